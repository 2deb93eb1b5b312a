"""The chapter's geometry: gluSphere, the floor quad, the axes ejes(), the shadow matrix.

Meshes are plain arrays (positions, normals, triangle or line indices) in the order the
chapter's immediate-mode calls emit them. `Mesh.to_trimesh()` gives the trimesh view
(imported lazily: trimesh costs ~0.5 s at start-up and a render does not need it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import trimesh

f32 = np.float32


@dataclass(frozen=True, eq=False)  # compared and hashed by identity: backends cache GPU buffers per mesh
class Mesh:
    positions: np.ndarray            # (V, 3) float32, object space, emission order
    normals: np.ndarray | None       # (V, 3) float32, or None: the draw uses the current normal
    indices: np.ndarray              # (T, 3) triangles or (S, 2) line segments, uint32
    primitive: str = "triangles"     # "triangles" | "lines"
    last_normal: np.ndarray | None = None  # the current normal GL holds after the mesh is drawn
    name: str = ""
    meta: dict = field(default_factory=dict)

    def to_trimesh(self) -> trimesh.Trimesh:
        import trimesh

        if self.primitive != "triangles":
            raise ValueError("only triangle meshes have a trimesh view")
        return trimesh.Trimesh(vertices=self.positions.astype(np.float64), faces=self.indices,
                               vertex_normals=None if self.normals is None else self.normals,
                               process=False)


# ---------------------------------------------------------------------------------------
# gluSphere (SGI GLU src/libutil/quad.c, GLU_FILL, GLU_SMOOTH, GLU_OUTSIDE, no texture)
# ---------------------------------------------------------------------------------------

def _glu_caches(radius: float, slices: int, stacks: int):
    """quad.c's float caches. `angle` is a GLfloat, sin/cos run in double, results stored float."""
    i = np.arange(slices)
    angle_a = (2 * math.pi * i / slices).astype(np.float32).astype(np.float64)
    sin_a = np.empty(slices + 1, np.float32)
    cos_a = np.empty(slices + 1, np.float32)
    sin_a[:slices] = np.sin(angle_a)
    cos_a[:slices] = np.cos(angle_a)
    sin_a[slices], cos_a[slices] = sin_a[0], cos_a[0]          # the seam repeats i = 0
    j = np.arange(stacks + 1)
    angle_b = (math.pi * j / stacks).astype(np.float32).astype(np.float64)
    sin_2b = np.sin(angle_b).astype(np.float32)                   # normal caches
    cos_2b = np.cos(angle_b).astype(np.float32)
    sin_1b = (radius * np.sin(angle_b)).astype(np.float32)        # vertex caches
    cos_1b = (radius * np.cos(angle_b)).astype(np.float32)
    sin_1b[0] = 0                                                 # "make sure it comes to a point"
    sin_1b[stacks] = 0
    return sin_a, cos_a, sin_2b, cos_2b, sin_1b, cos_1b


def glu_sphere(radius: float, slices: int = 50, stacks: int = 50) -> Mesh:
    """gluSphere's vertices, normals and order: top fan, bottom fan, then the quad strips.

    Pole axis z, north pole (+r) first, slice 0 along +y. Each GL_QUAD_STRIP quad
    (v2k, v2k+1, v2k+3, v2k+2) is split as Mesa's draw module splits it (draw_decompose_tmp.h:
    (v2k+2, v2k, v2k+3) and (v2k, v2k+1, v2k+3)), so the last vertex of each triangle is the
    GL provoking vertex (for GL_FLAT) and Gouraud interpolates across the same diagonal.
    """
    if slices < 3 or stacks < 2:
        raise ValueError("gluSphere needs at least 3 slices and 2 stacks")
    sa, ca, s2b, c2b, s1b, c1b = _glu_caches(radius, slices, stacks)
    pos, nrm, tris = [], [], []

    def ring(j):  # the slices+1 vertices of stack row j, i = 0..slices
        return (np.stack([s1b[j] * sa, s1b[j] * ca, np.full_like(sa, c1b[j])], 1),
                np.stack([sa * s2b[j], ca * s2b[j], np.full_like(sa, c2b[j])], 1))

    def emit(p, n):
        start = sum(len(x) for x in pos)
        pos.append(np.asarray(p, np.float32).reshape(-1, 3))
        nrm.append(np.asarray(n, np.float32).reshape(-1, 3))
        return start

    def fan(apex_index, first, count):  # GL_TRIANGLE_FAN -> (apex, r_k, r_k+1)
        k = np.arange(count - 1)
        tris.append(np.stack([np.full_like(k, apex_index), first + k, first + k + 1], 1))

    # Top fan: apex normal (sin2a[0]*sin2b[0], cos2a[0]*sin2b[0], cos2b[0]), ring j = 1 for i = slices..0.
    apex = emit([0, 0, radius], [sa[0] * s2b[0], ca[0] * s2b[0], c2b[0]])
    p, n = ring(1)
    fan(apex, emit(p[::-1], n[::-1]), slices + 1)
    # Bottom fan: GLU indexes sinCache2a with `stacks` (an off-by-one); sinCache2a is
    # defined up to `slices`, so for stacks > slices GLU reads an uninitialised entry; we use 0.
    k = stacks if stacks <= slices else None
    a_s, a_c = (sa[k], ca[k]) if k is not None else (f32(0), f32(1))
    apex = emit([0, 0, -radius], [a_s * s2b[stacks], a_c * s2b[stacks], c2b[stacks]])
    p, n = ring(stacks - 1)
    fan(apex, emit(p, n), slices + 1)
    # Quad strips j = 1 .. stacks-2: (high j+1, low j) pairs for i = 0..slices.
    for j in range(1, stacks - 1):
        ph, nh = ring(j + 1)
        pl, nl = ring(j)
        start = emit(np.stack([ph, pl], 1), np.stack([nh, nl], 1))
        v = start + 2 * np.arange(slices)  # v = index of v2k
        tris.append(np.stack([v + 2, v, v + 3], 1))
        tris.append(np.stack([v, v + 1, v + 3], 1))
    positions = np.concatenate(pos)
    normals = np.concatenate(nrm)
    faces = _interleave_strip_triangles(tris, slices, stacks)
    return Mesh(positions, normals, faces.astype(np.uint32), "triangles",
                last_normal=normals[-1].copy(), name=f"gluSphere({radius:g}, {slices}, {stacks})",
                meta={"radius": radius, "slices": slices, "stacks": stacks})


def _interleave_strip_triangles(tris, slices, stacks):
    """Fans first; each strip's two triangles per quad in emission order (quad by quad)."""
    out = [tris[0], tris[1]]
    for s in range(stacks - 2):
        a, b = tris[2 + 2 * s], tris[3 + 2 * s]
        out.append(np.stack([a, b], 1).reshape(-1, 3))
    return np.concatenate(out)


# ---------------------------------------------------------------------------------------
# The floor (the shadow demo) and the axes ejes(), from the chapter's listings
# ---------------------------------------------------------------------------------------

def floor_quad(height: float, size: float, split: str = "fan", normal: tuple = (0.0, 1.0, 0.0)) -> Mesh:
    """The shadow demo's floor, as its listing draws it:

        glBegin(GL_QUADS); glColor3f(0, 0, 1); glNormal3fv(floor_normal);
        glVertex3f(-S, H, -S); glVertex3f(S, H, -S); glVertex3f(S, H, S); glVertex3f(-S, H, S);

    (S = SIZEFLOOR, H = HEIGHTFLOOR.) Seen from +y the vertices run clockwise; nothing culls, and
    one-sided lighting uses floor_normal whichever way the quad faces. Which diagonal Mesa splits a
    GL_QUADS quad along depends on the path the primitive takes through llvmpipe's draw module
    (measured against real fixed-function GL, tests/test_equivalence.py): unclipped and smooth-shaded
    it is the fan (v0, v1, v2), (v0, v2, v3) (split="fan"); when a vertex lies outside the view
    volume, or under GL_FLAT, it goes through the draw pipeline, which splits (v0, v1, v3),
    (v1, v2, v3) and keeps v3, the quad's provoking vertex, last (split="pipeline"). Gouraud
    interpolates across it.
    """
    return floor_grid(height, size, 1, [split])


def floor_grid(height: float, size: float, n: int, splits: list[str], normal=(0.0, 1.0, 0.0)) -> Mesh:
    """The floor as n x n GL_QUADS in one glBegin, row by row (x first, then z), each quad's
    corners in the listing's order (x0, z0) (x1, z0) (x1, z1) (x0, z1); n = 1 is the listing's own
    quad. splits[k] is quad k's diagonal ("fan" or "pipeline", see floor_quad); one entry applies
    to every quad."""
    edges = np.linspace(-size, size, n + 1).astype(np.float32)
    edges[0], edges[-1] = np.float32(-size), np.float32(size)
    quads = []
    for j in range(n):
        for i in range(n):
            x0, x1, z0, z1 = edges[i], edges[i + 1], edges[j], edges[j + 1]
            quads.append([[x0, height, z0], [x1, height, z0], [x1, height, z1], [x0, height, z1]])
    p = np.array(quads, np.float32).reshape(-1, 3)
    nrm = np.tile(np.array(normal, np.float32), (len(p), 1))
    table = {"fan": [[0, 1, 2], [0, 2, 3]], "pipeline": [[0, 1, 3], [1, 2, 3]]}
    splits = splits * (n * n) if len(splits) == 1 else splits
    faces = np.concatenate([np.array(table[sp]) + 4 * k for k, sp in enumerate(splits)])
    return Mesh(p, nrm, faces.astype(np.uint32), "triangles", last_normal=nrm[-1].copy(), name="floor",
                meta={"subdivisions": n})


# ejes(), as the listing draws it: three GL_LINES from +5 to -5 (the order decides which end the
# line rasteriser starts from), then three GL_TRIANGLES arrowheads, 0.3 long and 0.2 wide, at +x,
# +y and -z. Neither glBegin has a glNormal: lit, they take the current normal.
AXIS_LINES = ((5.0, 0.0, 0.0), (-5.0, 0.0, 0.0),
              (0.0, 5.0, 0.0), (0.0, -5.0, 0.0),
              (0.0, 0.0, 5.0), (0.0, 0.0, -5.0))
ARROWHEADS = ((5.0, 0.0, 0.0), (4.7, 0.1, 0.0), (4.7, -0.1, 0.0),
              (0.0, 5.0, 0.0), (-0.1, 4.7, 0.0), (0.1, 4.7, 0.0),
              (0.0, 0.0, -5.0), (0.0, 0.1, -4.7), (0.0, -0.1, -4.7))


def axes_lines() -> Mesh:
    """ejes(), part 1: the x, y and z axes as GL_LINES, each from +5 to -5, no normals."""
    p = np.array(AXIS_LINES, np.float32)
    return Mesh(p, None, np.arange(6, dtype=np.uint32).reshape(3, 2), "lines", name="axes")


def axes_arrowheads() -> Mesh:
    """ejes(), part 2: the GL_TRIANGLES arrowheads at +x, +y and -z, no normals."""
    p = np.array(ARROWHEADS, np.float32)
    return Mesh(p, None, np.arange(9, dtype=np.uint32).reshape(3, 3), "triangles", name="arrowheads")


# ---------------------------------------------------------------------------------------
# The planar projected shadow (Kilgard's shadowMatrix, the chapter's myShadowMatrix)
# ---------------------------------------------------------------------------------------

def shadow_matrix(plane: tuple | np.ndarray, light: tuple | np.ndarray) -> np.ndarray:
    """M = (P.L) I - L P^T, in float32 as myShadowMatrix computes it.

    plane P = (a, b, c, d) with a x + b y + c z + d = 0; light L = (x, y, z, w).
    Returned as a [row, col] matrix; the chapter's GLfloat shadowMat[4][4] is its transpose
    in memory (column-major) and is passed to glMultMatrixf.
    """
    P = np.asarray(plane, np.float32)
    L = np.asarray(light, np.float32)
    dot = f32(f32(f32(f32(P[0] * L[0]) + f32(P[1] * L[1])) + f32(P[2] * L[2])) + f32(P[3] * L[3]))
    m = np.empty((4, 4), np.float32)
    for r in range(4):
        for c in range(4):
            m[r, c] = (dot if r == c else f32(0)) - f32(L[r] * P[c])
    return m
