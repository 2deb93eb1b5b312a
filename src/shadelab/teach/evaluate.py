"""A student's GLSL function run for real on sampled inputs, against lighting.py.

Each exercise's function is compiled into a tiny vertex shader (glsl/harness/NAME.vert, the
student's chunk spliced in place of glsl/chunks/NAME.glsl) that writes its result for every
sample to a buffer by transform feedback, on the same llvmpipe context as the renders. The
expected values are lighting.py's, in float64, from the same float32 inputs. Where a result is
off, the first failing input is named with its class ("N.L < 0 gives 0.37, expected 0"), and
a hint names the classic mistake the results match: each mistake has a model (lighting.py's
functions with the mistake made), or, where GLSL leaves the result undefined (pow(0, 0)), the
set of inputs it shows on.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from shadelab import shaders
from shadelab.maths import lighting
from shadelab.maths.lighting import dot, normalize

RTOL, ATOL = 2e-4, 2e-5     # float32 on the GPU against float64: far inside one 8-bit step
SEED = 20261216             # the same samples every run


@dataclass
class Samples:
    inputs: dict                      # attribute (without "sample_") -> (S, k) float32
    category: np.ndarray              # (S,) the class of each input, for people
    batch: np.ndarray | None = None   # (S,) index into batches (basic_lighting)
    batches: list = field(default_factory=list)


@dataclass
class Verdict:
    passed: bool
    count: int
    failed: int
    first: str = ""                   # the first failing input, in words
    hints: list = field(default_factory=list)


@dataclass(frozen=True)
class Mistake:
    hint: str
    model: Callable | None = None     # (samples) -> what the mistake computes
    shows_on: Callable | None = None  # (samples) -> mask of inputs where an undefined result shows


# ------------------------------------------------------------------ running GLSL on the GPU

def run_harness(ctx, name: str, overrides: dict, samples: Samples, components: int) -> np.ndarray:
    """(S, components) float32: glsl/harness/NAME.vert at every sample, by transform feedback."""
    import moderngl

    from shadelab.backends.gl import set_uniform

    vert = shaders.assemble(f"harness/{name}.vert", "vertex", "330", "plain", overrides)
    count = len(samples.category)
    out = np.empty((count, components), np.float32)
    with ctx:
        try:
            prog = ctx.program(vertex_shader=vert.text, varyings=["result"])
        except moderngl.Error as e:
            raise shaders.ShaderError(shaders.map_program_log(str(e), vert, vert)) from None
        fbo = ctx.simple_framebuffer((1, 1))          # transform feedback needs a framebuffer bound
        fbo.use()
        buffers = {k: ctx.buffer(np.ascontiguousarray(v, np.float32)) for k, v in samples.inputs.items()}
        content = [(buf, f"{samples.inputs[k].shape[1]}f", f"sample_{k}") for k, buf in buffers.items()]
        vao = ctx.vertex_array(prog, content, skip_errors=True)
        groups = [(None, np.arange(count))] if samples.batch is None else \
            [(b, np.flatnonzero(samples.batch == i)) for i, b in enumerate(samples.batches)]
        result = ctx.buffer(reserve=count * components * 4)
        for uniforms, idx in groups:
            for k, v in (uniforms or {}).items():
                if k in prog:
                    set_uniform(prog[k], v)
            vao.transform(result, moderngl.POINTS, vertices=len(idx), first=int(idx[0]))
            got = np.frombuffer(result.read(size=len(idx) * components * 4), np.float32)
            out[idx] = got.reshape(-1, components)
        for x in (vao, result, fbo, prog, *buffers.values()):
            x.release()
    return out


# ------------------------------------------------------------------ judging the results

def close(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """(S,) per sample: every component finite and within tolerance of the expected value."""
    got = np.asarray(got, np.float64).reshape(len(got), -1)
    expected = np.asarray(expected, np.float64).reshape(len(expected), -1)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(got) & (np.abs(got - expected) <= ATOL + RTOL * np.abs(expected))
    return ok.all(axis=1)


def _num(x: np.ndarray) -> str:
    x = np.atleast_1d(np.asarray(x, np.float64))
    text = ", ".join(f"{v:.4g}" if abs(v) >= 1e-4 or v == 0 else "0" if abs(v) < 5e-8 else f"{v:.2g}" for v in x)
    return text if len(x) == 1 else f"({text})"


def judge(ex: ExerciseSamples, samples: Samples, got: np.ndarray) -> Verdict:
    expected = ex.expected(samples)
    ok = close(got, expected)
    verdict = Verdict(bool(ok.all()), len(ok), int((~ok).sum()))
    if verdict.passed:
        return verdict
    i = int(np.flatnonzero(~ok)[0])
    verdict.first = (f"{samples.category[i]} gives {_num(got[i])}, expected {_num(expected[i])}: "
                     f"{ex.call(samples, i)}")
    for m in ex.mistakes:
        if m.model is not None:
            model = m.model(samples)
            shows = ~close(model, expected)                     # where this mistake changes the result
            if shows.any() and close(got[shows], model[shows]).all():
                verdict.hints.append(m.hint)
        else:
            where = m.shows_on(samples)
            if where.any() and (~ok[where]).all():
                verdict.hints.append(m.hint)
    return verdict


# ------------------------------------------------------------------ the sampled inputs

def _rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


def _unit(rng: np.random.Generator, k: int) -> np.ndarray:
    v = rng.normal(size=(k, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _f32(*arrays: np.ndarray) -> list[np.ndarray]:
    return [np.asarray(a, np.float32).astype(np.float64) for a in arrays]


def _vec(v: np.ndarray) -> str:
    return _num(v)


@dataclass(frozen=True)
class ExerciseSamples:
    name: str
    components: int
    make: Callable            # () -> Samples
    expected: Callable        # (Samples) -> (S, components) float64 from lighting.py
    call: Callable            # (Samples, i) -> "lambert(N=..., L=...)"
    mistakes: tuple = ()


# 5.1.1 lambert -----------------------------------------------------------------------------

def _lambert_samples() -> Samples:
    rng = _rng()
    N, L = _unit(rng, 400), _unit(rng, 400)
    c = np.einsum("ij,ij->i", N, L)
    lit, dark = np.flatnonzero(c > 0.02)[:40], np.flatnonzero(c < -0.02)[:40]
    N = np.concatenate([N[lit], N[dark], [[0, 0, 1], [0, 1, 0]], N[lit[:2]]])
    L = np.concatenate([L[lit], L[dark], [[1, 0, 0], [0, 0, -1]], N[lit[:2]]])
    cat = ["N.L > 0"] * len(lit) + ["N.L < 0"] * len(dark) + ["N.L = 0"] * 2 + ["N = L"] * 2
    N, L = _f32(N, L)
    return Samples({"N": N, "L": L}, np.array(cat))


LAMBERT = ExerciseSamples(
    "lambert", 1, _lambert_samples,
    lambda s: lighting.lambert(s.inputs["N"], s.inputs["L"]),
    lambda s, i: f"lambert(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])})",
    (Mistake("no N.L > 0 guard: where the light is behind the surface (N.L < 0) Lambert's term is 0, "
             "max(N.L, 0), not N.L", lambda s: dot(s.inputs["N"], s.inputs["L"])),
     Mistake("abs(N.L): the side facing away from the light is lit as if it faced it; Lambert's term is "
             "max(N.L, 0)", lambda s: np.abs(dot(s.inputs["N"], s.inputs["L"])))))


# 5.1.3 distance_factor -------------------------------------------------------------------

def _distance_samples() -> Samples:
    rng = _rng()
    ks = [((1.0, 0.0, 0.0), "k = (1, 0, 0), no factor"), ((1.0, 0.1, 0.0), "kc and kl"),
          ((0.5, 0.0, 0.05), "kc and kq"), ((1.0, 0.1, 0.05), "kc, kl and kq"), ((0.0, 0.0, 1.0), "kq only")]
    k, dist, cat = [], [], []
    for kv, label in ks:
        d = np.concatenate([[1.0, 2.0], rng.uniform(0.2, 20.0, 14)])
        k += [kv] * len(d)
        dist += list(d)
        cat += [label] * len(d)
    k, dist = _f32(np.array(k), np.array(dist)[:, None])
    return Samples({"k": k, "dist": dist}, np.array(cat))


def _attenuation(k: np.ndarray, dist: np.ndarray) -> np.ndarray:
    return k[:, 0] + k[:, 1] * dist + k[:, 2] * dist * dist


DISTANCE_FACTOR = ExerciseSamples(
    "distance_factor", 1, _distance_samples,
    lambda s: lighting.distance_factor(s.inputs["k"], s.inputs["dist"][:, 0]),
    lambda s, i: f"distance_factor(k={_vec(s.inputs['k'][i])}, dist={_num(s.inputs['dist'][i])})",
    (Mistake("the factor divides: d = 1 / (kc + kl dist + kq dist^2), the reciprocal",
             lambda s: _attenuation(s.inputs["k"], s.inputs["dist"][:, 0])),
     Mistake("kq multiplies dist^2, not dist: d = 1 / (kc + kl dist + kq dist^2)",
             lambda s: 1.0 / (s.inputs["k"][:, 0]
                              + (s.inputs["k"][:, 1] + s.inputs["k"][:, 2]) * s.inputs["dist"][:, 0])),
     Mistake("k is (kc, kl, kq) in that order: k.x constant, k.y linear, k.z quadratic",
             lambda s: 1.0 / _attenuation(s.inputs["k"][:, ::-1], s.inputs["dist"][:, 0]))))


# 5.2 the highlights ----------------------------------------------------------------------

def _specular_samples(kind: str) -> Samples:
    rng = _rng()
    shininess = np.array([1, 2, 5, 10, 16, 32, 64, 128], np.float64)
    N, L, V, n, cat = [], [], [], [], []

    def add(Ns, Ls, Vs, ns, label):
        N.extend(Ns); L.extend(Ls); V.extend(Vs); n.extend(ns); cat.extend([label] * len(Ns))

    def cosine(Ns, Ls, Vs):
        if kind == "blinn":
            return dot(Ns, normalize(Ls + Vs))
        return dot(2.0 * dot(Ns, Ls)[:, None] * Ns - Ls, Vs)

    # near the mirror direction, where the highlight is bright; then everywhere else
    Nr, Lr = _unit(rng, 600), _unit(rng, 600)
    lit = dot(Nr, Lr) > 0.05
    Nr, Lr = Nr[lit], Lr[lit]
    R = 2.0 * dot(Nr, Lr)[:, None] * Nr - Lr
    Vr = normalize(R + 0.15 * _unit(rng, len(R)))
    if kind == "blinn":       # V with N.H near 1: H near N
        Vr = normalize(2.0 * dot(Nr, Lr)[:, None] * Nr - Lr + 0.15 * _unit(rng, len(R)))
    c = cosine(Nr, Lr, Vr)
    bright = np.flatnonzero(c > 0.2)[:24]
    add(Nr[bright], Lr[bright], Vr[bright], rng.choice(shininess, len(bright)), "N.L > 0 near the highlight")
    Na, La, Va = _unit(rng, 800), _unit(rng, 800), _unit(rng, 800)
    nl, ca = dot(Na, La), cosine(Na, La, Va)
    some = np.flatnonzero((nl > 0.05) & (ca > 0.05))[:16]
    add(Na[some], La[some], Va[some], rng.choice(shininess, len(some)), "N.L > 0")
    dark = np.flatnonzero(nl < -0.05)
    dark = np.concatenate([dark[ca[dark] > 0.4][:12], dark[ca[dark] <= 0.4][:12]])   # bright if unguarded
    add(Na[dark], La[dark], Va[dark], rng.choice(shininess, len(dark)), "N.L < 0 (the light behind the surface)")
    zero = np.flatnonzero((nl > 0.05) & (ca > 0.05))[16:24]
    add(Na[zero], La[zero], Va[zero], np.zeros(len(zero)), "shininess 0, N.L > 0")
    away = np.flatnonzero((nl > 0.05) & (ca < -0.05))
    add(Na[away[:8]], La[away[:8]], Va[away[:8]], np.zeros(8), f"shininess 0, N.L > 0, {_cos_name(kind)} < 0")
    add(Na[away[8:16]], La[away[8:16]], Va[away[8:16]], rng.choice(shininess, 8), f"N.L > 0, {_cos_name(kind)} < 0")
    Ns, Ls, Vs, ns = _f32(np.array(N), np.array(L), np.array(V), np.array(n)[:, None])
    return Samples({"N": Ns, "L": Ls, "V": Vs, "n": ns}, np.array(cat))


def _cos_name(kind: str) -> str:
    return "N.H" if kind == "blinn" else "R.V"


def _power(cosine: np.ndarray, n: np.ndarray, lit: np.ndarray | bool) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.where(n == 0, 1.0, np.power(np.maximum(cosine, 0.0), n))
    return np.where(lit, p, 0.0)


def _specular(kind: str) -> ExerciseSamples:
    fn = lighting.specular_blinn if kind == "blinn" else lighting.specular_phong
    cos_name = _cos_name(kind)

    def args(s):
        return s.inputs["N"], s.inputs["L"], s.inputs["V"], s.inputs["n"][:, 0]

    def cosine(s):
        N, L, V, _ = args(s)
        return dot(N, normalize(L + V)) if kind == "blinn" else lighting.phong_cosine(N, L, V)

    def no_guard(s):
        return _power(cosine(s), args(s)[3], True)

    mistakes = [Mistake(f"no N.L > 0 guard: there is no highlight where the light is behind the surface "
                        f"(f = 0 where N.L <= 0), whatever {cos_name} is", no_guard)]
    if kind == "blinn":
        mistakes.append(Mistake(
            "un-normalised H: H = (L + V) / |L + V| is a unit vector; N.(L + V) is |L + V| times too large",
            lambda s: _power(dot(s.inputs["N"], s.inputs["L"] + s.inputs["V"]), args(s)[3],
                             dot(s.inputs["N"], s.inputs["L"]) > 0)))
        mistakes.append(Mistake(
            "Phong's R.V instead of Blinn's N.H: this chunk is Blinn's half vector, H = (L + V) / |L + V|",
            lambda s: lighting.specular_phong(*args(s))))
    else:
        mistakes.append(Mistake(
            "reflect(L, N) sign: GLSL's reflect(I, N) reflects an incoming direction, I - 2 (N.I) N; the light "
            "arrives along -L, so R = reflect(-L, N) = 2 (N.L) N - L",
            lambda s: _power(-lighting.phong_cosine(*args(s)[:3]), args(s)[3], dot(s.inputs["N"], s.inputs["L"]) > 0)))
        mistakes.append(Mistake(
            "Blinn's N.H instead of Phong's R.V: this chunk is Phong's reflection vector, R = 2 (N.L) N - L",
            lambda s: lighting.specular_blinn(*args(s))))
    mistakes.append(Mistake(
        f"pow(0, 0): GLSL leaves pow(x, y) undefined for x = 0, y <= 0 (llvmpipe gives 0); with shininess 0 the "
        f"highlight is x^0 = 1 on the lit side even where max({cos_name}, 0) = 0: test n == 0",
        shows_on=lambda s: (args(s)[3] == 0) & (dot(s.inputs["N"], s.inputs["L"]) > 0) & (cosine(s) <= 0)))
    mistakes.append(Mistake(
        f"pow of a negative number: GLSL leaves pow(x, y) undefined for x < 0; clamp first, max({cos_name}, 0)",
        shows_on=lambda s: (args(s)[3] > 0) & (dot(s.inputs["N"], s.inputs["L"]) > 0) & (cosine(s) < 0)))
    return ExerciseSamples(
        f"specular_{kind}", 1, lambda: _specular_samples(kind), lambda s: fn(*args(s)),
        lambda s, i: (f"specular_{kind}(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])}, "
                      f"V={_vec(s.inputs['V'][i])}, n={_num(s.inputs['n'][i])})"),
        tuple(mistakes))


# 5.2 the whole model: light0_color -------------------------------------------------------

def _light(position, Ia=0.3, Id=0.7, Is=1.0, k=(1.0, 0.0, 0.0)):
    from shadelab.frame import Light
    from shadelab.maths import glmath

    p = np.array(position, np.float32)
    v4 = lambda x: np.array((x, x, x, 1.0), np.float32)
    return Light(p, v4(Ia), v4(Id), v4(Is), np.array(k, np.float32), glmath.normalize3(p[:3]),
                 glmath.infinite_half_vector(p[:3]), p)


@dataclass(frozen=True)
class Batch:
    """One set of uniforms for light0_color, and the Python values that feed them."""
    label: str
    light0: object
    Ka: tuple
    Kd: tuple
    Ks: tuple
    n: float
    Ke: tuple = (0.0, 0.0, 0.0)
    Ia_model: float = 0.2
    local_viewer: bool = False
    specular_model: int = 0

    def material(self):
        from shadelab.frame import Material

        f = lambda x: np.array(x + (1.0,) * (4 - len(x)), np.float32)
        return Material(f(self.Ka), f(self.Kd), f(self.Ks), f(self.Ke), float(self.n))

    def uniforms(self) -> dict:
        L = self.light0
        m = self.material()
        return {"light0.position": L.position, "light0.Ia": L.Ia[:3], "light0.Id": L.Id[:3], "light0.Is": L.Is[:3],
                "light0.k": L.k, "Ia_model": np.full(3, self.Ia_model, np.float32), "local_viewer": self.local_viewer,
                "specular_model": self.specular_model, "Ka": m.Ka, "Kd": m.Kd, "Ks": m.Ks[:3], "Ke": m.Ke[:3],
                "n": m.n}


BATCHES = (
    Batch("the chapter's red sphere (no specular material)", _light((0.2, 1.57, -5.15, 1.0)),
          (1.0, 0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), 0.0),
    Batch("the specular sphere, Brillo 64", _light((0.2, 1.57, -5.15, 1.0)),
          (1.0, 0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0), 64.0),
    Batch("an attenuated light, a local viewer, Phong's (R.V)^n, emission",
          _light((3.0, 2.0, -3.0, 1.0), k=(1.0, 0.1, 0.05)),
          (0.2, 0.4, 0.6, 1.0), (0.3, 0.5, 0.7, 0.8), (0.9, 0.8, 0.7), 16.0, Ke=(0.1, 0.05, 0.0),
          local_viewer=True, specular_model=1),
    Batch("a directional light, shininess 0", _light((1.0, 2.0, 3.0, 0.0)),
          (0.0, 0.6, 0.2, 1.0), (0.0, 0.6, 0.2, 1.0), (0.5, 0.5, 0.5), 0.0),
    Batch("a bright light: the sum goes over 1", _light((0.0, 4.0, -2.0, 1.0), Ia=0.6, Id=1.0),
          (1.0, 0.8, 0.2, 1.0), (1.0, 0.8, 0.2, 1.0), (1.0, 1.0, 1.0), 8.0, Ia_model=0.6),
)


def _basic_samples() -> Samples:
    rng = _rng()
    P, N, batch, cat = [], [], [], []
    for i, b in enumerate(BATCHES):
        p = np.array([0.0, 0.0, -6.0]) + rng.uniform(-2.0, 2.0, (40, 3))
        pos = np.asarray(b.light0.position, np.float64)
        to_light = normalize(pos[:3] / pos[3] - p) if pos[3] else np.broadcast_to(normalize(pos[:3]), p.shape)
        # most normals face the light (highlights, diffuse), some face away
        nrm = normalize(np.where(np.arange(40)[:, None] < 28, to_light + 0.6 * _unit(rng, 40), _unit(rng, 40)))
        P.append(p); N.append(nrm); batch += [i] * 40; cat += [b.label] * 40
    Ps, Ns = _f32(np.concatenate(P), np.concatenate(N))
    return Samples({"P": Ps, "N": Ns}, np.array(cat), np.array(batch), [b.uniforms() for b in BATCHES])


def _per_batch(s: Samples, fn: Callable) -> np.ndarray:
    out = np.empty((len(s.category), 4))
    for i, b in enumerate(BATCHES):
        idx = s.batch == i
        out[idx] = fn(s.inputs["P"][idx], s.inputs["N"][idx], b)
    return out


def _expected_light0_color(s: Samples) -> np.ndarray:
    from shadelab.scene import SPECULAR_MODELS
    return _per_batch(s, lambda P, N, b: lighting.light0_color(
        P, N, b.light0, b.material(), np.full(4, b.Ia_model), b.local_viewer, SPECULAR_MODELS[b.specular_model]))


def basic_model(P: np.ndarray, N: np.ndarray, b: Batch, clamp: bool = True, d_on_all: bool = False,
                no_model_ambient: bool = False, no_light_ambient: bool = False, blinn_only: bool = False,
                infinite_only: bool = False, unnormalised_L: bool = False, d_divides: bool = False) -> np.ndarray:
    """chunks/basic_lighting.glsl composed from lighting.py's functions, with one mistake made
    on request (all off: lighting.light0_color, tests/test_teach_exercises.py checks it)."""
    pos = np.asarray(b.light0.position, np.float64)
    m = b.material()
    Ka, Kd, Ks, Ke = (np.asarray(x, np.float64) for x in (m.Ka, m.Kd, m.Ks, m.Ke))
    Ia, Id, Is = (np.asarray(x, np.float64)[:3] for x in (b.light0.Ia, b.light0.Id, b.light0.Is))
    if pos[3] != 0:
        VP = pos[:3] / pos[3] - P
        dist = np.sqrt(dot(VP, VP))
        L = VP if unnormalised_L else VP / dist[:, None]
        d = lighting.distance_factor(np.asarray(b.light0.k, np.float64), dist)
        d = 1.0 / d if d_divides else d
    else:
        L = np.broadcast_to(normalize(pos[:3]), P.shape)
        d = np.ones(len(P))
    V = normalize(-P) if b.local_viewer and not infinite_only else np.broadcast_to([0.0, 0.0, 1.0], P.shape)
    spec = lighting.specular_phong if b.specular_model == 1 and not blinn_only else lighting.specular_blinn
    h = spec(N, L, V, m.n)
    inner = (0 if no_light_ambient else lighting.ambient(Ka[:3], Ia)) + Kd[:3] * Id * lighting.lambert(N, L)[:, None] \
        + Ks[:3] * Is * h[:, None]
    outer = Ke[:3] + (0 if no_model_ambient else lighting.ambient(Ka[:3], np.full(3, b.Ia_model)))
    I = d[:, None] * (outer + inner) if d_on_all else outer + d[:, None] * inner
    rgba = np.concatenate([I, np.full((len(P), 1), Kd[3])], axis=1)
    return np.clip(rgba, 0.0, 1.0) if clamp else rgba


def _mistake(**flag) -> Callable:
    return lambda s: _per_batch(s, lambda P, N, b: basic_model(P, N, b, **flag))


BASIC_LIGHTING = ExerciseSamples(
    "basic_lighting", 4, _basic_samples, _expected_light0_color,
    lambda s, i: f"light0_color(P={_vec(s.inputs['P'][i])}, N={_vec(s.inputs['N'][i])})",
    (Mistake("no clamp: each channel of I is clamped to [0, 1], as fixed-function GL clamps it", _mistake(clamp=False)),
     Mistake("the distance factor d multiplies the light's terms only; Ke and the scene's ambient Ka Ia_model stay "
             "outside it", _mistake(d_on_all=True)),
     Mistake("the scene's ambient Ka Ia_model is missing (5.1.2)", _mistake(no_model_ambient=True)),
     Mistake("the light's own ambient Ka Ia is missing (5.1.2)", _mistake(no_light_ambient=True)),
     Mistake("specular_model == 1 asks for Phong's (R.V)^n: specular_phong", _mistake(blinn_only=True)),
     Mistake("local_viewer: V = normalize(-P), towards the eye at the origin, instead of (0, 0, 1)",
             _mistake(infinite_only=True)),
     Mistake("L is a unit vector: normalize(light0.position.xyz / light0.position.w - P)",
             _mistake(unnormalised_L=True)),
     Mistake("distance_factor() is already 1 / (kc + kl dist + kq dist^2): multiply by it", _mistake(d_divides=True))))


FUNCTIONS = {e.name: e for e in (LAMBERT, DISTANCE_FACTOR, _specular("blinn"), _specular("phong"), BASIC_LIGHTING)}


def evaluate(name: str, ctx, overrides: dict) -> tuple[Verdict, Samples, np.ndarray]:
    """Run the student's function (overrides in place of chunks/NAME.glsl) on its samples."""
    ex = FUNCTIONS[name]
    samples = ex.make()
    got = run_harness(ctx, name, overrides, samples, ex.components)
    return judge(ex, samples, got), samples, got
