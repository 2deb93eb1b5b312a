"""A student's GLSL function run for real on sampled inputs, against lighting.py.

Each exercise's function is compiled into a tiny vertex shader (glsl/harness/NAME.vert, the
student's chunk spliced in place of glsl/chunks/NAME.glsl) that writes its result for every
sample to a buffer by transform feedback, on the same llvmpipe context as the renders. The
expected values are lighting.py's, in float64, from the same float32 inputs. Where a result is
off, the first failing input is named with its class ("N.L < 0 gives 0.37, expected 0"), and
a hint names the classic mistake the results equal: each mistake has a model (lighting.py's
functions with the mistake made) that the results must equal on every input, or, where GLSL
leaves the result undefined (pow(0, 0)), the set of inputs it explains, which must hold every
failing input. An answer that is wrong in another way too gets no hint: a wrong diagnosis
misleads more than none. `lesson_data` gives the samples, the expected values, the models and
the rule to a port (the playground's lesson mode).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from shadelab import shaders
from shadelab.maths import lighting
from shadelab.maths.lighting import dot, normalize
from shadelab.output.files import jsonable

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
    mistakes: list = field(default_factory=list)   # the ids of the hinted mistakes
    first_index: int | None = None    # the index of the first failing input


@dataclass(frozen=True)
class Mistake:
    id: str                           # a stable name, for tests and the playground
    hint: str
    model: Callable | None = None     # (samples) -> what the mistake computes
    explains: Callable | None = None  # (samples) -> mask of inputs where an undefined result may show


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
    verdict.first_index = i
    verdict.first = (f"{samples.category[i]} gives {_num(got[i])}, expected {_num(expected[i])}: "
                     f"{ex.call(samples, i)}")
    for m in ex.mistakes:
        if matches(m, samples, got, ok):
            verdict.hints.append(m.hint)
            verdict.mistakes.append(m.id)
    return verdict


def matches(m: Mistake, samples: Samples, got: np.ndarray, ok: np.ndarray) -> bool:
    """The rule for a hint (lesson_data's docstring states it for a port): with a model, the
    student's output equals the model's on every sampled input; without one, every failing
    input is one the mistake explains (and at least one fails)."""
    if m.model is not None:
        return bool(close(got, m.model(samples)).all())
    return bool((~ok).any() and not (~ok & ~m.explains(samples)).any())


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
    N, L = (np.concatenate([N[lit], N[dark], [[0, 0, 1], [0, 1, 0]], N[lit[:2]]]),
            np.concatenate([L[lit], L[dark], [[1, 0, 0], [0, 0, -1]], N[lit[:2]]]))
    cat = ["N.L > 0"] * len(lit) + ["N.L < 0"] * len(dark) + ["N.L = 0"] * 2 + ["N = L"] * 2
    N, L = _f32(N, L)
    return Samples({"N": N, "L": L}, np.array(cat))


def _NL(s: Samples) -> np.ndarray:
    return dot(s.inputs["N"], s.inputs["L"])


LAMBERT = ExerciseSamples(
    "lambert", 1, _lambert_samples,
    lambda s: lighting.lambert(s.inputs["N"], s.inputs["L"]),
    lambda s, i: f"lambert(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])})",
    (Mistake("no_guard", "no N.L > 0 guard: where the light is behind the surface (N.L < 0) Lambert's term is 0, "
             "max(N.L, 0), not N.L", _NL),
     Mistake("abs", "abs(N.L): the side facing away from the light is lit as if it faced it; Lambert's term is "
             "max(N.L, 0)", lambda s: np.abs(_NL(s))),
     Mistake("flipped", "the sign of N or of L is flipped: your result is max(-N.L, 0), lit where the light is "
             "behind the surface; L points from the surface towards the light and N out of the surface",
             lambda s: np.maximum(-_NL(s), 0.0)),
     Mistake("min", "min for max: min(N.L, 0) is 0 on the lit side and negative on the dark side; the guard is "
             "max(N.L, 0)", lambda s: np.minimum(_NL(s), 0.0)),
     Mistake("half_lambert", "0.5 N.L + 0.5 is the wrapped (\"half\") Lambert of later games, not 5.1.1: the dark "
             "side must be 0, max(N.L, 0)", lambda s: 0.5 * _NL(s) + 0.5),
     Mistake("step", "the guard without the cosine: 1 wherever N.L > 0; Lambert's term falls off as N.L, "
             "max(N.L, 0)", lambda s: (_NL(s) > 0).astype(np.float64))))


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


def _d(k: np.ndarray, dist: np.ndarray) -> np.ndarray:
    return k[:, 0] + k[:, 1] * dist + k[:, 2] * dist * dist


def _k_dist(s: Samples) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return s.inputs["k"][:, 0], s.inputs["k"][:, 1], s.inputs["k"][:, 2], s.inputs["dist"][:, 0]


def _no_linear(s: Samples) -> np.ndarray:
    kc, _, kq, dist = _k_dist(s)
    return kc + kq * dist * dist


DISTANCE_FACTOR = ExerciseSamples(
    "distance_factor", 1, _distance_samples,
    lambda s: lighting.distance_factor(s.inputs["k"], s.inputs["dist"][:, 0]),
    lambda s, i: f"distance_factor(k={_vec(s.inputs['k'][i])}, dist={_num(s.inputs['dist'][i])})",
    (Mistake("reciprocal", "1 / (kc + kl dist + kq dist^2) is OpenGL's multiplier 1 / d, its attenuation: the "
             "distance factor is the divisor itself, d = kc + kl dist + kq dist^2 (basic_lighting divides by it)",
             lambda s: 1.0 / _d(s.inputs["k"], s.inputs["dist"][:, 0])),
     Mistake("kq_dist", "kq multiplies dist^2, not dist: d = kc + kl dist + kq dist^2",
             lambda s: s.inputs["k"][:, 0] + (s.inputs["k"][:, 1] + s.inputs["k"][:, 2]) * s.inputs["dist"][:, 0]),
     Mistake("k_order", "k is (kc, kl, kq) in that order: k.x constant, k.y linear, k.z quadratic",
             lambda s: _d(s.inputs["k"][:, ::-1], s.inputs["dist"][:, 0])),
     Mistake("no_linear", "the linear term kl dist is missing: d = kc + kl dist + kq dist^2", _no_linear)))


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

    def lit(s):
        return dot(s.inputs["N"], s.inputs["L"]) > 0

    def swapped_pow(s):
        n = args(s)[3]
        with np.errstate(divide="ignore"):
            p = np.where(n == 0, 1.0, np.power(n, np.maximum(cosine(s), 0.0)))
        return np.where(lit(s), p, 0.0)

    mistakes = [Mistake("no_guard", f"no N.L > 0 guard: there is no highlight where the light is behind the surface "
                        f"(f = 0 where N.L <= 0), whatever {cos_name} is", no_guard)]
    if kind == "blinn":
        mistakes.append(Mistake(
            "unnormalised_H",
            "un-normalised H: H = (L + V) / |L + V| is a unit vector; N.(L + V) is |L + V| times too large",
            lambda s: _power(dot(s.inputs["N"], s.inputs["L"] + s.inputs["V"]), args(s)[3], lit(s))))
        mistakes.append(Mistake(
            "flipped_V", "H = normalize(L - V): V points from the surface towards the eye, so H = (L + V) / |L + V|",
            lambda s: _power(dot(s.inputs["N"], normalize(s.inputs["L"] - s.inputs["V"])), args(s)[3], lit(s))))
        mistakes.append(Mistake(
            "phong", "Phong's R.V instead of Blinn's N.H: this chunk is Blinn's half vector, H = (L + V) / |L + V|",
            lambda s: lighting.specular_phong(*args(s))))
    else:
        mistakes.append(Mistake(
            "reflect_sign",
            "the sign of R (or of V) is flipped: GLSL's reflect(I, N) reflects an incoming direction, I - 2 (N.I) N; "
            "the light arrives along -L, so R = reflect(-L, N) = 2 (N.L) N - L, and V points from the surface "
            "towards the eye",
            lambda s: _power(-lighting.phong_cosine(*args(s)[:3]), args(s)[3], lit(s))))
        mistakes.append(Mistake(
            "blinn", "Blinn's N.H instead of Phong's R.V: this chunk is Phong's reflection vector, R = 2 (N.L) N - L",
            lambda s: lighting.specular_blinn(*args(s))))
    mistakes.append(Mistake(
        "flipped_L", "L is taken from the light to the point: L is the unit vector from the surface towards the "
        "light, so the lit side is N.L > 0" + (" and H = (L + V) / |L + V|" if kind == "blinn" else
                                                " and R = 2 (N.L) N - L"),
        lambda s: fn(s.inputs["N"], -s.inputs["L"], s.inputs["V"], s.inputs["n"][:, 0])))
    mistakes.append(Mistake(
        "flipped_N", "N points into the surface: N is the outward unit normal, so the lit side is N.L > 0",
        lambda s: fn(-s.inputs["N"], s.inputs["L"], s.inputs["V"], s.inputs["n"][:, 0])))
    mistakes.append(Mistake(
        "swapped_pow", f"pow(n, {cos_name}): pow(x, y) is x^y, so the highlight is pow({cos_name}, n)", swapped_pow))
    mistakes.append(Mistake(
        "pow00",
        f"pow(0, 0): GLSL leaves pow(x, y) undefined for x = 0, y <= 0 (llvmpipe gives 0); with shininess 0 the "
        f"highlight is x^0 = 1 on the lit side even where max({cos_name}, 0) = 0: test n == 0",
        explains=lambda s: (args(s)[3] == 0) & lit(s) & (cosine(s) <= 0)))
    mistakes.append(Mistake(
        "pow_negative",
        f"pow of a negative number: GLSL leaves pow(x, y) undefined for x < 0; clamp first, max({cos_name}, 0)",
        explains=lambda s: (args(s)[3] > 0) & lit(s) & (cosine(s) < 0)))
    return ExerciseSamples(
        f"specular_{kind}", 1, lambda: _specular_samples(kind), lambda s: fn(*args(s)),
        lambda s, i: (f"specular_{kind}(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])}, "
                      f"V={_vec(s.inputs['V'][i])}, n={_num(s.inputs['n'][i])})"),
        tuple(mistakes))


# 5.2 the whole model: light0_color -------------------------------------------------------

def _light(position, Ia=0.3, Ii=0.7, Is=1.0, k=(1.0, 0.0, 0.0)):
    from shadelab.frame import Light
    from shadelab.maths import glmath

    p = np.array(position, np.float32)
    v4 = lambda x: np.array((x, x, x, 1.0), np.float32)
    return Light(p, v4(Ia), v4(Ii), v4(Is), np.array(k, np.float32), glmath.normalize3(p[:3]),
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
    specular_model: int = lighting.BLINN

    def material(self):
        from shadelab.frame import Material

        f = lambda x: np.array(x + (1.0,) * (4 - len(x)), np.float32)
        return Material(f(self.Ka), f(self.Kd), f(self.Ks), f(self.Ke), float(self.n))

    def uniforms(self) -> dict:
        L = self.light0
        m = self.material()
        return {"light0.position": L.position, "light0.Ia": L.Ia[:3], "light0.Ii": L.Ii[:3], "light0.Is": L.Is[:3],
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
          local_viewer=True, specular_model=lighting.PHONG),
    Batch("a directional light, shininess 0", _light((1.0, 2.0, 3.0, 0.0)),
          (0.0, 0.6, 0.2, 1.0), (0.0, 0.6, 0.2, 1.0), (0.5, 0.5, 0.5), 0.0),
    Batch("a bright light: the sum goes over 1", _light((0.0, 4.0, -2.0, 1.0), Ia=0.6, Ii=1.0),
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
    return _per_batch(s, lambda P, N, b: lighting.light0_color(
        P, N, b.light0, b.material(), np.full(4, b.Ia_model), b.local_viewer, b.specular_model))


def basic_model(P: np.ndarray, N: np.ndarray, b: Batch, clamp: bool = True, d_on_all: bool = False,
                no_model_ambient: bool = False, no_light_ambient: bool = False, blinn_only: bool = False,
                infinite_only: bool = False, unnormalised_L: bool = False, d_multiplies: bool = False,
                flipped_L: bool = False, flipped_V: bool = False, position_as_direction: bool = False,
                alpha_one: bool = False, clamp_light_only: bool = False) -> np.ndarray:
    """chunks/basic_lighting.glsl composed from lighting.py's functions, with one mistake made
    on request (all off: lighting.light0_color, tests/test_teach_exercises.py checks it)."""
    pos = np.asarray(b.light0.position, np.float64)
    m = b.material()
    Ka, Kd, Ks, Ke = (np.asarray(x, np.float64) for x in (m.Ka, m.Kd, m.Ks, m.Ke))
    Ia, Ii, Is = (np.asarray(x, np.float64)[:3] for x in (b.light0.Ia, b.light0.Ii, b.light0.Is))
    if pos[3] != 0:
        VP = pos[:3] / pos[3] - P
        dist = np.sqrt(dot(VP, VP))
        L = VP if unnormalised_L else VP / dist[:, None]
        if position_as_direction:
            L = np.broadcast_to(normalize(pos[:3]), P.shape)
        d = lighting.distance_factor(np.asarray(b.light0.k, np.float64), dist)
    else:
        L = np.broadcast_to(normalize(pos[:3]), P.shape)
        d = np.ones(len(P))
    L = -L if flipped_L else L
    V = normalize(-P) if b.local_viewer and not infinite_only else np.broadcast_to([0.0, 0.0, 1.0], P.shape)
    V = -V if flipped_V else V
    spec = lighting.specular_phong if b.specular_model == lighting.PHONG and not blinn_only else lighting.specular_blinn
    h = spec(N, L, V, m.n)
    inner = (0 if no_light_ambient else lighting.ambient(Ka[:3], Ia)) + Kd[:3] * Ii * lighting.lambert(N, L)[:, None] \
        + Ks[:3] * Is * h[:, None]
    outer = Ke[:3] + (0 if no_model_ambient else lighting.ambient(Ka[:3], np.full(3, b.Ia_model)))
    att = (d if d_multiplies else 1.0 / d)[:, None]   # the light's terms divided by d (5.1.3)
    if clamp_light_only:                           # the light's terms clamped, the sum not
        return np.concatenate([outer + np.clip(att * inner, 0.0, 1.0), np.full((len(P), 1), Kd[3])], axis=1)
    I = att * (outer + inner) if d_on_all else outer + att * inner
    rgba = np.concatenate([I, np.full((len(P), 1), 1.0 if alpha_one else Kd[3])], axis=1)
    return np.clip(rgba, 0.0, 1.0) if clamp else rgba


def _mistake(**flag) -> Callable:
    return lambda s: _per_batch(s, lambda P, N, b: basic_model(P, N, b, **flag))


BASIC_LIGHTING = ExerciseSamples(
    "basic_lighting", 4, _basic_samples, _expected_light0_color,
    lambda s, i: f"light0_color(P={_vec(s.inputs['P'][i])}, N={_vec(s.inputs['N'][i])})",
    (Mistake("no_clamp", "no clamp: each channel of I is clamped to [0, 1], as fixed-function GL clamps it",
             _mistake(clamp=False)),
     Mistake("d_on_all", "the distance factor d divides the light's terms only; Ke and the scene's ambient "
             "Ka Ia_model stay outside it", _mistake(d_on_all=True)),
     Mistake("no_model_ambient", "the scene's ambient Ka Ia_model is missing (5.1.2)", _mistake(no_model_ambient=True)),
     Mistake("no_light_ambient", "the light's own ambient Ka Ia is missing (5.1.2)", _mistake(no_light_ambient=True)),
     Mistake("blinn_only", "specular_model == PHONG asks for Phong's (R.V)^n: specular_phong",
             _mistake(blinn_only=True)),
     Mistake("infinite_viewer", "local_viewer: V = normalize(-P), towards the eye at the origin, instead of (0, 0, 1)",
             _mistake(infinite_only=True)),
     Mistake("unnormalised_L", "L is a unit vector: normalize(light0.position.xyz / light0.position.w - P)",
             _mistake(unnormalised_L=True)),
     Mistake("d_multiplies", "the chapter divides the light's terms by d = distance_factor(light0.k, dist), "
             "kc + kl dist + kq dist^2, which grows with the distance: (...) / d, or (1.0 / d) * (...), not d * (...)",
             _mistake(d_multiplies=True)),
     Mistake("flipped_L", "L points from the light to the point: L is the unit vector from the point towards the "
             "light, normalize(light0.position.xyz / light0.position.w - P)", _mistake(flipped_L=True)),
     Mistake("flipped_V", "V points from the eye to the point: V is towards the viewer, normalize(-P) with "
             "local_viewer, else (0, 0, 1)", _mistake(flipped_V=True)),
     Mistake("position_as_direction", "a positional light (w != 0) is a point, not a direction: L = "
             "normalize(light0.position.xyz / light0.position.w - P), which changes over the surface",
             _mistake(position_as_direction=True)),
     Mistake("alpha_one", "the lit alpha is Kd.a, the diffuse coefficient's alpha, not 1", _mistake(alpha_one=True)),
     Mistake("clamp_light_only", "the clamp is in the wrong place: clamping the light's terms (...) / d leaves the sum "
             "with Ke and Ka Ia_model above 1; clamp the whole I, clamp(vec4(I, Kd.a), 0.0, 1.0)",
             _mistake(clamp_light_only=True))))


FUNCTIONS = {e.name: e for e in (LAMBERT, DISTANCE_FACTOR, _specular("blinn"), _specular("phong"), BASIC_LIGHTING)}


def evaluate(name: str, ctx, overrides: dict) -> tuple[Verdict, Samples, np.ndarray]:
    """Run the student's function (overrides in place of chunks/NAME.glsl) on its samples."""
    ex = FUNCTIONS[name]
    samples = ex.make()
    got = run_harness(ctx, name, overrides, samples, ex.components)
    return judge(ex, samples, got), samples, got


# ------------------------------------------------------------------ the data a port judges with

LESSON_SCHEMA = 1
PHONG_SHADING_MISTAKES = (   # judged per pixel by shadelab.teach.exercises.phong_shading_samples
    ("per_vertex", "lighting per vertex where per fragment was asked: the pixels equal Gouraud shading (5.3); "
                   "move light0_color into shade_fragment and pass P and N on from shade_vertex"),
    ("unnormalised_N", "the interpolated normal is shorter than 1 between the vertices: normalize(v_N) before "
                       "lighting the fragment"),
    ("object_space", "lighting in the wrong space: in_P and in_N are the model's own (object-space) coordinates, "
                     "but the light and the viewer are in eye space; pass on the eye-space P and N that "
                     "shade_vertex receives"),
)


def _rows(a: np.ndarray) -> list:
    """(S, k) as a list of S lists of k floats, every one finite (JSON has no NaN)."""
    a = np.asarray(a, np.float64).reshape(len(a), -1)
    assert np.isfinite(a).all(), "a sampled value or a model output is not finite"
    return a.tolist()


def lesson_data(name: str) -> dict:
    """Everything a port (the playground's lesson mode) needs to judge exercise `name` as
    `shadelab exercise check` judges its sampled inputs; JSON-serialisable. Schema 1:

        schema       1
        name         "lambert"; section "5.1.1"; summary: one line
        formula      the formula to write, text ("max(N.L, 0)")
        why          [two lines of text]
        stub         the text `shadelab exercise start NAME` writes (the student's file)
        chunk        the glsl/ path the student's file replaces ("chunks/lambert.glsl")
        harness      the glsl/ path of the vertex shader that runs it ("harness/lambert.vert"), or
                     null (phong_shading: judged per pixel by the CLI only; samples is null)
        varying      the transform-feedback output of the harness ("result"), `components` floats
        components   1 (a float) or 4 (a vec4)
        tolerance    {"rtol": r, "atol": a}
        samples      {attributes: {"sample_N": [[x, y, z], ...], ...}  one row per input, S rows
                      category:   [S strings], the class of each input, for people
                      calls:      [S strings], the call in words ("lambert(N=(...), L=(...))")
                      batch:      [S ints] or null: input i runs under uniforms[batch[i]]
                      uniforms:   [{GLSL uniform name: number | bool | [numbers]}, ...] ([] if none)
                      expected:   [S lists of `components` floats], lighting.py in float64}
        mistakes     [{id, hint,
                       model:    [S lists of `components` floats]: what the mistake computes, or null
                       explains: [S bools] (model null): inputs where its undefined result may show}]

    The judging rule, with got[i] the harness's float32 output for input i, as float64:
      close(a, b) at i  <=>  for every component c: a[i][c] is finite and
                             |a[i][c] - b[i][c]| <= atol + rtol * |b[i][c]|
      ok[i]  = close(got, expected) at i; the exercise passes when ok[i] for every i; else the
      first failing input is the smallest i with not ok[i].
      A failing answer gets the hint of each mistake m, in list order, for which
        m.model is not null and close(got, m.model) at every i, or
        m.model is null and m.explains[i] for every i with not ok[i].
      A passing answer gets no hint. (judge_data below runs this rule on these lists; tests check
      it against judge() and `shadelab exercise check --json`'s samples.mistakes.)

    Running the harness in WebGL2: assemble `harness` for GLSL ES 3.00 with the student's text in
    place of `chunk` (the include rule of shadelab.shaders), link it with any fragment shader,
    capture `varying` by transform feedback (RASTERIZER_DISCARD, POINTS, one vertex per input)
    with each attribute from samples.attributes; with batch, draw each batch's inputs (they are
    consecutive) under its uniforms. phong_shading has no harness: its mistakes (model and
    explains null) are judged per pixel by the CLI only.
    """
    from shadelab.teach.exercises import exercise, stub

    ex = exercise(name)
    out = {"schema": LESSON_SCHEMA, "name": ex.name, "section": ex.equation, "summary": ex.summary,
           "formula": ex.formula, "why": list(ex.why), "stub": stub(ex), "chunk": f"chunks/{ex.name}.glsl",
           "tolerance": {"rtol": RTOL, "atol": ATOL}}
    if name not in FUNCTIONS:
        return {**out, "harness": None, "varying": None, "components": None, "samples": None,
                "mistakes": [{"id": i, "hint": h, "model": None, "explains": None} for i, h in PHONG_SHADING_MISTAKES]}
    fn = FUNCTIONS[name]
    s = fn.make()
    count = len(s.category)
    samples = {"attributes": {f"sample_{k}": _rows(v) for k, v in s.inputs.items()},
               "category": [str(c) for c in s.category], "calls": [fn.call(s, i) for i in range(count)],
               "batch": None if s.batch is None else [int(b) for b in s.batch],
               "uniforms": [{k: jsonable(v) for k, v in b.items()} for b in s.batches],
               "expected": _rows(fn.expected(s))}
    mistakes = [{"id": m.id, "hint": m.hint, "model": _rows(m.model(s)) if m.model is not None else None,
                 "explains": None if m.model is not None else [bool(x) for x in m.explains(s)]}
                for m in fn.mistakes]
    return {**out, "harness": f"harness/{ex.name}.vert", "varying": "result", "components": fn.components,
            "samples": samples, "mistakes": mistakes}


def judge_data(data: dict, got: list) -> dict:
    """lesson_data's judging rule on plain lists, as a port runs it: {passed, failed, first, mistakes}."""
    tol = data["tolerance"]

    def close(a, b):
        a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
        with np.errstate(invalid="ignore"):
            return (np.isfinite(a) & (np.abs(a - b) <= tol["atol"] + tol["rtol"] * np.abs(b))).all(axis=1)

    ok = close(got, data["samples"]["expected"])
    if ok.all():
        return {"passed": True, "failed": 0, "first": None, "mistakes": []}
    hinted = [m["id"] for m in data["mistakes"]
              if (m["model"] is not None and close(got, m["model"]).all())
              or (m["model"] is None and np.asarray(m["explains"])[~ok].all())]
    return {"passed": False, "failed": int((~ok).sum()), "first": int(np.flatnonzero(~ok)[0]), "mistakes": hinted}
