"""Reading a mesh file into its polygons (trimesh), placing it, and the file checks.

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

import logging
import math
import os
import stat
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import UsageError
from shadelab.meshes.samples import SAMPLES, sample_dir
from shadelab.numbers import FLOAT32_TINY, MAX_COORDINATE

if TYPE_CHECKING:
    import trimesh

MESH_NORMALS = ("chapter", "angle", "area", "face", "file")    # [mesh] normals (shadelab.meshes.normals)
MESH_SUFFIXES = (".obj", ".ply", ".stl", ".off", ".glb", ".gltf")   # read through trimesh
SAMPLE_PREFIX = "sample:"                                       # sample:NAME, a mesh shipped in the package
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


# ---------------------------------------------------------------------------------------
# Reading a file (trimesh)
# ---------------------------------------------------------------------------------------

def _trimesh():
    """trimesh, imported where a mesh is read. Its loaders log warnings (some with tracebacks)
    and it installs no handler, so Python would print them on stderr: they go to a NullHandler
    unless the caller configured logging (a refused file is one line)."""

    import trimesh
    log = logging.getLogger("trimesh")
    if not log.handlers:
        log.addHandler(logging.NullHandler())
    return trimesh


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


class FolderFiles(Mapping):
    """The files a mesh file may name, as trimesh's loaders ask for them (a Mapping is a trimesh
    resolver: trimesh/resolvers.py, ResolverLike): a glTF's external buffers. A name resolves
    (symlinks too) inside the mesh file's own folder and names a regular file, or the load fails
    with the name: nothing outside the folder is read, and no FIFO or device is opened to block.
    Materials and textures (OBJ mtllib, glTF images, PLY TextureFile) are never asked for: every
    load passes skip_materials, as nothing drawn uses them."""

    def __init__(self, mesh_file: Path):
        self.folder = Path(mesh_file).resolve().parent

    def __getitem__(self, name: str) -> bytes:
        path = (self.folder / str(name).strip()).resolve()
        if not path.is_relative_to(self.folder):
            raise ValueError(f"it names the file {name!r}, outside its own folder")
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
        except OSError as e:
            raise ValueError(f"it names the file {name!r}: {e.strerror or e}") from None
        with os.fdopen(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise ValueError(f"it names the file {name!r}, which is not a regular file")
            return f.read()

    def __iter__(self) -> Iterator[str]:
        return iter(())           # the folder is not listed: only the names the file gives are read

    def __len__(self) -> int:
        return 0


def _one_line(text: str) -> str:
    """An error's text on one line of printable characters (a file's bytes may reach it)."""
    text = " ".join(text.split())
    return "".join(ch if ch.isprintable() else ascii(ch)[1:-1] for ch in text)


def _trimesh_parts(path: Path) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """The file's triangle meshes as trimesh reads them, order and vertices as in the file
    (process=False, maintain_order=True): (vertices, faces, the file's vertex normals or None)
    for each, a scene's node transforms applied (normals by the inverse transpose)."""
    trimesh = _trimesh()

    kwargs = {"process": False, "maintain_order": True, "skip_materials": True, "resolver": FolderFiles(path)}
    if path.suffix.lower() == ".obj":   # one mesh in file order, not regrouped by material
        kwargs.update(group_material=False)
    try:
        loaded = trimesh.load(str(path), **kwargs)
    except Exception as e:   # trimesh's loaders raise anything from ValueError to IndexError
        why = _one_line(str(e))[:200] or type(e).__name__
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
