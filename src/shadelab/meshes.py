"""Meshes from files, and the chapter's vertex normals (5.3, the first step of Gouraud shading).

    read(path) -> Polygons              trimesh reads the file (OBJ, PLY, STL, OFF, GLB/glTF); the
                                        polygons it triangulated are recovered as coplanar facets
    vertex_normals(polys, rule, crease) -> Mesh   one normal per vertex, by `rule`:
        chapter   N_v = sum N_k / |sum N_k| over the polygons k sharing the vertex (5.3): each
                  polygon counts once, however many triangles it was split into
        angle     each N_k weighted by the polygon's angle at the vertex (trimesh's
                  weighted_vertex_normals, Thuerrner and Wuethrich 1998)
        area      each N_k weighted by the polygon's area
        face      each polygon's own N_k at its vertices (the vertices are split per polygon)
        file      the normals the file holds
      crease (degrees): polygons meeting at an edge sharper than this are not averaged across
      it; the vertices along it are split, one per side
    load(path, rule, crease, ...) -> LoadedMesh   both, cached, and the one warning line
    crease_figures(...)                 chapter vs angle vs area vs crease-split against the
                                        mesh's true face shading, per weighting
    samples: cube, prism, octahedron, uvsphere, cylinder, torus (SAMPLES, write_sample)

Drawing: each polygon is a fan from its first vertex, (v0, v_i, v_i+1), as OBJ loaders split
it, and the polygons go in file order, so a literal fixed-function run of the same file
(glBegin(GL_TRIANGLES), glNormal3fv, glVertex3fv) draws the same triangles in the same order.
trimesh's loaders split a polygon (p0, p1, ..., pk) into triangles that all contain p0, the
first of them starting at p0 ((p0,p1,p2), (p2,p3,p0) for a quad; a fan for more); polygon
recovery groups each coplanar facet's triangles after its first one and turns those that hold
p0 to start there. Two limits, both of the recovery: coplanar neighbouring polygons become one
polygon (a flat face split into several polygons counts once, and its triangles keep trimesh's
order within it), and trimesh's OFF and PLY readers move a mixed file's triangles ahead of its
quads, so those are drawn triangles first.

trimesh (with scipy) costs ~0.5-0.9 s to import: it is imported here only where a file is read,
never on the way to `shadelab render sphere`.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import UsageError
from shadelab.geometry import Mesh
from shadelab.scene import FLOAT32_TINY, MAX_COORDINATE, MESH_NORMALS, MESH_SUFFIXES, SAMPLE_PREFIX

if TYPE_CHECKING:
    import trimesh

MAX_TRIANGLES = 1_000_000          # triangles a mesh file may hold (after its polygons are split)
SUFFIXES = MESH_SUFFIXES           # OBJ, PLY, STL, OFF, GLB/glTF
POLYGON_FORMATS = (".obj", ".ply", ".off")   # formats whose faces may be polygons
NORMALS = MESH_NORMALS             # chapter, angle, area, face, file
COPLANAR_RAD = 1e-4                # triangles sharing an edge are one polygon when this close to coplanar


@dataclass(frozen=True, eq=False)
class Polygons:
    """A mesh as its polygons, in draw order. Positions are welded: one per distinct position,
    so that the polygons sharing a vertex are found however the file indexed it."""
    source: str
    positions: np.ndarray          # (V, 3) float32, distinct positions
    triangles: np.ndarray          # (T, 3) int64 into positions, draw order, each polygon a fan
    polygon: np.ndarray            # (T,) polygon of each triangle, numbered 0.. in draw order
    N: np.ndarray                  # (P, 3) float64 unit normal of each polygon
    area: np.ndarray               # (P,) float64
    file_normals: np.ndarray | None  # (T, 3, 3) float32 the file's normal at each corner, or None
    skipped: int = 0               # degenerate (zero-area) triangles left out

    @property
    def polygon_count(self) -> int:
        return len(self.N)


@dataclass(frozen=True, eq=False)
class LoadedMesh:
    polygons: Polygons
    mesh: Mesh                     # what is drawn: positions, one normal per vertex, triangles
    rule: str
    crease: float | None
    warnings: tuple = field(default=())


# ---------------------------------------------------------------------------------------
# Reading a file (trimesh)
# ---------------------------------------------------------------------------------------

def _trimesh():
    """trimesh, imported where a mesh is read. Its loaders log warnings (some with tracebacks)
    and it installs no handler, so Python would print them on stderr: they go to a NullHandler
    unless the caller configured logging (a refused file is one line)."""
    import logging

    import trimesh
    log = logging.getLogger("trimesh")
    if not log.handlers:
        log.addHandler(logging.NullHandler())
    return trimesh


def sample_dir() -> Path:
    return Path(__file__).resolve().parent / "samples"


def resolve(path: str, base: str | os.PathLike | None = None) -> Path:
    """`sample:NAME` -> the shipped sample; a relative path -> relative to `base` (a scene
    file's folder)."""
    if path.startswith(SAMPLE_PREFIX):
        name = path[len(SAMPLE_PREFIX):]
        if name not in SAMPLES:
            raise UsageError(f"unknown sample mesh {name!r} (samples: {', '.join(SAMPLES)})")
        return sample_dir() / f"{name}.obj"
    p = Path(path)
    if not p.is_absolute() and base is not None:
        p = Path(base) / p
    return p


def check_path(path: str | os.PathLike) -> Path:
    """The mesh file as a Path, or UsageError: unknown suffix, missing, not a file."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise UsageError(f"mesh file {path}: unknown format {p.suffix or '(none)'!r} "
                         f"(known: {', '.join(SUFFIXES)})")
    if not p.exists():
        raise UsageError(f"mesh file {path} does not exist")
    if not p.is_file():
        raise UsageError(f"mesh file {path} is not a file")
    if not os.access(p, os.R_OK):
        raise UsageError(f"cannot read mesh file {path}: permission denied")
    if p.stat().st_size == 0:
        raise UsageError(f"mesh file {path} is empty")
    return p


def _trimesh_parts(path: Path) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """The file's triangle meshes as trimesh reads them, order and vertices as in the file
    (process=False, maintain_order=True): (vertices, faces, the file's vertex normals or None)
    for each, a scene's node transforms applied (normals by the inverse transpose)."""
    trimesh = _trimesh()

    kwargs = {"process": False, "maintain_order": True}
    if path.suffix.lower() == ".obj":   # one mesh in file order, not regrouped by material
        kwargs.update(group_material=False, skip_materials=True)
    try:
        loaded = trimesh.load(str(path), **kwargs)
    except Exception as e:   # trimesh's loaders raise anything from ValueError to IndexError
        why = " ".join(str(e).split())[:200] or type(e).__name__
        raise UsageError(f"cannot read mesh file {path}: {why}") from None
    if isinstance(loaded, trimesh.Scene):
        placed = [(loaded.geometry[name], np.asarray(T, np.float64))
                  for T, name in (loaded.graph[node] for node in loaded.graph.nodes_geometry)]
    else:
        placed = [(loaded, np.eye(4))]
    parts = []
    for m, T in placed:
        if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
            continue
        V = np.asarray(m.vertices, np.float64)
        N = _file_normals(m)
        if np.array_equal(T, np.eye(4)):
            parts.append((V, np.asarray(m.faces, np.int64), N))
            continue
        with np.errstate(invalid="ignore", over="ignore"):   # NaN and inf are refused later
            V = V @ T[:3, :3].T + T[:3, 3]
        if N is not None:
            turned = N @ np.linalg.inv(T[:3, :3])          # (M^-T n) as rows
            size = np.linalg.norm(turned, axis=1, keepdims=True)
            N = turned * np.linalg.norm(N, axis=1, keepdims=True) / np.where(size > 0, size, 1.0)
        parts.append((V, np.asarray(m.faces, np.int64), N))
    return parts


def _file_normals(m: trimesh.Trimesh) -> np.ndarray | None:
    """The per-vertex normals the file gave trimesh, or None (trimesh would compute its own
    on first access of vertex_normals; what it was given sits in its cache)."""
    given = m._cache.cache.get("vertex_normals")
    if given is None or np.shape(given) != np.shape(m.vertices):
        return None
    return np.asarray(given, np.float64)


def read(path: str | os.PathLike) -> Polygons:
    """The file's polygons: trimesh reads it, degenerate triangles are left out, the polygons
    are recovered as coplanar facets and put in draw order (module docstring)."""
    p = check_path(path)
    parts = _trimesh_parts(p)
    if not parts:
        raise UsageError(f"mesh file {path} holds no triangles")
    count = sum(len(F) for _, F, _ in parts)
    if count > MAX_TRIANGLES:
        raise UsageError(f"mesh file {path} holds {count} triangles, more than {MAX_TRIANGLES}")
    offsets = np.cumsum([0] + [len(V) for V, _, _ in parts])
    V = np.concatenate([V for V, _, _ in parts])
    F = np.concatenate([F + o for (_, F, _), o in zip(parts, offsets)])
    if all(N is not None for _, _, N in parts):
        FN = np.concatenate([N for _, _, N in parts])[F].astype(np.float32)
        if not np.all(np.isfinite(FN)):
            raise UsageError(f"mesh file {path}: its normals hold NaN or infinite values")
    else:
        FN = None
    if F.min() < 0 or F.max() >= len(V):
        raise UsageError(f"mesh file {path}: a face refers to a vertex that does not exist")
    used = np.unique(F)
    if not np.all(np.isfinite(V[used])):
        bad = int(np.count_nonzero(~np.all(np.isfinite(V[used]), axis=1)))
        raise UsageError(f"mesh file {path}: {bad} vertices hold NaN or infinite coordinates")
    check_coordinates(V[used], f"mesh file {path}")
    return polygons_from_triangles(str(path), V, F, FN, polygon_order=p.suffix.lower() in POLYGON_FORMATS)


def polygons_from_triangles(source: str, V: np.ndarray, F: np.ndarray, FN: np.ndarray | None = None,
                            polygon_order: bool = True) -> Polygons:
    """Weld positions (in float32, as GL draws them), leave out zero-area triangles, recover the
    polygons as coplanar facets and order the triangles for drawing. `polygon_order`: the file
    has polygons that its reader triangulated (OBJ, PLY, OFF): group each polygon's triangles
    and turn them into a fan from its first vertex; otherwise keep the file's triangles as
    they are."""
    trimesh = _trimesh()
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    P32 = np.ascontiguousarray(np.asarray(V, np.float32) + np.float32(0.0))   # -0.0 welds with 0.0
    first, weld = _unique_rows(P32)
    positions = P32[first]
    tri = weld[np.asarray(F, np.int64)]
    # degenerate triangles: two corners at one position, or a cross product of exactly zero
    P = positions.astype(np.float64)
    cross = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
    keep = np.any(cross != 0, axis=1) & (tri[:, 0] != tri[:, 1]) & (tri[:, 1] != tri[:, 2]) \
        & (tri[:, 2] != tri[:, 0])
    skipped = int(np.count_nonzero(~keep))
    tri, cross = tri[keep], cross[keep]
    FN = FN[keep] if FN is not None else None
    if len(tri) == 0:
        raise UsageError(f"mesh file {source} holds no triangles with a non-zero area")
    # polygons: coplanar facets, triangles joined across the edges they share (trimesh's
    # face_adjacency) where their normals agree within COPLANAR_RAD. (trimesh's own facets
    # test is looser: it joins the quads of a finely divided torus.)
    adjacent = trimesh.Trimesh(P, tri, process=False).face_adjacency
    n = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    flat = np.einsum("ij,ij->i", n[adjacent[:, 0]], n[adjacent[:, 1]]) >= math.cos(COPLANAR_RAD)
    a, b = adjacent[flat].T
    _, poly = connected_components(coo_matrix((np.ones(len(a)), (a, b)), shape=(len(tri), len(tri))),
                                   directed=False)
    poly = poly.astype(np.int64)
    # number polygons by their first triangle in the file
    first = np.full(poly.max() + 1, len(tri), np.int64)
    np.minimum.at(first, poly, np.arange(len(tri)))
    rank = np.empty_like(first)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    poly = rank[poly]
    if polygon_order:
        order = np.argsort(poly, kind="stable")
        tri, cross, poly = tri[order], cross[order], poly[order]
        FN = FN[order] if FN is not None else None
        tri, FN = _fan_from_first_vertex(tri, poly, FN)
    n = poly.max() + 1
    summed = np.zeros((n, 3))
    np.add.at(summed, poly, cross)                # Newell's normal of a planar polygon: 2 area N
    length = np.linalg.norm(summed, axis=1)
    N = summed / np.where(length > 0, length, 1.0)[:, None]
    return Polygons(source, positions, tri, poly, N, length / 2, FN, skipped)


def _unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows of a C-contiguous 2-D array compared as bytes: the index of each distinct row's
    first occurrence, in order of first occurrence, and each row's distinct-row number."""
    rows = np.ascontiguousarray(a).view(np.dtype((np.void, a.dtype.itemsize * a.shape[1]))).reshape(-1)
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    renumber = np.empty_like(order)
    renumber[order] = np.arange(len(order))
    return first[order], renumber[inverse.reshape(-1)]


def _fan_from_first_vertex(tri: np.ndarray, poly: np.ndarray, FN: np.ndarray | None):
    """Turn each polygon's triangles that hold its first vertex p0 (the first corner of its
    first triangle) to start at p0: (p2, p3, p0) -> (p0, p2, p3). Same triangle, same winding."""
    start = np.r_[True, poly[1:] != poly[:-1]]
    p0 = tri[np.maximum.accumulate(np.where(start, np.arange(len(tri)), 0)), 0]
    shift = np.argmax(tri == p0[:, None], axis=1) * np.any(tri == p0[:, None], axis=1)
    idx = (np.arange(3)[None, :] + shift[:, None]) % 3
    tri = np.take_along_axis(tri, idx, axis=1)
    if FN is not None:
        FN = np.take_along_axis(FN, idx[:, :, None], axis=1)
    return tri, FN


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
# Scale, translate, fit to the unit sphere; the cached load with its one warning line
# ---------------------------------------------------------------------------------------

def check_coordinates(V: np.ndarray, what: str) -> None:
    """Vertices reach GL in float32, checked as the scene's own numbers are (scene.check_float32):
    at most scene.MAX_COORDINATE in magnitude (distances stay finite), and none a subnormal
    float32 (llvmpipe takes it as 0, fixed-function GL does not)."""
    V = np.abs(np.asarray(V, np.float64))
    far = float(V.max()) if V.size else 0.0
    if not far <= MAX_COORDINATE:
        raise UsageError(f"{what}: a vertex coordinate of {far:.3g} is beyond {MAX_COORDINATE:g} "
                         "(distances would overflow float32)")
    V32 = V.astype(np.float32)
    tiny = (V32 > 0) & (V32 < FLOAT32_TINY)
    if tiny.any():
        raise UsageError(f"{what}: {int(tiny.any(axis=-1).sum())} vertices have a subnormal float32 coordinate "
                         f"(below {FLOAT32_TINY:.3g}): the GPU takes it as 0 and fixed-function GL does not")


def place(V: np.ndarray, scale: tuple = (1.0, 1.0, 1.0), translate: tuple = (0.0, 0.0, 0.0),
          fit: bool = False) -> np.ndarray:
    """V * scale + translate; with `fit`, first centred on its bounding box's centre and scaled
    so that its farthest vertex lies on the unit sphere."""
    V = np.asarray(V, np.float64)
    if fit:
        centre = (V.min(axis=0) + V.max(axis=0)) / 2
        radius = np.linalg.norm(V - centre, axis=1).max()
        V = (V - centre) / (radius if radius > 0 else 1.0)
    return V * np.asarray(scale, np.float64) + np.asarray(translate, np.float64)


def moved(polys: Polygons, V: np.ndarray, scale: tuple = (1.0, 1.0, 1.0)) -> Polygons:
    """The same polygons at new positions V (V, 3): their normals and areas again (Newell), the
    file's normals through the inverse scale, at their own length."""
    positions = np.asarray(V, np.float32)
    P = positions.astype(np.float64)[polys.triangles]
    summed = np.zeros((polys.polygon_count, 3))
    np.add.at(summed, polys.polygon, np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]))
    length = np.linalg.norm(summed, axis=1)
    N = summed / np.where(length > 0, length, 1.0)[:, None]
    FN = polys.file_normals
    if FN is not None:
        FN64 = FN.astype(np.float64)
        turned = FN64 / np.asarray(scale, np.float64)
        size = np.linalg.norm(turned, axis=-1, keepdims=True)
        FN = (turned * np.linalg.norm(FN64, axis=-1, keepdims=True) / np.where(size > 0, size, 1.0)).astype(np.float32)
    return Polygons(polys.source, positions, polys.triangles, polys.polygon, N, length / 2, FN, polys.skipped)


def warn(mode: str, message: str) -> None:
    print(f"shadelab: warning: {mode}: {message}", file=sys.stderr)


@lru_cache(maxsize=8)
def _load(path: str, stamp: tuple, rule: str, crease: float | None, scale: tuple, translate: tuple,
          fit: bool) -> LoadedMesh:
    polys = read(path)
    if fit or scale != (1.0, 1.0, 1.0) or translate != (0.0, 0.0, 0.0):
        V = place(polys.positions, scale, translate, fit)
        check_coordinates(V, f"mesh {path} scaled and moved")
        polys = moved(polys, V, scale)
    if crease is not None and rule in ("face", "file"):
        raise UsageError(f"crease applies to the averaged normals (chapter, angle, area), not to normals = \"{rule}\"")
    mesh, cancelled = vertex_normals(polys, rule, crease)
    notes = []
    if polys.skipped:
        notes.append(("mesh-degenerate", f"{path}: skipped {polys.skipped} degenerate (zero-area) "
                      f"triangle{'s' if polys.skipped != 1 else ''}"))
    if cancelled:
        notes.append(("mesh-normals", f"{path}: at {cancelled} vertices the polygons' normals cancel; "
                      "each takes one polygon's normal"))
    for mode, text in notes:
        warn(mode, text)
    return LoadedMesh(polys, mesh, rule, crease, tuple(notes))


def load(path: str | os.PathLike, rule: str = "chapter", crease: float | None = None,
         scale: tuple = (1.0, 1.0, 1.0), translate: tuple = (0.0, 0.0, 0.0), fit: bool = False) -> LoadedMesh:
    """The mesh file ready to draw, read once per process while the file is unchanged (the
    warnings are printed on that first read)."""
    p = check_path(path)
    st = p.stat()
    scale = tuple(float(s) for s in (scale if np.ndim(scale) else (scale,) * 3))
    return _load(str(p), (st.st_mtime_ns, st.st_size), rule, None if crease is None else float(crease),
                 scale, tuple(float(t) for t in translate), bool(fit))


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


# ---------------------------------------------------------------------------------------
# Samples, made here (no downloads): polygons as written, each face counter-clockwise outside
# ---------------------------------------------------------------------------------------

def cube() -> tuple[np.ndarray, list]:
    """The cube [-1, 1]^3 as six quads."""
    V = np.array([[x, y, z] for z in (-1, 1) for y in (-1, 1) for x in (-1, 1)], np.float64)
    faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]]
    return V, faces


def prism() -> tuple[np.ndarray, list]:
    """A triangular prism: two triangles and three quads of different widths, so that a
    polygon's normal counted once per triangle (as a quad's two triangles would count it)
    differs from the chapter's once per polygon."""
    base = np.array([[1.0, 0.0], [-0.5, 0.875], [-0.625, -0.75]])
    V = np.array([[x, y, z] for z in (-1.0, 1.0) for x, y in base])
    faces = [[0, 2, 1], [3, 4, 5], [0, 1, 4, 3], [1, 2, 5, 4], [2, 0, 3, 5]]
    return V, faces


def octahedron() -> tuple[np.ndarray, list]:
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], np.float64)
    faces = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]
    return V, faces


def uvsphere(slices: int = 12, stacks: int = 6) -> tuple[np.ndarray, list]:
    """A low-poly sphere: triangles at the poles, quads between, pole axis y."""
    V = [[0.0, 1.0, 0.0]]
    for j in range(1, stacks):
        phi = math.pi * j / stacks
        for i in range(slices):
            theta = 2 * math.pi * i / slices
            V.append([math.sin(phi) * math.sin(theta), math.cos(phi), math.sin(phi) * math.cos(theta)])
    V.append([0.0, -1.0, 0.0])
    ring = lambda j, i: 1 + (j - 1) * slices + i % slices
    faces = [[0, ring(1, i), ring(1, i + 1)] for i in range(slices)]
    for j in range(1, stacks - 1):
        faces += [[ring(j, i), ring(j + 1, i), ring(j + 1, i + 1), ring(j, i + 1)] for i in range(slices)]
    bottom = len(V) - 1
    faces += [[bottom, ring(stacks - 1, i + 1), ring(stacks - 1, i)] for i in range(slices)]
    return np.array(V), faces


def cylinder(segments: int = 16, radius: float = 0.8, height: float = 1.6) -> tuple[np.ndarray, list]:
    """A cylinder with hard rims: each cap one polygon of `segments` sides, quads around; the
    rims are 90-degree edges, which averaging rounds off and a crease keeps."""
    h = height / 2
    angles = 2 * math.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.sin(angles), np.zeros(segments), radius * np.cos(angles)], axis=1)
    V = np.concatenate([ring + [0, -h, 0], ring + [0, h, 0]])
    top = [segments + i for i in range(segments)]
    bottom = [i for i in range(segments)][::-1]
    sides = [[i, (i + 1) % segments, segments + (i + 1) % segments, segments + i] for i in range(segments)]
    return V, [bottom, top] + sides


def torus(major: int = 24, minor: int = 12, R: float = 0.7, r: float = 0.3) -> tuple[np.ndarray, list]:
    """A torus about the y axis, all quads."""
    V = []
    for i in range(major):
        u = 2 * math.pi * i / major
        for j in range(minor):
            v = 2 * math.pi * j / minor
            d = R + r * math.cos(v)
            V.append([d * math.sin(u), r * math.sin(v), d * math.cos(u)])
    idx = lambda i, j: (i % major) * minor + j % minor
    faces = [[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for i in range(major) for j in range(minor)]
    return np.array(V), faces


SAMPLES = {"cube": cube, "prism": prism, "octahedron": octahedron, "uvsphere": uvsphere,
           "cylinder": cylinder, "torus": torus}


def obj_text(V: np.ndarray, faces: list, comment: str = "") -> str:
    """Wavefront OBJ with the polygons as given; coordinates rounded to float32 and written so
    that they read back exactly."""
    lines = [f"# {line}" for line in comment.splitlines()]
    V32 = np.asarray(V, np.float32)
    lines += ["v " + " ".join(format(float(c), ".9g") for c in v) for v in V32]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def sample_text(name: str) -> str:
    V, faces = SAMPLES[name]()
    doc = (SAMPLES[name].__doc__ or name).split("\n")[0].strip()
    return obj_text(V, faces, f"shadelab sample mesh `{name}` (shadelab.meshes.{SAMPLES[name].__name__}): {doc}")
