"""The sample meshes shipped in the package (sample:NAME), made here and written as OBJ."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np


def sample_dir() -> Path:
    return Path(__file__).resolve().parent / "samples"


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
