"""The NumPy rasterizer: one triangle's road from vertex to pixel, as llvmpipe drives it.

Read it top to bottom, like tinyrenderer's our_gl.cpp. Each stage is one function:

    1. vertex_stage            object -> eye -> clip coordinates (float32, as a shader computes
                               MVP * vec4(P, 1)) and the program's vertex shader (PROGRAMS, keyed
                               as shaders.PROGRAMS): Gouraud and flat light each vertex here (5.3)
    2. assemble_primitives     vertices -> triangles / line segments; flat shading copies the
                               provoking (last) vertex's colour onto the whole primitive
    3. clip_polygons/lines     Sutherland-Hodgman in homogeneous coordinates against the six
                               planes of the view volume (near plane: a camera inside the sphere)
                               and a user clip plane, in clipping.py beside this file
    4. viewport_transform      perspective divide, then window coordinates (float32)
    5. snap_to_fixed           8 sub-pixel bits, as llvmpipe snaps (lp_setup_tri.c)
    6. setup_triangles         integer edge functions with the left/bottom tie rule; planes for
                               depth and for the interpolation weights; glPolygonOffset's
                               per-triangle depth offset (1-pixel lines: lines.py)
    7. spans, depth_test        the covered pixels row by row (each edge function bounds x on
                               one side: exact integer runs), 24- or 16-bit depth with
                               GL_LEQUAL in draw order resolved on packed keys (with stencil or
                               blending, in draw order fragment by fragment: fragment_ops.py;
                               hidden back faces dropped whole first: early_z.py)
    8. interpolate             perspective-correct weights at pixel centres (GL "smooth"), or the
                               chapter's scanline form, I_s = I_{s-1} + dI_s (5.3)
    9. fragment_stage          the program's fragment shader: Phong shading lights every visible
                               fragment (5.4); the others take the interpolated colour
   10. to_unorm8               round as llvmpipe rounds: clip(round_half_even(float32(c) * 255))

render() at the bottom runs them in order. To follow one triangle by hand:

    frame = build_frame(load_scene("sphere")); draw = frame.draws[0]
    clip, I = vertex_stage(frame, draw)                 # I: the lit colour of every vertex
    tri = assemble_primitives(draw, clip, I)[100:101]   # triangle 100: (1, 3, 4 + 4)
    tris, src = clipping.clip_polygons(tri)
    setup = setup_triangles(tris, src, frame.width, frame.height)
    t, px, py = run_pixels(*spans(setup, np.arange(len(setup.prim))))   # its pixels
    best = np.full(frame.width * frame.height, EMPTY); depth_test(best, setup, 0, frame.width)
    pix, t = visible_fragments(best)
    I_pixels = interpolate(setup, t, pix % frame.width, pix // frame.width)   # one colour per pixel

Everything is vectorised over primitives and pixels, and only the fragments that survive the
depth test are shaded. The geometry goes through in batches of primitives and fragments in
chunks (MAX_PRIMITIVES and the others below), so memory stays bounded at any size and
tessellation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from shadelab.frame import beyond_one_clip_plane
from shadelab.maths import glmath
from shadelab.maths.lighting import light0_color, normalize
from shadelab.rasterizer import clipping
from shadelab.scene import INTERPOLATIONS

if TYPE_CHECKING:
    from shadelab.frame import Draw, Frame

f32 = np.float32
FIXED_ORDER = 8                  # llvmpipe lp_rast.h: 8 sub-pixel bits
FIXED_ONE = 1 << FIXED_ORDER
DEPTH_MAX = (1 << 24) - 1        # GL_DEPTH_COMPONENT24 (GL_DEPTH_COMPONENT16: 65535)
ORDER_BITS = 38                  # depth key = depth24 << ORDER_BITS | (ORDER_MASK - draw order)
ORDER_MASK = (1 << ORDER_BITS) - 1
EMPTY = np.iinfo(np.int64).max   # key of a pixel no fragment reached (depth cleared to 1.0)
# what is in flight at once, so that memory stays bounded at any size and tessellation
MAX_PRIMITIVES = 1 << 16         # primitives of one batch through the geometry stages (1-6)
MAX_ROWS = 1 << 16               # triangle rows spanned at once (stage 7)
MAX_FRAGMENTS = 1 << 19          # fragments depth-tested at once (stage 7)
MAX_SHADED = 1 << 18             # visible fragments shaded at once (stages 8-10)
MAX_KEPT = 1 << 17               # raster triangles whose setup is kept for shading, not made again


# ==========================================================================================
# 1. The vertex stage, and the programs' shaders (glsl/*.vert, glsl/*.frag)
# ==========================================================================================

def transform_vertices(M: np.ndarray, P: np.ndarray) -> np.ndarray:
    """M @ vec4(P, 1) for every vertex, (V, 4) float32, summed as a shader sums it:
    ((M0 x + M1 y) + M2 z) + M3 (the columns of M), one component at a time (column-major)."""
    M = np.asarray(M, f32)
    x, y, z = (np.asarray(P[:, i], f32) for i in range(3))
    out = np.empty((len(x), 4), f32, order="F")
    for k in range(4):
        out[:, k] = ((x * M[k, 0] + y * M[k, 1]) + z * M[k, 2]) + M[k, 3]
    return out


def lighting_normals(draw: Draw) -> np.ndarray:
    """Normals by the inverse transpose of the modelview (GL_NORMALIZE is off: no renormalising).
    Lines and arrowheads have none of their own and use the current normal (GL 2.1 section 2.7).
    A draw that fixed-function GL lights in object space (frame.lighting_space: a directional
    light, the infinite viewer, a rotation) keeps its normals as they are."""
    N = draw.mesh.normals if draw.current_normal is None else np.asarray(draw.current_normal)[None, :]
    N = np.broadcast_to(np.asarray(N, f32), (len(draw.mesh.positions), 3))
    if draw.light_space == "object":
        return N.astype(np.float64)
    M = draw.normal_matrix if draw.normal_matrix is not None else glmath.normal_matrix(draw.modelview)
    # normal_matrix * N in float32, column by column as the shader sums it
    out = np.empty((len(N), 3), np.float64, order="F")
    for k in range(3):
        out[:, k] = (N[:, 0] * M[k, 0] + N[:, 1] * M[k, 1]) + N[:, 2] * M[k, 2]
    return out


def eye_positions(draw: Draw) -> np.ndarray:
    """(V, 3) eye-space positions, MV * vec4(P, 1) in float32, as float64."""
    return transform_vertices(draw.modelview, draw.mesh.positions)[:, :3].astype(np.float64)


def lit_vertices(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/gouraud.vert and glsl/flat.vert: 5.3, the lighting model at every vertex; RGBA
    (V, 4), clamped per vertex as fixed-function GL does."""
    return light0_color(eye_positions(draw), lighting_normals(draw), draw.light0,  # @eq 5.3 light each vertex
                        draw.material, frame.Ia_model, frame.local_viewer, frame.specular_model,
                        mesa_shininess0_quirk=True)    # per vertex = fixed-function GL


def eye_position_and_normal(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/phong.vert: 5.4 passes the eye-space position and normal on, (V, 6)."""
    return np.concatenate([eye_positions(draw), lighting_normals(draw)], axis=1)


def current_color(frame: Frame, draw: Draw) -> np.ndarray:
    """glsl/unlit.vert and glsl/shadow.vert: lighting disabled, the current colour, (V, 4)."""
    return np.array(np.broadcast_to(np.asarray(draw.color, np.float64), (len(draw.mesh.positions), 4)))


def interpolated_color(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/gouraud.frag, glsl/flat.frag, glsl/unlit.frag, glsl/shadow.frag: the interpolated (or flat) colour."""
    return varyings[:, :4]


def lit_fragments(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/phong.frag: 5.4 renormalises the interpolated normal and lights the fragment."""
    varyings = np.asfortranarray(varyings)     # column by column: each step runs along the fragments
    P, N = varyings[:, :3], normalize(varyings[:, 3:6])  # @eq 5.4 the interpolated normal, unit again
    return light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                        frame.local_viewer, frame.specular_model)


def lit_fragments_unnormalised(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """glsl/phong_unnormalised.frag: 5.4 without the renormalisation (a debug program)."""
    P, N = varyings[:, :3], varyings[:, 3:6]
    return light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                        frame.local_viewer, frame.specular_model)


@dataclass(frozen=True)
class Program:
    vert: Callable          # (frame, draw) -> the varyings of each vertex
    frag: Callable          # (frame, draw, varyings at fragments) -> RGBA
    flat: bool = False      # GL_FLAT: the provoking vertex's varyings for the whole primitive


# keyed as shaders.PROGRAMS: the NumPy side of each GLSL program
PROGRAMS = {
    "gouraud": Program(lit_vertices, interpolated_color),
    "phong": Program(eye_position_and_normal, lit_fragments),
    "phong_unnormalised": Program(eye_position_and_normal, lit_fragments_unnormalised),
    "flat": Program(lit_vertices, interpolated_color, flat=True),
    "unlit": Program(current_color, interpolated_color),
    "shadow": Program(current_color, interpolated_color),
}


def clip_distances(draw: Draw) -> np.ndarray:
    """glsl/chunks/clip_plane.glsl: gl_ClipDistance[0] = dot(clip_plane, vec4(P, 1)) of every
    vertex, in the object space of the caster (before the shadow matrix), float32, (V,)."""
    a, b, c, d = (f32(x) for x in draw.clip_plane.plane)
    P = np.asarray(draw.mesh.positions, f32)
    return ((P[:, 0] * a + P[:, 1] * b) + P[:, 2] * c) + d


def vertex_stage(frame: Frame, draw: Draw) -> tuple[np.ndarray, np.ndarray]:
    """Clip-space positions (V, 4) float32 and the varyings (V, k) float64 each vertex hands on:
    the draw's program's vertex shader (PROGRAMS)."""
    clip = transform_vertices(draw.mvp, draw.mesh.positions)
    return clip, PROGRAMS[draw.program].vert(frame, draw)


# ==========================================================================================
# 2. Primitive assembly
# ==========================================================================================

def assemble_primitives(draw: Draw, clip: np.ndarray, varyings: np.ndarray) -> np.ndarray:
    """(T, n, 4 + k + 1): each primitive's n vertices (3 for triangles, 2 for lines) with the
    clip position first, the k varyings after, and last a flag the clipper sets on the vertices
    it makes (0 here). GL_FLAT gives the whole primitive the colour of its provoking vertex,
    the last one (GL's default convention)."""
    made_by_clipper = np.zeros((len(clip), 1))
    vertices = np.concatenate([clip.astype(np.float64), varyings, made_by_clipper], axis=1)
    prims = np.take(vertices, draw.mesh.indices.astype(np.intp), axis=0)
    if PROGRAMS[draw.program].flat:
        prims[:, :, 4:-1] = prims[:, -1:, 4:-1]
    return prims


# ==========================================================================================
# 3. Clipping in homogeneous coordinates: clipping.py (clip_polygons, clip_lines)
# ==========================================================================================


# ==========================================================================================
# 4. Perspective divide and the viewport transform
# ==========================================================================================

def viewport_transform(clip: np.ndarray, width: int, height: int,
                       made_by_clipper: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Window coordinates (..., 3) float32 and 1/w (...,) float64.

    x_w = x/w * W/2 + W/2, y_w likewise (y up, row 0 at the bottom: an FBO is not flipped),
    z_w = z/w * 1/2 + 1/2, in float32 with the reciprocal first, as Mesa's draw module computes
    them: its generated
    code fuses the multiply-add (lp_build_fmuladd: one rounding), while the vertices the
    clipper makes get theirs in C, rounded twice (draw_pipe_clip.c). The last bit matters where
    a line's end sits on the edge of its pixel's diamond."""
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


# ==========================================================================================
# 5. Snapping to llvmpipe's sub-pixel grid
# ==========================================================================================

def snap_to_fixed(xy: np.ndarray) -> np.ndarray:
    """X = round_half_even((x_w - 0.5) * 256) in float32: pixel centres land on multiples of 256
    (lp_setup_tri.c, subpixel_snap with the half-pixel offset)."""
    xy = np.asarray(xy, f32)
    return np.rint((xy - f32(0.5)) * f32(FIXED_ONE)).astype(np.int64)


# ==========================================================================================
# 6. Setup: edge functions, bounding boxes, planes (1-pixel lines: lines.py)
# ==========================================================================================

@dataclass
class Setup:
    """What the raster stage needs for each raster triangle (lines become two triangles)."""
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


def depth_coefficients(w: np.ndarray) -> np.ndarray:
    """(T, 3) float32 a0, dz/dx, dz/dy of z_w as llvmpipe's setup forms them (lp_state_setup.c
    init_args, calc_coef4), for w in setup order: the fragment's z is then
    fma(dz/dy, y, fma(dz/dx, x, a0)) at the integer pixel (x, y) (lp_bld_interp.c)."""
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
    lp_do_offset_tri, in float32), for w in setup order: factor * max(|dz/dx|, |dz/dy|) +
    units * 2 r, with r the minimum resolvable difference 1 / (2^bits - 1) of a unorm depth
    buffer (util_get_depth_format_mrd; lp_make_setup_variant_key doubles it). (T,) float32."""
    d01 = w[:, 0] - w[:, 1]                                   # dxyz01 = v0 - v1
    d20 = w[:, 2] - w[:, 0]                                   # dxyz20 = v2 - v0
    ooa = f32(1) / (d01[:, 0] * d20[:, 1] - d01[:, 1] * d20[:, 0])
    dzdx = np.abs((d20[:, 2] * d01[:, 1] - d20[:, 1] * d01[:, 2]) * ooa)
    dzdy = np.abs((d20[:, 0] * d01[:, 2] - d20[:, 2] * d01[:, 0]) * ooa)
    slope = np.where(~(dzdx <= dzdy), dzdx, dzdy)             # LLVMRealUGT: NaN takes dzdx
    mrd = 1.0 / ((1 << depth_bits) - 1)
    return (f32(units * mrd * 2) + slope * f32(factor)).astype(f32)


def setup_triangles(tris: np.ndarray, src: np.ndarray, width: int, height: int,
                    offset: tuple[float, float] | None = None, depth_bits: int = 24) -> Setup:
    """Triangles (T, 3, 4 + k) in clip space -> raster setup. Zero-area triangles are dropped.
    `offset`: glPolygonOffset's (factor, units) where GL_POLYGON_OFFSET_FILL is on."""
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


def depth_plane(setup: Setup, t: np.ndarray) -> np.ndarray:
    """(F, 3) z_w = a x + b y + c of raster triangles t: z_w is screen-linear, the sum of each
    vertex's z_w times its weight plane (a line's is kept in its setup)."""
    if setup.z_plane is not None:
        return np.take(setup.z_plane, t, axis=0)
    z = np.take(setup.window, t, axis=0)[:, :, 2:3].astype(np.float64)
    return (np.take(setup.weights, t, axis=0) * z).sum(axis=1)


# ==========================================================================================
# 7. Rasterising: the covered pixels, row by row, and the depth test
# ==========================================================================================

def spans(setup: Setup, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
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


def depth_to_unorm(z: np.ndarray, bits: int = 24) -> np.ndarray:
    """A fragment's window z, clamped to [0, 1] in float32, as the integer the depth buffer
    compares and stores (llvmpipe lp_bld_conv.c lp_build_clamped_float_to_unsigned_norm):
    24 bits: round_half_even(z * (2^24 - 1)); 16 bits: the low 16 mantissa bits of
    z * 65535/65536 + 128, i.e. round_half_even(float32(z * 65535/65536) * 65536)."""
    z = np.clip(np.asarray(z, f32), 0.0, 1.0)
    if bits == 24:
        return np.rint(z * f32(DEPTH_MAX)).astype(np.int64)
    magic = (z * f32(65535 / 65536)).astype(f32) + f32(1 << (23 - 16))
    return (magic.view(np.int32) & 0xFFFF).astype(np.int64)


def fragment_depth(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """z_w (F,) float32 at the pixel centres. A triangle's as llvmpipe evaluates it from its
    setup's coefficients: fma(dz/dy, y, fma(dz/dx, x, a0)) (lp_bld_interp.c), each multiply-add
    in float64 (which holds the product exactly) and then rounded to float32; this decides the
    ties between coplanar layers, such as the two halves of the flattened sphere. A line's (and a
    sliver's whose float32 area vanished) from its plane."""
    with np.errstate(invalid="ignore"):
        z = coefficient_depth(setup, t, px, py)
    plane = ~np.isfinite(z)
    if plane.any():
        zp = depth_plane(setup, t[plane])
        z[plane] = zp[:, 0] * (px[plane] + 0.5) + zp[:, 1] * (py[plane] + 0.5) + zp[:, 2]
    return z


def coefficient_depth(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """fma(dz/dy, y, fma(dz/dx, x, a0)) from the setup's coefficients, float32 (F,); not finite
    where they are not (a line, a sliver) or where it overflows."""
    a0, dzdx, dzdy = (np.take(setup.z_coef[:, k], t) for k in range(3))   # float32 values, in float64
    zx = (dzdx * px + a0).astype(f32)
    return (dzdy * py + zx).astype(f32)


def chunks(sizes: np.ndarray, limit: int) -> list[slice]:
    """Consecutive runs of items whose sizes add up to about `limit` (one item may pass it)."""
    starts = np.cumsum(sizes) - sizes
    cuts = (np.flatnonzero(np.diff(starts // limit)) + 1).tolist()
    edges = [0, *cuts, len(sizes)]
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]


def fragments(setup: Setup, depth_bits: int = 24,
              tri: np.ndarray | None = None) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """The fragments of the raster triangles `tri` of `setup` (default all, in order), in chunks
    of at most about MAX_FRAGMENTS, each chunk's triangles after the last one's: (raster
    triangle, px, py, depth as the buffer's unsigned integer)."""
    tri = np.arange(len(setup.prim)) if tri is None else tri
    b = np.take(setup.bbox, tri, axis=0)
    heights = np.maximum(b[:, 3] - b[:, 2] + 1, 0)
    tame = tame_triangles(setup)
    offset = setup.z_offset.any()                          # glPolygonOffset on some triangle
    for tris in chunks(heights, MAX_ROWS):
        ids = tri[tris]
        row_tri, y, x0, x1 = spans(setup, ids[tame[ids]])
        parts = [run_pixels(row_tri[rows], y[rows], x0[rows], x1[rows])
                 for rows in chunks(np.maximum(x1 - x0 + 1, 0), MAX_FRAGMENTS)]
        if not tame[ids].all():
            parts += wild_pixels(setup, ids[~tame[ids]])
        for t, px, py in parts:
            if t.size == 0:
                continue
            z = fragment_depth(setup, t, px, py)
            if offset:                                     # glPolygonOffset's, in float32
                z = z + setup.z_offset[t]
            yield t, px, py, depth_to_unorm(z, depth_bits)


def tame_triangles(setup: Setup) -> np.ndarray:
    """(T,) bool: the triangle's edge functions stay far inside int64 and float64's exact
    integers on the screen (|A|, |B| < 2^30, |C| < 2^52; a visible triangle's are below 2^23
    and 2^45), so that spans() gives exactly the pixel-by-pixel test. The others have a vertex
    at w = 0 (a NaN window position: the fixed point is garbage, the integers wrap)."""
    lim = lambda v, bits: ((v > -(1 << bits)) & (v < (1 << bits))).all(axis=1)
    return lim(setup.A, 30) & lim(setup.B, 30) & lim(setup.C, 52)


def wild_pixels(setup: Setup, tri: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """The pixel-by-pixel edge test (integers wrapping as they do) for triangles that are not
    tame: every pixel of the bounding box, a band of rows at a time, or for the halves of a
    line the three pixels nearest it in each column or row. Parts of (triangle, px, py)."""
    parts = []
    if setup.line is not None:
        which, px, py = lines.line_candidate_pixels(setup.line[tri], setup.bbox[tri])
        t = tri[which]
        inside = edge_test(setup.A[t], setup.B[t], setup.C[t], px * FIXED_ONE, py * FIXED_ONE)
        return [(t[inside], px[inside], py[inside])]
    for i in tri.tolist():
        x0, x1, y0, y1 = setup.bbox[i].tolist()
        band = max(1, MAX_FRAGMENTS // max(x1 - x0 + 1, 1))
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


def depth_test(best: np.ndarray, setup: Setup, first: int, width: int, depth_bits: int = 24) -> None:
    """GL_LEQUAL in draw order for every fragment at once: each covered pixel keeps the smallest
    key depth << 38 | (ORDER_MASK - order), order = first + the raster triangle's index: the
    nearest fragment and, among equal depths, the one drawn last, which is what a sequence of
    GL_LEQUAL tests leaves in the depth buffer. best: (H W,) int64, EMPTY where nothing yet.

    The minimum does not depend on the order, so the triangles facing the camera go first and
    those facing away that cannot pass any more are dropped whole (early_z.py)."""
    away = early_z.facing_away(setup) if setup.line is None else np.zeros(len(setup.prim), bool)
    back = np.flatnonzero(away)
    parts = [None]                                          # all at once
    if early_z.worth_it(setup, back):
        parts = [np.flatnonzero(~away), back]
    for ids in parts:
        if ids is back:
            ids = ids[~early_z.hidden(best, setup, ids, width, depth_bits)]
        for t, px, py, z in fragments(setup, depth_bits, ids):
            np.minimum.at(best, py * width + px, (z << ORDER_BITS) | (ORDER_MASK - first - t))


def visible_fragments(best: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The winners of the depth test: flat pixel index py W + px and the winner's order."""
    pix = np.flatnonzero(best != EMPTY)
    return pix, ORDER_MASK - (best[pix] & ORDER_MASK)

# ==========================================================================================
# 8. Interpolation at pixel centres
# ==========================================================================================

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
    """The varyings (F, k) of the visible fragments at their pixel centres."""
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


# ==========================================================================================
# 9. The fragment stage
# ==========================================================================================

def fragment_stage(frame: Frame, draw: Draw, varyings: np.ndarray) -> np.ndarray:
    """RGBA (F, 4) of the visible fragments of one draw: its program's fragment shader."""
    return PROGRAMS[draw.program].frag(frame, draw, varyings)


def shade(frame: Frame, draw: Draw, setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray,
          interpolation: str = "perspective") -> np.ndarray:
    """Stages 8 and 9 for fragments of one draw: RGBA (F, 4)."""
    vary = interpolate(setup, t, px, py, "perspective" if PROGRAMS[draw.program].flat else interpolation)
    return fragment_stage(frame, draw, vary)


# ==========================================================================================
# 10. Writing the pixels
# ==========================================================================================

def to_unorm8(rgba: np.ndarray) -> np.ndarray:
    """llvmpipe's float -> 8-bit conversion: clip(round_half_even(float32(c) * 255))."""
    return np.clip(np.rint(np.asarray(rgba, f32) * f32(255)), 0, 255).astype(np.uint8)


# ==========================================================================================
# The whole pipeline for one frame
# ==========================================================================================

@dataclass(frozen=True)
class Batch:
    """Primitives lo..hi-1 of draw d: the geometry in flight at once (MAX_PRIMITIVES at most)."""
    d: int
    lo: int
    hi: int


def batches(frame: Frame) -> list[Batch]:
    """The frame's primitives in draw order, in batches, skipping draws that cannot reach the
    screen: a draw of up to MAX_PRIMITIVES primitives is one batch, a larger one several."""
    out = []
    for d, draw in enumerate(frame.draws):
        n = len(draw.mesh.indices)
        if n and not beyond_one_clip_plane(draw):
            out += [Batch(d, lo, min(lo + MAX_PRIMITIVES, n)) for lo in range(0, n, MAX_PRIMITIVES)]
    return out


def batch_draw(frame: Frame, batch: Batch) -> Draw:
    """The draw itself, or for part of a large draw the same draw of that part: its primitives
    and the vertices they use (each vertex's results do not depend on its neighbours)."""
    draw = frame.draws[batch.d]
    indices = draw.mesh.indices
    if batch.lo == 0 and batch.hi == len(indices):
        return draw
    used, local = np.unique(indices[batch.lo:batch.hi], return_inverse=True)
    m = draw.mesh
    part = replace(m, positions=m.positions[used], normals=None if m.normals is None else m.normals[used],
                   indices=local.reshape(-1, indices.shape[1]).astype(indices.dtype))
    return replace(draw, mesh=part)


def geometry_stages(frame: Frame, draw: Draw) -> Setup:
    """Stages 1-6 for one draw (or a batch of its primitives): its raster triangles in order."""
    clip, varyings = vertex_stage(frame, draw)
    user = None
    if draw.clip_plane is not None:                         # the user clip distance rides along
        varyings = np.concatenate([varyings, clip_distances(draw)[:, None]], axis=1)
        user = 4 + varyings.shape[1] - 1
    prims = assemble_primitives(draw, clip, varyings)
    if draw.mesh.primitive == "lines":
        segs, src = clipping.clip_lines(prims)
        return lines.setup_lines(segs, src, frame.width, frame.height)
    vertices = clip if user is None else np.concatenate([clip, varyings[:, -1:].astype(f32)], axis=1)
    codes = np.take(clipping.outcodes(vertices, None if user is None else 4), draw.mesh.indices, axis=0)
    tris, src = clipping.clip_polygons(prims, user, codes)
    if user is not None:
        tris = np.delete(tris, user, axis=2)
    offset = draw.polygon_offset
    return setup_triangles(tris, src, frame.width, frame.height,
                           None if offset is None else (offset.factor, offset.units), frame.depth_bits)


def clear_image(frame: Frame, float_target: bool) -> np.ndarray:
    """glClear: the colour buffer, (H, W, 4), RGBA8 (uint8) or RGBA32F, top row first."""
    clear = np.asarray(frame.clear_color, np.float64)
    if float_target:
        return np.tile(clear.astype(f32), (frame.height, frame.width, 1))
    return np.tile(to_unorm8(clear), (frame.height, frame.width, 1))


def write_pixels(image: np.ndarray, pix: np.ndarray, rgba: np.ndarray, float_target: bool) -> None:
    """Stage 10 for fragments at flat pixel index py W + px (GL's row 0 at the bottom of the
    image, top row first)."""
    H, W = image.shape[:2]
    at = (H - 1 - pix // W) * W + pix % W
    if float_target:
        image.reshape(-1, 4)[at] = rgba
    else:                                                   # RGBA8: a pixel's 4 bytes as one word
        q = to_unorm8(rgba).astype("<u4")
        image.reshape(-1).view("<u4")[at] = (q[:, 0] | q[:, 1] << 8) | (q[:, 2] << 16 | q[:, 3] << 24)


def render(frame: Frame, float_target: bool = False, interpolation: str = "perspective") -> np.ndarray:
    """The frame as (H, W, 4) RGBA, top row first: uint8 (an RGBA8 target) or, with
    float_target, float32 (RGBA32F).

    The geometry goes through in batches (stages 1-6), each rasterised into the frame's depth
    keys (stage 7) as it comes; then only the winners are shaded (stages 8-10), batch by batch,
    with each batch's setup kept from the first pass when the frame is small (MAX_KEPT raster
    triangles) and made again otherwise, so that memory stays bounded at any size."""
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"unknown interpolation {interpolation!r}")
    image = clear_image(frame, float_target)
    work = batches(frame)
    if fragment_ops.in_draw_order(frame):                   # stencil or blending: fragment by fragment
        return fragment_ops.render(frame, work, image, float_target, interpolation)
    W = frame.width
    best = np.full(frame.height * W, EMPTY, np.int64)
    kept, first, n = {}, [], 0
    for b in work:                                          # stages 1-7
        setup = geometry_stages(frame, batch_draw(frame, b))
        depth_test(best, setup, n, W, frame.depth_bits)
        first.append(n)
        n += len(setup.prim)
        if n <= MAX_KEPT:
            kept[b] = setup
    pix, order = visible_fragments(best)
    owner = np.searchsorted(first, order, side="right") - 1
    for i, b in enumerate(work):                            # stages 8-10, the winners of each batch
        mine = owner == i
        p, t = np.compress(mine, pix), np.compress(mine, order) - first[i]
        if p.size == 0:
            continue
        draw = frame.draws[b.d]
        setup = kept[b] if b in kept else geometry_stages(frame, batch_draw(frame, b))
        for lo in range(0, len(p), MAX_SHADED):
            part = slice(lo, lo + MAX_SHADED)
            pp = p[part]
            rgba = shade(frame, draw, setup, t[part], pp % W, pp // W, interpolation)
            write_pixels(image, pp, rgba, float_target)
    return image


# the side paths build on the stages above
from shadelab.rasterizer import early_z, fragment_ops, lines  # noqa: E402
