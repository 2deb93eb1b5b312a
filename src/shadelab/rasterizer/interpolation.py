"""Interpolation at pixel centres (the spine's stage 8): the varyings of fragments from their
raster triangle's vertices, perspective-correct (GL "smooth") or in the chapter's scanline form
(5.3: I_a and I_b along the edges, I_s along the span).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from shadelab.rasterizer.setup import Setup


def screen_weights(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Screen-linear barycentric weights (F, 3) at the pixel centres (x, y) = (px + 0.5,
    py + 0.5): lambda_i = a_i x + b_i y + c_i."""
    x, y = px + 0.5, py + 0.5
    lam = np.empty((len(t), 3), order="F")                  # column-major: one array per vertex
    for i in range(3):
        a, b, c = (np.take(setup.weights[:, i, k], t) for k in range(3))
        lam[:, i] = (a * x + b * y) + c
    return lam


def perspective_weights(lam: np.ndarray, inv_w: np.ndarray) -> np.ndarray:
    """GL "smooth": interpolate a/w and 1/w linearly in the screen, then divide (GL 2.1
    section 3.5.1, equation 3.6); where the sum is 0 (a degenerate triangle) the screen weights."""
    q = lam * inv_w
    s = (q[:, 0] + q[:, 1]) + q[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        W = q / s[:, None]
    flat = s == 0
    if flat.any():
        W[flat] = lam[flat]
    return W


def scanline_weights(window: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """5.3 the chapter's Gouraud form: along the scanline through the pixel centre, I_a and I_b
    are interpolated along the two edges it crosses, and I_s along the span between them.

    Returned as the weights (F, 3) of the three vertices in I_s, so that any varying can be
    interpolated with them: the closed form of the chapter's incremental I_s = I_{s-1} + dI_s
    (tests/test_rasterizer.py runs the increments). window: (F, 3, >=2) positions of each
    fragment's triangle.
    """
    xc, yc = px + 0.5, py + 0.5
    x, y = window[:, :, 0], window[:, :, 1]
    eye = np.eye(3)
    ends = []                                        # for each edge: x at the scanline, weights
    for i, j in ((0, 1), (1, 2), (2, 0)):
        dy = y[:, j] - y[:, i]
        with np.errstate(invalid="ignore", divide="ignore"):
            u = (yc - y[:, i]) / dy                  # where along edge i -> j the scanline crosses
        crosses = (dy != 0) & (u >= 0) & (u <= 1)
        u = np.where(crosses, u, 0.0)
        xe = x[:, i] + u * (x[:, j] - x[:, i])
        We = eye[i] + u[:, None] * (eye[j] - eye[i])  # @eq 5.3 I_e = I_i + u (I_j - I_i)
        ends.append((np.where(crosses, xe, np.nan), We))
    xs = np.stack([e[0] for e in ends], axis=1)      # (F, 3) x of each crossing or NaN
    Ws = np.stack([e[1] for e in ends], axis=1)      # (F, 3, 3)
    # the span runs from the leftmost crossing a to the rightmost b
    a = np.nanargmin(np.where(np.isnan(xs), np.inf, xs), axis=1)
    b = np.nanargmax(np.where(np.isnan(xs), -np.inf, xs), axis=1)
    f = np.arange(len(px))
    xa, xb = xs[f, a], xs[f, b]
    Wa, Wb = Ws[f, a], Ws[f, b]
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (xc - xa) / (xb - xa)                    # I_s = I_a + (x_s - x_a) dI, dI = (I_b - I_a) / (x_b - x_a)
    ok = np.isfinite(s)
    W = Wa + np.where(ok, s, 0.0)[:, None] * (Wb - Wa)  # @eq 5.3 5.4 I_s (and N_s) along the span
    return np.where(ok[:, None], W, np.nan)


def interpolate(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray,
                interpolation: str = "perspective") -> np.ndarray:
    """The varyings of fragments at their pixel centres.

    Parameters
    ----------
    setup : the raster triangles.
    t, px, py : (F,) each fragment's raster triangle and pixel.
    interpolation : "perspective" (GL "smooth") or "scanline" (the chapter's 5.3 form; a line
        is interpolated along its major axis either way, screen-linear for "scanline").

    Returns
    -------
    (F, k) float64, the k varyings of setup.varyings: sum_i W_i v_i over the three vertices.
    """
    lam = screen_weights(setup, t, px, py)
    if interpolation == "scanline":
        if setup.line is not None:                   # a line: along its major axis, screen-linear
            W = lam
        else:
            W = scanline_weights(np.take(setup.window, t, axis=0).astype(np.float64), px, py)
            W = np.where(np.isnan(W), lam, W)        # a scanline that only grazes a vertex
    else:
        W = perspective_weights(lam, np.stack([np.take(setup.inv_w[:, i], t) for i in range(3)]).T)
    vary = setup.varyings
    out = np.empty((len(t), vary.shape[2]), order="F")
    for k in range(vary.shape[2]):                          # each varying: sum_i W_i v_i
        column = vary[:, :, k]
        if len(column) and (column == column.flat[0]).all():
            v0 = v1 = v2 = column.flat[0]                   # the same at every vertex (an alpha, a colour)
        else:
            v0, v1, v2 = (np.take(column[:, i], t) for i in range(3))
        out[:, k] = (W[:, 0] * v0 + W[:, 1] * v1) + W[:, 2] * v2   # @eq 5.3 5.4 intensities, or normals
    return out

