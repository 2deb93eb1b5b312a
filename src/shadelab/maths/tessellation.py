"""A sphere's outline, tessellated only as finely as the picture can show it.

A gluSphere's outline is a polygon inscribed in the true circle, and where it runs along a
quad's diagonal (it does, at most view angles) the chord spans the quad's diagonal angle
delta = hypot(2 pi / slices, pi / stacks), not only 2 pi / slices. The chord lies inside the
circle by at most its sagitta R_px (1 - cos(delta / 2)), R_px the sphere's projected radius in
pixels; keeping that within half a pixel keeps the mean gap (2/3 of the sagitta for a parabola)
within 1/3 px. This is the least any shading gets, and all the marker (lit by the light at its
centre: ambient only, one colour) needs; `--tessellation auto` (shadelab.request.tessellation)
starts from it and adds what the shading needs. Slices and stacks keep gluSphere's proportion
(stacks = slices / 2 gives square quads at the equator).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shadelab.scene import Scene

SILHOUETTE_PX = 0.5      # pixels the outline's chords may sag inside the circle
MIN_SLICES, MAX_SLICES = 8, 256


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


def stacks_for(slices: int) -> int:
    """gluSphere's proportion: stacks = slices / 2 (square quads at the equator), at least 2."""
    return max(2, math.ceil(slices / 2))


def silhouette_slices(R_px: float) -> int:
    """Fewest even slices (stacks = slices / 2) whose diagonal chords sag at most SILHOUETTE_PX."""
    if not math.isfinite(R_px):
        return MAX_SLICES
    if R_px <= SILHOUETTE_PX:
        return MIN_SLICES
    # closed form for square quads, then up to the first grid that meets it
    slices = max(MIN_SLICES, 2 * math.floor(math.sqrt(2) * math.pi / (2 * math.acos(1 - SILHOUETTE_PX / R_px)) / 2))
    while slices < MAX_SLICES and outline_sagitta_px(R_px, slices, stacks_for(slices)) > SILHOUETTE_PX:
        slices += 2
    return min(slices, MAX_SLICES)
