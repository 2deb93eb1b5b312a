"""The NumPy rasterizer: one triangle's road from vertex to pixel, as llvmpipe drives it.

Read it top to bottom, like tinyrenderer's our_gl.cpp. Each stage is one function:

    1. vertex_stage            object -> eye -> clip coordinates (float32, as a shader computes
                               MVP * vec4(P, 1)); Gouraud and flat light each vertex here (5.3)
    2. assemble_primitives     vertices -> triangles / line segments; flat shading copies the
                               provoking (last) vertex's colour onto the whole primitive
    3. clip_polygons/lines     Sutherland-Hodgman in homogeneous coordinates against the six
                               planes of the view volume (near plane: a camera inside the sphere)
    4. viewport_transform      perspective divide, then window coordinates (float32)
    5. snap_to_fixed           8 sub-pixel bits, as llvmpipe snaps (FACTS.md section 4)
    6. setup_triangles/lines   integer edge functions with the left/bottom tie rule; planes for
                               depth and for the interpolation weights
    7. rasterize_tile          candidate pixels in each bounding box, edge tests in integers,
                               24-bit depth with GL_LEQUAL in draw order resolved on packed keys
    8. interpolate             perspective-correct weights at pixel centres (GL "smooth"), or the
                               chapter's scanline form, I_s = I_{s-1} + dI_s (5.3)
    9. fragment_stage          Phong shading lights every visible fragment (5.4); the others
                               take the interpolated colour
   10. to_unorm8               round as llvmpipe rounds: clip(round_half_even(float32(c) * 255))

render() at the bottom runs them in order. To follow one triangle by hand:

    frame = build_frame(load_scene("sphere")); draw = frame.draws[0]
    clip, I = vertex_stage(frame, draw)                 # I: the lit colour of every vertex
    tri = assemble_primitives(draw, clip, I)[100:101]   # triangle 100: (1, 3, 4 + 4)
    tris, src = clip_polygons(tri)
    setup = setup_triangles(tris, src, frame.width, frame.height)
    best = rasterize_tile(setup, np.arange(len(setup.prim)), (0, 511, 0, 511))
    px, py, t = visible_fragments(best, np.arange(len(setup.prim)), (0, 511, 0, 511))
    I_pixels = interpolate(setup, t, px, py)            # one colour per covered pixel

Everything is vectorised over primitives and pixels, the image is processed in tiles (memory
stays bounded at any size) and only the fragments that survive the depth test are shaded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shadelab import glmath
from shadelab.lighting import light0_color, normalize

f32 = np.float32

FIXED_ORDER = 8                  # llvmpipe lp_rast.h: 8 sub-pixel bits
FIXED_ONE = 1 << FIXED_ORDER
DEPTH_MAX = (1 << 24) - 1        # GL_DEPTH_COMPONENT24
ORDER_BITS = 38                  # depth key = depth24 << ORDER_BITS | (ORDER_MASK - draw order)
ORDER_MASK = (1 << ORDER_BITS) - 1
EMPTY = np.iinfo(np.int64).max   # key of a pixel no fragment reached (depth cleared to 1.0)
TILE = 256                       # pixels on a side of one tile
MAX_CANDIDATES = 1 << 20         # candidate fragments per batch: bounds memory at any size

# The six clip planes in Mesa's order (draw_context.c): dot(plane, clip) >= 0 is inside.
CLIP_PLANES = np.array([[-1, 0, 0, 1], [1, 0, 0, 1],      # right, left:   -w <= x <= w
                        [0, -1, 0, 1], [0, 1, 0, 1],      # top, bottom:   -w <= y <= w
                        [0, 0, 1, 1], [0, 0, -1, 1]],     # near, far:     -w <= z <= w
                       np.float32)

INTERPOLATIONS = ("perspective", "scanline")


# ==========================================================================================
# 1. The vertex stage
# ==========================================================================================

def transform_vertices(M: np.ndarray, P: np.ndarray) -> np.ndarray:
    """M @ vec4(P, 1) for every vertex, float32, summed as a shader sums it:
    ((M0 x + M1 y) + M2 z) + M3 (the columns of M)."""
    M = np.asarray(M, f32)
    P = np.asarray(P, f32)
    return ((P[:, 0:1] * M[:, 0] + P[:, 1:2] * M[:, 1]) + P[:, 2:3] * M[:, 2]) + M[:, 3]


def lighting_normals(draw) -> np.ndarray:
    """Normals by the inverse transpose of the modelview (GL_NORMALIZE is off: no renormalising).
    Lines and arrowheads have none of their own and use the current normal (FACTS.md 1).
    A draw that fixed-function GL lights in object space (frame.lighting_space: a directional
    light, the infinite viewer, a rotation) keeps its normals as they are."""
    N = draw.mesh.normals if draw.current_normal is None else np.asarray(draw.current_normal)[None, :]
    N = np.broadcast_to(np.asarray(N, f32), (len(draw.mesh.positions), 3))
    if getattr(draw, "light_space", "eye") == "object":
        return N.astype(np.float64)
    M = draw.normal_matrix if draw.normal_matrix is not None else glmath.normal_matrix(draw.modelview)
    # normal_matrix * N in float32, column by column as the shader sums it
    return ((N[:, 0:1] * M[:, 0] + N[:, 1:2] * M[:, 1]) + N[:, 2:3] * M[:, 2]).astype(np.float64)


def vertex_stage(frame, draw):
    """Clip-space positions (V, 4) float32 and the varyings (V, k) float64 each vertex hands on.

    gouraud / flat: the lit colour of each vertex (5.3: light the vertices, interpolate I).
    phong:          the eye-space position P and normal N (5.4: interpolate N, light each pixel).
    unlit / shadow: the current colour (lighting disabled).
    """
    positions = draw.mesh.positions
    clip = transform_vertices(draw.mvp, positions)
    if draw.program in ("gouraud", "flat", "phong"):
        P = transform_vertices(draw.modelview, positions)[:, :3].astype(np.float64)
        N = lighting_normals(draw)
        if draw.program == "phong":
            return clip, np.concatenate([P, N], axis=1)
        return clip, light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                                  frame.local_viewer, frame.specular_model,
                                  mesa_shininess0_quirk=True)    # per vertex = fixed-function GL
    color = np.broadcast_to(np.asarray(draw.color, np.float64), (len(positions), 4))
    return clip, np.array(color)


# ==========================================================================================
# 2. Primitive assembly
# ==========================================================================================

def assemble_primitives(draw, clip: np.ndarray, varyings: np.ndarray) -> np.ndarray:
    """(T, n, 4 + k + 1): each primitive's n vertices (3 for triangles, 2 for lines) with the
    clip position first, the k varyings after, and last a flag the clipper sets on the vertices
    it makes (0 here). GL_FLAT gives the whole primitive the colour of its provoking vertex,
    the last one (GL's default convention)."""
    made_by_clipper = np.zeros((len(clip), 1))
    vertices = np.concatenate([clip.astype(np.float64), varyings, made_by_clipper], axis=1)
    prims = vertices[draw.mesh.indices.astype(np.intp)]
    if draw.program == "flat":
        prims[:, :, 4:-1] = prims[:, -1:, 4:-1]
    return prims


# ==========================================================================================
# 3. Clipping in homogeneous coordinates
# ==========================================================================================

def clip_distance(clip: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """dot(clip, plane) in float32, summed left to right as Mesa's dot4 sums it."""
    c = clip[..., :4].astype(f32)
    return ((c[..., 0] * plane[0] + c[..., 1] * plane[1]) + c[..., 2] * plane[2]) + c[..., 3] * plane[3]


def outcodes(clip: np.ndarray) -> np.ndarray:
    """Bit p set where a vertex lies outside clip plane p. clip: (..., 4)."""
    code = np.zeros(clip.shape[:-1], np.int64)
    for p, plane in enumerate(CLIP_PLANES):
        code |= (clip_distance(clip, plane) < 0) << p
    return code


def lerp_from_outside(out_v: np.ndarray, in_v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The new vertex out + t (in - out), the position in float32 (draw_pipe_clip.c interp)."""
    new = out_v + t[..., None] * (in_v - out_v)
    o, i, t32 = out_v[..., :4].astype(f32), in_v[..., :4].astype(f32), t.astype(f32)[..., None]
    new[..., :4] = o + t32 * (i - o)
    new[..., -1] = 1.0                                   # made by the clipper
    return new


def clip_polygons(prims: np.ndarray):
    """Clip triangles against the view volume; returns (triangles (T', 3, C), source index).

    Triangles inside every plane pass untouched, triangles outside one plane with all three
    vertices are dropped, and the rest are clipped as polygons (Sutherland-Hodgman, one plane at
    a time, all polygons at once) and fanned back into triangles. A new vertex lies on the edge
    from the vertex outside towards the one inside (Mesa's draw_pipe_clip.c), and every varying
    is interpolated linearly in clip space, as GL specifies.
    """
    codes = outcodes(prims)                                  # (T, 3)
    inside = (codes == 0).all(axis=1)
    culled = (codes[:, 0] & codes[:, 1] & codes[:, 2]) != 0
    crossing = ~inside & ~culled
    keep_idx = np.nonzero(inside)[0]
    if not crossing.any():
        return prims[keep_idx], keep_idx
    src = np.nonzero(crossing)[0]
    poly = np.zeros((len(src), 9, prims.shape[2]))            # a triangle clipped by 6 planes: <= 9
    poly[:, :3] = prims[src]
    count = np.full(len(src), 3)
    for plane in CLIP_PLANES:
        poly, count = clip_against_plane(poly, count, plane)
    # fan (v0, v_i, v_i+1) back into triangles
    tris, owner = [], []
    for i in range(1, 8):
        has = count > i + 1
        if not has.any():
            break
        tris.append(np.stack([poly[has, 0], poly[has, i], poly[has, i + 1]], axis=1))
        owner.append(src[has])
    if not tris:
        return prims[keep_idx], keep_idx
    tris = np.concatenate(tris)
    owner = np.concatenate(owner)
    all_tris = np.concatenate([prims[keep_idx], tris])
    all_src = np.concatenate([keep_idx, owner])
    order = np.argsort(all_src, kind="stable")               # keep draw order
    return all_tris[order], all_src[order]


def clip_against_plane(poly: np.ndarray, count: np.ndarray, plane: np.ndarray):
    """One Sutherland-Hodgman pass for every polygon at once. poly (P, 9, C), count (P,)."""
    P, M, C = poly.shape
    idx = np.arange(M)
    valid = idx[None, :] < count[:, None]
    d = clip_distance(poly, plane)                                        # signed distances
    nxt = (idx[None, :] + 1) % np.maximum(count[:, None], 1)              # the next vertex, cyclic
    nxt_v = np.take_along_axis(poly, nxt[:, :, None], axis=1)
    d_next = np.take_along_axis(d, nxt, axis=1)
    cur_in = d >= 0
    next_in = d_next >= 0
    # outputs per edge (cur -> next): cur if inside; the crossing point if the edge crosses
    crosses = valid & (cur_in != next_in)
    # from the outside vertex towards the inside one (draw_pipe_clip.c)
    out_v = np.where(cur_in[:, :, None], nxt_v, poly)
    in_v = np.where(cur_in[:, :, None], poly, nxt_v)
    d_out = np.where(cur_in, d_next, d)
    d_in = np.where(cur_in, d, d_next)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(crosses, d_out / (d_out - d_in), f32(0))             # float32, as Mesa
    new_v = lerp_from_outside(out_v, in_v, t)
    cand = np.stack([poly, new_v], axis=2).reshape(P, 2 * M, C)
    keep = np.stack([valid & cur_in, crosses], axis=2).reshape(P, 2 * M)
    # compact each row: kept vertices first, in order
    order = np.argsort(~keep, axis=1, kind="stable")[:, :M]
    out = np.take_along_axis(cand, order[:, :, None], axis=1)
    return out, np.minimum(keep.sum(axis=1), M)


def clip_lines(prims: np.ndarray):
    """Clip line segments (S, 2, C) against the view volume; returns (segments, source index).

    As Mesa's draw module: a segment with both ends outside one plane is dropped; otherwise
    (do_clip_line) for every plane t0 grows where the first vertex is outside and t1 where the
    second is, each measured from its own (outside) vertex, and t0 + t1 >= 1 drops it."""
    a, b = prims[:, 0], prims[:, 1]
    t0 = np.zeros(len(prims), f32)
    t1 = np.zeros(len(prims), f32)
    with np.errstate(invalid="ignore", divide="ignore"):
        for plane in CLIP_PLANES:
            da, db = clip_distance(a, plane), clip_distance(b, plane)
            t1 = np.where(db < 0, np.maximum(t1, db / (db - da)), t1)
            t0 = np.where(da < 0, np.maximum(t0, da / (da - db)), t0)
    code_a, code_b = outcodes(a), outcodes(b)
    culled = (code_a & code_b) != 0                    # both ends outside one plane
    keep = np.nonzero(~culled & (t0 + t1 < 1))[0]
    a, b, t0, t1 = a[keep], b[keep], t0[keep], t1[keep]
    a_out = code_a[keep] != 0
    b_out = code_b[keep] != 0
    a2 = np.where(a_out[:, None], lerp_from_outside(a, b, t0), a)
    b2 = np.where(b_out[:, None], lerp_from_outside(b, a, t1), b)
    return np.stack([a2, b2], axis=1), keep


# ==========================================================================================
# 4. Perspective divide and the viewport transform
# ==========================================================================================

def viewport_transform(clip: np.ndarray, width: int, height: int, made_by_clipper=None):
    """Window coordinates (..., 3) float32 and 1/w (...,) float64.

    x_w = x/w * W/2 + W/2, y_w likewise (y up, row 0 at the bottom: an FBO is not flipped),
    z_w = z/w * 1/2 + 1/2, in float32 with the reciprocal first, as Mesa's draw module computes
    them: its generated
    code fuses the multiply-add (lp_build_fmuladd: one rounding), while the vertices the
    clipper makes get theirs in C, rounded twice (draw_pipe_clip.c). The last bit matters where
    a line's end sits on the edge of its pixel's diamond."""
    clip = clip.astype(f32)
    inv_w = f32(1.0) / clip[..., 3]                       # the perspective divide: 1/w once
    ndc = clip[..., :3] * inv_w[..., None]                 # normalised device coordinates
    scale = np.array([width / 2, height / 2, 0.5], f32)    # viewport (0, 0, W, H), depth range [0, 1]
    translate = scale
    fused = (ndc.astype(np.float64) * scale + translate).astype(f32)   # exact product, one rounding
    if made_by_clipper is not None:
        window = np.where(np.asarray(made_by_clipper, bool)[..., None], ndc * scale + translate, fused)
    else:
        window = fused
    return window.astype(f32), inv_w.astype(np.float64)


# ==========================================================================================
# 5. Snapping to llvmpipe's sub-pixel grid
# ==========================================================================================

def snap_to_fixed(xy: np.ndarray) -> np.ndarray:
    """X = round_half_even((x_w - 0.5) * 256) in float32: pixel centres land on multiples of 256
    (lp_setup_tri.c, subpixel_snap with the half-pixel offset)."""
    xy = np.asarray(xy, f32)
    return np.rint((xy - f32(0.5)) * f32(FIXED_ONE)).astype(np.int64)


# ==========================================================================================
# 6. Setup: edge functions, bounding boxes, planes
# ==========================================================================================

@dataclass
class Setup:
    """What the raster stage needs for each raster triangle (lines become two triangles)."""
    A: np.ndarray        # (T, 3) int64 edge functions E_k = A_k X + B_k Y + C_k, inside: all >= 0
    B: np.ndarray
    C: np.ndarray
    bbox: np.ndarray     # (T, 4) int64 inclusive pixel bounds x0, x1, y0, y1
    z_plane: np.ndarray  # (T, 3) float64 z_w = a x + b y + c at pixel centres
    weights: np.ndarray  # (T, 3, 3) float64 screen-linear weight planes of the 3 vertices
    inv_w: np.ndarray    # (T, 3) 1/w of the interpolation vertices
    window: np.ndarray   # (T, 3, 3) window positions of the interpolation vertices
    varyings: np.ndarray  # (T, 3, k)
    prim: np.ndarray     # (T,) index of the source primitive in its draw
    line: np.ndarray     # (T, 5) for the halves of a line: x1, y1, x2, y2 (window), x-major; else NaN


def edge_functions(X: np.ndarray, Y: np.ndarray):
    """Integer edge functions of triangles with fixed-point vertices X, Y (T, 3), ordered so
    that their area is positive, with the tie rule folded into C so that "inside" is E >= 0
    for all three.

    A pixel centre exactly on an edge belongs to the triangle whose left or bottom edge it is
    in GL window coordinates, y up (FACTS.md 4; llvmpipe's "top-left" rule in its own y-down
    terms, as an FBO's row 0 is its top). Returns A, B, C (T, 3) and the twice-signed area (T,)."""
    area = (X[:, 1] - X[:, 0]) * (Y[:, 2] - Y[:, 0]) - (X[:, 2] - X[:, 0]) * (Y[:, 1] - Y[:, 0])
    cw = area < 0                                     # make every triangle counter-clockwise
    X = np.where(cw[:, None], X[:, [0, 2, 1]], X)
    Y = np.where(cw[:, None], Y[:, [0, 2, 1]], Y)
    Xa, Ya = X, Y
    Xb, Yb = np.roll(X, -1, axis=1), np.roll(Y, -1, axis=1)      # edge k runs from vertex k to k+1
    dx, dy = Xb - Xa, Yb - Ya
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
    x0 = (X.min(axis=1) + FIXED_ONE - 1) >> FIXED_ORDER
    x1 = ((X.max(axis=1) + FIXED_ONE - 1) >> FIXED_ORDER) - 1
    y0 = (Y.min(axis=1) + FIXED_ONE - 1 + adj) >> FIXED_ORDER
    y1 = ((Y.max(axis=1) + FIXED_ONE - 1 + adj) >> FIXED_ORDER) - 1
    return np.stack([np.maximum(x0, 0), np.minimum(x1, width - 1),
                     np.maximum(y0, 0), np.minimum(y1, height - 1)], axis=1)


def barycentric_planes(window: np.ndarray) -> np.ndarray:
    """(T, 3, 3): screen-space barycentric weight lambda_i = a x + b y + c of each vertex, from
    the unsnapped window positions (as llvmpipe sets up its attribute planes)."""
    x = window[:, :, 0].astype(np.float64)
    y = window[:, :, 1].astype(np.float64)
    j, k = [1, 2, 0], [2, 0, 1]
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    area = np.where(area == 0, np.inf, area)          # degenerate in float: weights 0, see below
    a = (y[:, j] - y[:, k]) / area[:, None]
    b = (x[:, k] - x[:, j]) / area[:, None]
    c = (x[:, j] * y[:, k] - x[:, k] * y[:, j]) / area[:, None]
    planes = np.stack([a, b, c], axis=2)
    planes[np.isinf(area), :, 2] = 1.0 / 3.0
    return planes


def setup_triangles(tris: np.ndarray, src: np.ndarray, width: int, height: int) -> Setup:
    """Triangles (T, 3, 4 + k) in clip space -> raster setup. Zero-area triangles are dropped."""
    window, inv_w = viewport_transform(tris[:, :, :4], width, height, tris[:, :, -1])
    X, Y = snap_to_fixed(window[:, :, 0]), snap_to_fixed(window[:, :, 1])
    A, B, C, area = edge_functions(X, Y)
    live = area > 0
    weights = barycentric_planes(window)
    z = window[:, :, 2].astype(np.float64)
    z_plane = (weights * z[:, :, None]).sum(axis=1)                     # z_w is screen-linear
    return Setup(A[live], B[live], C[live], bounding_boxes(X, Y, width, height)[live],
                 z_plane[live], weights[live], inv_w[live], window[live].astype(np.float64),
                 tris[live, :, 4:-1], src[live], np.full((int(live.sum()), 5), np.nan))


@np.errstate(invalid="ignore", divide="ignore")
def diamond_exit_quads(p1: np.ndarray, p2: np.ndarray):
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
    # y-major: ends shift along y. Which pixel-centre ties the raster keeps at each end was
    # measured against llvmpipe with line ends on the half-pixel grid: the source reads one
    # bottom_edge_rule for both ends; llvmpipe 22.3.6 behaves as below (start >=, end <=)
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
    win3 = np.concatenate([window, window[:, :1]], axis=1).astype(np.float64)
    iw3 = np.concatenate([inv_w, inv_w[:, :1]], axis=1)
    # the two triangles of one line follow each other in draw order
    inter = np.stack([np.arange(n), np.arange(n) + n], axis=1).ravel()
    rep = np.repeat(np.arange(n), 2)
    keep = area[inter] > 0
    sel, rep = inter[keep], rep[keep]
    line = np.concatenate([window[:, 0, :2], window[:, 1, :2], x_major[:, None]], axis=1)
    return Setup(A[sel], B[sel], C[sel], bounding_boxes(TX, TY, width, height)[sel],
                 z_plane[rep], weights[rep], iw3[rep], win3[rep], vary[rep], src[rep],
                 line[rep].astype(np.float64))


# ==========================================================================================
# 7. Rasterising a tile: coverage and the depth test
# ==========================================================================================

def candidate_pixels(bbox: np.ndarray):
    """Every pixel of every bounding box (inclusive bounds x0, x1, y0, y1):
    (which box, px, py), vectorised with repeat and arange."""
    w = bbox[:, 1] - bbox[:, 0] + 1
    h = bbox[:, 3] - bbox[:, 2] + 1
    n = np.where((w > 0) & (h > 0), w * h, 0)
    which = np.repeat(np.arange(len(bbox)), n)
    start = np.repeat(np.cumsum(n) - n, n)
    local = np.arange(which.size, dtype=np.int64) - start
    wr = np.repeat(w, n)
    row = local // wr
    px = np.repeat(bbox[:, 0], n) + (local - row * wr)
    py = np.repeat(bbox[:, 2], n) + row
    return which, px, py, n


def edge_test(A, B, C, X, Y, counts=None) -> np.ndarray:
    """Inside (all three edge functions >= 0) for candidates at fixed-point X, Y. A, B, C are the
    per-primitive coefficients (P, 3); with `counts`, primitive p owns the next counts[p]
    candidates (repeat, faster than gathering), otherwise A, B, C are already per candidate."""
    spread = (lambda c: np.repeat(c, counts)) if counts is not None else (lambda c: c)
    e_all = None
    for k in range(3):
        e = spread(A[:, k]) * X
        e += spread(B[:, k]) * Y
        e += spread(C[:, k])
        e_all = e if e_all is None else (e_all | e)     # the sign bit of the OR: any negative
    return e_all >= 0


def line_candidate_pixels(line: np.ndarray, bbox: np.ndarray):
    """A long line's bounding box is mostly empty: along its major axis take the three pixels
    nearest the line in each column (x-major) or row (y-major); the edge tests then decide
    exactly as for a triangle. line: (L, 5) x1, y1, x2, y2, x-major; bbox clipped to the tile."""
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


def rasterize_tile(setup: Setup, order: np.ndarray, tile: tuple) -> np.ndarray:
    """Depth keys of the tile's pixels after all draws: (th, tw) int64, EMPTY where nothing.

    Each covered pixel's fragment gets the key depth24 << 38 | (ORDER_MASK - order): the
    smallest key is the nearest fragment and, among equal depths, the one drawn last, which is
    what GL_LEQUAL in draw order leaves in the depth buffer."""
    tx0, tx1, ty0, ty1 = tile                            # inclusive pixel bounds
    th, tw = ty1 - ty0 + 1, tx1 - tx0 + 1
    best = np.full(th * tw, EMPTY, np.int64)
    b = setup.bbox
    hit = (b[:, 0] <= tx1) & (b[:, 1] >= tx0) & (b[:, 2] <= ty1) & (b[:, 3] >= ty0) \
        & (b[:, 0] <= b[:, 1]) & (b[:, 2] <= b[:, 3])
    ids = np.nonzero(hit)[0]
    if ids.size == 0:
        return best.reshape(th, tw)
    boxes = np.stack([np.maximum(b[ids, 0], tx0), np.minimum(b[ids, 1], tx1),
                      np.maximum(b[ids, 2], ty0), np.minimum(b[ids, 3], ty1)], axis=1)
    sizes = (boxes[:, 1] - boxes[:, 0] + 1) * (boxes[:, 3] - boxes[:, 2] + 1)
    # batches of primitives with a bounded number of candidates each
    is_line = ~np.isnan(setup.line[ids, 0])
    sizes = np.where(is_line, 3 * (boxes[:, 1] - boxes[:, 0] + boxes[:, 3] - boxes[:, 2] + 2), sizes)
    ends = np.cumsum(sizes)
    batch_of = ends // MAX_CANDIDATES
    for batch in np.unique(batch_of):
        sel = np.nonzero(batch_of == batch)[0]
        tri, lin = ids[sel[~is_line[sel]]], ids[sel[is_line[sel]]]
        which, px, py, counts = candidate_pixels(boxes[sel[~is_line[sel]]])
        inside = edge_test(setup.A[tri], setup.B[tri], setup.C[tri], px * FIXED_ONE, py * FIXED_ONE, counts)
        t, px, py = tri[which[inside]], px[inside], py[inside]
        if lin.size:
            which, lx, ly = line_candidate_pixels(setup.line[lin], boxes[sel[is_line[sel]]])
            lt = lin[which]
            inside = edge_test(setup.A[lt], setup.B[lt], setup.C[lt], lx * FIXED_ONE, ly * FIXED_ONE)
            t = np.concatenate([t, lt[inside]])
            px, py = np.concatenate([px, lx[inside]]), np.concatenate([py, ly[inside]])
        # depth at the pixel centre, 24-bit unsigned integer
        zp = setup.z_plane[t]
        z = zp[:, 0] * (px + 0.5) + zp[:, 1] * (py + 0.5) + zp[:, 2]
        z24 = np.rint(np.clip(z.astype(f32), 0.0, 1.0) * f32(DEPTH_MAX)).astype(np.int64)
        key = (z24 << ORDER_BITS) | (ORDER_MASK - order[t])
        np.minimum.at(best, (py - ty0) * tw + (px - tx0), key)
    return best.reshape(th, tw)


def visible_fragments(best: np.ndarray, order_to_raster: np.ndarray, tile: tuple):
    """The winners of the depth test: pixel coordinates and raster-triangle index."""
    tx0, tx1, ty0, ty1 = tile
    rows, cols = np.nonzero(best != EMPTY)
    order = ORDER_MASK - (best[rows, cols] & ORDER_MASK)
    return cols + tx0, rows + ty0, order_to_raster[order]


# ==========================================================================================
# 8. Interpolation at pixel centres
# ==========================================================================================

def screen_weights(setup: Setup, t: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Screen-linear barycentric weights (F, 3) at the pixel centres (px + 0.5, py + 0.5)."""
    w = setup.weights[t]
    return w[:, :, 0] * (px + 0.5)[:, None] + w[:, :, 1] * (py + 0.5)[:, None] + w[:, :, 2]


def perspective_weights(lam: np.ndarray, inv_w: np.ndarray) -> np.ndarray:
    """GL "smooth": interpolate a/w and 1/w linearly in the screen, then divide (FACTS.md 4)."""
    q = lam * inv_w
    s = q.sum(axis=1, keepdims=True)
    return np.divide(q, s, out=lam.copy(), where=s != 0)


def scanline_weights(window: np.ndarray, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """5.3 the chapter's Gouraud form: along the scanline through the pixel centre, I_a and I_b
    are interpolated along the two edges it crosses, and I_s along the span between them.

    Returned as the weights (F, 3) of the three vertices in I_s, so that any varying can be
    interpolated with them; scanline_span() shows the incremental form I_s = I_{s-1} + dI_s
    that these closed forms sum up. window: (F, 3, >=2) positions of each fragment's triangle.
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
        We = eye[i] + u[:, None] * (eye[j] - eye[i])  # I_e = I_i + u (I_j - I_i)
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
    W = Wa + np.where(ok, s, 0.0)[:, None] * (Wb - Wa)
    return np.where(ok[:, None], W, np.nan)


def scanline_span(Ia: np.ndarray, Ib: np.ndarray, xa: float, xb: float, x_first: float, count: int):
    """The chapter's incremental span (5.3): I_s = I_{s-1} + dI_s, dI_s = (I_b - I_a) / (x_b - x_a),
    for `count` pixel centres starting at x_first. Returns (count, ...) intensities."""
    dI = (np.asarray(Ib, np.float64) - Ia) / (xb - xa)
    I = np.asarray(Ia, np.float64) + (x_first - xa) * dI        # the first pixel of the span
    out = [I]
    for _ in range(count - 1):
        I = I + dI                                               # I_s = I_{s-1} + dI_s
        out.append(I)
    return np.array(out)


def interpolate(setup: Setup, t, px, py, interpolation: str = "perspective") -> np.ndarray:
    """The varyings (F, k) of the visible fragments at their pixel centres."""
    lam = screen_weights(setup, t, px, py)
    if interpolation == "scanline":
        W = scanline_weights(setup.window[t], px, py)
        W = np.where(np.isnan(W), lam, W)            # a line, or a scanline that only grazes a vertex
        is_line = ~np.isnan(setup.line[t, 0])
        W = np.where(is_line[:, None], lam, W)
    else:
        W = perspective_weights(lam, setup.inv_w[t])
    return np.einsum("fi,fik->fk", W, setup.varyings[t])


# ==========================================================================================
# 9. The fragment stage
# ==========================================================================================

def fragment_stage(frame, draw, varyings: np.ndarray) -> np.ndarray:
    """RGBA (F, 4) of the visible fragments of one draw.

    5.4 Phong shading: renormalise the interpolated normal and evaluate the lighting model at
    the fragment. Every other program: the interpolated (or flat) colour is the pixel's colour."""
    if draw.program == "phong":
        P, N = varyings[:, :3], normalize(varyings[:, 3:6])
        return light0_color(P, N, draw.light0, draw.material, frame.Ia_model,
                            frame.local_viewer, frame.specular_model)
    return varyings[:, :4]


# ==========================================================================================
# 10. Writing the pixels
# ==========================================================================================

def to_unorm8(rgba: np.ndarray) -> np.ndarray:
    """llvmpipe's float -> 8-bit conversion: clip(round_half_even(float32(c) * 255))."""
    return np.clip(np.rint(np.asarray(rgba, f32) * f32(255)), 0, 255).astype(np.uint8)


# ==========================================================================================
# The whole pipeline for one frame
# ==========================================================================================

@dataclass
class Prepared:
    """A frame after the geometry stages (1-6): every draw's raster triangles in draw order."""
    setup: Setup
    draw_start: np.ndarray     # (D + 1,) raster-triangle index where each draw begins


def beyond_one_clip_plane(draw) -> bool:
    """Whole-draw rejection: the corners of the mesh's bounding box all lie beyond one clip
    plane (by a margin), so every vertex does and no primitive of the draw can reach the screen
    (the marker at the light, off-screen in the sphere scene). The output does not change."""
    P = draw.mesh.positions
    lo, hi = P.min(axis=0).astype(np.float64), P.max(axis=0).astype(np.float64)
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    clip = corners @ np.asarray(draw.mvp, np.float64).T
    margin = 1e-4 * (np.abs(clip).max() + 1.0)
    return any(bool(np.all(clip @ plane.astype(np.float64) < -margin)) for plane in CLIP_PLANES)


def geometry_stages(frame) -> Prepared:
    """Stages 1-6 for every draw of the frame, concatenated in draw order."""
    parts, starts, n = [], [0], 0
    k = 6                                                   # widest varyings (phong: P, N)
    for draw in frame.draws:
        if beyond_one_clip_plane(draw):
            starts.append(n)                                # an empty draw: nothing to raster
            continue
        clip, varyings = vertex_stage(frame, draw)
        prims = assemble_primitives(draw, clip, varyings)
        if draw.mesh.primitive == "lines":
            segs, src = clip_lines(prims)
            s = setup_lines(segs, src, frame.width, frame.height)
        else:
            tris, src = clip_polygons(prims)
            s = setup_triangles(tris, src, frame.width, frame.height)
        pad = k - s.varyings.shape[2]
        if pad:
            s.varyings = np.concatenate([s.varyings, np.zeros(s.varyings.shape[:2] + (pad,))], axis=2)
        parts.append(s)
        n += len(s.prim)
        starts.append(n)
    fields = Setup.__dataclass_fields__
    setup = Setup(**{name: np.concatenate([getattr(p, name) for p in parts]) if parts else None
                     for name in fields})
    return Prepared(setup, np.array(starts))


def tiles(width: int, height: int, size: int = TILE):
    for y0 in range(0, height, size):
        for x0 in range(0, width, size):
            yield x0, min(x0 + size, width) - 1, y0, min(y0 + size, height) - 1


def render(frame, float_target: bool = False, interpolation: str = "perspective"):
    """The frame as (H, W, 4) float32 RGBA, top row first (8-bit values unless float_target)."""
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"unknown interpolation {interpolation!r}")
    W, H = frame.width, frame.height
    prepared = geometry_stages(frame)
    setup, draw_start = prepared.setup, prepared.draw_start
    clear = np.asarray(frame.clear_color, np.float64)
    image = np.empty((H, W, 4), f32)
    image[:] = clear if float_target else to_unorm8(clear) / f32(255)
    if setup.prim is None:                                  # nothing reached the screen
        return image
    n = len(setup.prim)
    order = np.arange(n, dtype=np.int64)                    # raster triangles are in draw order
    for tile in tiles(W, H):
        best = rasterize_tile(setup, order, tile)                         # stage 7
        px, py, t = visible_fragments(best, order, tile)
        if t.size == 0:
            continue
        draw_of = np.searchsorted(draw_start, t, side="right") - 1
        for d in np.unique(draw_of):
            m = draw_of == d
            draw = frame.draws[d]
            vary = interpolate(setup, t[m], px[m], py[m],                  # stage 8
                               interpolation if draw.program != "flat" else "perspective")
            rgba = fragment_stage(frame, draw, vary)                      # stage 9
            rows = H - 1 - py[m]                                          # GL y up -> top row first
            image[rows, px[m]] = rgba if float_target else to_unorm8(rgba) / f32(255)  # stage 10
    return image
