"""Clipping in homogeneous coordinates, as llvmpipe's draw module clips (draw_pipe_clip.c):
against the six planes of the view volume, then a user clip plane (gl_ClipDistance[0]), in
float32, one plane at a time, the new vertex on the edge from the outside vertex towards the
inside one. A side path of the rasterizer's spine
(shadelab.rasterizer, stage 3): most primitives never reach it.
"""

from __future__ import annotations

import numpy as np

from shadelab.maths.glmath import CLIP_PLANES

f32 = np.float32

def clip_distance(clip: np.ndarray, plane: np.ndarray) -> np.ndarray:
    """dot(clip, plane) in float32, summed left to right as Mesa's dot4 sums it."""
    c = np.asarray(clip[..., :4], f32)
    return ((c[..., 0] * plane[0] + c[..., 1] * plane[1]) + c[..., 2] * plane[2]) + c[..., 3] * plane[3]


def outcodes(clip: np.ndarray, user: int | None = None) -> np.ndarray:
    """Bit p set where a vertex lies outside clip plane p. clip: (..., 4 + ...); `user`: the
    column holding a user clip distance (bit 6, negative outside), or None."""
    code = np.zeros(clip.shape[:-1], np.int64)
    c = np.asarray(clip[..., :4], f32)
    for p, plane in enumerate(CLIP_PLANES):
        code |= (clip_distance(c, plane) < 0) << p
    if user is not None:
        code |= (clip[..., user] < 0) << len(CLIP_PLANES)
    return code


def lerp_from_outside(out_v: np.ndarray, in_v: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The new vertex out + t (in - out), the position in float32 (draw_pipe_clip.c interp)."""
    new = out_v + t[..., None] * (in_v - out_v)
    o, i, t32 = out_v[..., :4].astype(f32), in_v[..., :4].astype(f32), t.astype(f32)[..., None]
    new[..., :4] = o + t32 * (i - o)
    new[..., -1] = 1.0                                   # made by the clipper
    return new


def clip_polygons(prims: np.ndarray, user: int | None = None,
                  codes: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Clip triangles against the view volume; returns (triangles (T', 3, C), source index).
    `user`: the column of prims with each vertex's gl_ClipDistance[0], clipped against after
    the six planes (Mesa's plane order), where it is negative; interpolated like a varying.
    `codes`: the outcodes of prims' vertices (T, 3) where they are known already (made once
    per vertex of the mesh).

    Triangles inside every plane pass untouched, triangles outside one plane with all three
    vertices are dropped, and the rest are clipped as polygons (Sutherland-Hodgman, one plane at
    a time, all polygons at once) and fanned back into triangles. A new vertex lies on the edge
    from the vertex outside towards the one inside (Mesa's draw_pipe_clip.c), and every varying
    is interpolated linearly in clip space, as GL specifies.
    """
    if codes is None:
        codes = outcodes(prims, user)                        # (T, 3)
    inside = (codes[:, 0] | codes[:, 1] | codes[:, 2]) == 0
    culled = (codes[:, 0] & codes[:, 1] & codes[:, 2]) != 0
    crossing = ~inside & ~culled
    keep_idx = np.flatnonzero(inside)
    if not crossing.any():
        return (prims, keep_idx) if len(keep_idx) == len(prims) else (np.take(prims, keep_idx, axis=0), keep_idx)
    src = np.nonzero(crossing)[0]
    poly = np.zeros((len(src), 9, prims.shape[2]))            # a triangle clipped by 6 planes: <= 9
    poly[:, :3] = prims[src]
    count = np.full(len(src), 3)
    for plane in CLIP_PLANES:
        poly, count = clip_against_plane(poly, count, plane)
    if user is not None:
        poly, count = clip_against_plane(poly, count, user=user)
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
    all_tris = np.concatenate([np.take(prims, keep_idx, axis=0), tris])
    all_src = np.concatenate([keep_idx, owner])
    order = np.argsort(all_src, kind="stable")               # keep draw order
    return all_tris[order], all_src[order]


def clip_against_plane(poly: np.ndarray, count: np.ndarray, plane: np.ndarray | None = None,
                       user: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """One Sutherland-Hodgman pass for every polygon at once. poly (P, 9, C), count (P,). The
    signed distance is dot(clip, plane), or for a user plane the vertices' column `user`."""
    P, M, C = poly.shape
    idx = np.arange(M)
    valid = idx[None, :] < count[:, None]
    d = clip_distance(poly, plane) if user is None else poly[..., user].astype(f32)   # signed distances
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


def clip_lines(prims: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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

