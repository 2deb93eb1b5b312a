"""`--tessellation auto`: a sphere tessellated only as finely as the picture can show.

Two errors decide, both measured in what the image shows (pixels and 1/255 steps):

1. The silhouette. A gluSphere edge spanning the angle delta lies inside the circle by the
   sagitta r (1 - cos(delta / 2)). In pixels, with the sphere's projected radius R_px, the
   outline stays within half a pixel of the true one when R_px (1 - cos(delta / 2)) <= 1/2,
   so delta <= 2 acos(1 - 1 / (2 R_px)). This is the least any shading gets.

2. The shading. A pixel shows a point F of a flat facet, where the truth is the sphere point S
   on the same ray. Phong shading (5.4) evaluates the lighting at F with the interpolated
   normal, F's direction from the centre, where it should use S's: near the outline and
   under a small highlight (large shininess n, 5.2) the two differ by more than 2/255.
   Gouraud shading (5.3) lights the vertices only and interpolates between them, so it also
   needs vertices close enough that the lighting between them is nearly linear: the highlight
   and the terminator where N.L crosses 0 (5.1.1) demand many, and where they fall depends on
   the light direction and the viewer. The error is estimated, not rendered: for a candidate
   grid, the lighting equation (shadelab.lighting) is evaluated at each quad's corners, edge
   midpoints and centre as the shading would show it and as the truth has it.
   The grid is fine enough when the samples whose error exceeds 2/255 stand for at most
   0.5% of the image's pixels (each quad's pixels from its area, its cosine towards the eye
   and its distance): half of a 1% allowance, the other half left to the outline and the rest.
   (Measured against rendered images, the estimate is within a few tenths of a percent of the
   share of the sphere's pixels that really are off: tests/test_tessellation.py.)

Flat shading is estimated the same way, with the provoking vertex's colour across the quad.

Slices and stacks keep gluSphere's proportion (stacks = slices / 2 gives square quads at the
equator). The floor is one quad whatever this says: Gouraud on the shadow scene's floor stays
as far from the truth as four lit corners make it.
"""

from __future__ import annotations

import math
import sys

import numpy as np

from shadelab import lighting
from shadelab.scene import Scene

TOLERANCE = 2.0          # 1/255 steps a pixel may be off
BUDGET = 0.005           # share of the image's pixels the sphere's shading may have over TOLERANCE
SILHOUETTE_PX = 0.5      # pixels the outline may move
MIN_SLICES, MAX_SLICES = 8, 256


def projected_radius_px(s: Scene) -> float:
    """The sphere's outline radius in pixels: a sphere of radius r at distance D subtends
    asin(r / D); gluPerspective maps tan of an angle to (H / 2) cot(fovy / 2) pixels."""
    D = math.hypot(*s.eye)                        # the sphere sits at the world origin
    if D <= s.sphere_radius:
        return math.inf                           # the eye is inside the sphere
    focal_px = 0.5 * s.height / math.tan(math.radians(s.fovy) / 2)
    return focal_px * s.sphere_radius / math.sqrt(D * D - s.sphere_radius ** 2)


def silhouette_slices(R_px: float) -> int:
    """Fewest slices with the outline within SILHOUETTE_PX of the circle (stacks = slices / 2
    gives the same edge angle along the meridians)."""
    if not math.isfinite(R_px):
        return MAX_SLICES
    if R_px <= SILHOUETTE_PX:
        return MIN_SLICES
    delta = 2 * math.acos(1 - SILHOUETTE_PX / R_px)
    return math.ceil(2 * math.pi / delta)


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
    from shadelab.frame import build_frame

    frame = build_frame(_with_grid(s, 8, 4))      # light, material, matrices as rendered
    sphere = frame.draws[0]                       # the chapter's sphere: the first draw
    MV = sphere.modelview.astype(np.float64)
    centre = MV[:3, 3]                            # the sphere's centre in eye space
    r = s.sphere_radius

    def light(P, N):
        c = lighting.light0_color(P, N, frame.light, sphere.material, frame.Ia_model,
                                  frame.local_viewer, frame.specular_model)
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


def _with_grid(s: Scene, slices: int, stacks: int) -> Scene:
    from shadelab.scene import with_overrides
    return with_overrides(s, slices=slices, stacks=stacks)


def choose(s: Scene) -> tuple[int, int]:
    """(slices, stacks) for scene s as it will be rendered (size, shading, light, material)."""
    slices = max(MIN_SLICES, silhouette_slices(projected_radius_px(s)))
    if s.lighting:
        budget = BUDGET * s.width * s.height
        while slices < MAX_SLICES and shading_error_pixels(s, slices, _stacks(slices))[0] > budget:
            slices = min(MAX_SLICES, math.ceil(slices * 1.15))
    slices = min(MAX_SLICES, slices + slices % 2)
    return slices, _stacks(slices)


def _stacks(slices: int) -> int:
    return max(2, math.ceil(slices / 2))


def apply(s: Scene, quiet: bool = False) -> Scene:
    """The scene with the automatic tessellation, announced on stderr as `tessellation SxT`."""
    if s.mesh_path:
        from shadelab.errors import UsageError
        raise UsageError("--tessellation auto sizes the sphere's grid, and this scene draws a mesh in its place")
    slices, stacks = choose(s)
    if not quiet:
        print(f"tessellation {slices}x{stacks}", file=sys.stderr)
    return _with_grid(s, slices, stacks)
