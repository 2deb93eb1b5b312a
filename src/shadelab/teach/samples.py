"""The sampled inputs of each function exercise, lighting.py's values for them, and the classic mistakes.

Each function exercise (FUNCTIONS) has its inputs, chosen so that every class of input a mistake
shows on is there (the light behind the surface, shininess 0, ...), each with its class in words;
its expected values, lighting.py's functions in float64 on the same float32 inputs; and its classic
mistakes, each with a hint and a model of what it computes: lighting.py's own functions called with
the mistake made (an argument flipped, a function of light0_color swapped), or, where GLSL leaves
the result undefined (pow(0, 0)), the inputs it explains. shadelab.teach.judging judges a student's
results against them; phong_shading, a whole stage, has its mistakes as edits of the real chunk,
rendered for real (shadelab.teach.steps).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from shadelab.frame import Light, Material
from shadelab.maths import geometry, glmath, lighting
from shadelab.maths.lighting import dot, normalize

SEED = 20261216             # the same samples every run: the inputs a student is shown
_seed = contextvars.ContextVar("samples_seed", default=SEED)


@contextlib.contextmanager
def seeded(seed: int) -> Iterator[None]:
    """Draw every exercise's random inputs with `seed` instead of SEED inside the block (an
    instructor's hidden inputs, a student's variant); the fixed edge cases stay as they are."""
    token = _seed.set(int(seed))
    try:
        yield
    finally:
        _seed.reset(token)


@dataclass
class Samples:
    inputs: dict                      # attribute (without "sample_") -> (S, k) float32
    category: np.ndarray              # (S,) the class of each input, for people
    batch: np.ndarray | None = None   # (S,) index into batches (basic_lighting)
    batches: list = field(default_factory=list)


@dataclass(frozen=True)
class Mistake:
    id: str                           # a stable name, for tests and the playground
    hint: str
    model: Callable | None = None     # (samples) -> what the mistake computes
    explains: Callable | None = None  # (samples) -> mask of inputs where an undefined result may show


@dataclass(frozen=True)
class ExerciseSamples:
    name: str
    components: int
    make: Callable            # () -> Samples
    expected: Callable        # (Samples) -> (S, components) float64 from lighting.py
    call: Callable            # (Samples, i) -> "lambert(N=..., L=...)"
    mistakes: tuple = ()
    source: str = "lighting.py"   # where the expected values come from, for people


def number_text(x: np.ndarray) -> str:
    """A number, or a vector in parentheses, as the checker writes it (%.4g; tiny values, and a
    zero of either sign, as 0)."""
    x = np.atleast_1d(np.asarray(x, np.float64)) + 0.0     # -0.0 + 0.0 is +0.0 (IEEE 754 6.3)
    text = ", ".join(f"{v:.4g}" if abs(v) >= 1e-4 or v == 0 else "0" if abs(v) < 5e-8 else f"{v:.2g}" for v in x)
    return text if len(x) == 1 else f"({text})"


def _rng() -> np.random.Generator:
    return np.random.default_rng(_seed.get())


def _unit(rng: np.random.Generator, k: int) -> np.ndarray:
    v = rng.normal(size=(k, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _f32(*arrays: np.ndarray) -> list[np.ndarray]:
    return [np.asarray(a, np.float32).astype(np.float64) for a in arrays]


_vec = number_text


# 5.1.1 lambert -----------------------------------------------------------------------------

def lambert_samples() -> Samples:
    rng = _rng()
    N, L = _unit(rng, 400), _unit(rng, 400)
    c = np.einsum("ij,ij->i", N, L)
    lit, dark = np.flatnonzero(c > 0.02)[:40], np.flatnonzero(c < -0.02)[:40]
    N, L = (np.concatenate([N[lit], N[dark], [[0, 0, 1], [0, 1, 0]], N[lit[:2]]]),
            np.concatenate([L[lit], L[dark], [[1, 0, 0], [0, 0, -1]], N[lit[:2]]]))
    cat = ["N.L > 0"] * len(lit) + ["N.L < 0"] * len(dark) + ["N.L = 0"] * 2 + ["N = L"] * 2
    N, L = _f32(N, L)
    return Samples({"N": N, "L": L}, np.array(cat))


def NL(s: Samples) -> np.ndarray:
    return dot(s.inputs["N"], s.inputs["L"])


LAMBERT = ExerciseSamples(
    "lambert", 1, lambert_samples,
    lambda s: lighting.lambert(s.inputs["N"], s.inputs["L"]),
    lambda s, i: f"lambert(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])})",
    (Mistake("no_guard", "no N.L > 0 guard: where the light is behind the surface (N.L < 0) Lambert's term is 0, "
             "max(N.L, 0), not N.L", NL),
     Mistake("abs", "abs(N.L): the side facing away from the light is lit as if it faced it; Lambert's term is "
             "max(N.L, 0)", lambda s: np.abs(NL(s))),
     Mistake("flipped", "the sign of N or of L is flipped: your result is max(-N.L, 0), lit where the light is "
             "behind the surface; L points from the surface towards the light and N out of the surface",
             lambda s: lighting.lambert(s.inputs["N"], -s.inputs["L"])),
     Mistake("min", "min for max: min(N.L, 0) is 0 on the lit side and negative on the dark side; the guard is "
             "max(N.L, 0)", lambda s: np.minimum(NL(s), 0.0)),
     Mistake("half_lambert", "0.5 N.L + 0.5 is the wrapped (\"half\") Lambert of later games, not 5.1.1: the dark "
             "side must be 0, max(N.L, 0)", lambda s: 0.5 * NL(s) + 0.5),
     Mistake("step", "the guard without the cosine: 1 wherever N.L > 0; Lambert's term falls off as N.L, "
             "max(N.L, 0)", lambda s: (NL(s) > 0).astype(np.float64))))


# 5.1.2 ambient ------------------------------------------------------------------------------

AMBIENT_UNIFORMS = {"Ia_model": (0.2, 0.2, 0.2), "light0.Ia": (0.3, 0.3, 0.3)}   # GL's default, the shadow demo's


def ambient_samples() -> Samples:
    rng = _rng()
    Ka, Ia = rng.uniform(0.05, 1.0, (32, 3)), rng.uniform(0.05, 1.0, (32, 3))
    Ka = np.concatenate([Ka, [[1, 0, 0], [0.2, 0.4, 0.6], [0, 0, 0], [0.5, 0.5, 0.5], [1, 1, 1]]])
    Ia = np.concatenate([Ia, [[0.2, 0.2, 0.2], [0, 0, 0], [0.7, 0.3, 0.1], [1, 1, 1], [0.3, 0.6, 0.9]]])
    cat = (["coloured Ka and Ia"] * 32 + ["the red sphere in GL's model ambient", "Ia = 0 (no ambient light)",
                                          "Ka = 0 (no ambient reflection)", "white Ia: I = Ka", "Ka = 1: I = Ia"])
    Ka, Ia = _f32(Ka, Ia)
    uniforms = {k: np.array(v, np.float32) for k, v in AMBIENT_UNIFORMS.items()}
    return Samples({"Ka": Ka, "Ia": Ia}, np.array(cat), np.zeros(len(cat), int), [uniforms])


def _ambient(s: Samples, Ka=None, Ia=None) -> np.ndarray:
    """lighting.ambient on the samples, Ka or Ia given otherwise as a mistake makes them."""
    return lighting.ambient(s.inputs["Ka"] if Ka is None else Ka, s.inputs["Ia"] if Ia is None else Ia)


AMBIENT = ExerciseSamples(
    "ambient", 3, ambient_samples, _ambient,
    lambda s, i: f"ambient(Ka={_vec(s.inputs['Ka'][i])}, Ia={_vec(s.inputs['Ia'][i])})",
    (Mistake("ka_only", "Ka alone: Ka is what the surface reflects of the ambient light, not the light itself; "
             "the term is Ka Ia", lambda s: _ambient(s, Ia=np.ones_like(s.inputs["Ia"]))),
     Mistake("ia_only", "Ia alone: every surface would reflect all the ambient light it gets; the term is Ka Ia, "
             "the reflection coefficient Ka times the intensity Ia",
             lambda s: _ambient(s, Ka=np.ones_like(s.inputs["Ka"]))),
     Mistake("added", "Ka + Ia: the ambient term is a product, Ka Ia (a surface with Ka = 0 reflects none of it)",
             lambda s: s.inputs["Ka"] + s.inputs["Ia"]),
     Mistake("dot", "dot(Ka, Ia) sums the channels into one number: the ambient term is per RGB channel, "
             "Ka * Ia in GLSL (each channel of Ka times the same channel of Ia)",
             lambda s: np.repeat(dot(s.inputs["Ka"], s.inputs["Ia"])[:, None], 3, axis=1)),
     Mistake("model_ambient", "the light model's Ia_model in place of the Ia passed in: light0_color calls ambient "
             "twice, with Ia_model (the scene's ambient) and with light0.Ia (the light's own, divided by d); "
             "use the argument, Ka * Ia",
             lambda s: _ambient(s, Ia=np.broadcast_to(s.batches[0]["Ia_model"], s.inputs["Ia"].shape))),
     Mistake("light_ambient", "light0.Ia in place of the Ia passed in: light0_color calls ambient twice, with "
             "Ia_model (the scene's ambient) and with light0.Ia (the light's own); use the argument, Ka * Ia",
             lambda s: _ambient(s, Ia=np.broadcast_to(s.batches[0]["light0.Ia"], s.inputs["Ia"].shape)))))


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


def _distance_factor(s: Samples, k: Callable = lambda k: k) -> np.ndarray:
    """lighting.distance_factor on the samples, its coefficients k = (kc, kl, kq) as `k` makes them."""
    return lighting.distance_factor(k(s.inputs["k"]), s.inputs["dist"][:, 0])


DISTANCE_FACTOR = ExerciseSamples(
    "distance_factor", 1, _distance_samples, _distance_factor,
    lambda s, i: f"distance_factor(k={_vec(s.inputs['k'][i])}, dist={number_text(s.inputs['dist'][i])})",
    (Mistake("reciprocal", "1 / (kc + kl dist + kq dist^2) is OpenGL's multiplier 1 / d, its attenuation: the "
             "distance factor is the divisor itself, d = kc + kl dist + kq dist^2 (basic_lighting divides by it)",
             lambda s: lighting.attenuation(_distance_factor(s))),
     Mistake("kq_dist", "kq multiplies dist^2, not dist: d = kc + kl dist + kq dist^2",
             lambda s: _distance_factor(s, lambda k: np.stack([k[:, 0], k[:, 1] + k[:, 2], 0 * k[:, 2]], 1))),
     Mistake("k_order", "k is (kc, kl, kq) in that order: k.x constant, k.y linear, k.z quadratic",
             lambda s: _distance_factor(s, lambda k: k[:, ::-1])),
     Mistake("no_linear", "the linear term kl dist is missing: d = kc + kl dist + kq dist^2",
             lambda s: _distance_factor(s, lambda k: k * [1.0, 0.0, 1.0]))))


# 5.2 the highlights ----------------------------------------------------------------------

def specular_samples(kind: str) -> Samples:
    rng = _rng()
    exponents = np.array([1, 2, 5, 10, 16, 32, 64, 128], np.float64)   # n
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
    add(Nr[bright], Lr[bright], Vr[bright], rng.choice(exponents, len(bright)), "N.L > 0 near the highlight")
    Na, La, Va = _unit(rng, 800), _unit(rng, 800), _unit(rng, 800)
    nl, ca = dot(Na, La), cosine(Na, La, Va)
    some = np.flatnonzero((nl > 0.05) & (ca > 0.05))[:16]
    add(Na[some], La[some], Va[some], rng.choice(exponents, len(some)), "N.L > 0")
    dark = np.flatnonzero(nl < -0.05)
    dark = np.concatenate([dark[ca[dark] > 0.4][:12], dark[ca[dark] <= 0.4][:12]])   # bright if unguarded
    add(Na[dark], La[dark], Va[dark], rng.choice(exponents, len(dark)), "N.L < 0 (the light behind the surface)")
    zero = np.flatnonzero((nl > 0.05) & (ca > 0.05))[16:24]
    add(Na[zero], La[zero], Va[zero], np.zeros(len(zero)), "shininess 0, N.L > 0")
    away = np.flatnonzero((nl > 0.05) & (ca < -0.05))
    add(Na[away[:8]], La[away[:8]], Va[away[:8]], np.zeros(8), f"shininess 0, N.L > 0, {_cos_name(kind)} < 0")
    add(Na[away[8:16]], La[away[8:16]], Va[away[8:16]], rng.choice(exponents, 8), f"N.L > 0, {_cos_name(kind)} < 0")
    Ns, Ls, Vs, ns = _f32(np.array(N), np.array(L), np.array(V), np.array(n)[:, None])
    return Samples({"N": Ns, "L": Ls, "V": Vs, "n": ns}, np.array(cat))


def _cos_name(kind: str) -> str:
    return "N.H" if kind == "blinn" else "R.V"


def _specular(kind: str) -> ExerciseSamples:
    fn = lighting.specular_blinn if kind == "blinn" else lighting.specular_phong
    cos_name = _cos_name(kind)

    def args(s):
        return s.inputs["N"], s.inputs["L"], s.inputs["V"], s.inputs["n"][:, 0]

    def cosine(s):
        N, L, V, _ = args(s)
        return lighting.blinn_cosine(N, L, V) if kind == "blinn" else lighting.phong_cosine(N, L, V)

    def lit(s):
        return dot(s.inputs["N"], s.inputs["L"]) > 0

    def swapped_pow(s):
        n = args(s)[3]
        with np.errstate(divide="ignore"):
            p = np.where(n == 0, 1.0, np.power(n, np.maximum(cosine(s), 0.0)))
        return np.where(lit(s), p, 0.0)

    def flip(s, name):         # the function itself, one of its vectors reversed
        return fn(*(-s.inputs[x] if x == name else s.inputs[x] for x in "NLV"), args(s)[3])

    mistakes = [Mistake("no_guard", f"no N.L > 0 guard: there is no highlight where the light is behind the surface "
                        f"(f = 0 where N.L <= 0), whatever {cos_name} is",
                        lambda s: lighting.power(cosine(s), args(s)[3], True))]
    if kind == "blinn":
        mistakes.append(Mistake(
            "unnormalised_H",
            "un-normalised H: H = (L + V) / |L + V| is a unit vector; N.(L + V) is |L + V| times too large",
            lambda s: lighting.power(dot(s.inputs["N"], s.inputs["L"] + s.inputs["V"]), args(s)[3], lit(s))))
        mistakes.append(Mistake(
            "flipped_V", "H = normalize(L - V): V points from the surface towards the eye, so H = (L + V) / |L + V|",
            lambda s: flip(s, "V")))
        mistakes.append(Mistake(
            "phong", "Phong's R.V instead of Blinn's N.H: this chunk is Blinn's half vector, H = (L + V) / |L + V|",
            lambda s: lighting.specular_phong(*args(s))))
    else:
        mistakes.append(Mistake(
            "reflect_sign",
            "the sign of R (or of V) is flipped: GLSL's reflect(I, N) reflects an incoming direction, I - 2 (N.I) N; "
            "the light arrives along -L, so R = reflect(-L, N) = 2 (N.L) N - L, and V points from the surface "
            "towards the eye",
            lambda s: flip(s, "V")))
        mistakes.append(Mistake(
            "blinn", "Blinn's N.H instead of Phong's R.V: this chunk is Phong's reflection vector, R = 2 (N.L) N - L",
            lambda s: lighting.specular_blinn(*args(s))))
    mistakes.append(Mistake(
        "flipped_L", "L is taken from the light to the point: L is the unit vector from the surface towards the "
        "light, so the lit side is N.L > 0" + (" and H = (L + V) / |L + V|" if kind == "blinn" else
                                                " and R = 2 (N.L) N - L"),
        lambda s: flip(s, "L")))
    mistakes.append(Mistake(
        "flipped_N", "N points into the surface: N is the outward unit normal, so the lit side is N.L > 0",
        lambda s: flip(s, "N")))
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
        f"specular_{kind}", 1, lambda: specular_samples(kind), lambda s: fn(*args(s)),
        lambda s, i: (f"specular_{kind}(N={_vec(s.inputs['N'][i])}, L={_vec(s.inputs['L'][i])}, "
                      f"V={_vec(s.inputs['V'][i])}, n={number_text(s.inputs['n'][i])})"),
        tuple(mistakes))


# 5.2 the whole model: light0_color -------------------------------------------------------

def _light(position, Ia=0.3, Ii=0.7, Is=1.0, k=(1.0, 0.0, 0.0)) -> Light:
    p = np.array(position, np.float32)
    v4 = lambda x: np.array((x, x, x, 1.0), np.float32)
    return Light(p, v4(Ia), v4(Ii), v4(Is), np.array(k, np.float32), glmath.normalize3(p[:3]),
                 glmath.infinite_half_vector(p[:3]), p)


@dataclass(frozen=True)
class Batch:
    """One set of uniforms for light0_color, and the Python values that feed them."""
    label: str
    light0: Light
    Ka: tuple
    Kd: tuple
    Ks: tuple
    n: float
    Ke: tuple = (0.0, 0.0, 0.0)
    Ia_model: float = 0.2
    local_viewer: bool = False
    specular_model: int = lighting.BLINN

    def material(self) -> Material:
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


def basic_samples() -> Samples:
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


def _light0_color(s: Samples, **swapped) -> np.ndarray:
    """lighting.light0_color for every batch; `swapped`: its uniforms (local_viewer,
    specular_model) or the functions it calls (to_light, to_viewer, attenuation_of, total,
    clamp) given otherwise, as a mistake makes them."""
    def lit(P, N, b):
        uniforms = {"local_viewer": b.local_viewer, "specular_model": b.specular_model}
        uniforms.update((k, v) for k, v in swapped.items() if k in uniforms)
        functions = {k: v for k, v in swapped.items() if k not in uniforms}
        return lighting.light0_color(P, N, b.light0, b.material(), np.full(4, b.Ia_model), **uniforms, **functions)
    return _per_batch(s, lit)


def _flipped_L(light0: Light, P: np.ndarray) -> tuple:
    L, dist = lighting.light_vector(light0, P)
    return -L, dist


def _unnormalised_L(light0: Light, P: np.ndarray) -> tuple:
    L, dist = lighting.light_vector(light0, P)
    return (L, dist) if dist is None else (L * dist[..., None], dist)


def _position_as_direction(light0: Light, P: np.ndarray) -> tuple:
    L, dist = lighting.light_vector(light0, P)
    if dist is None:
        return L, dist
    return np.broadcast_to(normalize(np.asarray(light0.position, np.float64)[:3]), L.shape), dist


def _sum_with(scene=None, light=None, alpha=None) -> Callable:
    """lighting.color_sum with some of its terms given otherwise: scene(scene_terms, att),
    light(light_terms), alpha(alpha)."""
    return lambda s, t, att, a: lighting.color_sum(scene(s, att) if scene else s, light(t) if light else t, att,
                                                   alpha(a) if alpha else a)


def _clamped_light_terms(scene_terms: tuple, light_terms: tuple, att: np.ndarray, alpha: float) -> np.ndarray:
    """The clamp around the light's terms alone: the scene's terms added after it, unclamped."""
    zero = tuple(0.0 * x for x in scene_terms)
    return lighting.color_sum(scene_terms, (), att, alpha) + lighting.clamp01(
        lighting.color_sum(zero, light_terms, att, 0.0))


def _model(**swapped) -> Callable:
    return lambda s: _light0_color(s, **swapped)


BASIC_LIGHTING = ExerciseSamples(
    "basic_lighting", 4, basic_samples, _model(),
    lambda s, i: f"light0_color(P={_vec(s.inputs['P'][i])}, N={_vec(s.inputs['N'][i])})",
    (Mistake("no_clamp", "no clamp: each channel of I is clamped to [0, 1], as fixed-function GL clamps it",
             _model(clamp=lambda rgba: rgba)),
     Mistake("d_on_all", "the distance factor d divides the light's terms only; Ke and the scene's ambient "
             "Ka Ia_model stay outside it", _model(total=_sum_with(scene=lambda s, att: tuple(att * x for x in s)))),
     Mistake("no_model_ambient", "the scene's ambient Ka Ia_model is missing (5.1.2)",
             _model(total=_sum_with(scene=lambda s, att: (0.0 * s[0], s[1])))),
     Mistake("no_light_ambient", "the light's own ambient Ka Ia is missing (5.1.2)",
             _model(total=_sum_with(light=lambda t: t[1:]))),
     Mistake("blinn_only", "specular_model == PHONG asks for Phong's (R.V)^n: specular_phong",
             _model(specular_model=lighting.BLINN)),
     Mistake("infinite_viewer", "local_viewer: V = normalize(-P), towards the eye at the origin, instead of (0, 0, 1)",
             _model(local_viewer=False)),
     Mistake("unnormalised_L", "L is a unit vector: normalize(light0.position.xyz / light0.position.w - P)",
             _model(to_light=_unnormalised_L)),
     Mistake("d_multiplies", "the chapter divides the light's terms by d = distance_factor(light0.k, dist), "
             "kc + kl dist + kq dist^2, which grows with the distance: (...) / d, or (1.0 / d) * (...), not d * (...)",
             _model(attenuation_of=lambda d: d)),
     Mistake("flipped_L", "L points from the light to the point: L is the unit vector from the point towards the "
             "light, normalize(light0.position.xyz / light0.position.w - P)", _model(to_light=_flipped_L)),
     Mistake("flipped_V", "V points from the eye to the point: V is towards the viewer, normalize(-P) with "
             "local_viewer, else (0, 0, 1)", _model(to_viewer=lambda P, local: -lighting.viewer_vector(P, local))),
     Mistake("position_as_direction", "a positional light (w != 0) is a point, not a direction: L = "
             "normalize(light0.position.xyz / light0.position.w - P), which changes over the surface",
             _model(to_light=_position_as_direction)),
     Mistake("alpha_one", "the lit alpha is Kd.a, the diffuse coefficient's alpha, not 1",
             _model(total=_sum_with(alpha=lambda a: 1.0))),
     Mistake("clamp_light_only", "the clamp is in the wrong place: clamping the light's terms (...) / d leaves the sum "
             "with Ke and Ka Ia_model above 1; clamp the whole I, clamp(vec4(I, Kd.a), 0.0, 1.0)",
             _model(total=_clamped_light_terms, clamp=lambda rgba: rgba))))


# the shadow demo's myShadowMatrix ----------------------------------------------------------

SHADOW_PLANE = (0.0, 1.0, 0.0, 1.49)      # the demo's floor_equation: y = -1.5 lifted by 0.01


def shadow_matrix_samples() -> Samples:
    rng = _rng()

    def planes(k):
        return np.concatenate([_unit(rng, k), rng.uniform(-2.0, 2.0, (k, 1))], axis=1)

    def points(k, w):
        return np.concatenate([rng.uniform(-4.0, 4.0, (k, 1)), rng.uniform(2.0, 6.0, (k, 1)),
                               rng.uniform(-4.0, 4.0, (k, 1)), np.full((k, 1), w)], axis=1)

    directions = np.concatenate([_unit(rng, 12) * rng.uniform(0.5, 3.0, (12, 1)), np.zeros((12, 1))], axis=1)
    plane = np.concatenate([[SHADOW_PLANE], planes(24), planes(12), planes(6), planes(4) * [1, 1, 1, 0]])
    light = np.concatenate([[(5.0, 5.0, 5.0, 1.0)], points(24, 1.0), directions, points(6, 1.0) * 2.0,
                            points(4, 1.0)])
    cat = (["the demo's floor and lightPos"] + ["a point light (w = 1)"] * 24 + ["a directional light (w = 0)"] * 12
           + ["a point light written with w = 2"] * 6 + ["a plane through the origin (d = 0)"] * 4)
    plane, light = _f32(plane, light)
    return Samples({"plane": plane, "light": light}, np.array(cat))


def _shadow(s: Samples, light: Callable = lambda L: L, change: Callable = lambda M, P, L: M) -> np.ndarray:
    """geometry.shadow_matrix at every sample, (S, 16) column after column as GLSL lays a mat4 out;
    `light` gives the light otherwise, `change(M, P, L)` the matrix, as a mistake makes them."""
    out = []
    for P, L in zip(s.inputs["plane"], s.inputs["light"]):
        M = change(geometry.shadow_matrix(P, light(L)).astype(np.float64), P, L)
        out.append(M.T.reshape(16))
    return np.array(out)


SHADOW_MATRIX = ExerciseSamples(
    "shadow_matrix", 16, shadow_matrix_samples, _shadow,
    lambda s, i: f"shadow_matrix(plane={_vec(s.inputs['plane'][i])}, light={_vec(s.inputs['light'][i])})",
    (Mistake("transpose", "the transpose: M = (P.L) I - L P^T has the light down its columns, M[row][col] = "
             "(P.L) [row = col] - L[row] P[col]; a GLSL mat4 is written column after column (m[col][row]), as "
             "the chapter's shadowMat[col][row], and outerProduct(c, r) is c r^T: outerProduct(light, plane)",
             lambda s: _shadow(s, change=lambda M, P, L: M.T)),
     Mistake("sign", "the sign: M = (P.L) I - L P^T; its negative L P^T - (P.L) I gives every vertex w' < 0, "
             "so GL clips the whole shadow away", lambda s: _shadow(s, change=lambda M, P, L: -M)),
     Mistake("plus", "(P.L) I + L P^T: the outer product is subtracted, M = (P.L) I - L P^T, so that the plane's "
             "points stay where they are", lambda s: _shadow(s, change=lambda M, P, L: M + 2.0 * np.outer(L, P))),
     Mistake("no_w", "P.L without the w terms: the dot product is over all four components, a x + b y + c z + "
             "d w = dot(plane, light), not dot(plane.xyz, light.xyz)",
             lambda s: _shadow(s, change=lambda M, P, L: M - P[3] * L[3] * np.eye(4))),
     Mistake("point_light", "the light's w taken as 1: a directional light (w = 0) is a direction, not a point; "
             "use the light as it is given, all four components",
             lambda s: _shadow(s, light=lambda L: np.append(L[:3], 1.0))),
     Mistake("no_dot", "I - L P^T: the identity is scaled by P.L, M = (P.L) I - L P^T",
             lambda s: _shadow(s, change=lambda M, P, L: M - (P @ L - 1.0) * np.eye(4)))),
    "geometry.py")


FUNCTIONS = {e.name: e for e in (LAMBERT, AMBIENT, DISTANCE_FACTOR, _specular("blinn"), _specular("phong"),
                                 BASIC_LIGHTING, SHADOW_MATRIX)}


# 5.4 phong_shading: a stage moved, sampled per pixel -------------------------------------

PHONG_SAMPLE_REQUESTS = (("specular", {"shininess": 32.0}), ("sphere", {}))   # each as PHONG_PIXEL_REQUEST
PHONG_PIXEL_REQUEST = {"width": 128, "height": 128, "shading": "phong", "slices": 12, "stacks": 8, "axes": False,
                       "marker": False}   # a coarse sphere, lit per pixel
PHONG_SHADING_MISTAKES = (   # (id, hint)
    ("per_vertex", "lighting per vertex where per fragment was asked: the pixels equal Gouraud shading (5.3); "
                   "move light0_color into shade_fragment and pass P and N on from shade_vertex"),
    ("unnormalised_N", "the interpolated normal is shorter than 1 between the vertices: normalize(v_N) before "
                       "lighting the fragment"),
    ("object_space", "lighting in the wrong space: in_P and in_N are the model's own (object-space) coordinates, "
                     "but the light and the viewer are in eye space; pass on the eye-space P and N that "
                     "shade_vertex receives"),
)
# the mistakes run for real: (id, edits of the real chunk); per_vertex is the chapter's Gouraud shading
PHONG_SHADING_MODELS = (
    ("unnormalised_N", (("normalize(v_N)", "v_N"),)),
    ("object_space", (("v_P = P;", "v_P = in_P;"), ("v_N = N;", "v_N = in_N;"))),
)


# 5.3 gouraud_shading: a stage written, sampled per pixel ---------------------------------

GOURAUD_PIXEL_REQUEST = {**PHONG_PIXEL_REQUEST, "shading": "gouraud"}   # the coarse sphere, lit per vertex
GOURAUD_SHADING_MISTAKES = (   # (id, hint)
    ("per_fragment", "lighting per fragment where per vertex was asked: the pixels equal Phong shading (5.4); "
                     "Gouraud shading lights each vertex, v_color = light0_color(P, N) in shade_vertex, and each "
                     "pixel takes the interpolated colour, return v_color"),
    ("interpolated_normal", "the normal interpolated and lit per fragment, not made unit length: Gouraud shading "
                            "interpolates the vertex's colour, not its normal; v_color = light0_color(P, N) in "
                            "shade_vertex, return v_color in shade_fragment"),
    ("flat", "a flat colour: one colour for each polygon (flat, GL_FLAT's provoking vertex); Gouraud shading "
             "interpolates the vertices' colours over the polygon: a smooth (the default) v_color"),
    ("object_space", "lighting in the wrong space: in_P and in_N are the model's own (object-space) coordinates, "
                     "but the light and the viewer are in eye space; light the eye-space P and N that shade_vertex "
                     "receives"),
)
_PER_FRAGMENT = (("out vec4 v_color;", "out vec3 v_P;\nout vec3 v_N;"),
                 ("v_color = light0_color(P, N);", "v_P = P;\n    v_N = N;"),
                 ("in vec4 v_color;", "in vec3 v_P;\nin vec3 v_N;"))
# the mistakes run for real, (id, edits of the real chunk); per_fragment and flat are the chapter's
# Phong shading and GL_FLAT (GOURAUD_SHADING_SHADINGS)
GOURAUD_SHADING_EDITS = (
    ("per_fragment", _PER_FRAGMENT + (("return v_color;", "return light0_color(v_P, normalize(v_N));"),)),
    ("interpolated_normal", _PER_FRAGMENT + (("return v_color;", "return light0_color(v_P, v_N);"),)),
    ("flat", (("out vec4 v_color;", "flat out vec4 v_color;"), ("in vec4 v_color;", "flat in vec4 v_color;"))),
    ("object_space", (("v_color = light0_color(P, N);", "v_color = light0_color(in_P, in_N);"),)),
)
GOURAUD_SHADING_SHADINGS = (("per_fragment", "phong"), ("flat", "flat"))


@dataclass(frozen=True)
class Stage:
    """A stage exercise, judged per pixel on a coarse sphere: the student's program against the
    NumPy rasterizer's `shading`; each mistake's model is the NumPy rasterizer's render with
    another shading (`shadings`) or the real chunk with a mistake's edits, run for real (`models`)."""
    name: str
    shading: str              # the shading the student's chunk is rendered with
    requests: tuple           # (scene, overrides), each as `pixel_request`
    pixel_request: dict
    mistakes: tuple           # (id, hint)
    models: tuple             # (id, edits of the real chunk)
    shadings: tuple           # (id, the shading whose render is that mistake's)
    words: str                # what the pixels are of, for people


STAGES = {s.name: s for s in (
    Stage("gouraud_shading", "gouraud", PHONG_SAMPLE_REQUESTS, GOURAUD_PIXEL_REQUEST, GOURAUD_SHADING_MISTAKES,
          tuple(m for m in GOURAUD_SHADING_EDITS if m[0] not in dict(GOURAUD_SHADING_SHADINGS)),
          GOURAUD_SHADING_SHADINGS, "per-vertex lighting, interpolated,"),
    Stage("phong_shading", "phong", PHONG_SAMPLE_REQUESTS, PHONG_PIXEL_REQUEST, PHONG_SHADING_MISTAKES,
          PHONG_SHADING_MODELS, (("per_vertex", "gouraud"),), "per-fragment lighting"),
)}
