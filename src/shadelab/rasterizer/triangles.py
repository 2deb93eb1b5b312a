"""Triangle setup (the spine's stages 4-6), as llvmpipe sets a triangle up (lp_setup_tri.c):
window coordinates, the snap to 8 sub-pixel bits, integer edge functions with the tie rule,
bounding boxes, and the planes for depth and for the interpolation weights.

It fills the Setup record (setup.py) that the rasterisation stage takes: a set of raster
triangles. 1-pixel lines are set up as two raster triangles each (lines.py), so they fill the
same record.
"""

from __future__ import annotations

import numpy as np

from shadelab.rasterizer.depth import depth_coefficients, polygon_offset
from shadelab.rasterizer.setup import Setup

f32 = np.float32
FIXED_ORDER = 8                  # llvmpipe lp_rast.h: 8 sub-pixel bits
FIXED_ONE = 1 << FIXED_ORDER


def viewport_transform(clip: np.ndarray, width: int, height: int,
                       made_by_clipper: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Stage 4: the perspective divide and the viewport transform.

    x_w = x/w * W/2 + W/2, y_w likewise (y up, row 0 at the bottom: an FBO is not flipped),
    z_w = z/w * 1/2 + 1/2, in float32 with the reciprocal first, as Mesa's draw module computes
    them: its generated code fuses the multiply-add (lp_build_fmuladd: one rounding), while the
    vertices the clipper makes get theirs in C, rounded twice (draw_pipe_clip.c). The last bit
    matters where a line's end sits on the edge of its pixel's diamond.

    Parameters
    ----------
    clip : (..., 4) clip-space positions.
    made_by_clipper : (...,) nonzero for the vertices the clipper made, or None.

    Returns
    -------
    window : (..., 3) float32 window coordinates.
    inv_w : (...,) float64, 1/w in float32.
    """
    c = np.moveaxis(np.asarray(clip, f32), -1, 0)           # x, y, z, w: one array each
    inv_w = f32(1.0) / c[3]                                 # the perspective divide: 1/w once
    made = None if made_by_clipper is None else np.asarray(made_by_clipper) != 0
    window = np.empty(c.shape[1:] + (3,), f32, order="F")
    # viewport (0, 0, W, H), depth range [0, 1]: scale = translate = W/2, H/2, 1/2
    for k, scale in enumerate(f32(v) for v in (width / 2, height / 2, 0.5)):
        ndc = c[k] * inv_w                                  # normalised device coordinates
        window[..., k] = (ndc.astype(np.float64) * scale + scale).astype(f32)   # exact product, one rounding
        if made is not None and made.any():
            window[..., k][made] = ndc[made] * scale + scale  # rounded twice
    return window, inv_w.astype(np.float64)


def snap_to_fixed(xy: np.ndarray) -> np.ndarray:
    """Stage 5: X = round_half_even((x_w - 0.5) * 256) in float32, int64 of xy's shape: pixel
    centres land on multiples of 256 (lp_setup_tri.c, subpixel_snap with the half-pixel offset)."""
    xy = np.asarray(xy, f32)
    return np.rint((xy - f32(0.5)) * f32(FIXED_ONE)).astype(np.int64)


def edge_functions(X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integer edge functions of triangles with fixed-point vertices X, Y (T, 3), edge k from
    vertex k to k + 1, negated for a clockwise triangle (the same as taking its vertices in
    the other order), with the tie rule folded into C so that "inside" is E >= 0 for all three.

    A pixel centre exactly on an edge belongs to the triangle whose left or bottom edge it is
    in GL window coordinates, y up (llvmpipe's "top-left" rule, lp_setup_tri.c, in its own
    y-down terms, as an FBO's row 0 is its top). Returns A, B, C (T, 3) and the twice-signed area (T,)."""
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    Xa, Ya = X, Y
    Xb, Yb = X[:, [1, 2, 0]], Y[:, [1, 2, 0]]                  # edge k runs from vertex k to k+1
    cw = np.where(area < 0, -1, 1)[:, None]                   # clockwise: each edge the other way
    dx, dy = (Xb - Xa) * cw, (Yb - Ya) * cw
    # E_k(P) = cross(b - a, P - a) = dx (Y - Ya) - dy (X - Xa) > 0 on the inside
    A = -dy
    B = dx
    C = dy * Xa - dx * Ya
    # counter-clockwise, y up: left edges run downwards (dy < 0) and bottom edges (horizontal)
    # to the right: those own their pixel centres, E >= 0 there; the others need E > 0,
    # i.e. E - 1 >= 0
    owns = (dy < 0) | ((dy == 0) & (dx > 0))
    C = C - (~owns)
    return A, B, C, np.abs(area)


def bounding_boxes(X: np.ndarray, Y: np.ndarray, width: int, height: int) -> np.ndarray:
    """Inclusive pixel bounds of the snapped bounding box as llvmpipe rounds it (lp_setup_tri.c):
    a pixel centre (a multiple of 256) exactly on the left or bottom side is in, on the right
    or top side out."""
    adj = 0                                            # bottom_edge_rule off for an FBO
    lo = lambda V: np.minimum(np.minimum(V[:, 0], V[:, 1]), V[:, 2])
    hi = lambda V: np.maximum(np.maximum(V[:, 0], V[:, 1]), V[:, 2])
    x0 = (lo(X) + FIXED_ONE - 1) >> FIXED_ORDER
    x1 = ((hi(X) + FIXED_ONE - 1) >> FIXED_ORDER) - 1
    y0 = (lo(Y) + FIXED_ONE - 1 + adj) >> FIXED_ORDER
    y1 = ((hi(Y) + FIXED_ONE - 1 + adj) >> FIXED_ORDER) - 1
    return np.stack([np.maximum(x0, 0), np.minimum(x1, width - 1),
                     np.maximum(y0, 0), np.minimum(y1, height - 1)], axis=1)


def barycentric_planes(window: np.ndarray) -> np.ndarray:
    """(T, 3, 3): screen-space barycentric weight lambda_i = a x + b y + c of each vertex, from
    the unsnapped window positions (as llvmpipe sets up its attribute planes)."""
    x = window[:, :, 0].astype(np.float64)
    y = window[:, :, 1].astype(np.float64)
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    area = np.where(area == 0, np.inf, area)          # degenerate in float: weights 0, see below
    planes = np.empty((len(x), 3, 3))
    for i in range(3):                                # vertex i, and j, k the other two in turn
        j, k = (i + 1) % 3, (i + 2) % 3
        planes[:, i, 0] = (y[:, j] - y[:, k]) / area
        planes[:, i, 1] = (x[:, k] - x[:, j]) / area
        planes[:, i, 2] = (x[:, j] * y[:, k] - x[:, k] * y[:, j]) / area
    planes[np.isinf(area), :, 2] = 1.0 / 3.0
    return planes


def setup_order(window: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """The window positions (T, 3, 3) float32 in the vertex order llvmpipe's setup takes them:
    a clockwise triangle (in its fixed-point area) is set up as v1, v0, v2 (lp_setup_tri.c
    calc_fixed_position, triangle_both)."""
    w = np.array(window, f32)
    llvm_area = (X[:, 0] - X[:, 1]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 0] - Y[:, 1])
    cw = np.flatnonzero(llvm_area < 0)
    w[cw, 0], w[cw, 1] = window[cw, 1], window[cw, 0]
    return w


def setup_triangles(tris: np.ndarray, src: np.ndarray, width: int, height: int,
                    offset: tuple[float, float] | None = None, depth_bits: int = 24) -> Setup:
    """Stages 4-6 for clipped triangles: their raster setup, in order; zero-area triangles and
    those with a vertex at w = 0 are dropped.

    Parameters
    ----------
    tris : (T, 3, 4 + k + 1) clip position, k varyings and the clipper's flag of each vertex
        (clipping.clip_polygons).
    src : (T,) the source primitive of each triangle.
    offset : glPolygonOffset's (factor, units) where GL_POLYGON_OFFSET_FILL is on, or None.
    depth_bits : 24 or 16, the depth buffer's (the offset's unit depends on it).
    """
    window, inv_w = viewport_transform(tris[:, :, :4], width, height, tris[:, :, -1])
    X, Y = snap_to_fixed(window[:, :, 0]), snap_to_fixed(window[:, :, 1])
    A, B, C, area = edge_functions(X, Y)
    # a vertex the clipper left at w = 0 (float32 cancellation on huge coordinates) has no window
    # position: its triangle draws nothing (its snapped edges would be garbage, not NaN)
    live = (area > 0) & np.isfinite(window).all(axis=(1, 2))
    varyings = tris[:, :, 4:-1]
    if not live.all():
        A, B, C, X, Y, window, inv_w, varyings, src = (
            v[live] for v in (A, B, C, X, Y, window, inv_w, varyings, src))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        w = setup_order(window, X, Y)
        z_coef = depth_coefficients(w)
        z_offset = polygon_offset(w, *offset, depth_bits) if offset is not None else np.zeros(len(w), f32)
    return Setup(A, B, C, bounding_boxes(X, Y, width, height), None, barycentric_planes(window), inv_w,
                 window, np.ascontiguousarray(varyings), src, None, z_offset, z_coef.astype(np.float64))

