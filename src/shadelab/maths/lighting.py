"""The basic lighting model on the NumPy side: the twin of glsl/chunks/*.glsl, in float64.

One function per GLSL function, same names, same symbols (N, L, V, H, R, Ia, Ii, Is, Ka, Kd, Ks,
n, d), so a student can read this file against glsl/chunks/ line by line (and light0_color
against glsl/exact/chunks/basic_lighting.glsl, whose Mesa details it follows where they matter
in float64). Every function takes arrays of any leading shape (..., 3): one vertex, all vertices
of a mesh, or all visible fragments of an image. `shadelab exercise check` tests a student's
GLSL against these functions; `# @eq` tags name the chapter's equation a line implements.

    I = Ke + Ka Ia_model + (Ka Ia + Kd Ii max(N.L, 0) + f Ks Is max(cos, 0)^n) / d

(OpenGL 2.1 eq. 2.1, per RGB channel, which multiplies by its attenuation att = 1 / d; d is the
distance factor of 5.1.3; Kd Ii max(N.L, 0) is the reflected diffuse Id of 5.1.1; f = 1 only
where N.L > 0; cos = N.H for Blinn, R.V for Phong; shininess 0 makes the highlight
factor 1 wherever N.L > 0, as Mesa does.)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from shadelab.frame import Light, Material

# the specular model (5.2), numbered as glsl/chunks/light0.glsl numbers it (the uniform
# specular_model) and in the order of scene.SPECULAR_MODELS' words
BLINN = 0   # Blinn's (N.H)^n, fixed-function GL's
PHONG = 1   # Phong's (R.V)^n


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a.b over the last axis, summed as (a0 b0 + a2 b2) + a1 b1: the order NumPy's einsum sums
    three terms in (two lanes), which the reference renders hold; written out, it does not
    depend on the arrays' memory layout or the NumPy build."""
    return (a[..., 0] * b[..., 0] + a[..., 2] * b[..., 2]) + a[..., 1] * b[..., 1]


def normalize(v: np.ndarray) -> np.ndarray:
    """GLSL normalize(): v / |v| (a zero vector stays zero instead of becoming NaN)."""
    length = np.sqrt(dot(v, v))[..., None]
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0)


# 5.1.2 Ambient light ---------------------------------------------------------------------

def ambient(Ka: np.ndarray, Ia: np.ndarray) -> np.ndarray:
    """A constant term Ka Ia, so that no face is wholly dark (the light model's Ia, and each
    light's own)."""
    return Ka * Ia  # @eq 5.1.2


# 5.1.1 Lambert's cosine law -------------------------------------------------------------

def lambert(N: np.ndarray, L: np.ndarray) -> np.ndarray:
    """Diffuse reflection is proportional to N.L, and zero when the light is behind the surface."""
    return np.maximum(dot(N, L), 0.0)  # @eq 5.1.1


# 5.1.3 The distance factor ----------------------------------------------------------------

def distance_factor(k: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """d = kc + kl dist + kq dist^2 for a positional light: the chapter divides the light's
    terms by it (a directional light has d = 1)."""
    k = np.asarray(k, np.float64)
    return k[..., 0] + k[..., 1] * dist + k[..., 2] * dist * dist  # @eq 5.1.3


def attenuation(d: np.ndarray) -> np.ndarray:
    """GL's multiplier att = 1 / d (OpenGL 2.1 section 2.14.1). At the light itself with kc = 0,
    d = 0 and the multiplier is infinite: the largest float instead (the clamp to [0, 1] then
    makes it white wherever a term is non-zero), never inf * 0 = NaN."""
    return np.divide(1.0, d, out=np.full(np.shape(d), np.finfo(np.float64).max), where=d > 0)


# 5.2 The highlight: Blinn's half vector and Phong's reflection vector -------------------

def blinn_cosine(N: np.ndarray, L: np.ndarray, V: np.ndarray) -> np.ndarray:
    """H = normalize(L + V); the highlight is (N.H)^n."""
    H = normalize(L + V)  # @eq 5.2.H
    return dot(N, H)


def phong_cosine(N: np.ndarray, L: np.ndarray, V: np.ndarray) -> np.ndarray:
    """R = 2 (N.L) N - L (GLSL reflect(-L, N)); the highlight is (R.V)^n."""
    R = 2.0 * dot(N, L)[..., None] * N - L  # @eq 5.2.R
    return dot(R, V)


def power(cosine: np.ndarray, n: np.ndarray | float, lit_side: np.ndarray) -> np.ndarray:
    """cosine^n on the lit side, 0 elsewhere and where the cosine is negative; x^0 = 1."""
    n = np.asarray(n, np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        powered = np.where(n == 0.0, 1.0, np.power(np.maximum(cosine, 0.0), n))
    return np.where(lit_side, powered, 0.0)


def specular_blinn(N: np.ndarray, L: np.ndarray, V: np.ndarray, n: np.ndarray | float) -> np.ndarray:
    """Blinn's highlight (N.H)^n, H = (L + V) / |L + V|; 0 where N.L <= 0 (chunks/specular_blinn.glsl)."""
    return power(blinn_cosine(N, L, V), n, dot(N, L) > 0.0)  # @eq 5.2.H


def specular_phong(N: np.ndarray, L: np.ndarray, V: np.ndarray, n: np.ndarray | float) -> np.ndarray:
    """Phong's highlight (R.V)^n, R = 2 (N.L) N - L; 0 where N.L <= 0 (chunks/specular_phong.glsl)."""
    return power(phong_cosine(N, L, V), n, dot(N, L) > 0.0)  # @eq 5.2.R


# 5.1-5.2 The whole model for light0 -------------------------------------------------------

def light_vector(light0: Light, P: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """(L, dist): the unit vector from the points P towards light0 and the distance to it; a
    directional light (w = 0): its L, normalize(position), made once on the CPU, and dist None.
    A point exactly at the light has no direction to it (GL gives NaN there): L = 0, so it gets
    ambient only."""
    position = np.asarray(light0.position, np.float64)
    if position[3] == 0.0:
        return np.asarray(light0.L, np.float64), None
    VP = position[:3] / position[3] - P
    dist2 = dot(VP, VP)
    inv_dist = np.divide(1.0, np.sqrt(dist2), out=np.full(dist2.shape, np.inf), where=dist2 > 0)
    L = np.where((dist2 > 0)[..., None], VP * np.where(dist2 > 0, inv_dist, 0.0)[..., None], 0.0)
    return L, 1.0 / inv_dist


def viewer_vector(P: np.ndarray, local_viewer: bool) -> np.ndarray:
    """V: towards the eye at the origin (a local viewer), else GL's infinite viewer (0, 0, 1)."""
    return normalize(-P) if local_viewer else np.array([0.0, 0.0, 1.0])


def color_sum(scene_terms: tuple, light_terms: tuple, att: np.ndarray, alpha: float) -> np.ndarray:
    """GL's sum (OpenGL 2.1 eq. 2.1), channel first: the scene's terms (Ka Ia_model, Ke) as they
    are, then each of the light's terms (factor, colour), in the order (1, Ka Ia), (max(N.L, 0),
    Kd Ii), (highlight, Ks Is), as (att * factor) * colour with att = 1 / d; alpha (Kd.a)
    appended. Colours are rows (3, ...); the result (..., 4), not clamped."""
    I = scene_terms[0] + scene_terms[1]
    for factor, colour in light_terms:
        I = (att * factor) * colour + I
    alpha = np.broadcast_to(alpha, I.shape[1:])[None]
    return np.moveaxis(np.concatenate([I, alpha]), 0, -1)


def clamp01(rgba: np.ndarray) -> np.ndarray:
    """Each channel clamped to [0, 1], as fixed-function GL clamps the lit colour."""
    return np.clip(rgba, 0.0, 1.0)


def light0_color(P: np.ndarray, N: np.ndarray, light0: Light, material: Material, Ia_model: np.ndarray,
                 local_viewer: bool, specular_model: int,
                 mesa_shininess0_quirk: bool = False, *, to_light=light_vector, to_viewer=viewer_vector,
                 attenuation_of=attenuation, total=color_sum, clamp=clamp01) -> np.ndarray:
    """RGBA intensity at eye-space points P with normals N (both (..., 3)), clamped to [0, 1].

    light0 is a frame.Light (position in eye space, Ia, Ii, Is, k; for a directional light the
    unit L and Blinn's H for the infinite viewer, which fixed-function GL computes once on the
    CPU, in the space the draw is lit in: a Draw's light0); material a frame.Material
    (Ka, Kd, Ks, Ke, n); Ia_model the light model's ambient; specular_model BLINN or PHONG.
    The sum is built in the order of exact/chunks/basic_lighting.glsl (Mesa's fixed-function
    program): scene colour, + ambient, + diffuse, + specular.

    mesa_shininess0_quirk: as in basic_lighting.glsl, for the per-vertex programs that must
    equal real fixed-function GL: with n = 0 and coefficients k other than (1, 0, 0) on a
    positional light, Mesa's program gives the highlight factor (N.L)^(N.L) instead of 1.

    The functions it calls, one keyword each (the defaults are this module's): to_light
    (light_vector), to_viewer (viewer_vector), attenuation_of (attenuation), total (color_sum),
    clamp (clamp01): the exercise checker's models of a student's mistakes swap one. Blinn's H
    of a directional light's CPU-made L is used with to_light's default only.
    """
    P = np.asarray(P, np.float64)
    N = np.asarray(N, np.float64)
    position = np.asarray(light0.position, np.float64)
    k = np.asarray(light0.k, np.float64)
    L, dist = to_light(light0, P)
    if position[3] != 0.0:                        # positional light: L towards it, attenuated
        d = distance_factor(k, dist) if tuple(k) != (1.0, 0.0, 0.0) else np.ones(dist.shape)
    else:                                         # directional light (w = 0): d = 1
        L = np.broadcast_to(L, N.shape)
        d = np.ones(N.shape[:-1])
    V = np.broadcast_to(to_viewer(P, local_viewer), N.shape)   # V towards the eye, or GL's infinite viewer

    NdotL = dot(N, L)
    lit_side = NdotL > 0.0                        # f: no highlight on the dark side
    if specular_model == PHONG:
        cosine = phong_cosine(N, L, V)
    elif position[3] == 0.0 and not local_viewer and to_light is light_vector:
        cosine = dot(N, np.asarray(light0.H, np.float64))   # H = normalize(L + V), once per light
    else:
        cosine = blinn_cosine(N, L, V)
    n = float(np.float32(material.n))              # a float uniform: 1e-300 is 0 there too
    attenuated = position[3] != 0.0 and tuple(k) != (1.0, 0.0, 0.0)
    if n == 0.0 and mesa_shininess0_quirk and attenuated:   # Mesa's LIT with N.L in every lane
        with np.errstate(invalid="ignore", divide="ignore"):
            highlight = np.where(lit_side, np.power(np.maximum(NdotL, 0.0), NdotL), 0.0)
    elif n == 0.0:                                # shininess 0: pow(cos, 0) taken as 1
        highlight = np.where(lit_side, 1.0, 0.0)
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            highlight = np.where(lit_side & (cosine > 0.0),
                                 np.power(np.maximum(cosine, 0.0), n), 0.0)

    Ka, Kd = np.asarray(material.Ka, np.float64), np.asarray(material.Kd, np.float64)
    Ks, Ke = np.asarray(material.Ks, np.float64), np.asarray(material.Ke, np.float64)
    Ia, Ii, Is = (np.asarray(x, np.float64)[:3] for x in (light0.Ia, light0.Ii, light0.Is))
    Ia_model = np.asarray(Ia_model, np.float64)[:3]

    # I channel first, (3, ...): each line runs along the points, R, G and B one row each; the
    # light's terms divided by d as GL does it, times att = 1 / d (1 where d is 1)
    att = attenuation_of(d) if attenuated else d
    rgb = lambda c: np.asarray(c)[:3].reshape((3,) + (1,) * d.ndim)
    scene_terms = (rgb(ambient(Ka[:3], Ia_model)), rgb(Ke[:3]))  # @eq 5.1.2 scene ambient (+ emission)
    light_terms = ((1.0, rgb(ambient(Ka[:3], Ia))),              # @eq 5.1.2 5.1.3 the light's ambient
                   (lambert(N, L), rgb(Kd[:3] * Ii)),            # @eq 5.1.1 5.1.3 diffuse Id
                   (highlight, rgb(Ks[:3] * Is)))                # @eq 5.2.H 5.2.R 5.1.3 the highlight
    return clamp(total(scene_terms, light_terms, att, Kd[3]))   # (..., 4)
