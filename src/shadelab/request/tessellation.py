"""`--tessellation auto`: every object tessellated only as finely as the picture can show.

Two errors decide, both measured in what the image shows (pixels and 1/255 steps):

1. The outline (shadelab.maths.tessellation): the faceted outline's chords sag at most half a
   pixel inside the true circle. This is the least any shading gets, and all the marker needs.

2. The shading. A pixel shows a point F of a flat facet, where the truth is the sphere point S
   on the same ray. Phong shading (5.4) evaluates the lighting at F with the interpolated
   normal, F's direction from the centre, where it should use S's: near the outline and
   under a small highlight (large n, 5.2) the two differ by more than 2/255.
   Gouraud shading (5.3) lights the vertices only and interpolates between them, so it also
   needs vertices close enough that the lighting between them is nearly linear: the highlight
   and the terminator where N.L crosses 0 (5.1.1) demand many, and where they fall depends on
   the light direction and the viewer. The error is estimated, not rendered: for a candidate
   grid, the lighting equation (shadelab.maths.lighting) is evaluated at each quad's corners, edge
   midpoints and centre as the shading would show it and as the truth has it, each sample
   standing for its share of the quad's pixels (area, cosine towards the eye, distance). The
   grid is fine enough when the pixels over 2/255 are at most the error budget (default 0.5% of
   the image, --error-budget), shared equally between the sphere and, when there is one, the floor.
   tests/test_tessellation.py holds the estimate against rendered images.

The estimates light with the frame builder's own eye-space state (shadelab.frame.lit_state and
material): the light, the material and the modelviews the draws will have. Flat shading is
estimated the same way, with the provoking vertex's colour across the quad. The floor under
Gouraud is subdivided into n x n quads (n = 1 is the chapter's): its corners are lit and the
light falls off across it non-linearly, so one quad cannot follow it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING

import numpy as np

from shadelab import frame
from shadelab.maths import glmath, lighting
from shadelab.maths.tessellation import MAX_SLICES, MIN_SLICES, projected_radius_px, silhouette_slices, stacks_for

if TYPE_CHECKING:
    from shadelab.scene import Scene

TOLERANCE = 2.0          # 1/255 steps a pixel may be off
BUDGET = 0.005           # share of the image's pixels the shading may have over TOLERANCE
MAX_FLOOR = 64           # floor subdivisions at most
MARKER_BOX = (8, 4)      # the gluSphere tessellation whose bounding box stands for any marker's


def lit_state(s: Scene) -> frame.LitState:
    """The frame builder's eye-space state, with the float32 overflows it tolerates quiet (a
    scene the frame refuses is refused there, not here)."""
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return frame.lit_state(s)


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
    material = frame.material(lit, s.mesh_color if s.mesh_path else s.sphere_color)

    def light(P, N):
        c = lighting.light0_color(P, N, lit.light, material, lit.Ia_model, lit.local_viewer, lit.specular_model)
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


def floor_error_pixels(s: Scene, subdivisions: int) -> float:
    """Pixels of the floor estimated over TOLERANCE under Gouraud with subdivisions x
    subdivisions quads: each quad's corners lit, its centre, edge midpoints and quarter points
    interpolated (GL interpolates perspective-correctly, i.e. linearly on the floor) against the
    lighting there."""
    lit = lit_state(s)
    MV = lit.model.astype(np.float64)             # the floor's modelview: the sphere's
    material = frame.material(lit, s.floor_color)
    e = np.linspace(-s.floor_size, s.floor_size, subdivisions + 1)
    X, Z = np.meshgrid(e, e)
    corner_obj = np.stack([X, np.full_like(X, s.floor_height), Z], -1)
    N_eye = (MV[:3, :3] @ np.array([0.0, 1.0, 0.0]))

    def eye(P):
        return P @ MV[:3, :3].T + MV[:3, 3]

    def light(P):
        c = lighting.light0_color(eye(P), np.broadcast_to(N_eye, P.shape), lit.light, material,
                                  lit.Ia_model, lit.local_viewer, lit.specular_model)
        return c[..., :3] * 255.0

    Ic = light(corner_obj)
    v0, v1, v2, v3 = Ic[:-1, :-1], Ic[:-1, 1:], Ic[1:, 1:], Ic[1:, :-1]     # each quad's corners
    Pa = corner_obj[:-1, :-1]
    h = (e[1] - e[0])
    over = np.zeros(v0.shape[:2])
    samples = [(0.5, 0.5), (0.5, 0.0), (1.0, 0.5), (0.5, 1.0), (0.0, 0.5), (0.25, 0.25), (0.75, 0.75),
               (0.75, 0.25), (0.25, 0.75)]
    for u, v in samples:                          # u along x, v along z; the fan's diagonal v0-v2
        P = Pa + np.array([u * h, 0.0, v * h])
        shown = (v0 + u * (v1 - v0) + v * (v2 - v1)) if u >= v else (v0 + v * (v3 - v0) + u * (v2 - v3))
        over += (np.abs(light(P) - shown).max(-1) > TOLERANCE) / len(samples)
    # each quad's pixels: its area times its cosine towards the eye, over its distance squared
    Pm = eye(Pa + np.array([0.5 * h, 0.0, 0.5 * h]))
    dist = np.linalg.norm(Pm, axis=-1)
    facing = np.abs(Pm @ N_eye) / dist
    focal_px = 0.5 * s.height / math.tan(math.radians(s.fovy) / 2)
    pixels = h * h * facing / dist ** 2 * focal_px ** 2
    return float((pixels * over).sum())


def marker_modelview(s: Scene, lit: frame.LitState) -> np.ndarray:
    """The marker's modelview: puntos()'s glTranslatef(lightPos) after the sphere's rotation."""
    x, y, z = s.light_position[:3]
    with np.errstate(over="ignore", invalid="ignore"):
        return glmath.translate(lit.model, x, y, z)


def marker_off_screen(s: Scene, lit: frame.LitState, modelview: np.ndarray) -> bool:
    """The backends' whole-draw rejection (frame.mesh_beyond_one_clip_plane) of the marker: the
    bounding box of gluSphere(marker_radius, *MARKER_BOX) beyond one clip plane."""
    box = frame.sphere_mesh(s.marker_radius, *MARKER_BOX)
    with np.errstate(over="ignore", invalid="ignore"):
        return frame.mesh_beyond_one_clip_plane(box, glmath.mul(lit.projection, modelview))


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
        while slices < MAX_SLICES and shading_error_pixels(s, slices, stacks_for(slices))[0] > share:
            slices = min(MAX_SLICES, math.ceil(slices * 1.15))
    slices = min(MAX_SLICES, slices + slices % 2) if not s.mesh_path else slices
    out = {"slices": slices, "stacks": stacks_for(slices) if not s.mesh_path else s.stacks}
    marker = MIN_SLICES
    if s.marker and s.lighting:                   # the marker's outline (it is one colour)
        lit = lit_state(s)
        modelview = marker_modelview(s, lit)
        if not marker_off_screen(s, lit, modelview):   # off-screen, any tessellation draws nothing
            world = np.linalg.inv(lit.view.astype(float)) @ modelview.astype(float)[:, 3]
            marker = max(MIN_SLICES, silhouette_slices(projected_radius_px(s, tuple(world[:3]), s.marker_radius)))
    out.update(marker_slices=marker, marker_stacks=stacks_for(marker))
    subdivisions = 1
    if s.floor and s.lighting and s.shading == "gouraud":
        while subdivisions < MAX_FLOOR and floor_error_pixels(s, subdivisions) > share:
            subdivisions = min(MAX_FLOOR, subdivisions + max(1, subdivisions // 4))
    out["floor_subdivisions"] = subdivisions
    return out


def apply(s: Scene, quiet: bool = False, budget: float = BUDGET) -> Scene:
    """The scene with the automatic tessellation, announced on stdout as
    `tessellation SxT (marker SxT, floor NxN)`; a mesh scene keeps its mesh as the file has it
    and gets the marker and the floor only. The chosen counts lie within the scene's bounds."""
    t = choose(s, budget)
    if not quiet:
        extra = [f"marker {t['marker_slices']}x{t['marker_stacks']}"] if s.marker and s.lighting else []
        extra += [f"floor {t['floor_subdivisions']}x{t['floor_subdivisions']}"] if s.floor else []
        grid = "" if s.mesh_path else f" {t['slices']}x{t['stacks']}"
        print(f"tessellation{grid}" + (f" ({', '.join(extra)})" if extra else ""))
    return dataclasses.replace(s, **t)
