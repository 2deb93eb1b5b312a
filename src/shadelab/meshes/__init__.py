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

The package: reader (files, polygons, placement), normals (5.3 and the crease figures), samples;
this module holds the cached load and names the package's API.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from shadelab.errors import UsageError
from shadelab.maths.geometry import Mesh
from shadelab.meshes.normals import crease_figures, vertex_normals
from shadelab.meshes.reader import (
    MAX_TRIANGLES,
    NORMALS,
    SAMPLE_PREFIX,
    SUFFIXES,
    Polygons,
    check_coordinates,
    check_path,
    moved,
    place,
    polygons_from_triangles,
    read,
    resolve,
)
from shadelab.meshes.samples import (
    SAMPLES,
    cube,
    cylinder,
    obj_text,
    octahedron,
    prism,
    sample_dir,
    sample_text,
    torus,
    uvsphere,
)

__all__ = ["MAX_TRIANGLES", "NORMALS", "SAMPLES", "SAMPLE_PREFIX", "SUFFIXES", "LoadedMesh", "Polygons",
           "check_coordinates", "check_path", "crease_figures", "cube", "cylinder", "load", "moved",
           "obj_text", "octahedron", "place", "polygons_from_triangles", "prism", "read", "resolve",
           "sample_dir", "sample_text", "torus", "uvsphere", "vertex_normals"]


@dataclass(frozen=True, eq=False)
class LoadedMesh:
    polygons: Polygons
    mesh: Mesh                     # what is drawn: positions, one normal per vertex, triangles
    rule: str
    crease: float | None
    warnings: tuple = field(default=())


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
