"""The chapter's vertex normals (5.3, the first step of Gouraud shading) and where the weightings differ."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError
from shadelab.maths.geometry import Mesh
from shadelab.meshes.reader import NORMALS, Polygons, _trimesh, _unique_rows

# ---------------------------------------------------------------------------------------
# Vertex normals: 5.3, "determine the unit average normal at each vertex"
# ---------------------------------------------------------------------------------------

def polygon_corners(polys: Polygons) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners of the polygons: (C, 2) [polygon, vertex] pairs, and for every triangle
    corner (T, 3) the index of its polygon corner."""
    key = polys.polygon[:, None] * len(polys.positions) + polys.triangles
    corners, of = np.unique(key.reshape(-1), return_inverse=True)
    pairs = np.stack([corners // len(polys.positions), corners % len(polys.positions)], axis=1)
    return pairs, of.reshape(-1, 3)


def smoothing_groups(polys: Polygons, pairs: np.ndarray, crease: float | None) -> np.ndarray:
    """For each polygon corner, the vertex it shares a normal with. Without a crease every
    polygon at a vertex shares it (the chapter's N_v); with one, two polygons meeting at an edge
    through the vertex share it only when their normals are at most `crease` degrees apart,
    and the vertex splits into one per connected group."""
    if crease is None:
        return pairs[:, 1].copy()
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    V = len(polys.positions)
    tri, poly = polys.triangles, polys.polygon
    edges = np.sort(tri[:, [[0, 1], [1, 2], [2, 0]]].reshape(-1, 2), axis=1)
    owner = np.repeat(poly, 3)
    rows = np.unique(np.c_[edges, owner], axis=0)          # each polygon's edges once, sorted by edge
    same_edge = np.all(rows[1:, :2] == rows[:-1, :2], axis=1) & (rows[1:, 2] != rows[:-1, 2])
    a, b = rows[:-1][same_edge], rows[1:][same_edge]      # polygons a[:, 2], b[:, 2] meet at edge
    cos = np.einsum("ij,ij->i", polys.N[a[:, 2]], polys.N[b[:, 2]])
    smooth = cos >= math.cos(math.radians(crease)) - 1e-12
    a, b = a[smooth], b[smooth]
    key = pairs[:, 0] * V + pairs[:, 1]
    lookup = lambda p, v: np.searchsorted(key, p * V + v)  # pairs are sorted by (polygon, vertex)
    i = np.concatenate([lookup(a[:, 2], a[:, 0]), lookup(a[:, 2], a[:, 1])])
    j = np.concatenate([lookup(b[:, 2], b[:, 0]), lookup(b[:, 2], b[:, 1])])
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(len(pairs), len(pairs)))
    _, label = connected_components(graph, directed=False)
    return label


def corner_weights(polys: Polygons, pairs: np.ndarray, of: np.ndarray, rule: str) -> np.ndarray:
    """The weight of polygon k's normal at each of its corners: 1 (chapter), its area, or its
    interior angle there (the angles of its triangles at the corner, summed)."""
    if rule == "chapter":
        return np.ones(len(pairs))
    if rule == "area":
        return polys.area[pairs[:, 0]]
    if rule == "angle":
        trimesh = _trimesh()
        angles = trimesh.triangles.angles(polys.positions.astype(np.float64)[polys.triangles])
        w = np.zeros(len(pairs))
        np.add.at(w, of.reshape(-1), angles.reshape(-1))
        return w
    raise ValueError(f"no weights for rule {rule!r}")


def vertex_normals(polys: Polygons, rule: str = "chapter", crease: float | None = None,
                   name: str = "") -> tuple[Mesh, int]:
    """The mesh to draw: one vertex per (position, normal), the triangles in draw order, and
    the count of vertices whose polygons' normals cancel (they get their first polygon's)."""
    if rule not in NORMALS:
        raise UsageError(f"normals must be one of {', '.join(NORMALS)}, got {rule!r}")
    if rule == "file":
        if polys.file_normals is None:
            raise UsageError(f"mesh file {polys.source} holds no vertex normals (normals = \"file\"): "
                             "use chapter, angle, area or face")
        key = np.concatenate([polys.triangles.reshape(-1, 1).astype(np.int32),
                              polys.file_normals.reshape(-1, 3).view(np.int32)], axis=1)
        return _indexed(key, polys.file_normals.reshape(-1, 3), name, polys), 0
    pairs, of = polygon_corners(polys)
    if rule == "face":
        group = np.arange(len(pairs))
        N = polys.N[pairs[:, 0]]
        cancelled = 0
    else:
        group = smoothing_groups(polys, pairs, crease)
        if rule == "angle" and crease is None:
            # trimesh's own weighting, over the triangles with their polygon's normal
            trimesh = _trimesh()
            angles = trimesh.triangles.angles(polys.positions.astype(np.float64)[polys.triangles])
            N_group = trimesh.geometry.weighted_vertex_normals(len(polys.positions), polys.triangles,
                                                               polys.N[polys.polygon], angles)
        else:
            w = corner_weights(polys, pairs, of, rule)
            N_group = np.zeros((group.max() + 1, 3))
            np.add.at(N_group, group, w[:, None] * polys.N[pairs[:, 0]])   # sum_k w_k N_k
        length = np.linalg.norm(N_group, axis=1)
        zero = length < 1e-12
        first = np.full(len(N_group), -1)
        first[group[::-1]] = pairs[::-1, 0]                               # a polygon of each group
        N_group = np.where(zero[:, None], polys.N[np.maximum(first, 0)], N_group / np.where(zero, 1, length)[:, None])
        cancelled = int(np.count_nonzero(zero[np.unique(group)]))
        N = N_group[group]                                                # / |sum_k w_k N_k|
    key = group[of].reshape(-1, 1)                                        # one vertex per group
    return _indexed(key, N[of].reshape(-1, 3), name, polys), cancelled


def _indexed(key: np.ndarray, corner_N: np.ndarray, name: str, polys: Polygons) -> Mesh:
    """Triangle corners -> a Mesh: one vertex per distinct row of `key` (T * 3, k), numbered in
    order of first use, with its corner's position and normal (T * 3, 3)."""
    vertex, index = _unique_rows(key)
    positions = np.ascontiguousarray(polys.positions[polys.triangles.reshape(-1)[vertex]], np.float32)
    normals = np.ascontiguousarray(np.asarray(corner_N)[vertex], np.float32)
    faces = index.reshape(-1, 3).astype(np.uint32)
    return Mesh(positions, normals, faces, "triangles", last_normal=normals[faces[-1, -1]].copy(),
                name=name or Path(polys.source).name, meta={"source": polys.source})


# ---------------------------------------------------------------------------------------
# Where the weightings differ: smoothing across hard edges (the atlas entry mesh-creases)
# ---------------------------------------------------------------------------------------

def crease_figures(polys: Polygons, light: tuple = (5.0, 5.0, 5.0), crease: float = 30.0,
                   samples: int = 6) -> dict:
    """How far each rule's smooth shading is from the mesh's true face shading: the Lambert
    term max(N.L, 0) (5.1.1) with a directional light `light`, evaluated at points spread over
    every polygon (barycentric samples of each triangle, weighted by area), Gouraud-interpolated
    from the vertex normals, against the polygon's own normal there. For each rule: the
    area-weighted mean and the largest |difference| in N.L, the share of the surface off by more
    than 2/255, and the largest angle between the vertex normal and the true face normal.
    `crease` is the threshold of the crease-split rows."""
    L = np.asarray(light[:3], np.float64)
    L = L / np.linalg.norm(L)
    k = np.arange(samples + 1)
    a, b = np.meshgrid(k, k)
    keep = a + b <= samples
    bary = np.stack([samples - a[keep] - b[keep], a[keep], b[keep]], axis=1) / samples  # (S, 3)
    tri_area = np.linalg.norm(np.cross(*(polys.positions[polys.triangles[:, i]].astype(np.float64)
                                         - polys.positions[polys.triangles[:, 0]] for i in (1, 2))), axis=1) / 2
    truth = np.maximum(polys.N[polys.polygon] @ L, 0.0)                  # (T,) face shading
    rows = {}
    for label, rule, c in (("chapter", "chapter", None), ("angle", "angle", None), ("area", "area", None),
                           (f"chapter+crease{crease:g}", "chapter", crease),
                           (f"angle+crease{crease:g}", "angle", crease), (f"area+crease{crease:g}", "area", crease)):
        mesh, _ = vertex_normals(polys, rule, c)
        Nv = mesh.normals.astype(np.float64)[mesh.indices.astype(np.int64)]   # (T, 3, 3)
        I_v = np.maximum(Nv @ L, 0.0)                                     # lit vertices (5.3)
        I = I_v @ bary.T                                                  # (T, S) interpolated
        err = np.abs(I - truth[:, None])
        w = np.repeat(tri_area[:, None] / len(bary), len(bary), axis=1)
        cosang = np.clip(np.einsum("tij,tj->ti", Nv, polys.N[polys.polygon]), -1, 1)
        rows[label] = {
            "rule": rule, "crease": c,
            "mean_dNL": float((err * w).sum() / w.sum()),
            "max_dNL": float(err.max()),
            "share_over_2_255": float(w[err > 2 / 255].sum() / w.sum()),
            "max_normal_angle_deg": float(np.degrees(np.arccos(cosang)).max()),
            "vertices": int(len(mesh.positions)),
        }
    return rows
