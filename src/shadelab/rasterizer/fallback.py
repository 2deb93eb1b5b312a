"""The exact fallback of rasterisation (the spine's stage 7): the pixel-by-pixel edge test for
the raster triangles whose edge functions are too large for spans.py's exact row runs.

Only a vertex at w = 0 makes such a triangle (a NaN window position: its fixed point is
garbage and the edge functions' integers wrap), as the shadow matrix does with the light on the
sphere's surface. The test here takes the same int64 products and sums, wrapping as they wrap,
at every candidate pixel.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer import batching, lines
from shadelab.rasterizer.triangles import FIXED_ONE

if TYPE_CHECKING:
    from shadelab.rasterizer.setup import Setup


def tame_triangles(setup: Setup) -> np.ndarray:
    """(T,) bool: the triangle's edge functions stay far inside int64 and float64's exact
    integers on the screen (|A|, |B| < 2^30, |C| < 2^52; a visible triangle's are below 2^23
    and 2^45), so that spans.row_spans gives exactly the pixel-by-pixel test."""
    lim = lambda v, bits: ((v > -(1 << bits)) & (v < (1 << bits))).all(axis=1)
    return lim(setup.A, 30) & lim(setup.B, 30) & lim(setup.C, 52)


def wild_pixels(setup: Setup, tri: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The pixel-by-pixel edge test for raster triangles `tri` that are not tame: every pixel of
    the bounding box, a band of rows at a time (batching.MAX_FRAGMENTS pixels), or for the halves
    of a line the three pixels nearest it in each column or row (lines.line_candidate_pixels).

    Returns
    -------
    list of (triangle, px, py), the inside pixels, one part per band.
    """
    parts = []
    if setup.line is not None:
        which, px, py = lines.line_candidate_pixels(setup.line[tri], setup.bbox[tri])
        t = tri[which]
        inside = edge_test(setup.A[t], setup.B[t], setup.C[t], px * FIXED_ONE, py * FIXED_ONE)
        return [(t[inside], px[inside], py[inside])]
    for i in tri.tolist():
        x0, x1, y0, y1 = setup.bbox[i].tolist()
        band = max(1, batching.MAX_FRAGMENTS // max(x1 - x0 + 1, 1))
        for y in range(y0, y1 + 1, band):
            _, px, py, counts = candidate_pixels(np.array([[x0, x1, y, min(y + band - 1, y1)]]))
            inside = edge_test(setup.A[i:i + 1], setup.B[i:i + 1], setup.C[i:i + 1],
                               px * FIXED_ONE, py * FIXED_ONE, counts)
            parts.append((np.full(int(inside.sum()), i), px[inside], py[inside]))
    return parts


def candidate_pixels(bbox: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every pixel of every bounding box (inclusive bounds x0, x1, y0, y1):
    (which box, px, py, pixels per box), vectorised with repeat and arange."""
    w = bbox[:, 1] - bbox[:, 0] + 1
    h = bbox[:, 3] - bbox[:, 2] + 1
    n = np.where((w > 0) & (h > 0), w * h, 0)
    which = np.repeat(np.arange(len(bbox)), n)
    local = np.arange(which.size, dtype=np.int64) - np.repeat(np.cumsum(n) - n, n)
    wr = np.repeat(w, n)
    row = local // wr
    return which, np.repeat(bbox[:, 0], n) + (local - row * wr), np.repeat(bbox[:, 2], n) + row, n


def edge_test(A: np.ndarray, B: np.ndarray, C: np.ndarray, X: np.ndarray, Y: np.ndarray,
              counts: np.ndarray | None = None) -> np.ndarray:
    """Inside (all three edge functions >= 0) for candidates at fixed-point X, Y. A, B, C are the
    per-primitive coefficients (P, 3); with `counts`, primitive p owns the next counts[p]
    candidates, otherwise A, B, C are already per candidate."""
    spread = (lambda c: np.repeat(c, counts)) if counts is not None else (lambda c: c)
    e_all = None
    for k in range(3):
        e = spread(A[:, k]) * X
        e += spread(B[:, k]) * Y
        e += spread(C[:, k])
        e_all = e if e_all is None else (e_all | e)     # the sign bit of the OR: any negative
    return e_all >= 0

