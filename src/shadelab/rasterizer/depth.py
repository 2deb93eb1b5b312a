"""Depth maths, as llvmpipe does it: the depth plane of each raster triangle and its polygon
offset (made in setup, stage 6), a fragment's window z and the buffer's integer (stage 7), and
the depth key that orders fragments for GL_LEQUAL.

A depth key packs the buffer's integer depth above the fragment's draw order, reversed:
key = depth << ORDER_BITS | (ORDER_MASK - order). The smallest key of a pixel is its nearest
fragment and, among equal depths, the one drawn last: what a sequence of GL_LEQUAL tests
leaves in the depth buffer.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from shadelab.rasterizer.setup import Setup

f32 = np.float32
DEPTH_MAX = (1 << 24) - 1        # GL_DEPTH_COMPONENT24 (GL_DEPTH_COMPONENT16: 65535)
ORDER_BITS = 38                  # depth key = depth << ORDER_BITS | (ORDER_MASK - draw order)
ORDER_MASK = (1 << ORDER_BITS) - 1
EMPTY = np.iinfo(np.int64).max   # the key of a pixel no fragment reached (depth cleared to 1.0)


# ------------------------------------------------------------------ setup (stage 6)

def depth_coefficients(w: np.ndarray) -> np.ndarray:
    """z_w's plane as llvmpipe's setup forms it (lp_state_setup.c init_args, calc_coef4).

    Parameters
    ----------
    w : (T, 3, 3) float32 window positions in setup order (triangles.setup_order).

    Returns
    -------
    (T, 3) float32 a0, dz/dx, dz/dy: a fragment's z is then fma(dz/dy, y, fma(dz/dx, x, a0)) at
    the integer pixel (x, y) (lp_bld_interp.c).
    """
    d01 = w[:, 0] - w[:, 1]                                   # dxyz01 = v0 - v1
    d20 = w[:, 2] - w[:, 0]                                   # dxyz20 = v2 - v0
    ooa = f32(1) / (d01[:, 0] * d20[:, 1] - d01[:, 1] * d20[:, 0])
    dx20, dy20, dx01, dy01 = d20[:, 0] * ooa, d20[:, 1] * ooa, d01[:, 0] * ooa, d01[:, 1] * ooa
    da01, da20 = d01[:, 2], d20[:, 2]
    dzdx = da01 * dy20 - da20 * dy01
    dzdy = da20 * dx01 - da01 * dx20
    a0 = w[:, 0, 2] - (dzdx * (w[:, 0, 0] - f32(0.5)) + dzdy * (w[:, 0, 1] - f32(0.5)))
    return np.stack([a0, dzdx, dzdy]).astype(f32).T              # (T, 3), one array per coefficient


def polygon_offset(w: np.ndarray, factor: float, units: float, depth_bits: int = 24) -> np.ndarray:
    """glPolygonOffset(factor, units) as llvmpipe's setup computes it (lp_state_setup.c
    lp_do_offset_tri, in float32): factor * max(|dz/dx|, |dz/dy|) + units * 2 r.

    r is the minimum resolvable difference 1 / (2^bits - 1) of a unorm depth buffer
    (util_get_depth_format_mrd; lp_make_setup_variant_key doubles it).

    Parameters
    ----------
    w : (T, 3, 3) float32 window positions in setup order.

    Returns
    -------
    (T,) float32, added to every fragment's z_w.
    """
    d01 = w[:, 0] - w[:, 1]                                   # dxyz01 = v0 - v1
    d20 = w[:, 2] - w[:, 0]                                   # dxyz20 = v2 - v0
    ooa = f32(1) / (d01[:, 0] * d20[:, 1] - d01[:, 1] * d20[:, 0])
    dzdx = np.abs((d20[:, 2] * d01[:, 1] - d20[:, 1] * d01[:, 2]) * ooa)
    dzdy = np.abs((d20[:, 0] * d01[:, 2] - d20[:, 2] * d01[:, 0]) * ooa)
    slope = np.where(~(dzdx <= dzdy), dzdx, dzdy)             # LLVMRealUGT: NaN takes dzdx
    mrd = 1.0 / ((1 << depth_bits) - 1)
    return (f32(units * mrd * 2) + slope * f32(factor)).astype(f32)


# ------------------------------------------------------------------ fragments (stage 7)

def coefficient_depth(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """fma(dz/dy, y, fma(dz/dx, x, a0)) from the setup's coefficients of raster triangles t at
    pixels (px, py), each multiply-add in float64 (which holds the product exactly) and then
    rounded to float32.

    Returns
    -------
    (F,) float32; not finite where the coefficients are not (a line, a sliver) or it overflows.
    """
    a0, dzdx, dzdy = (np.take(setup.z_coef[:, k], t) for k in range(3))   # float32 values, in float64
    zx = (dzdx * px + a0).astype(f32)
    return (dzdy * py + zx).astype(f32)


def depth_plane(setup: Setup, t: np.ndarray) -> np.ndarray:
    """(F, 3) z_w = a x + b y + c of raster triangles t: z_w is screen-linear, the sum of each
    vertex's z_w times its weight plane (a line keeps its own in setup.z_plane)."""
    if setup.z_plane is not None:
        return np.take(setup.z_plane, t, axis=0)
    z = np.take(setup.window, t, axis=0)[:, :, 2:3].astype(np.float64)
    return (np.take(setup.weights, t, axis=0) * z).sum(axis=1)


def fragment_depth(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """z_w (F,) float32 at the pixel centres, before any polygon offset.

    A triangle's as llvmpipe evaluates it from its setup's coefficients (coefficient_depth); this
    decides the ties between coplanar layers, such as the two halves of the flattened sphere. A
    line's (and a sliver's whose float32 area vanished) from its plane (depth_plane).
    """
    with np.errstate(invalid="ignore"):
        z = coefficient_depth(setup, t, px, py)
    plane = ~np.isfinite(z)
    if plane.any():
        zp = depth_plane(setup, t[plane])
        z[plane] = zp[:, 0] * (px[plane] + 0.5) + zp[:, 1] * (py[plane] + 0.5) + zp[:, 2]
    return z


def depth_to_unorm(z: np.ndarray, bits: int = 24) -> np.ndarray:
    """A fragment's window z, clamped to [0, 1] in float32, as the integer the depth buffer
    compares and stores (llvmpipe lp_bld_conv.c lp_build_clamped_float_to_unsigned_norm).

    24 bits: round_half_even(z * (2^24 - 1)); 16 bits: the low 16 mantissa bits of
    z * 65535/65536 + 128, i.e. round_half_even(float32(z * 65535/65536) * 65536). (F,) int64.
    """
    z = np.clip(np.asarray(z, f32), 0.0, 1.0)
    if bits == 24:
        return np.rint(z * f32(DEPTH_MAX)).astype(np.int64)
    magic = (z * f32(65535 / 65536)).astype(f32) + f32(1 << (23 - 16))
    return (magic.view(np.int32) & 0xFFFF).astype(np.int64)


def buffer_depth(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray, bits: int = 24) -> np.ndarray:
    """(F,) int64 the depth buffer's integer of each fragment: fragment_depth, plus
    glPolygonOffset's offset in float32 where the draw has one, converted by depth_to_unorm."""
    z = fragment_depth(setup, t, px, py)
    if setup.z_offset.any():
        z = z + setup.z_offset[t]
    return depth_to_unorm(z, bits)


def depth_keys(z: np.ndarray, t: np.ndarray, first: int = 0) -> np.ndarray:
    """(F,) int64 the depth key of fragments with buffer depths z and draw orders first + t."""
    return (z << ORDER_BITS) | (ORDER_MASK - first - t)
