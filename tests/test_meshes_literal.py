"""Meshes against an independent fixed-function run: the test reads the OBJ file itself, computes
the chapter's vertex normals itself (5.3: N_v = sum N_k / |sum N_k| over the polygons k that
share the vertex, each polygon once) or each polygon's own normal, splits each polygon as a fan
from its first vertex, and hands the corners to tests/chapter/chapter.c, which draws them with
glBegin(GL_TRIANGLES) / glNormal3f / glVertex3f in the red sphere's place of the chapter's
listing. Nothing here calls shadelab's mesh code; shadelab reads the same file through its
[mesh] table and renders it with gl, legacy and numpy."""

import numpy as np
import pytest

from chapter import literal
from helpers import agreement, render

MESHES = ("cube", "prism", "octahedron")
ANGLES = (0.0, 35.0)
SIZE = 256


def parse_obj(text: str) -> tuple[np.ndarray, list]:
    V, polygons = [], []
    for line in text.splitlines():
        t = line.split()
        if t and t[0] == "v":
            V.append([float(x) for x in t[1:4]])
        elif t and t[0] == "f":
            polygons.append([int(x.split("/")[0]) - 1 for x in t[1:]])
    return np.array(V), polygons


def polygon_normal(V: np.ndarray, p: list) -> np.ndarray:
    n = np.cross(V[p[1]] - V[p[0]], V[p[2]] - V[p[0]])
    return n / np.linalg.norm(n)


def corners(V: np.ndarray, polygons: list, normals: str) -> np.ndarray:
    """(T, 3, 6): nx ny nz x y z of every triangle corner, polygons as fans in file order."""
    N_k = [polygon_normal(V, p) for p in polygons]
    N_v = np.zeros_like(V)
    for p, n in zip(polygons, N_k):
        for i in p:
            N_v[i] += n                                 # sum_k N_k
    N_v /= np.linalg.norm(N_v, axis=1, keepdims=True)   # / |sum_k N_k|
    out = []
    for p, n in zip(polygons, N_k):
        for i in range(1, len(p) - 1):
            out.append([[*(N_v[k] if normals == "chapter" else n), *V[k]] for k in (p[0], p[i], p[i + 1])])
    return np.array(out, np.float32)


SPHERE_TOML = """name = "literal-{mesh}"
[output]
size = [{size}, {size}]
[camera]
eye = {eye}
fovy = 45.0
near = 0.1
far = 100.0
[light0]
ambient = [0.3, 0.3, 0.3, 1.0]
diffuse = [0.7, 0.7, 0.7, 1.0]
position = [5.0, 5.0, 5.0, 1.0]
[mesh]
path = "{path}"
normals = "{normals}"
color = [1.0, 0.0, 0.0]
"""
SHADOW_TABLES = """[floor]
height = -1.5
size = 4.0
color = [0.0, 0.0, 1.0]
[shadow]
lift = 0.01
color = [0.0, 0.0, 0.0, 0.9]
"""


def sample_path(name: str):
    from shadelab.meshes.samples import sample_dir
    return sample_dir() / f"{name}.obj"


def scene_file(tmp_path, mesh: str, normals: str, shadow: bool = False):
    eye = "[2.0, 6.0, 12.0]" if shadow else "[3.0, 2.5, 6.0]"
    text = SPHERE_TOML.format(mesh=mesh, size=SIZE, eye=eye, path=sample_path(mesh), normals=normals)
    p = tmp_path / f"{mesh}-{normals}-{'shadow' if shadow else 'sphere'}.toml"
    p.write_text(text + (SHADOW_TABLES if shadow else ""))
    return str(p)


@pytest.fixture(scope="module")
def binary(tmp_path_factory):
    return literal.build(tmp_path_factory.mktemp("chapter"))


@pytest.fixture(scope="module")
def literal_runs(binary):
    runs = {}

    def get(mesh, normals, angle, scene="sphere"):
        key = (mesh, normals, angle, scene)
        if key not in runs:
            V, polygons = parse_obj(sample_path(mesh).read_text())
            runs[key] = literal.run(binary, scene, width=SIZE, height=SIZE, angle=angle,
                                    mesh=corners(V, polygons, normals))
        return runs[key]
    return get


@pytest.mark.process
@pytest.mark.parametrize("backend", ["gl", "legacy", "numpy"])
@pytest.mark.parametrize("angle", ANGLES)
@pytest.mark.parametrize("normals", ["chapter", "face"])
@pytest.mark.parametrize("mesh", MESHES)
def test_mesh_equals_the_literal_run(tmp_path, literal_runs, mesh, normals, angle, backend):
    """>= 99.9% of pixels within 1/255, none beyond 3/255 (axes and marker on: the axes are lit
    with the current normal the mesh's last vertex left). Measured: every pixel within 1/255 for
    all three backends; legacy gives the C program's bytes exactly."""
    ours = render(scene_file(tmp_path, mesh, normals), backend=backend, angle=angle)
    a = agreement(ours, literal_runs(mesh, normals, angle))
    print(f"{mesh} {normals} angle {angle:g} {backend}: within1 {a['within1']:.6f} max {a['max']}")
    assert a["within1"] >= 0.999 and a["max"] <= 3, a
    if backend == "legacy":
        assert a["max"] == 0, a   # vertex arrays and immediate mode, the same triangles: the same bytes


@pytest.mark.process
@pytest.mark.parametrize("backend", ["gl", "legacy", "numpy"])
def test_mesh_and_its_shadow_equal_the_literal_shadow_demo(tmp_path, literal_runs, backend):
    """The shadow demo with the prism in the sphere's place: the floor, the prism through
    myShadowMatrix, the axes."""
    ours = render(scene_file(tmp_path, "prism", "chapter", shadow=True), backend=backend, angle=20.0)
    a = agreement(ours, literal_runs("prism", "chapter", 20.0, scene="shadow"))
    assert a["within1"] >= 0.999 and a["max"] <= 3, a


def test_the_prism_is_where_per_polygon_and_per_triangle_averaging_differ():
    """The literal run's normals are the chapter's, not the average over triangles: on the
    prism the two differ (a quad's two triangles meet at two of its corners only)."""
    V, polygons = parse_obj(sample_path("prism").read_text())
    per_polygon = corners(V, polygons, "chapter")
    N = np.zeros_like(V)
    for p in polygons:
        for i in range(1, len(p) - 1):
            n = polygon_normal(V, [p[0], p[i], p[i + 1]])
            for k in (p[0], p[i], p[i + 1]):
                N[k] += n
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    index = {tuple(v): k for k, v in enumerate(V.astype(np.float32))}
    per_triangle = np.array([[N[index[tuple(c[3:])]] for c in tri] for tri in per_polygon])
    angle = np.degrees(np.arccos(np.clip(np.sum(per_triangle * per_polygon[..., :3], axis=-1), -1, 1)))
    assert angle.max() > 5.0, angle.max()


@pytest.mark.process
@pytest.mark.parametrize("mesh,other", [("prism", "angle"), ("prism", "area"), ("cube", "face"),
                                        ("octahedron", "face")])
def test_the_literal_run_tells_the_rules_apart(tmp_path, literal_runs, mesh, other):
    """The comparison above can fail: another rule's normals miss the chapter's literal run (on the
    regular octahedron area and angle weights are all equal, so only face differs there)."""
    ours = render(scene_file(tmp_path, mesh, other), backend="gl", angle=35.0)
    a = agreement(ours, literal_runs(mesh, "chapter", 35.0))
    print(f"{mesh} {other} against chapter: within1 {a['within1']:.4f} max {a['max']}")
    assert a["within1"] < 0.999 or a["max"] > 3, a
