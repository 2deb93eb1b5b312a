"""Per-fragment operations in draw order (GL 2.1 chapter 4.1): the stencil test, the depth
test against a 16- or 24-bit depth buffer, and blending in llvmpipe's 8-bit fixed point.

A side path of the rasterizer's spine (shadelab.rasterizer, stage 7). The spine resolves
visibility for all draws at once on packed depth keys, which is exact while GL_LEQUAL is the
only test. Once a draw tests or writes the stencil, or blends, a pixel's result depends on the
order of its fragments: this path replays the frame draw by draw over real depth, stencil and
colour buffers (each draw's fragments in consecutive parts of bounded size), and a stencil or
blending draw fragment by fragment in primitive order: the k-th fragment of every pixel at
once, k = 0, 1, ...
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer import (
    EMPTY,
    ORDER_BITS,
    ORDER_MASK,
    batch_draw,
    depth_to_unorm,
    fragments,
    geometry_stages,
    shade,
    to_unorm8,
)

if TYPE_CHECKING:
    from shadelab.frame import Blend, Draw, Frame, Stencil
    from shadelab.rasterizer import Batch, Setup

f32 = np.float32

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
    converted to 8 bits first, each term an 8-bit lp_build_mul_norm, the sum saturated. Measured
    here: this matches every value of 256 alphas x 256 destinations x 3 channels; a float model
    of the same blend matched 75% of them."""
    return np.minimum(mul_unorm8(src, blend_factor(b.src, src, 255))
                      + mul_unorm8(dst, blend_factor(b.dst, src, 255)), 255)


def blend_float(b: Blend, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The same on an RGBA32F target: float32 products and sum (not measured bit for bit)."""
    src = src.astype(f32)
    return src * blend_factor(b.src, src, f32(1)) + dst * blend_factor(b.dst, src, f32(1))


# ------------------------------------------------------------------------- one draw

def depth_tested(frame: Frame, draw: Draw, setup: Setup, frags, buffers, interpolation: str) -> None:
    """A draw with GL_LEQUAL alone: within the draw, the nearest fragment (the last of equals)
    is what a sequence of GL_LEQUAL tests leaves; it passes if it is not behind the buffer.
    The draw's fragments may come in consecutive parts: each part after the last is the same."""
    t, px, py, z, pix = frags
    depth, color = buffers["depth"], buffers["color"]
    best = np.full(len(depth), EMPTY, np.int64)
    np.minimum.at(best, pix, (z << ORDER_BITS) | (ORDER_MASK - t))
    pix = np.flatnonzero(best != EMPTY)
    zq, t = best[pix] >> ORDER_BITS, ORDER_MASK - (best[pix] & ORDER_MASK)
    ok = zq <= depth[pix]
    pix, zq, t = pix[ok], zq[ok], t[ok]
    depth[pix] = zq
    W = buffers["width"]
    rgba = shade(frame, draw, setup, t, pix % W, pix // W, interpolation)
    color[pix] = buffers["write"](rgba)


def in_primitive_order(frame: Frame, draw: Draw, setup: Setup, frags, buffers, interpolation: str) -> None:
    """A draw with the stencil test or blending: every pixel's fragments in primitive order,
    the k-th fragment of all pixels at once; each one tested against the stencil, then the
    depth (GL_LEQUAL), the stencil updated, depth written and colour blended where both pass."""
    t, px, py, z, pix = frags
    order = np.lexsort((t, pix))
    t, px, py, z, pix = t[order], px[order], py[order], z[order], pix[order]
    first = np.r_[True, pix[1:] != pix[:-1]]
    rank = np.arange(len(pix)) - np.maximum.accumulate(np.where(first, np.arange(len(pix)), 0))
    src = buffers["write"](shade(frame, draw, setup, t, px, py, interpolation))
    depth, stencil, color = buffers["depth"], buffers["stencil"], buffers["color"]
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
            c = buffers["blend"](draw.blend, c, color[p])
        color[p] = c


# ------------------------------------------------------------------------- the frame

def render(frame: Frame, work: list[Batch], image: np.ndarray, float_target: bool,
           interpolation: str = "perspective") -> np.ndarray:
    """The frame draw by draw over depth, stencil and colour buffers, each draw's batches in
    order and their fragments in consecutive parts; fills `image` (H, W, 4), top row first,
    cleared already, and returns it."""
    W, H = frame.width, frame.height
    far = depth_to_unorm(np.ones(1, f32), frame.depth_bits)[0]              # glClearDepth(1)
    buffers = {"width": W, "depth": np.full(W * H, far, np.int64),
               "stencil": np.zeros(W * H, np.int64)}                        # glClearStencil(0)
    clear = image[::-1].reshape(-1, 4)                                      # GL y up: row 0 at the bottom
    if float_target:
        buffers.update(color=clear.copy(), blend=blend_float, write=lambda rgba: np.asarray(rgba, f32))
    else:
        buffers.update(color=clear.astype(np.int64), blend=blend_unorm8,
                       write=lambda rgba: to_unorm8(rgba).astype(np.int64))
    for b in work:
        draw = frame.draws[b.d]
        setup = geometry_stages(frame, batch_draw(frame, b))
        for t, px, py, z in fragments(setup, frame.depth_bits):
            frags = (t, px, py, z, py * W + px)
            if draw.stencil is None and draw.blend is None:
                depth_tested(frame, draw, setup, frags, buffers, interpolation)
            else:
                in_primitive_order(frame, draw, setup, frags, buffers, interpolation)
    image[:] = buffers["color"].reshape(H, W, 4)[::-1]                     # top row first
    return image
