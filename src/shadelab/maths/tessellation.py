"""`--tessellation auto`: every object tessellated only as finely as the picture can show.

Two errors decide, both measured in what the image shows (pixels and 1/255 steps):

1. The outline. A gluSphere's outline is a polygon inscribed in the true circle, and where it
   runs along a quad's diagonal (it does, at most view angles) the chord spans the quad's
   diagonal angle delta = hypot(2 pi / slices, pi / stacks), not only 2 pi / slices. The chord
   lies inside the circle by at most its sagitta R_px (1 - cos(delta / 2)), R_px the sphere's
   projected radius in pixels; keeping that within half a pixel keeps the mean gap (2/3 of the
   sagitta for a parabola) within 1/3 px. This is the least any shading gets, and all the
   marker (lit by the light at its centre: ambient only, one colour) needs.

2. The shading. A pixel shows a point F of a flat facet, where the truth is the sphere point S
   on the same ray. Phong shading (5.4) evaluates the lighting at F with the interpolated
   normal, F's direction from the centre, where it should use S's: near the outline and
   under a small highlight (large shininess n, 5.2) the two differ by more than 2/255.
   Gouraud shading (5.3) lights the vertices only and interpolates between them, so it also
   needs vertices close enough that the lighting between them is nearly linear: the highlight
   and the terminator where N.L crosses 0 (5.1.1) demand many, and where they fall depends on
   the light direction and the viewer. The error is estimated, not rendered: for a candidate
   grid, the lighting equation (shadelab.maths.lighting) is evaluated at each quad's corners, edge
   midpoints and centre as the shading would show it and as the truth has it, each sample
   standing for its share of the quad's pixels (area, cosine towards the eye, distance). The
   grid is fine enough when the pixels over 2/255 are at most the error budget (default 0.5% of
   the image, --error-budget), shared equally between the sphere and, when there is one, the floor.
   (Measured against rendered images, the estimate is within a few tenths of a percent of the
   share of the sphere's pixels that really are off: tests/test_tessellation.py.)

Flat shading is estimated the same way, with the provoking vertex's colour across the quad.
Slices and stacks keep gluSphere's proportion (stacks = slices / 2 gives square quads at the
equator). The floor under Gouraud is subdivided into n x n quads (n = 1 is the chapter's): its
corners are lit and the light falls off across it non-linearly, so one quad cannot follow it
(the chapter's quad leaves about 23% of the shadow scene's floor over 2/255).
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from shadelab.maths import geometry, glmath, lighting

if TYPE_CHECKING:
    from shadelab.scene import Scene

TOLERANCE = 2.0          # 1/255 steps a pixel may be off
BUDGET = 0.005           # share of the image's pixels the shading may have over TOLERANCE
SILHOUETTE_PX = 0.5      # pixels the outline's chords may sag inside the circle
MIN_SLICES, MAX_SLICES = 8, 256
MAX_FLOOR = 64           # floor subdivisions at most


def projected_radius_px(s: Scene, centre=(0.0, 0.0, 0.0), radius: float | None = None) -> float:
    """A sphere's outline radius in pixels (the chapter's sphere by default): a sphere of radius
    r at distance D subtends asin(r / D); gluPerspective maps tan of an angle to
    (H / 2) cot(fovy / 2) pixels. `centre` is in world coordinates."""
    r = s.sphere_radius if radius is None else radius
    D = math.dist(s.eye, centre)
    if D <= r:
        return math.inf                           # the eye is inside the sphere
    focal_px = 0.5 * s.height / math.tan(math.radians(s.fovy) / 2)
    return focal_px * r / math.sqrt(D * D - r * r)


def diagonal_angle(slices: int, stacks: int) -> float:
    """The angle a quad's diagonal spans on the sphere at the equator (radians)."""
    return math.hypot(2 * math.pi / slices, math.pi / stacks)


def outline_sagitta_px(R_px: float, slices: int, stacks: int) -> float:
    """How far inside the true outline the faceted one can sag: the diagonal chord's sagitta."""
    return R_px * (1 - math.cos(diagonal_angle(slices, stacks) / 2))


def silhouette_slices(R_px: float) -> int:
    """Fewest even slices (stacks = slices / 2) whose diagonal chords sag at most SILHOUETTE_PX."""
    if not math.isfinite(R_px):
        return MAX_SLICES
    if R_px <= SILHOUETTE_PX:
        return MIN_SLICES
    # closed form for square quads, then up to the first grid that meets it
    slices = max(MIN_SLICES, 2 * math.floor(math.sqrt(2) * math.pi / (2 * math.acos(1 - SILHOUETTE_PX / R_px)) / 2))
    while slices < MAX_SLICES and outline_sagitta_px(R_px, slices, _stacks(slices)) > SILHOUETTE_PX:
        slices += 2
    return min(slices, MAX_SLICES)


def shading_error_pixels(s: Scene, slices: int, stacks: int) -> tuple[float, float]:
    """(pixels off by more than TOLERANCE/255, pixels of the sphere), as estimated for this
    grid under the scene's shading.

    Samples: each quad's centre and edge midpoints, as points F on the flat facets the
    rasteriser draws. The pixel that shows F shows, in truth, the sphere point S where the eye's
    ray through F meets the sphere first. Truth: the lighting at S with normal S / r. Gouraud:
    the corners' colours interpolated to F. Phong: the lighting at F with the interpolated
    normal, which for gluSphere's normals (positions / r) is F / |F|. Flat: the provoking
    (last) corner's colour.
    """
    lit = lit_state(s)
    MV = lit.model.astype(np.float64)             # the sphere's modelview
    centre = MV[:3, 3]                            # the sphere's centre in eye space
    r = s.sphere_radius
    material = _material(s.mesh_color if s.mesh_path else s.sphere_color, lit)

    def light(P, N):
        c = lighting.light0_color(P, N, lit.light, material, lit.Ia_model, s.viewer == "local", _model(s))
        return c[..., :3] * 255.0

    # The gluSphere grid in eye space: theta along the slices, phi from the pole (z).
    th, ph = np.meshgrid(np.linspace(0, 2 * np.pi, slices + 1), np.linspace(0, np.pi, stacks + 1))
    n_obj = np.stack([np.sin(ph) * np.sin(th), np.sin(ph) * np.cos(th), np.cos(ph)], -1)
    Nv = n_obj @ MV[:3, :3].T                     # a rotation: lengths stay 1
    Pv = r * Nv + centre
    Iv = light(Pv, Nv)                            # 5.3: the lit vertices
    corners = [(slice(None, -1), slice(None, -1)), (slice(None, -1), slice(1, None)),
               (slice(1, None), slice(None, -1)), (slice(1, None), slice(1, None))]
    Pc = [Pv[c] for c in corners]
    Ic = [Iv[c] for c in corners]
    # Facet points as weights of the corners a, b (one stack row), c, d (the next).
    weights = [(0.25, 0.25, 0.25, 0.25), (0.5, 0.5, 0, 0), (0, 0, 0.5, 0.5), (0.5, 0, 0.5, 0), (0, 0.5, 0, 0.5)]
    over = np.zeros(Pv[:-1, :-1].shape[:2])      # share of each quad's samples over TOLERANCE
    for w in weights:
        F = sum(wi * p for wi, p in zip(w, Pc))
        S = _first_hit(F, centre, r)
        truth = light(S, (S - centre) / r)
        if s.shading == "phong":
            shown = light(F, lighting.normalize(F - centre))
        elif s.shading == "gouraud":
            shown = sum(wi * i for wi, i in zip(w, Ic))
        else:
            shown = Ic[3]
        over += (np.abs(truth - shown).max(-1) > TOLERANCE) / len(weights)
    # Each quad's pixels: its area r^2 sin(phi) dtheta dphi, times its cosine towards the eye,
    # over its distance squared, times the focal length in pixels squared.
    Pm = sum(0.25 * p for p in Pc)
    Nm = lighting.normalize(Pm - centre)
    dist = np.linalg.norm(Pm, axis=-1)
    facing = np.maximum(-(Pm * Nm).sum(-1) / dist, 0.0)
    focal_px = 0.5 * s.height / math.tan(math.radians(s.fovy) / 2)
    quad = r * r * np.sin(0.5 * (ph[:-1, :-1] + ph[1:, :-1])) * (2 * np.pi / slices) * (np.pi / stacks)
    pixels = quad * facing / dist ** 2 * focal_px ** 2
    return float((pixels * over).sum()), float(pixels.sum())


def shading_error_fraction(s: Scene, slices: int, stacks: int) -> float:
    """The estimated share of the sphere's pixels off by more than TOLERANCE/255."""
    bad, visible = shading_error_pixels(s, slices, stacks)
    return bad / visible if visible > 0 else 0.0


def _first_hit(F: np.ndarray, centre: np.ndarray, r: float) -> np.ndarray:
    """Where the ray from the eye (the origin) through F first meets the sphere."""
    D = F / np.linalg.norm(F, axis=-1, keepdims=True)
    b = D @ centre
    disc = np.maximum(b * b - centre @ centre + r * r, 0.0)
    return (b - np.sqrt(disc))[..., None] * D


def floor_error_pixels(s: Scene, n: int) -> float:
    """Pixels of the floor estimated over TOLERANCE under Gouraud with n x n quads: each quad's
    corners lit, its centre, edge midpoints and quarter points interpolated (GL interpolates
    perspective-correctly, i.e. linearly on the floor) against the lighting there."""
    lit = lit_state(s)
    MV = lit.model.astype(np.float64)             # the floor's modelview: the sphere's
    material = _material(s.floor_color, lit)
    e = np.linspace(-s.floor_size, s.floor_size, n + 1)
    X, Z = np.meshgrid(e, e)
    corner_obj = np.stack([X, np.full_like(X, s.floor_height), Z], -1)
    N_eye = (MV[:3, :3] @ np.array([0.0, 1.0, 0.0]))

    def eye(P):
        return P @ MV[:3, :3].T + MV[:3, 3]

    def light(P):
        c = lighting.light0_color(eye(P), np.broadcast_to(N_eye, P.shape), lit.light, material,
                                  lit.Ia_model, s.viewer == "local", _model(s))
        return c[..., :3] * 255.0

    Ic = light(corner_obj)
    a, b, c, d = Ic[:-1, :-1], Ic[:-1, 1:], Ic[1:, 1:], Ic[1:, :-1]     # the quad's v0 v1 v2 v3
    Pa = corner_obj[:-1, :-1]
    h = (e[1] - e[0])
    over = np.zeros(a.shape[:2])
    samples = [(0.5, 0.5), (0.5, 0.0), (1.0, 0.5), (0.5, 1.0), (0.0, 0.5), (0.25, 0.25), (0.75, 0.75),
               (0.75, 0.25), (0.25, 0.75)]
    for u, v in samples:                          # u along x, v along z; the fan's diagonal v0-v2
        P = Pa + np.array([u * h, 0.0, v * h])
        shown = (a + u * (b - a) + v * (c - b)) if u >= v else (a + v * (d - a) + u * (c - d))
        over += (np.abs(light(P) - shown).max(-1) > TOLERANCE) / len(samples)
    # each quad's pixels: its area times its cosine towards the eye, over its distance squared
    Pm = eye(Pa + np.array([0.5 * h, 0.0, 0.5 * h]))
    dist = np.linalg.norm(Pm, axis=-1)
    facing = np.abs(Pm @ N_eye) / dist
    focal_px = 0.5 * s.height / math.tan(math.radians(s.fovy) / 2)
    pixels = h * h * facing / dist ** 2 * focal_px ** 2
    return float((pixels * over).sum())


def choose(s: Scene, budget: float = BUDGET) -> dict:
    """The tessellation of every object of scene s as it will be rendered (size, shading, light,
    material): {"slices", "stacks", "marker_slices", "marker_stacks", "floor_subdivisions"}.
    `budget`: the share of the image's pixels the shading may have over TOLERANCE."""
    pixels = budget * s.width * s.height
    share = pixels / 2 if (s.floor and s.lighting and s.shading == "gouraud") else pixels
    slices = max(MIN_SLICES, silhouette_slices(projected_radius_px(s)))
    if s.mesh_path:                               # a mesh is drawn as its file has it
        slices = s.slices
    elif s.lighting:
        while slices < MAX_SLICES and shading_error_pixels(s, slices, _stacks(slices))[0] > share:
            slices = min(MAX_SLICES, math.ceil(slices * 1.15))
    slices = min(MAX_SLICES, slices + slices % 2) if not s.mesh_path else slices
    out = {"slices": slices, "stacks": _stacks(slices) if not s.mesh_path else s.stacks}
    marker = MIN_SLICES
    if s.marker and s.lighting:                   # the marker's outline (it is one colour)
        modelview = marker_modelview(s)
        if not marker_beyond_one_clip_plane(s, modelview):   # off-screen, any tessellation draws nothing
            world = np.linalg.inv(build_view(s)) @ modelview.astype(float)[:, 3]
            marker = max(MIN_SLICES, silhouette_slices(projected_radius_px(s, tuple(world[:3]), s.marker_radius)))
    out.update(marker_slices=marker, marker_stacks=_stacks(marker))
    n = 1
    if s.floor and s.lighting and s.shading == "gouraud":
        while n < MAX_FLOOR and floor_error_pixels(s, n) > share:
            n = min(MAX_FLOOR, n + max(1, n // 4))
    out["floor_subdivisions"] = n
    return out


def build_view(s: Scene) -> np.ndarray:
    return glmath.look_at(s.eye, s.center, s.up).astype(float)


class _Light(NamedTuple):
    """light0 as frame.Light holds it: the fields lighting.light0_color reads."""
    position: np.ndarray     # (4,) eye space, as glLightfv stored it
    Ia: np.ndarray
    Ii: np.ndarray
    Is: np.ndarray
    k: np.ndarray
    L: np.ndarray            # unit direction to a directional light
    H: np.ndarray            # Blinn's H for the infinite viewer


class _Material(NamedTuple):
    """frame.Material's fields: colour material sets Ka and Kd to the current colour."""
    Ka: np.ndarray
    Kd: np.ndarray
    Ks: np.ndarray
    Ke: np.ndarray
    n: float


class LitState(NamedTuple):
    """What the estimates light with, made from the Scene by the calls the paint body makes
    (shadelab.frame): light0 in eye space (glLightfv after gluLookAt), the specular material and
    shininess (glMaterialfv, glMateriali), the light model's ambient, and the sphere's modelview
    (glRotatef(angulo, 1, 1, 0) after gluLookAt), which the floor shares."""
    light: _Light
    Ks: np.ndarray
    n: float
    Ia_model: np.ndarray
    model: np.ndarray


def lit_state(s: Scene) -> LitState:
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        view = glmath.look_at(s.eye, s.center, s.up)
        position = glmath.transform_point(view, s.light_position)
        light = _Light(position, _v4(s.light_ambient), _v4(s.light_diffuse), _v4(s.light_specular),
                       np.array(s.attenuation, np.float32), glmath.normalize3(position[:3]),
                       glmath.infinite_half_vector(position[:3]))
        Ks, n = s.effective_specular
        return LitState(light, _v4(Ks), float(n), _v4(s.model_ambient), glmath.rotate(view, s.angle, 1, 1, 0))


def _model(s: Scene) -> int:
    """The specular model as lighting numbers it (the Frame's specular_model)."""
    return lighting.PHONG if s.specular_model == "phong" else lighting.BLINN


def _material(color, lit: LitState) -> _Material:
    c = _v4(color)
    return _Material(c, c, lit.Ks, _v4((0, 0, 0)), lit.n)


def _v4(c) -> np.ndarray:
    c = tuple(c)
    return np.array(c + (1.0,) * (4 - len(c)), np.float32)


def marker_modelview(s: Scene) -> np.ndarray:
    """The marker's modelview: glTranslatef to the light's position after the sphere's rotation."""
    x, y, z = s.light_position[:3]
    with np.errstate(over="ignore", invalid="ignore"):
        return glmath.translate(lit_state(s).model, x, y, z)


def marker_beyond_one_clip_plane(s: Scene, modelview: np.ndarray) -> bool:
    """The whole-draw rejection the backends apply (frame.beyond_one_clip_plane) to the marker:
    every corner of its bounding box beyond one clip plane, by the same margin. The box is
    gluSphere(marker_radius, 8, 4)'s, the mesh the marker's test draw had."""
    P = np.asarray(geometry.glu_sphere(s.marker_radius, 8, 4).positions, np.float64)
    lo, hi = P.min(axis=0), P.max(axis=0)
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    with np.errstate(over="ignore", invalid="ignore"):
        projection = glmath.perspective(s.fovy, s.width / s.height, s.near, s.far)
        clip = corners @ np.asarray(glmath.mul(projection, modelview), np.float64).T
        margin = 1e-4 * (np.abs(clip).max() + 1.0)
        return bool((clip @ glmath.CLIP_PLANES.T.astype(np.float64) < -margin).all(axis=0).any())


def _stacks(slices: int) -> int:
    return max(2, math.ceil(slices / 2))


def _with(s: Scene, **changes) -> Scene:
    """The scene with the chosen counts, which lie within the scene's bounds."""
    return dataclasses.replace(s, **changes)


def apply(s: Scene, quiet: bool = False, budget: float = BUDGET) -> Scene:
    """The scene with the automatic tessellation, announced on stdout as
    `tessellation SxT (marker SxT, floor NxN)`; a mesh scene keeps its mesh as the file has it
    and gets the marker and the floor only."""
    t = choose(s, budget)
    if not quiet:
        extra = [f"marker {t['marker_slices']}x{t['marker_stacks']}"] if s.marker and s.lighting else []
        extra += [f"floor {t['floor_subdivisions']}x{t['floor_subdivisions']}"] if s.floor else []
        grid = "" if s.mesh_path else f" {t['slices']}x{t['stacks']}"
        print(f"tessellation{grid}" + (f" ({', '.join(extra)})" if extra else ""))
    return _with(s, **t)
