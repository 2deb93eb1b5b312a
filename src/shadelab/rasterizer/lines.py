"""One-pixel lines as llvmpipe draws them (lp_setup_line.c): the diamond-exit parallelogram,
set up as two raster triangles (the spine's stage 6 for lines), which the triangles' row runs
rasterise (a long line's rows each hold a run of a pixel or two), and the candidate pixels
of a line that the exact fallback tests pixel by pixel (fallback.py).
"""

from __future__ import annotations

import numpy as np

from shadelab.rasterizer.setup import Setup
from shadelab.rasterizer.triangles import (
    FIXED_ONE,
    bounding_boxes,
    edge_functions,
    snap_to_fixed,
    viewport_transform,
)

f32 = np.float32


@np.errstate(invalid="ignore", divide="ignore")
def diamond_exit_quads(p1: np.ndarray, p2: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fixed-point parallelogram llvmpipe rasterises for a 1-pixel line from p1 to p2
    (window xy, float32), after its diamond-exit tests (lp_setup_line.c, try_setup_line).

    GL's diamond-exit rule: a pixel is drawn where the segment leaves the diamond
    |x - x_c| + |y - y_c| < 1/2 around its centre. llvmpipe draws a parallelogram one pixel
    tall (x-major) or wide (y-major) around the segment and moves its two ends by up to half a
    pixel so that the first and last pixels follow that rule. Returns corners QX, QY (L, 4)."""
    x1, y1, x2, y2 = (np.asarray(a, f32) for a in (p1[:, 0], p1[:, 1], p2[:, 0], p2[:, 1]))
    half = f32(0.5)
    dx, dy = x1 - x2, y1 - y2                                  # llvmpipe's dx, dy run v2 -> v1
    x1d, y1d = x1 - np.floor(x1) - half, y1 - np.floor(y1) - half
    x2d, y2d = x2 - np.floor(x2) - half, y2 - np.floor(y2) - half
    frac = lambda v: v - np.floor(v)
    sign = lambda v: v >= 0
    dydx, dxdy = dy / dx, dx / dy             # inf / NaN only in the branch not taken
    x_major = np.abs(dx) >= np.abs(dy)
    in_diamond1 = np.abs(x1d) + np.abs(y1d) < half

    # x-major: does the line start (end) with its first (last) pixel?
    y2dx = np.where((y2d == -half) & (dy < 0), half, y2d)
    in_diamond2x = np.abs(x2d) + np.abs(y2dx) < half
    yi1 = frac(y1) + x1d * dydx
    yi2 = frac(y2) + x2d * dydx
    start_x = np.where(in_diamond1, True, np.where(sign(x1d) == sign(-dx), False,
                       np.where(sign(-y1d) != sign(dy), True, (yi1 < 1) & (yi1 > 0))))
    end_x = np.where(in_diamond2x, False, np.where(sign(x2d) != sign(-dx), False,
                     np.where(sign(-y2dx) == sign(dy), True, (yi2 < 1) & (yi2 > 0))))
    # y-major
    x2dy = np.where((x2d == -half) & (dx < 0), half, x2d)
    in_diamond2y = np.abs(x2dy) + np.abs(y2d) < half
    xi1 = frac(x1) + y1d * dxdy
    xi2 = frac(x2) + y2d * dxdy
    start_y = np.where(in_diamond1, True, np.where(sign(-y1d) == sign(dy), False,
                       np.where(sign(x1d) != sign(-dx), True, (xi1 < 1) & (xi1 > 0))))
    end_y = np.where(in_diamond2y, False, np.where(sign(-y2d) != sign(dy), False,
                     np.where(sign(x2dy) == sign(-dx), True, (xi2 < 1) & (xi2 >= 0))))

    zero = np.zeros_like(x1)
    # x-major: ends shift along x (and y with the slope) where the raster would disagree
    swap_x = dx < 0                                            # v1 becomes the right-hand end
    will_start = np.where(swap_x, x1d <= 0, x1d > 0)
    will_end = np.where(swap_x, x2d > 0, x2d <= 0)
    fix_s, fix_e = x_major & (will_start != start_x), x_major & (will_end != end_x)
    xo_s = np.where(fix_s, np.where(swap_x, -x1d - half, -x1d + half), zero)   # shift of original v1
    xo_e = np.where(fix_e, np.where(swap_x, -x2d - half, -x2d + half), zero)   # shift of original v2
    yo_s, yo_e = xo_s * dydx, xo_e * dydx
    # y-major: ends shift along y. The pixel-centre ties kept at each end are llvmpipe 22.3.6's
    # for line ends on the half-pixel grid (start >=, end <=; tests/test_rasterizer.py draws
    # such lines), although lp_setup_line.c reads one bottom_edge_rule for both ends
    swap_y = dy > 0
    will_start = np.where(swap_y, y1d >= 0, y1d < 0)
    will_end = np.where(swap_y, y2d <= 0, y2d > 0)
    fix_s, fix_e = ~x_major & (will_start != start_y), ~x_major & (will_end != end_y)
    yo_s = np.where(fix_s, np.where(swap_y, -y1d + half, -y1d - half), yo_s)
    yo_e = np.where(fix_e, np.where(swap_y, -y2d + half, -y2d - half), yo_e)
    xo_s = np.where(~x_major, yo_s * dxdy, xo_s)
    xo_e = np.where(~x_major, yo_e * dxdy, xo_e)
    xo_s, xo_e, yo_s, yo_e = (np.where(np.isfinite(v), v, 0).astype(f32) for v in (xo_s, xo_e, yo_s, yo_e))
    X1 = snap_to_fixed(x1 + xo_s)
    Y1 = snap_to_fixed(y1 + yo_s)
    X2 = snap_to_fixed(x2 + xo_e)
    Y2 = snap_to_fixed(y2 + yo_e)
    w = FIXED_ONE // 2                                          # half the 1-pixel width
    side = np.array([-1, -1, 1, 1])
    QX = np.stack([X1, X2, X2, X1], axis=1) + np.where(x_major, 0, w)[:, None] * side
    QY = np.stack([Y1, Y2, Y2, Y1], axis=1) + np.where(x_major, w, 0)[:, None] * side
    return QX, QY, x_major


def setup_lines(segs: np.ndarray, src: np.ndarray, width: int, height: int) -> Setup:
    """1-pixel lines as llvmpipe draws them: the diamond-exit parallelogram, rasterised with the
    triangles' edge rule as two triangles. Attributes vary along the major axis only (llvmpipe's
    "wide-lines formula"): weights (1 - t, t, 0) with t = (x - x1) / (x2 - x1) for an x-major
    line, (y - y1) / (y2 - y1) for a y-major one, made perspective-correct like any varying."""
    window, inv_w = viewport_transform(segs[:, :, :4], width, height, segs[:, :, -1])
    d = (window[:, 1, :2] - window[:, 0, :2]).astype(f32)
    live = (d * d).sum(axis=1) > 0
    window, inv_w, segs, src = window[live], inv_w[live], segs[live], src[live]
    QX, QY, x_major = diamond_exit_quads(window[:, 0, :2], window[:, 1, :2])
    TX = np.concatenate([QX[:, [0, 1, 2]], QX[:, [0, 2, 3]]])   # two triangles per quad
    TY = np.concatenate([QY[:, [0, 1, 2]], QY[:, [0, 2, 3]]])
    A, B, C, area = edge_functions(TX, TY)
    # t along the major axis, from the unsnapped window positions
    p1 = window[:, 0, :2].astype(np.float64)
    d = (window[:, 1, :2] - window[:, 0, :2]).astype(np.float64)
    axis = np.where(x_major, 0, 1)
    n = len(segs)
    t_plane = np.zeros((n, 3))
    t_plane[np.arange(n), axis] = 1.0 / d[np.arange(n), axis]
    t_plane[:, 2] = -p1[np.arange(n), axis] / d[np.arange(n), axis]
    one = np.array([0.0, 0.0, 1.0])
    weights = np.stack([one - t_plane, t_plane, np.zeros_like(t_plane)], axis=1)
    z = window[:, :, 2].astype(np.float64)
    z_plane = weights[:, 0] * z[:, 0, None] + weights[:, 1] * z[:, 1, None]
    vary = np.concatenate([segs[:, :, 4:-1], segs[:, :1, 4:-1]], axis=1)
    win3 = np.concatenate([window, window[:, :1]], axis=1)
    iw3 = np.concatenate([inv_w, inv_w[:, :1]], axis=1)
    # the two triangles of one line follow each other in draw order
    inter = np.stack([np.arange(n), np.arange(n) + n], axis=1).ravel()
    rep = np.repeat(np.arange(n), 2)
    keep = area[inter] > 0
    sel, rep = inter[keep], rep[keep]
    line = np.concatenate([window[:, 0, :2], window[:, 1, :2], x_major[:, None]], axis=1)
    return Setup(A[sel], B[sel], C[sel], bounding_boxes(TX, TY, width, height)[sel],
                 z_plane[rep], weights[rep], iw3[rep], win3[rep], vary[rep], src[rep],
                 line[rep].astype(np.float64), np.zeros(len(sel), f32),   # glPolygonOffset: fill only
                 np.full((len(sel), 3), np.nan))


def line_candidate_pixels(line: np.ndarray, bbox: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The candidate pixels of a line whose halves the exact fallback tests pixel by pixel
    (fallback.wild_pixels: a vertex at w = 0): along its major axis the three pixels nearest
    the line in each column (x-major) or row (y-major). line: (L, 5) x1, y1, x2, y2, x-major;
    bbox (L, 4). Returns (which line, px, py)."""
    x_major = line[:, 4] == 1
    lo = np.where(x_major, bbox[:, 0], bbox[:, 2])
    hi = np.where(x_major, bbox[:, 1], bbox[:, 3])
    n = np.maximum(hi - lo + 1, 0)
    which = np.repeat(np.arange(len(line)), n)
    major = np.repeat(lo, n) + np.arange(which.size) - np.repeat(np.cumsum(n) - n, n)
    l = line[which]
    xm = x_major[which]
    a0, a1 = np.where(xm, l[:, 0], l[:, 1]), np.where(xm, l[:, 2], l[:, 3])      # major axis
    b0, b1 = np.where(xm, l[:, 1], l[:, 0]), np.where(xm, l[:, 3], l[:, 2])      # minor axis
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(a1 != a0, (major + 0.5 - a0) / (a1 - a0), 0.0)
    minor = np.floor(b0 + u * (b1 - b0)).astype(np.int64)
    which = np.repeat(which, 3)
    major = np.repeat(major, 3)
    minor = np.repeat(minor, 3) + np.tile(np.array([-1, 0, 1]), n.sum())
    xm = np.repeat(xm, 3)
    px, py = np.where(xm, major, minor), np.where(xm, minor, major)
    b = bbox[which]
    ok = (px >= b[:, 0]) & (px <= b[:, 1]) & (py >= b[:, 2]) & (py <= b[:, 3])
    return which[ok], px[ok], py[ok]

