"""The span loop of rasterisation (the spine's stage 7): the covered pixels of raster
triangles as one run per row of their bounding boxes, exact for every triangle whose edge
functions are tame (fallback.py tests the others pixel by pixel).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer.triangles import FIXED_ONE

if TYPE_CHECKING:
    from shadelab.rasterizer.setup import Setup


def row_spans(setup: Setup, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The covered pixels of raster triangles `tri` on each row y of their bounding boxes, as
    one run x0..x1 per row: (triangle, y, x0, x1), x1 < x0 where the row has none.

    A pixel centre (X, Y) = 256 (px, py) is inside where all three edge functions
    E_k = A_k X + B_k Y + C_k are >= 0. On one row E_k = a px + n with a = 256 A_k and
    n = B_k Y + C_k, so each edge bounds px on one side: px >= -floor(n / a) where a > 0,
    px <= floor(n / -a) where a < 0; where a = 0 it keeps the whole row (n >= 0) or none.

    Exactly, in float64: on a tame triangle every integer here is below 2^53 and so exact,
    products and sums included, and floor(n / d) is right: the quotient's rounding error is
    below |n / d| 2^-53 < 1 / d, while a quotient that is not a whole number lies at least 1 / d
    from one. So the run holds exactly the centres whose three edge tests pass."""
    b = np.take(setup.bbox, tri, axis=0)
    rows = np.where(b[:, 1] >= b[:, 0], np.maximum(b[:, 3] - b[:, 2] + 1, 0), 0)
    row_tri = np.repeat(tri, rows)
    y = np.arange(row_tri.size) + np.repeat(b[:, 2] - (np.cumsum(rows) - rows), rows)
    x0, x1 = np.repeat(b[:, 0], rows).astype(np.float64), np.repeat(b[:, 1], rows).astype(np.float64)
    Y = (y * FIXED_ONE).astype(np.float64)
    for k in range(3):                                  # the edge's coefficients, row by row
        a, B, C = (np.repeat(np.take(E[:, k], tri).astype(np.float64), rows) for E in (setup.A, setup.B, setup.C))
        a *= FIXED_ONE
        n = B * Y + C
        q = np.floor(n / np.maximum(np.abs(a), 1))
        x0 = np.where(a > 0, np.maximum(x0, -q), x0)
        x1 = np.where(a < 0, np.minimum(x1, q), x1)
        x1 = np.where((a == 0) & (n < 0), x0 - 1, x1)               # parallel to the row, outside
    return row_tri, y, x0.astype(np.int64), x1.astype(np.int64)


def run_pixels(row_tri: np.ndarray, y: np.ndarray, x0: np.ndarray, x1: np.ndarray) -> tuple[np.ndarray, ...]:
    """Every pixel of every run: (triangle, px, py), vectorised with repeat and arange."""
    n = np.maximum(x1 - x0 + 1, 0)
    t = np.repeat(row_tri, n)
    px = np.arange(t.size) + np.repeat(x0 - (np.cumsum(n) - n), n)
    return t, px, np.repeat(y, n)

