"""Mesh files: reading them through trimesh, the chapter's vertex normals and the other rules,
the [mesh] table, rendering a mesh file directly, bad input, and the backends on meshes that
are open or non-manifold."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from shadelab import meshes
from shadelab.cli.main import main

from helpers import agreement, read_png, render, run_cli


def sample(name: str) -> str:
    return str(meshes.sample_dir() / f"{name}.obj")


def write(path, text: str) -> str:
    path.write_text(text)
    return str(path)


def corner_normals(mesh) -> dict:
    """{position: set of normals} of a drawn mesh, rounded for comparison."""
    out: dict = {}
    for p, n in zip(mesh.positions, mesh.normals):
        out.setdefault(tuple(np.round(p, 6)), set()).add(tuple(np.round(n, 5)))
    return out


# ------------------------------------------------------------------------------ samples

@pytest.mark.parametrize("name", meshes.SAMPLES)
def test_shipped_samples_are_what_the_code_makes(name):
    assert (meshes.sample_dir() / f"{name}.obj").read_text() == meshes.sample_text(name)


@pytest.mark.parametrize("name", meshes.SAMPLES)
def test_samples_are_closed_and_face_outwards(name):
    import trimesh
    V, faces = meshes.SAMPLES[name]()
    polys = meshes.read(sample(name))
    tm = trimesh.Trimesh(polys.positions, polys.triangles, process=False)
    assert tm.is_watertight and tm.is_winding_consistent and tm.volume > 0, name
    assert polys.polygon_count == len(faces) and polys.skipped == 0


# ----------------------------------------------------------------------- the chapter's rule

def test_chapter_normals_of_the_cube_point_to_its_corners():
    mesh, cancelled = meshes.vertex_normals(meshes.read(sample("cube")), "chapter")
    assert cancelled == 0 and len(mesh.positions) == 8
    expected = mesh.positions / np.linalg.norm(mesh.positions, axis=1, keepdims=True)
    assert np.allclose(mesh.normals, expected, atol=1e-7)


def test_a_quad_counts_once_however_it_is_triangulated(tmp_path):
    """The cube as six OBJ quads, and as an STL triangle soup split along the other diagonals:
    the facets are the same six polygons and the chapter's normals the same. Averaged per
    triangle (trimesh.geometry.mean_vertex_normals) they would not be."""
    import trimesh
    V, faces = meshes.cube()
    other = [[f[1], f[2], f[3]] for f in faces] + [[f[1], f[3], f[0]] for f in faces]
    soup = trimesh.Trimesh(V[np.array(other)].reshape(-1, 3), np.arange(36).reshape(-1, 3), process=False)
    soup.export(tmp_path / "cube.stl")
    quads = meshes.read(sample("cube"))
    tris = meshes.read(tmp_path / "cube.stl")
    assert quads.polygon_count == tris.polygon_count == 6
    a, _ = meshes.vertex_normals(quads, "chapter")
    b, _ = meshes.vertex_normals(tris, "chapter")
    assert corner_normals(a) == corner_normals(b)
    per_triangle = trimesh.geometry.mean_vertex_normals(len(tris.positions), tris.triangles,
                                                        tris.N[tris.polygon])
    per_triangle /= np.linalg.norm(per_triangle, axis=1, keepdims=True)
    corner = tris.positions / np.linalg.norm(tris.positions, axis=1, keepdims=True)
    assert np.degrees(np.arccos(np.clip(np.sum(per_triangle * corner, 1), -1, 1))).max() > 5


def test_chapter_normals_are_the_unweighted_sum_over_polygons():
    """N_v = sum N_k / |sum N_k| (5.3), written out by hand for the prism's six vertices."""
    V, faces = meshes.prism()
    N_k = []
    for f in faces:
        n = np.cross(V[f[1]] - V[f[0]], V[f[2]] - V[f[0]])
        N_k.append(n / np.linalg.norm(n))
    mesh, _ = meshes.vertex_normals(meshes.read(sample("prism")), "chapter")
    for p, n in zip(mesh.positions, mesh.normals):
        k = int(np.argmin(np.linalg.norm(V - p, axis=1)))
        s = sum(N_k[i] for i, f in enumerate(faces) if k in f)
        assert np.allclose(n, s / np.linalg.norm(s), atol=1e-7)


def test_angle_rule_is_trimeshs_weighting():
    """On a triangle mesh whose facets are its triangles the angle rule is trimesh's own
    Trimesh.vertex_normals (angle-weighted)."""
    import trimesh
    ico = trimesh.creation.icosphere(subdivisions=1)
    polys = meshes.polygons_from_triangles("ico", ico.vertices, ico.faces)
    assert polys.polygon_count == len(ico.faces)
    mesh, _ = meshes.vertex_normals(polys, "angle")
    expected = trimesh.Trimesh(polys.positions.astype(np.float64), polys.triangles, process=False).vertex_normals
    got = {tuple(np.round(p, 6)): n for p, n in zip(mesh.positions, mesh.normals)}
    for p, n in zip(polys.positions, expected):
        assert np.allclose(got[tuple(np.round(p, 6))], n, atol=1e-6)


def test_the_rules_differ_where_polygons_differ():
    polys = meshes.read(sample("prism"))
    normals = {rule: corner_normals(meshes.vertex_normals(polys, rule)[0]) for rule in ("chapter", "angle", "area")}
    assert normals["chapter"] != normals["angle"] != normals["area"] != normals["chapter"]


def test_face_normals_split_every_vertex_per_polygon():
    polys = meshes.read(sample("prism"))
    mesh, _ = meshes.vertex_normals(polys, "face")
    assert len(mesh.positions) == 3 + 3 + 4 * 3
    for tri, k in zip(mesh.indices, polys.polygon):
        assert np.allclose(mesh.normals[tri], polys.N[k], atol=1e-7)


def test_crease_splits_the_cylinders_rims_and_keeps_its_side_smooth():
    polys = meshes.read(sample("cylinder"))
    smooth, _ = meshes.vertex_normals(polys, "chapter")
    creased, _ = meshes.vertex_normals(polys, "chapter", crease=30.0)
    assert len(smooth.positions) == 32 and len(creased.positions) == 64
    ny = np.abs(creased.normals[:, 1])
    assert np.count_nonzero(np.isclose(ny, 1.0)) == 32           # the caps' vertices: straight up/down
    assert np.count_nonzero(np.isclose(ny, 0.0, atol=1e-7)) == 32  # the side's: horizontal, averaged
    # averaged, a rim vertex takes its cap's normal once and its two side quads' (each 11.25 degrees
    # off the radius), unweighted: N_y = 1 / |(1, 2 cos 11.25)|
    assert np.allclose(np.abs(smooth.normals[:, 1]), 1 / math.hypot(1, 2 * math.cos(math.pi / 16)), atol=1e-6)
    # a crease above the rims' 90 degrees smooths them again
    assert len(meshes.vertex_normals(polys, "chapter", crease=95.0)[0].positions) == 32


def test_crease_figures_per_weighting():
    """The mesh-creases figures: averaged across the cube's hard edges every rule is far from
    its true face shading; split at a 30 degree crease every rule is exact."""
    rows = meshes.crease_figures(meshes.read(sample("cube")))
    for rule in ("chapter", "angle", "area"):
        assert rows[rule]["max_normal_angle_deg"] == pytest.approx(54.7356, abs=1e-3)
        assert rows[rule]["share_over_2_255"] > 0.5
        creased = rows[f"{rule}+crease30"]
        assert creased["max_normal_angle_deg"] < 1e-3 and creased["max_dNL"] < 1e-6
    prism = meshes.crease_figures(meshes.read(sample("prism")))
    assert prism["chapter"]["mean_dNL"] != prism["angle"]["mean_dNL"] != prism["area"]["mean_dNL"]


# ------------------------------------------------------------------------ file formats

def test_draw_order_is_the_files_polygons_as_fans():
    """Each polygon a fan (v0, v_i, v_i+1) from its first vertex, in file order: what the literal
    run draws. trimesh splits a quad (p0, p1, p2), (p2, p3, p0) and puts an all-quad file's second
    halves after all the first halves; shadelab puts them back."""
    for name in ("cube", "prism", "cylinder", "torus"):
        V, faces = meshes.SAMPLES[name]()
        V = V.astype(np.float32)
        expected = np.array([[V[f[0]], V[f[i]], V[f[i + 1]]] for f in faces for i in range(1, len(f) - 1)])
        mesh, _ = meshes.vertex_normals(meshes.read(sample(name)), "chapter")
        assert np.array_equal(mesh.positions[mesh.indices], expected), name


OFF_PRISM = "OFF\n6 5 0\n" + "\n".join(" ".join(map(str, v)) for v in meshes.prism()[0]) + "\n" + \
    "\n".join(f"{len(f)} " + " ".join(map(str, f)) for f in meshes.prism()[1]) + "\n"


def ply_text(V, faces, normals=None) -> str:
    head = ["ply", "format ascii 1.0", f"element vertex {len(V)}", "property float x", "property float y",
            "property float z"]
    if normals is not None:
        head += ["property float nx", "property float ny", "property float nz"]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    rows = [" ".join(map(str, list(v) + ([] if normals is None else list(n))))
            for v, n in zip(V, normals if normals is not None else V)]
    return "\n".join(head + rows + [f"{len(f)} " + " ".join(map(str, f)) for f in faces]) + "\n"


def test_every_format_gives_the_same_chapter_normals(tmp_path):
    import trimesh
    V, faces = meshes.prism()
    files = {"obj": sample("prism"), "off": write(tmp_path / "p.off", OFF_PRISM),
             "ply": write(tmp_path / "p.ply", ply_text(V, faces))}
    tm = trimesh.Trimesh(V, [t for f in faces for t in ([f] if len(f) == 3 else [f[:3], [f[0], f[2], f[3]]])],
                         process=False)
    for ext in ("stl", "glb", "gltf"):
        tm.export(tmp_path / f"p.{ext}")
        files[ext] = str(tmp_path / f"p.{ext}")
    want = corner_normals(meshes.vertex_normals(meshes.read(files["obj"]), "chapter")[0])
    for ext, path in files.items():
        polys = meshes.read(path)
        assert polys.polygon_count == 5, ext
        assert corner_normals(meshes.vertex_normals(polys, "chapter")[0]) == want, ext


def test_file_normals_from_obj_ply_and_glb(tmp_path):
    import trimesh
    V, faces = meshes.octahedron()
    N = V * np.array([1.0, 0.5, 0.25])          # deliberately not the geometric normals
    obj = "".join(f"v {x} {y} {z}\n" for x, y, z in V) + "".join(f"vn {x} {y} {z}\n" for x, y, z in N)
    obj += "".join("f " + " ".join(f"{i + 1}//{i + 1}" for i in f) + "\n" for f in faces)
    paths = [write(tmp_path / "o.obj", obj), write(tmp_path / "o.ply", ply_text(V, faces, N))]
    trimesh.Trimesh(V, faces, vertex_normals=N, process=False).export(tmp_path / "o.glb", include_normals=True)
    paths.append(str(tmp_path / "o.glb"))
    for path in paths:
        mesh, _ = meshes.vertex_normals(meshes.read(path), "file")
        for p, n in zip(mesh.positions, mesh.normals):
            k = int(np.argmin(np.linalg.norm(V - p, axis=1)))
            want = N[k] / np.linalg.norm(N[k]) if path.endswith(".glb") else N[k]   # glTF's are unit
            assert np.allclose(n, want, atol=1e-6), path


def test_fit_centres_and_scales_to_the_unit_sphere():
    loaded = meshes.load(sample("prism"), fit=True)
    P = loaded.mesh.positions.astype(np.float64)
    assert np.isclose(np.linalg.norm(P, axis=1).max(), 1.0, atol=1e-6)
    assert np.allclose((P.min(0) + P.max(0)) / 2, 0, atol=1e-6)


# ------------------------------------------------------------------- scenes and the CLI

MESH_SCENE = '[mesh]\npath = "{path}"\n{extra}'


def test_mesh_table_path_is_relative_to_the_scene_file(tmp_path, monkeypatch):
    d = tmp_path / "scenes"
    d.mkdir()
    (d / "models").mkdir()
    (d / "models" / "p.obj").write_text(meshes.sample_text("prism"))
    toml = write(d / "s.toml", MESH_SCENE.format(path="models/p.obj", extra='normals = "face"\n'))
    monkeypatch.chdir(tmp_path)
    assert main(["render", toml, "-o", str(tmp_path / "o.png"), "--size", "64x64"]) == 0
    assert read_png(tmp_path / "o.png").shape == (64, 64, 3)


@pytest.mark.process
def test_render_a_mesh_file_directly(tmp_path):
    """`shadelab render model.obj`: the sphere scene's camera and light, the mesh in the unit
    sphere, every render flag applying; the default output is named after the file."""
    (tmp_path / "model.obj").write_text(meshes.sample_text("torus"))
    r = run_cli("render", "model.obj", "--size", "96x96", "--angle", "30", "--shading", "flat",
                "--no-axes", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    img = read_png(tmp_path / "model.png")
    assert img.shape == (96, 96, 3) and np.count_nonzero(img[..., 0]) > 500


def test_render_a_sample_by_name_with_the_mesh_flags(tmp_path):
    out = tmp_path / "c.png"
    assert main(["render", "sample:cylinder", "--normals", "angle", "--crease", "30", "--size", "64x64",
                 "-o", str(out)]) == 0
    assert out.exists()


def test_check_works_on_mesh_scenes(tmp_path, capsys):
    toml = write(tmp_path / "m.toml", MESH_SCENE.format(path=sample("torus"), extra="[floor]\n[shadow]\n"))
    assert main(["check", toml, "--size", "128x128", "--backends", "gl,numpy"]) == 0
    out = capsys.readouterr().out
    assert "within 1/255" in out or "within1" in out, out


BAD_MESH_SCENES = {
    "mesh-and-sphere": '[sphere]\nradius = 1.0\n[mesh]\npath = "{cube}"\n',
    "no-path": "[mesh]\nnormals = \"chapter\"\n",
    "missing": '[mesh]\npath = "nowhere.obj"\n',
    "unknown-key": '[mesh]\npath = "{cube}"\nsmooth = true\n',
    "bad-normals": '[mesh]\npath = "{cube}"\nnormals = "gouraud"\n',
    "crease-range": '[mesh]\npath = "{cube}"\ncrease = 200\n',
    "crease-with-face": '[mesh]\npath = "{cube}"\nnormals = "face"\ncrease = 30\n',
    "zero-scale": '[mesh]\npath = "{cube}"\nscale = 0\n',
    "unknown-format": '[mesh]\npath = "{tmp}/m.3ds"\n',
    "unknown-sample": '[mesh]\npath = "sample:teapot"\n',
}


@pytest.mark.parametrize("name", BAD_MESH_SCENES)
def test_bad_mesh_tables(tmp_path, capsys, name):
    (tmp_path / "m.3ds").write_text("x")
    toml = write(tmp_path / f"{name}.toml", BAD_MESH_SCENES[name].format(cube=sample("cube"), tmp=tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    assert main(["render", toml, "-o", str(out / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert list(out.iterdir()) == []


BAD_FILES = {
    "empty.obj": "",
    "blank.obj": "# nothing\n\n",
    "lines-only.obj": "v 0 0 0\nv 1 0 0\nl 1 2\n",
    "points.ply": "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n0 0 0\n",
    "nan.obj": "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n",
    "inf.off": "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n",
    "truncated.ply": "ply\nformat ascii 1.0\nelement vertex 2\n",
    "garbage.stl": bytes(range(256)) * 3,
    "garbage.glb": b"glTF\x02\x00\x00\x00garbage",
    "all-degenerate.obj": "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    "bad-index.off": "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
}


@pytest.mark.parametrize("name", BAD_FILES)
def test_bad_mesh_files_exit_2_with_one_line(tmp_path, capsys, name):
    content = BAD_FILES[name]
    p = tmp_path / name
    p.write_bytes(content) if isinstance(content, bytes) else p.write_text(content)
    out = tmp_path / "out"
    out.mkdir()
    assert main(["render", str(p), "-o", str(out / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert "Traceback" not in err and list(out.iterdir()) == []


def test_unreadable_and_missing_and_directory(tmp_path, capsys):
    for path in (tmp_path / "missing.obj", tmp_path / "dir.obj"):
        if path.name == "dir.obj":
            path.mkdir()
        assert main(["render", str(path), "-o", str(tmp_path / "o.png")]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and str(path) in err, err
    assert not (tmp_path / "o.png").exists()


def test_too_many_triangles(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(meshes.reader, "MAX_TRIANGLES", 100)
    (tmp_path / "t.obj").write_text(meshes.sample_text("torus"))     # 576 triangles
    assert main(["render", str(tmp_path / "t.obj"), "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == f"shadelab: error: mesh file {tmp_path / 't.obj'} holds 576 triangles, more than 100"
    assert not (tmp_path / "o.png").exists()


def test_file_normals_missing(tmp_path, capsys):
    toml = write(tmp_path / "f.toml", MESH_SCENE.format(path=sample("cube"), extra='normals = "file"\n'))
    assert main(["render", toml, "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "holds no vertex normals" in err, err
    assert not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("args", [
    ["render", "sphere", "--normals", "angle"],
    ["render", "sphere", "--crease", "30"],
    ["render", "sample:cube", "--crease", "181"],
    ["render", "sample:cube", "--normals", "face", "--crease", "30"],
    ["render", "sample:cube", "--backend", "analytic"],
])
def test_bad_mesh_flags(tmp_path, capsys, args):
    assert main(args + ["-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert not (tmp_path / "o.png").exists()


@pytest.mark.process
def test_auto_on_a_mesh_leaves_the_mesh_and_sizes_the_marker(tmp_path):
    """--tessellation auto on a mesh: the mesh is drawn as its file has it; the marker gets its own."""
    r = run_cli("render", "sample:cube", "--tessellation", "auto", "--light", "1.5,1.5,1.5", "--size", "128x128",
                "-o", tmp_path / "a.png")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("tessellation (marker ") and "x" in r.stdout, r.stdout


@pytest.mark.process
def test_degenerate_faces_are_skipped_and_counted_in_one_warning(tmp_path):
    V, faces = meshes.octahedron()
    text = meshes.obj_text(np.vstack([V, [[2, 0, 0], [3, 0, 0]]]), faces + [[0, 6, 7], [6, 7, 0], [1, 1, 2]])
    (tmp_path / "d.obj").write_text(text)
    r = run_cli("render", "d.obj", "--size", "64x64", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr.splitlines() == [f"shadelab: warning: mesh-degenerate: {tmp_path / 'd.obj'}: "
                                     "skipped 3 degenerate (zero-area) triangles"], r.stderr
    assert (tmp_path / "d.png").exists()


@pytest.mark.process
def test_trimesh_is_not_imported_to_render_the_sphere(tmp_path):
    code = ("import sys\nfrom shadelab.cli.main import main\n"
            f"main(['render', 'sphere', '--size', '32x32', '-o', {str(tmp_path / 's.png')!r}])\n"
            "print('trimesh' in sys.modules, 'scipy' in sys.modules)\n"
            f"main(['render', 'sample:cube', '--size', '32x32', '-o', {str(tmp_path / 'c.png')!r}])\n"
            "print('trimesh' in sys.modules)\n")
    import subprocess
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False", "False", "True"]


# --------------------------------------------------------------- backends on odd meshes

OPEN_BOX = meshes.obj_text(*(lambda V, f: (V, f[:3] + f[4:]))(*meshes.cube()))   # no +y face
NON_MANIFOLD = ("v 0 0 0\nv 0 1 0\nv 1 0 0\nv 1 1 0\nv -0.7 0 0.7\nv -0.7 1 0.7\nv -0.7 0 -0.7\nv -0.7 1 -0.7\n"
                "f 1 3 4 2\nf 1 2 6 5\nf 1 7 8 2\n")                    # three quads on one edge


@pytest.mark.parametrize("text,kw", [(OPEN_BOX, dict(angle=0.0)), (OPEN_BOX, dict(angle=40.0)),
                                     (NON_MANIFOLD, dict(angle=25.0))], ids=["open", "open-40", "non-manifold"])
def test_open_and_non_manifold_meshes_draw_as_gl_draws_them(tmp_path, text, kw):
    """One-sided lighting: seen from the back, a polygon is lit with its front normal, which
    faces away from the light there, so its back shows the ambient colour (as the witness,
    real fixed-function GL, shows it)."""
    path = write(tmp_path / "m.obj", text)
    legacy = render(path, backend="legacy", width=128, height=128, **kw)
    for backend in ("gl", "numpy"):
        a = agreement(render(path, backend=backend, width=128, height=128, **kw), legacy)
        assert a["within1"] >= 0.999 and a["max"] <= 3, (backend, a)
    # the box's inside, seen through the open top, holds pixels of exactly the ambient colour:
    # (Ia_model + Ia_light) Ka = (0.2 + 0.3) * red
    if text == OPEN_BOX and kw["angle"] == 0.0:
        red = legacy[..., 0][(legacy[..., 1] == 0) & (legacy[..., 0] > 0)]
        assert np.count_nonzero(np.abs(red.astype(int) - 128) <= 1) > 50


@pytest.mark.parametrize("shading", ["flat", "phong"])
def test_gl_equals_legacy_and_numpy_on_the_samples(shading):
    """Beyond the literal run: every sample, flat shading (the provoking vertex: the fan's last),
    and phong against numpy (legacy has no phong)."""
    for name in ("uvsphere", "cylinder", "torus"):
        gl = render(f"sample:{name}", backend="gl", width=128, height=128, shading=shading, angle=30.0)
        others = ("legacy", "numpy") if shading == "flat" else ("numpy",)
        for backend in others:
            a = agreement(render(f"sample:{name}", backend=backend, width=128, height=128, shading=shading,
                                 angle=30.0), gl)
            assert a["within1"] >= 0.999 and a["max"] <= 3, (name, backend, a)


def test_pyrender_covers_what_gl_covers():
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides
    frame = build_frame(with_overrides(load_scene("sample:torus"), width=128, height=128, axes=False,
                                       marker=False, angle=30.0))
    gl = get_backend("gl").render(frame).to_uint8()[..., :3]
    theirs = get_backend("pyrender").render(frame)
    covered_gl = np.any(gl > 0, axis=-1)
    covered_theirs = theirs.depth < 1.0
    assert covered_gl.sum() > 1000
    assert (covered_gl != covered_theirs).sum() <= 0.002 * covered_gl.size


def test_mesh_shadow_falls_on_the_floor(tmp_path):
    toml = write(tmp_path / "s.toml", '[camera]\neye = [2.0, 6.0, 12.0]\n[light0]\nposition = [5.0, 5.0, 5.0, 1.0]\n'
                 f'[mesh]\npath = "{sample("cube")}"\n[floor]\n[shadow]\n[toggles]\naxes = false\nmarker = false\n')
    with_shadow = render(toml, backend="gl", width=128, height=128)
    without = render(toml, backend="gl", width=128, height=128, shadow=False)
    blue_lost = (without[..., 2] > 0) & (with_shadow[..., 2] == 0) & (with_shadow[..., 0] == 0)
    assert blue_lost.sum() > 200          # floor pixels turned black by the cube's shadow


def test_the_bench_rows_of_the_weightings():
    from shadelab.bench import meshes as mesh_bench
    rows = mesh_bench.crease_rows(("cube", "cylinder"))
    assert [r["label"] for r in rows[:6]] == ["chapter", "angle", "area", "chapter+crease30", "angle+crease30",
                                              "area+crease30"]
    assert all(set(mesh_bench.CREASE_COLUMNS) <= set(r) for r in rows)
    cylinder = {r["label"]: r for r in rows if r["mesh"] == "cylinder"}
    # smoothing across the rims: each weighting rounds them differently, the crease stops it
    assert len({round(cylinder[k]["mean_dNL"], 6) for k in ("chapter", "angle", "area")}) == 3
    assert cylinder["chapter+crease30"]["mean_dNL"] < cylinder["chapter"]["mean_dNL"] / 3


def test_scenes_lists_the_samples(capsys):
    assert main(["scenes"]) == 0
    out = capsys.readouterr().out
    assert all(f"sample:{name}" in out for name in meshes.SAMPLES)


@pytest.mark.parametrize("light", [(2.0, 3.0, 4.0, 0.0), (-3.0, 1.0, 2.0, 1.0)], ids=["directional", "positional"])
def test_gl_equals_legacy_on_a_mesh_under_other_lights(light):
    """A directional light with the infinite viewer: fixed-function GL lights the mesh in object
    space (frame.lighting_space), as it does the sphere."""
    for name in ("prism", "torus"):
        kw = dict(width=128, height=128, angle=50.0, light_position=light)
        a = agreement(render(f"sample:{name}", backend="gl", **kw), render(f"sample:{name}", backend="legacy", **kw))
        assert a["within1"] >= 0.999 and a["max"] <= 3, (name, a)


def test_scale_translate_and_color(tmp_path):
    V, _ = meshes.cube()
    loaded = meshes.load(sample("cube"), scale=(2.0, 1.0, 0.5), translate=(0.5, 0.0, -1.0))
    got = {tuple(p) for p in loaded.mesh.positions.astype(np.float64)}
    assert got == {tuple(v) for v in V * (2.0, 1.0, 0.5) + (0.5, 0.0, -1.0)}
    # the normals are the scaled box's: its corners' face normals are still the axes
    assert np.allclose(np.abs(loaded.mesh.normals), 1 / math.sqrt(3), atol=1e-6)
    toml = write(tmp_path / "g.toml", MESH_SCENE.format(
        path=sample("cube"), extra="color = [0.0, 1.0, 0.0]\nscale = 0.5\n[toggles]\naxes = false\nmarker = false\n"))
    img = render(toml, backend="gl", width=64, height=64)
    assert img[..., 1].sum() > 0 and img[..., 0].sum() == 0 and img[..., 2].sum() == 0
