"""Per-fragment operations in draw order (GL 2.1 chapter 4.1) and the write to the framebuffer
(the spine's stage 10): the stencil test, the depth test against a 16- or 24-bit depth buffer,
blending in llvmpipe's 8-bit fixed point, and the conversion of colour to RGBA8.

The spine's forward loop hands over each draw's fragments in consecutive parts of bounded size
with the draw's shader (stages 8 and 9). A draw with GL_LEQUAL alone keeps, within each part,
the nearest fragment of each pixel (the last of equals) and shades it where it passes; a draw
that tests or writes the stencil, or blends, goes fragment by fragment in primitive order: the
k-th fragment of every pixel at once, k = 0, 1, ...
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer.depth import EMPTY, ORDER_BITS, ORDER_MASK, depth_keys, depth_to_unorm

if TYPE_CHECKING:
    from shadelab.frame import Blend, Draw, Frame, Stencil

f32 = np.float32
Shader = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]   # (t, px, py) -> RGBA (F, 4)

# glStencilFunc(func, ref, mask): the test (ref & mask) func (stencil & mask)
STENCIL_FUNCS = {
    "GL_NEVER": lambda ref, s: np.zeros(s.shape, bool), "GL_ALWAYS": lambda ref, s: np.ones(s.shape, bool),
    "GL_LESS": lambda ref, s: ref < s, "GL_LEQUAL": lambda ref, s: ref <= s,
    "GL_GREATER": lambda ref, s: ref > s, "GL_GEQUAL": lambda ref, s: ref >= s,
    "GL_EQUAL": lambda ref, s: ref == s, "GL_NOTEQUAL": lambda ref, s: ref != s,
}
# glStencilOp's operations on the 8-bit stencil value s
STENCIL_OPS = {
    "GL_KEEP": lambda s, ref: s, "GL_ZERO": lambda s, ref: np.zeros_like(s),
    "GL_REPLACE": lambda s, ref: np.full_like(s, ref), "GL_INVERT": lambda s, ref: ~s & 0xFF,
    "GL_INCR": lambda s, ref: np.minimum(s + 1, 0xFF), "GL_DECR": lambda s, ref: np.maximum(s - 1, 0),
    "GL_INCR_WRAP": lambda s, ref: (s + 1) & 0xFF, "GL_DECR_WRAP": lambda s, ref: (s - 1) & 0xFF,
}


def in_draw_order(frame: Frame) -> bool:
    """Does some draw test the stencil or blend (so that fragment order matters)?"""
    return any(d.stencil is not None or d.blend is not None for d in frame.draws)


# ------------------------------------------------------------------------- the tests

def stencil_test(st: Stencil, s: np.ndarray) -> np.ndarray:
    return STENCIL_FUNCS[st.func](st.ref & st.mask, s & st.mask)


def stencil_update(st: Stencil, s: np.ndarray, s_pass: np.ndarray, z_pass: np.ndarray) -> np.ndarray:
    """glStencilOp(sfail, dpfail, dppass), written through glStencilMask(0xff)."""
    out = np.where(z_pass, STENCIL_OPS[st.dppass](s, st.ref), STENCIL_OPS[st.dpfail](s, st.ref))
    return np.where(s_pass, out, STENCIL_OPS[st.sfail](s, st.ref))


# ------------------------------------------------------------------------- blending

def mul_unorm8(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a b / 255 for 8-bit unorm integers, rounded as llvmpipe rounds (gallivm lp_bld_arit.c
    lp_build_mul_norm): t = a b, (t + (t >> 8) + 128) >> 8."""
    t = np.asarray(a, np.int64) * np.asarray(b, np.int64)
    return (t + (t >> 8) + 128) >> 8


def blend_factor(name: str, src: np.ndarray, one) -> np.ndarray:
    """A glBlendFunc factor for RGBA fragments src (F, 4); `one` is 255 (unorm8) or 1.0."""
    A = src[:, 3:4]
    return {"GL_ZERO": np.zeros_like(A), "GL_ONE": np.full_like(A, one), "GL_SRC_ALPHA": A,
            "GL_ONE_MINUS_SRC_ALPHA": one - A}[name]


def blend_unorm8(b: Blend, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """C = src_factor Cs + dst_factor Cd (GL_FUNC_ADD) on an RGBA8 target as llvmpipe blends it
    (lp_bld_blend_aos.c lp_build_blend_aos, lp_bld_blend.c lp_build_blend): the fragment
    converted to 8 bits first, each term an 8-bit lp_build_mul_norm, the sum saturated, which a
    float model of the same blend is not (tests/test_shadow_fixes.py compares every alpha and
    destination with llvmpipe's)."""
    return np.minimum(mul_unorm8(src, blend_factor(b.src, src, 255))
                      + mul_unorm8(dst, blend_factor(b.dst, src, 255)), 255)


def blend_float(b: Blend, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The same on an RGBA32F target: float32 products and sum (not compared with llvmpipe bit for bit)."""
    src = src.astype(f32)
    return src * blend_factor(b.src, src, f32(1)) + dst * blend_factor(b.dst, src, f32(1))


# ------------------------------------------------------------------------- the framebuffer

def to_unorm8(rgba: np.ndarray) -> np.ndarray:
    """llvmpipe's float -> 8-bit conversion: clip(round_half_even(float32(c) * 255)), uint8."""
    return np.clip(np.rint(np.asarray(rgba, f32) * f32(255)), 0, 255).astype(np.uint8)


def clear_image(frame: Frame, float_target: bool) -> np.ndarray:
    """glClear: the colour buffer, (H, W, 4), RGBA8 (uint8) or RGBA32F, top row first."""
    clear = np.asarray(frame.clear_color, np.float64)
    if float_target:
        return np.tile(clear.astype(f32), (frame.height, frame.width, 1))
    return np.tile(to_unorm8(clear), (frame.height, frame.width, 1))


def write_pixels(image: np.ndarray, pix: np.ndarray, rgba: np.ndarray, float_target: bool) -> None:
    """Colour written for fragments at flat pixel index py W + px (GL's row 0 at the bottom of
    the image, top row first), with no test: the winners-only pass has made them already."""
    H, W = image.shape[:2]
    at = (H - 1 - pix // W) * W + pix % W
    if float_target:
        image.reshape(-1, 4)[at] = rgba
    else:                                                   # RGBA8: a pixel's 4 bytes as one word
        q = to_unorm8(rgba).astype("<u4")
        image.reshape(-1).view("<u4")[at] = (q[:, 0] | q[:, 1] << 8) | (q[:, 2] << 16 | q[:, 3] << 24)


@dataclass
class Buffers:
    """The depth, stencil and colour buffers of the forward loop, flat index py W + px (GL's
    row 0 at the bottom). Colour is RGBA8 as int64 or RGBA32F."""
    width: int
    depth: np.ndarray       # (H W,) int64, the buffer's integer
    stencil: np.ndarray     # (H W,) int64, 8 bits
    color: np.ndarray       # (H W, 4)
    blend: Callable         # blend_unorm8 or blend_float
    write: Callable         # RGBA (F, 4) float -> the colour buffer's values


def cleared_buffers(frame: Frame, image: np.ndarray, float_target: bool) -> Buffers:
    """glClearDepth(1), glClearStencil(0), and `image` (cleared already, top row first) as the
    colour buffer."""
    W, H = frame.width, frame.height
    far = depth_to_unorm(np.ones(1, f32), frame.depth_bits)[0]
    clear = image[::-1].reshape(-1, 4)                                      # GL y up: row 0 at the bottom
    if float_target:
        return Buffers(W, np.full(W * H, far, np.int64), np.zeros(W * H, np.int64), clear.copy(),
                       blend_float, lambda rgba: np.asarray(rgba, f32))
    return Buffers(W, np.full(W * H, far, np.int64), np.zeros(W * H, np.int64), clear.astype(np.int64),
                   blend_unorm8, lambda rgba: to_unorm8(rgba).astype(np.int64))


def to_image(buffers: Buffers, image: np.ndarray) -> np.ndarray:
    """The colour buffer into `image` (H, W, 4), top row first; returns it."""
    H, W = image.shape[:2]
    image[:] = buffers.color.reshape(H, W, 4)[::-1]
    return image


# ------------------------------------------------------------------------- one part of a draw

def per_fragment(draw: Draw, buffers: Buffers, t: np.ndarray, px: np.ndarray, py: np.ndarray, z: np.ndarray,
                 shader: Shader) -> None:
    """The per-fragment operations of one part of a draw's fragments (raster triangle t, pixel
    px, py, buffer depth z), in draw order after the parts before it; `shader` colours them."""
    if draw.stencil is None and draw.blend is None:
        depth_tested(buffers, t, py * buffers.width + px, z, shader)
    else:
        in_primitive_order(draw, buffers, t, px, py, z, shader)


def depth_tested(buffers: Buffers, t: np.ndarray, pix: np.ndarray, z: np.ndarray, shader: Shader) -> None:
    """GL_LEQUAL alone: within the part, the nearest fragment of each pixel (the last of equals)
    is what a sequence of GL_LEQUAL tests leaves; it passes if it is not behind the buffer, and
    only those are shaded."""
    depth, color = buffers.depth, buffers.color
    best = np.full(len(depth), EMPTY, np.int64)
    np.minimum.at(best, pix, depth_keys(z, t))
    pix = np.flatnonzero(best != EMPTY)
    zq, t = best[pix] >> ORDER_BITS, ORDER_MASK - (best[pix] & ORDER_MASK)
    ok = zq <= depth[pix]
    pix, zq, t = pix[ok], zq[ok], t[ok]
    depth[pix] = zq
    W = buffers.width
    color[pix] = buffers.write(shader(t, pix % W, pix // W))


def in_primitive_order(draw: Draw, buffers: Buffers, t: np.ndarray, px: np.ndarray, py: np.ndarray,
                       z: np.ndarray, shader: Shader) -> None:
    """The stencil test or blending: every pixel's fragments in primitive order, the k-th
    fragment of all pixels at once; each one tested against the stencil, then the depth
    (GL_LEQUAL), the stencil updated, depth written and colour blended where both pass."""
    pix = py * buffers.width + px
    order = np.lexsort((t, pix))
    t, px, py, z, pix = t[order], px[order], py[order], z[order], pix[order]
    first = np.r_[True, pix[1:] != pix[:-1]]
    rank = np.arange(len(pix)) - np.maximum.accumulate(np.where(first, np.arange(len(pix)), 0))
    src = buffers.write(shader(t, px, py))
    depth, stencil, color = buffers.depth, buffers.stencil, buffers.color
    for k in range(int(rank.max()) + 1):
        sel = rank == k
        p, zk = pix[sel], z[sel]
        s_pass = stencil_test(draw.stencil, stencil[p]) if draw.stencil is not None else np.ones(len(p), bool)
        z_pass = zk <= depth[p]
        if draw.stencil is not None:
            stencil[p] = stencil_update(draw.stencil, stencil[p], s_pass, z_pass)
        ok = s_pass & z_pass
        p = p[ok]
        depth[p] = zk[ok]
        c = src[sel][ok]
        if draw.blend is not None:
            c = buffers.blend(draw.blend, c, color[p])
        color[p] = c
