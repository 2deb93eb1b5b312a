"""The record the setup stages fill and the rasterisation stage takes (the spine's stages 4-7):
a set of raster triangles, T of them; a 1-pixel line is two (lines.py). Its own module, so that
every stage beside the spine names it without importing another stage.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Setup:
    """What the rasterisation stage needs of each raster triangle (T of them; a line is two)."""
    A: np.ndarray        # (T, 3) int64 edge functions E_k = A_k X + B_k Y + C_k, inside: all >= 0
    B: np.ndarray
    C: np.ndarray
    bbox: np.ndarray     # (T, 4) int64 inclusive pixel bounds x0, x1, y0, y1
    z_plane: np.ndarray | None  # (T, 3) float64 z_w = a x + b y + c at pixel centres (None: depth_plane)
    weights: np.ndarray  # (T, 3, 3) float64 screen-linear weight planes of the 3 vertices
    inv_w: np.ndarray    # (T, 3) 1/w of the interpolation vertices
    window: np.ndarray   # (T, 3, 3) float32 window positions of the interpolation vertices
    varyings: np.ndarray  # (T, 3, k)
    prim: np.ndarray     # (T,) index of the source primitive in its draw
    line: np.ndarray | None  # (T, 5) for the halves of a line: x1, y1, x2, y2 (window), x-major; None: triangles
    z_offset: np.ndarray  # (T,) float32 glPolygonOffset's offset added to every fragment's z_w (0: off)
    z_coef: np.ndarray   # (T, 3) llvmpipe's float32 a0, dz/dx, dz/dy, held in float64 (NaN for lines: z_plane)
