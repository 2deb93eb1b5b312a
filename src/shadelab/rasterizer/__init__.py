"""The NumPy rasterizer: a frame's road from vertex to pixel, as llvmpipe drives it.

This file is the pipeline, read top to bottom like tinyrenderer's our_gl.cpp: each stage is a
named step, and what a step does in detail lives in a file beside this one.

    1. vertex processing    vertex_stage: MVP * vec4(P, 1) in float32 and the program's vertex
                            shader (programs.py, the twins of glsl/*.vert): Gouraud and flat
                            light each vertex here (5.3)
    2. primitive assembly   assemble_primitives: triangles or line segments; GL_FLAT copies the
                            provoking (last) vertex's varyings onto the whole primitive
    3. clipping             clip_triangles: Sutherland-Hodgman in homogeneous coordinates against
                            the view volume and a user clip plane (clipping.py)
    4-6. setup              window coordinates, llvmpipe's 8 sub-pixel bits, integer edge
                            functions with the tie rule, planes for depth (depth.py) and for the
                            interpolation weights (triangles.py; 1-pixel lines: lines.py)
    7. rasterisation        fragments: the covered pixels as exact integer runs row by row
                            (spans.py; the pixel-by-pixel fallback: fallback.py), in chunks of
                            bounded size (batching.py), each with the depth buffer's integer
    8. interpolation        the varyings at pixel centres, perspective-correct (GL "smooth") or
                            in the chapter's scanline form (interpolation.py)
    9. fragment shading     the program's fragment shader (programs.py, glsl/*.frag): Phong
                            shading lights every fragment (5.4)
   10. per-fragment ops     the depth test (GL_LEQUAL, 24 or 16 bits), the stencil test,
       and the write        blending, and the colour rounded as llvmpipe rounds it (fragment_ops.py)

render_forward runs them in that order, draw by draw. render_winners is an optimisation beside
it for frames whose only per-fragment test is GL_LEQUAL: a pixel then shows its nearest
fragment whatever order the fragments come in, so the depth test goes first for the whole
frame and only its winners are interpolated and shaded (winners.py; hidden back faces are
dropped whole: early_z.py). render() takes render_winners where it applies; both give the same
bytes (tests/test_rasterizer.py). The geometry goes through in batches of primitives and the
fragments in chunks (batching.py), so that memory stays bounded at any size and tessellation.

To follow one triangle by hand:

    frame = build_frame(load_scene("sphere")); draw = frame.draws[0]
    clip, I = vertex_stage(frame, draw)                 # I: the lit colour of every vertex
    prims = assemble_primitives(draw, clip, I)[100:101]  # triangle 100
    tris, src = clipping.clip_polygons(prims)
    setup = setup_triangles(tris, src, frame.width, frame.height)
    [(t, px, py, z)] = fragments(setup)                 # its pixels and their 24-bit depths
    I_pixels = interpolate(setup, t, px, py)            # one colour per pixel
"""

from __future__ import annotations

from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer import batching, clipping, fallback, fragment_ops, lines, programs, winners
from shadelab.rasterizer.depth import buffer_depth
from shadelab.rasterizer.interpolation import interpolate
from shadelab.rasterizer.programs import PROGRAMS, transform_vertices
from shadelab.rasterizer.setup import Setup
from shadelab.rasterizer.spans import row_spans, run_pixels
from shadelab.rasterizer.triangles import setup_triangles
from shadelab.scene import INTERPOLATIONS

if TYPE_CHECKING:
    from collections.abc import Iterator

    from shadelab.frame import Draw, Frame

f32 = np.float32


# ==========================================================================================
# 1. Vertex processing
# ==========================================================================================

def vertex_stage(frame: Frame, draw: Draw) -> tuple[np.ndarray, np.ndarray]:
    """The draw's vertices through MVP and its program's vertex shader (programs.PROGRAMS).

    Returns
    -------
    clip : (V, 4) float32 clip-space positions.
    varyings : (V, k) float64, what each vertex hands on (a colour, or a position and normal).
    """
    clip = transform_vertices(draw.mvp, draw.mesh.positions)
    return clip, PROGRAMS[draw.program].vert(frame, draw)


# ==========================================================================================
# 2. Primitive assembly
# ==========================================================================================

def assemble_primitives(draw: Draw, clip: np.ndarray, varyings: np.ndarray) -> np.ndarray:
    """The draw's primitives from their vertices, GL_FLAT giving each primitive the varyings of
    its provoking vertex, the last one (GL's default convention).

    Returns
    -------
    (T, n, 4 + k + 1): each primitive's n vertices (3 for triangles, 2 for lines), the clip
    position first, the k varyings after, and last a flag the clipper sets on the vertices it
    makes (0 here).
    """
    made_by_clipper = np.zeros((len(clip), 1))
    vertices = np.concatenate([clip.astype(np.float64), varyings, made_by_clipper], axis=1)
    prims = np.take(vertices, draw.mesh.indices.astype(np.intp), axis=0)
    if PROGRAMS[draw.program].flat:
        prims[:, :, 4:-1] = prims[:, -1:, 4:-1]
    return prims


# ==========================================================================================
# 3. Clipping
# ==========================================================================================

def clip_triangles(draw: Draw, clip: np.ndarray, varyings: np.ndarray, prims: np.ndarray,
                   user: int | None) -> tuple[np.ndarray, np.ndarray]:
    """The draw's triangles clipped against the view volume and, where the draw has one, its
    user clip plane: gl_ClipDistance[0] rides along as the last varying (column `user` of
    prims), dropped once clipped. Outcodes are made once per vertex of the mesh.

    Returns
    -------
    tris : (T', 3, 4 + k + 1), as assemble_primitives, in draw order.
    src : (T',) the source primitive of each triangle.
    """
    vertices = clip if user is None else np.concatenate([clip, varyings[:, -1:].astype(f32)], axis=1)
    codes = np.take(clipping.outcodes(vertices, None if user is None else 4), draw.mesh.indices, axis=0)
    tris, src = clipping.clip_polygons(prims, user, codes)
    return (tris, src) if user is None else (np.delete(tris, user, axis=2), src)


# ==========================================================================================
# 1-6. The geometry stages of one draw
# ==========================================================================================

def geometry_stages(frame: Frame, draw: Draw) -> Setup:
    """Stages 1-6 for one draw (or a batch of its primitives): its raster triangles, in draw
    order. Lines part from triangles here, in clipping and setup, and meet again as raster
    triangles."""
    clip, varyings = vertex_stage(frame, draw)                              # 1
    user = None
    if draw.clip_plane is not None:                         # gl_ClipDistance[0] rides along as a varying
        varyings = np.concatenate([varyings, programs.clip_distances(draw)[:, None]], axis=1)
        user = 4 + varyings.shape[1] - 1
    prims = assemble_primitives(draw, clip, varyings)                       # 2
    if draw.mesh.primitive == "lines":
        segs, src = clipping.clip_lines(prims)                              # 3
        return lines.setup_lines(segs, src, frame.width, frame.height)      # 4-6
    tris, src = clip_triangles(draw, clip, varyings, prims, user)           # 3
    offset = draw.polygon_offset
    return setup_triangles(tris, src, frame.width, frame.height,            # 4-6
                           None if offset is None else (offset.factor, offset.units), frame.depth_bits)


# ==========================================================================================
# 7. Rasterisation
# ==========================================================================================

def fragments(setup: Setup, depth_bits: int = 24,
              tri: np.ndarray | None = None) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The fragments of raster triangles `tri` (default all, in order), in chunks of at most
    about batching.MAX_FRAGMENTS, each chunk's triangles after the last one's.

    Yields
    ------
    (t, px, py, z), each (F,): the raster triangle, the pixel, and the depth as the buffer's
    unsigned integer (depth.buffer_depth).
    """
    tri = np.arange(len(setup.prim)) if tri is None else tri
    b = np.take(setup.bbox, tri, axis=0)
    heights = np.maximum(b[:, 3] - b[:, 2] + 1, 0)
    tame = fallback.tame_triangles(setup)
    for rows_of in batching.chunks(heights, batching.MAX_ROWS):
        ids = tri[rows_of]
        row_tri, y, x0, x1 = row_spans(setup, ids[tame[ids]])               # exact runs, row by row
        parts = [run_pixels(row_tri[rows], y[rows], x0[rows], x1[rows])
                 for rows in batching.chunks(np.maximum(x1 - x0 + 1, 0), batching.MAX_FRAGMENTS)]
        if not tame[ids].all():
            parts += fallback.wild_pixels(setup, ids[~tame[ids]])           # pixel by pixel
        for t, px, py in parts:
            if t.size:
                yield t, px, py, buffer_depth(setup, t, px, py, depth_bits)


# ==========================================================================================
# 8-9. Interpolation and fragment shading
# ==========================================================================================

def shade(frame: Frame, draw: Draw, setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray,
          interpolation: str = "perspective") -> np.ndarray:
    """Fragments of one draw (raster triangle t of `setup`, pixel px, py) interpolated and
    shaded by the draw's program: RGBA (F, 4). GL_FLAT's varyings are the same at every vertex."""
    program = PROGRAMS[draw.program]
    varyings = interpolate(setup, t, px, py, "perspective" if program.flat else interpolation)   # 8
    return program.frag(frame, draw, varyings)                                                # 9


# ==========================================================================================
# The frame: stages 1-10 in order, and the winners-only pass beside them
# ==========================================================================================

def render(frame: Frame, float_target: bool = False, interpolation: str = "perspective") -> np.ndarray:
    """The frame as (H, W, 4) RGBA, top row first: uint8 (an RGBA8 target) or, with
    float_target, float32 (RGBA32F). interpolation: "perspective" or "scanline"."""
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"unknown interpolation {interpolation!r}")
    image = fragment_ops.clear_image(frame, float_target)                  # glClear
    if winners.order_free(frame):
        return render_winners(frame, image, float_target, interpolation)
    return render_forward(frame, image, float_target, interpolation)


def render_forward(frame: Frame, image: np.ndarray, float_target: bool = False,
                   interpolation: str = "perspective") -> np.ndarray:
    """Stages 1-10 draw by draw, batch by batch, and each batch's fragments chunk by chunk
    through the per-fragment operations into depth, stencil and colour buffers. image: the
    cleared colour buffer (H, W, 4), top row first; filled and returned."""
    buffers = fragment_ops.cleared_buffers(frame, image, float_target)
    for b in batching.batches(frame):
        draw = frame.draws[b.d]
        setup = geometry_stages(frame, batching.batch_draw(frame, b))      # 1-6
        shader = partial(shade, frame, draw, setup, interpolation=interpolation)   # 8-9
        for t, px, py, z in fragments(setup, frame.depth_bits):            # 7
            fragment_ops.per_fragment(draw, buffers, t, px, py, z, shader)  # 8-10: shaded, tested, written
    return fragment_ops.to_image(buffers, image)


def render_winners(frame: Frame, image: np.ndarray, float_target: bool = False,
                   interpolation: str = "perspective") -> np.ndarray:
    """render_forward's image where GL_LEQUAL is the only per-fragment test (winners.order_free):
    stages 1-7 for every batch into one frame of depth keys, then stages 8-10 batch by batch
    for the fragments that won. A batch's setup is kept for the second pass while the frame's
    raster triangles are few (batching.MAX_KEPT), made again otherwise, so that memory stays
    bounded."""
    W, bits = frame.width, frame.depth_bits
    work = batching.batches(frame)
    keys = winners.cleared_keys(frame)
    kept, first, n = {}, [], 0
    for b in work:                                                          # 1-7: each pixel's nearest
        setup = geometry_stages(frame, batching.batch_draw(frame, b))
        for tri in winners.front_then_back(keys, setup, W, bits):
            for t, px, py, z in fragments(setup, bits, tri):
                winners.keep_nearest(keys, py * W + px, z, t, n)
        first.append(n)
        n += len(setup.prim)
        if n <= batching.MAX_KEPT:
            kept[b] = setup
    for i, pix, t in winners.winners_by_batch(keys, first):                 # 8-10: the winners only
        b = work[i]
        draw = frame.draws[b.d]
        setup = kept[b] if b in kept else geometry_stages(frame, batching.batch_draw(frame, b))
        for lo in range(0, len(pix), batching.MAX_SHADED):
            p = pix[lo:lo + batching.MAX_SHADED]
            rgba = shade(frame, draw, setup, t[lo:lo + batching.MAX_SHADED], p % W, p // W, interpolation)
            fragment_ops.write_pixels(image, p, rgba, float_target)
    return image
