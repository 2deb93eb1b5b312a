"""Text from an input file (a scene, a mesh, a student's chunk, a reference manifest, a campaign's
JSON) is data: a name that becomes a file name is one plain path component, a file a scene names
stays in its folder, a mesh file opens nothing beyond its own buffers, and every string that
reaches a page is escaped. One test per place such text reaches the file system, a subprocess or
a page (the audit of issue 28)."""

from __future__ import annotations

import contextlib
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadelab import meshes
from shadelab.cli.main import main
from shadelab.errors import UsageError

from helpers import read_png, run_cli

# ------------------------------------------------------------------ helpers

VICTIM = b"precious, not a PNG"


def victim(tmp_path: Path) -> tuple[Path, Path, tuple]:
    """A work folder (the cwd of the render) and, beside it, victim/keep.png: (work, file, its stat)."""
    work, other = tmp_path / "work", tmp_path / "victim"
    work.mkdir()
    other.mkdir()
    keep = other / "keep.png"
    keep.write_bytes(VICTIM)
    os.utime(keep, ns=(1_000_000_000, 1_000_000_000))
    return work, keep, (keep.stat().st_mtime_ns, keep.stat().st_size)


def tree(path: Path) -> set:
    return {p.relative_to(path) for p in path.rglob("*")}


def one_error_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("shadelab: error: ") and "Traceback" not in err, err
    assert all(ch.isprintable() for ch in lines[0]), repr(lines[0])
    return lines[0]


def toml_string(text: str) -> str:
    """A TOML basic string holding `text` (every character outside printable ASCII escaped)."""
    return '"' + "".join(ch if 32 <= ord(ch) < 127 and ch not in '"\\' else f"\\U{ord(ch):08x}"
                         for ch in text) + '"'


_OPENED: list | None = None


def _audit(event: str, args: tuple) -> None:
    if event == "open" and _OPENED is not None and isinstance(args[0], (str, bytes, os.PathLike)):
        _OPENED.append(os.path.realpath(os.fsdecode(args[0])))


@contextlib.contextmanager
def opened_files():
    """Every path this process opens meanwhile (Python's audit event "open": open(), os.open(),
    io.open_code, whoever calls them: trimesh's loaders included)."""
    global _OPENED
    if not getattr(sys, "_shadelab_untrusted_hook", False):
        sys.addaudithook(_audit)
        sys._shadelab_untrusted_hook = True
    _OPENED = []
    try:
        yield _OPENED
    finally:
        _OPENED = None


# ------------------------------------------------------------------ a scene's name -> NAME.png

BAD_NAMES = {
    "relative": "../victim/keep",
    "absolute": "{victim}/keep",
    "dot-dot": "..",
    "separator": "a/b",
    "backslash": "a\\b",
    "leading-dot": ".hidden",
    "leading-dash": "-rf",
    "control": "a\u0007b",
    "newline": "a\nb",
    "nul": "a\u0000b",
    "right-to-left": "gnp\u202eexe",
    "empty": "",
    "too-long": "n" * 101,
    "too-many-bytes": "\U0001f600" * 51,         # 51 characters, 204 bytes of UTF-8
}


@pytest.mark.process
@pytest.mark.parametrize("case", BAD_NAMES)
def test_a_scene_name_that_is_not_a_plain_name_exits_2_and_writes_nothing(tmp_path, case):
    """The issue's case first: `name = "../victim/keep"` and no -o replaced another folder's file."""
    work, keep, before = victim(tmp_path)
    name = BAD_NAMES[case].format(victim=keep.parent)
    (work / "ball.toml").write_text(f"name = {toml_string(name)}\n")
    files = tree(tmp_path)
    r = run_cli("render", "ball.toml", "--size", "16x16", cwd=work)
    assert r.returncode == 2 and r.stdout == "", (r.returncode, r.stdout, r.stderr)
    line = one_error_line(r.stderr)
    assert line.startswith("shadelab: error: ball.toml: name ") and "is not a plain name" in line, line
    assert keep.read_bytes() == VICTIM and (keep.stat().st_mtime_ns, keep.stat().st_size) == before
    assert tree(tmp_path) == files                   # no file anywhere, no temporary left


@pytest.mark.process
def test_without_o_the_picture_lands_in_the_current_folder_and_its_name_is_printed(tmp_path):
    work, keep, before = victim(tmp_path)
    (work / "ball.toml").write_text('name = "ball \\"1\\" <b>"\n')      # quotes and markup are plain
    r = run_cli("render", "ball.toml", "--size", "16x16", cwd=work)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert r.stdout == 'wrote ball "1" <b>.png\n', r.stdout
    assert sorted(p.name for p in work.iterdir()) == ["ball \"1\" <b>.png", "ball.toml"]
    assert read_png(work / 'ball "1" <b>.png').shape == (16, 16, 3)
    assert keep.read_bytes() == VICTIM and (keep.stat().st_mtime_ns, keep.stat().st_size) == before


def test_a_name_taken_from_the_file_name_follows_the_rule_and_says_how_to_fix_it(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "-x.toml").write_text("[output]\nsize = [16, 16]\n")
    (tmp_path / ".m.obj").write_text(meshes.sample_text("cube"))
    assert main(["render", "./-x.toml"]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "'-x' is not a plain name: it starts with '-'" in line and 'give the scene a name = "..." key' in line
    assert main(["render", "./.m.obj"]) == 2
    assert "'.m' is not a plain name: it starts with '.'" in one_error_line(capsys.readouterr().err)
    assert main(["render", "./-x.toml", "-o", "ok.png"]) == 2      # refused at load: -o does not rescue it
    capsys.readouterr()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["-x.toml", ".m.obj"]


def test_every_road_to_a_scene_checks_its_name():
    from shadelab.scene import load_scene, with_overrides
    with pytest.raises(UsageError, match=r"sphere.toml: name '\.\./x' is not a plain name"):
        with_overrides(load_scene("sphere"), name="../x")


def test_a_sweep_has_no_default_output(tmp_path, monkeypatch, capsys):
    """The sweep never names its files after the scene: -o is required."""
    monkeypatch.chdir(tmp_path)
    assert main(["render", "sphere", "--size", "16x16", "--sweep-angle", "0:20:10"]) == 2
    assert "--sweep-angle needs -o" in one_error_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------ a scene's [mesh] path -> a file read

def mesh_folder(tmp_path: Path) -> tuple[Path, Path]:
    """tmp/scenes/ (the scene's folder, with models/p.obj and link.obj -> ../outside.obj) and tmp/out/."""
    d, out = tmp_path / "scenes", tmp_path / "out"
    (d / "models").mkdir(parents=True)
    out.mkdir()
    (d / "models" / "p.obj").write_text(meshes.sample_text("prism"))
    (tmp_path / "outside.obj").write_text(meshes.sample_text("cube"))
    (d / "link.obj").symlink_to(tmp_path / "outside.obj")
    return d, out


@pytest.mark.parametrize("path", ["../outside.obj", "{tmp}/outside.obj", "link.obj", "models/../../outside.obj"])
def test_a_scene_names_no_mesh_outside_its_folder(tmp_path, capsys, path):
    d, out = mesh_folder(tmp_path)
    toml = d / "s.toml"
    toml.write_text(f'[mesh]\npath = "{path.format(tmp=tmp_path)}"\n')
    assert main(["render", str(toml), "--size", "16x16", "-o", str(out / "o.png")]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "mesh.path" in line and "outside the scene file's folder" in line, line
    assert list(out.iterdir()) == []


def test_inside_the_folder_a_scene_names_its_mesh_and_the_command_line_names_any(tmp_path, capsys):
    d, out = mesh_folder(tmp_path)
    (d / "s.toml").write_text('[mesh]\npath = "models/p.obj"\n')
    assert main(["render", str(d / "s.toml"), "--size", "16x16", "-o", str(out / "in.png")]) == 0
    assert main(["render", str(tmp_path / "outside.obj"), "--size", "16x16", "-o", str(out / "cli.png")]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["cli.png", "in.png"]


def test_a_mesh_path_with_a_control_character_is_one_line(tmp_path, capsys):
    (tmp_path / "s.toml").write_text('[mesh]\npath = "a\\nb\\u001b[2J.obj"\n')
    assert main(["render", str(tmp_path / "s.toml"), "-o", str(tmp_path / "o.png")]) == 2
    assert "holds a control character" in one_error_line(capsys.readouterr().err)


def test_the_atlas_scene_file_of_a_sample_mesh_renders_from_any_folder(tmp_path):
    """The atlas writes a mesh scene's path as the shipped sample's file: a sample is allowed
    wherever the scene file lies."""
    from shadelab.atlas.page import scene_toml
    from shadelab.scene import load_scene
    s = load_scene("sample:cylinder")
    (tmp_path / "worst.toml").write_text(scene_toml(s))
    assert load_scene(str(tmp_path / "worst.toml")).mesh_path == s.mesh_path


# ------------------------------------------------------------------ a mesh file's contents -> the files trimesh opens

PLY_HEADER = ("ply\nformat ascii 1.0\ncomment TextureFile {texture}\nelement vertex 3\nproperty float x\n"
              "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")


def gltf(buffer_uri: str, image_uri: str | None = None) -> str:
    """One triangle whose buffer is the file `buffer_uri` (tri.bin), with a textured material when
    `image_uri` is given."""
    d = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
         "buffers": [{"uri": buffer_uri, "byteLength": 44}],
         "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                         {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                        "min": [0, 0, 0], "max": [1, 1, 0]},
                       {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}
    if image_uri:
        d |= {"images": [{"uri": image_uri}], "textures": [{"source": 0}],
              "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]}
        d["meshes"][0]["primitives"][0]["material"] = 0
    return json.dumps(d)


def tri_bin() -> bytes:
    import numpy as np
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    return V.tobytes() + np.array([0, 1, 2], np.uint16).tobytes() + b"\0\0"


TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"
NAMED = {   # case: (the file the mesh names, relative to tmp_path or absolute; the mesh file; its text)
    "obj-mtllib-up": ("secret.mtl", "a.obj", "mtllib ../secret.mtl\n" + TRI),
    "obj-mtllib-absolute": ("/etc/passwd", "a.obj", "mtllib /etc/passwd\n" + TRI),
    "obj-mtllib-beside": ("m/m.mtl", "a.obj", "mtllib m.mtl\n" + TRI),
    "ply-texture-up": ("secret.png", "a.ply", PLY_HEADER.format(texture="../secret.png")),
    "ply-texture-beside": ("m/tex.png", "a.ply", PLY_HEADER.format(texture="tex.png")),
    "gltf-image-up": ("secret.png", "a.gltf", gltf("tri.bin", "../secret.png")),
    "gltf-image-beside": ("m/tex.png", "a.gltf", gltf("tri.bin", "tex.png")),
}


@pytest.mark.parametrize("case", NAMED)
def test_a_mesh_file_opens_no_material_or_texture_it_names(tmp_path, capsys, case):
    """OBJ mtllib, a PLY's TextureFile, a glTF's images: shadelab draws none of them, so none is
    opened, inside the mesh's folder or outside it (/etc/passwd, ../secret)."""
    d = tmp_path / "m"
    d.mkdir()
    for mtl in (tmp_path / "secret.mtl", d / "m.mtl"):
        mtl.write_text("newmtl red\nKd 1 0 0\nmap_Kd ../secret.png\n")
    for png in (tmp_path / "secret.png", d / "tex.png"):
        png.write_bytes(b"\x89PNG not really")
    (d / "tri.bin").write_bytes(tri_bin())
    named, name, text = NAMED[case]
    path = d / name
    path.write_text(text)
    with opened_files() as opened:
        status = main(["render", str(path), "--size", "16x16", "--backend", "numpy", "-o", str(tmp_path / "o.png")])
    assert status == 0, capsys.readouterr().err
    assert str(path.resolve()) in opened                          # the hook sees trimesh's opens
    for never in (tmp_path / named, tmp_path / "secret.png", d / "tex.png"):
        assert str(never.resolve()) not in opened, never
    assert read_png(tmp_path / "o.png").shape == (16, 16, 3)


@pytest.mark.process
@pytest.mark.parametrize("uri,status", [("tri.bin", 0), ("../outside.bin", 2), ("{tmp}/outside.bin", 2),
                                        ("fifo.bin", 2)], ids=["beside", "up", "absolute", "fifo"])
def test_a_gltf_reads_its_buffers_only_from_its_own_folder(tmp_path, uri, status):
    """A buffer outside the folder is refused (trimesh's own resolver would read its base name in
    the folder instead); a FIFO is refused at once (opened, trimesh's resolver blocks for ever)."""
    d = tmp_path / "m"
    d.mkdir()
    (d / "tri.bin").write_bytes(tri_bin())
    (tmp_path / "outside.bin").write_bytes(tri_bin())
    os.mkfifo(d / "fifo.bin")
    (d / "a.gltf").write_text(gltf(uri.format(tmp=tmp_path)))
    r = run_cli("render", d / "a.gltf", "--size", "16x16", "-o", tmp_path / "o.png")
    assert r.returncode == status, r.stderr
    if status:
        assert re.search(r"it names the file .*(outside its own folder|not a regular file)", one_error_line(r.stderr))
        assert not (tmp_path / "o.png").exists()


def test_a_mesh_file_whose_text_reaches_the_error_gives_one_printable_line(tmp_path, capsys):
    """trimesh quotes a glTF's asset.version in its error: the escape sequences the file holds
    come out as text (\\x1b), not as bytes to the terminal."""
    (tmp_path / "v.gltf").write_text('{"asset": {"version": "1.\\u001b]0;owned\\u0007\\n\\u001b[31mred"}}')
    assert main(["render", str(tmp_path / "v.gltf"), "-o", str(tmp_path / "o.png")]) == 2
    line = one_error_line(capsys.readouterr().err)
    assert "only GLTF 2 is supported" in line and "\\x1b]0;owned\\x07" in line, line


# ------------------------------------------------------------------ a reference manifest's names -> file names

def test_the_backends_page_takes_a_plain_request_name_and_escapes_it(tmp_path):
    from shadelab.qa import report
    out = tmp_path / "out"
    req = {"name": "../../escaped", "scene": "sphere", "overrides": {"width": 16, "height": 16},
           "backend": "gl", "platform": "egl"}
    with pytest.raises(UsageError, match=r"reference request name '\.\./\.\./escaped' is not a plain name"):
        report.write_backends_page([req], out, backends=("gl",))
    assert not (tmp_path / "escaped-gl.png").exists() and tree(tmp_path) <= {Path("out"), Path("out/backends")}
    info = report.write_backends_page([req | {"name": 'a"b<i>'}], out, backends=("gl",))
    page = info["path"].read_text()
    assert 'data-name="a&quot;b&lt;i&gt;"' in page and "<i>" not in page
    assert (out / "backends" / 'a"b<i>-gl.png').is_file()


# ------------------------------------------------------------------ strings that reach a page

HOSTILE = '<script>alert(1)</script>" onload="alert(2)'


def raw_markup(page: str) -> list[str]:
    return [m for m in ("<script>alert(1)", 'onload="alert(2)') if m in page]


def test_the_image_report_escapes_what_the_manifest_and_the_comparison_say(tmp_path):
    """report.html's rows carry the manifest entry's command and where the reference was made,
    and the comparison's reason: escaped in text and in attributes."""
    from shadelab.qa import report
    row = {"name": HOSTILE, "verdict": "fail", "reason": HOSTILE, "command": HOSTILE, "made": HOSTILE,
           "new": "images/n.png", "reference": "images/r.png", "diff": None, "flip": None,
           "figures": {"reason": HOSTILE}}
    page = report.write_report([row], tmp_path, title=HOSTILE, mode="exact", mode_why=HOSTILE,
                               intro=(HOSTILE,)).read_text()
    assert raw_markup(page) == [] and page.count("&lt;script&gt;alert(1)&lt;/script&gt;") >= 6


@pytest.mark.process
def test_the_student_report_escapes_the_students_own_text(tmp_path, capsys):
    """The compiler quotes the student's file in its errors (#error TEXT): the page shows it as text."""
    assert main(["exercise", "start", "lambert", str(tmp_path)]) == 0
    path = tmp_path / "lambert.glsl"
    hostile = "#error <img src=x onerror=alert(1)>\n"
    path.write_text(path.read_text().replace("float lambert(", hostile + "float lambert(", 1))
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 1
    assert "#error <img src=x onerror=alert(1)>" in capsys.readouterr().out       # it did reach the checker
    page = (tmp_path / "lambert-report" / "report.html").read_text()
    assert "&lt;img src=x onerror=alert(1)&gt;" in page and "<img src=x" not in page


@pytest.mark.process
def test_the_student_shader_reaches_glslang_as_file_content_only():
    """The ES 3.00 check runs glslangValidator on files it names itself (0.vert, 1.frag) in a
    private folder: the student's path and text never reach its command line."""
    from shadelab import shaders
    from shadelab.teach.glslang import ES300Validation
    label = "../../x; rm -rf ~ $(id)"
    overrides = {"chunks/lambert.glsl": (label, (Path(shaders.glsl_dir()) / "chunks" / "lambert.glsl").read_text())}
    stages = [("gouraud", stage, sh) for stage, sh in
              zip(shaders.STAGES, shaders.program_shaders("gouraud", "es300", "plain", overrides))]
    v = ES300Validation(stages)
    try:
        assert isinstance(v.proc, subprocess.Popen) and v.proc.args[1:] == list(v.named)
        assert all(re.fullmatch(r"\d+\.(vert|frag)", a) for a in v.named)
    finally:
        assert v.errors() == []


def test_the_mutation_page_escapes_the_campaigns_json(tmp_path):
    """`scripts/mutation --page` writes DIR/index.html again from DIR/mutation.json, a file."""
    from shadelab.bench import mutation as MU
    refs = {mode: {"before": False, "after": True} for mode in MU.MODES}
    rate = {"caught": 1, "of": 2, "caught_of_visible": HOSTILE, "visible": 1}
    mutant = {"name": HOSTILE, "where": [{"path": HOSTILE, "line": HOSTILE}], "mistake": HOSTILE, "status": HOSTILE,
              "killed_by": HOSTILE, "killed_by_references": HOSTILE, "references": refs, "seconds": 1.0}
    data = {"summary": {"mutants": HOSTILE, "killed_by_suite": HOSTILE, "survived": [], "equivalent": [],
                        **{f"references_{m}_{w}": rate for m in MU.MODES for w in ("before", "after")},
                        "visible_on_gl_but_missed_by_references": [HOSTILE]},
            "mutants": [mutant], "done": True, "seconds": 60.0, "cores": HOSTILE,
            "machine": {"renderer": HOSTILE, "mesa_version": HOSTILE}, "known_requests": HOSTILE,
            "references_before": [], "references_after": []}
    (tmp_path / "mutation.json").write_text(json.dumps(data))
    assert MU.main(["--page", "--out", str(tmp_path)]) == 0
    page = (tmp_path / "index.html").read_text()
    assert raw_markup(page) == [] and 'class="&lt;script&gt;' in page


def test_the_atlas_card_escapes_every_field():
    """The atlas's cards are built from its own modes (no input file reaches them); each field is
    escaped all the same."""
    from shadelab.atlas.page import card
    e = {k: HOSTILE for k in ("unit", "parameter", "said", "command", "playground", "playground_note", "fix",
                              "notes", "id", "title", "equation", "chart", "metric", "test", "lesson")}
    e |= {"values": [HOSTILE], "measured": [HOSTILE], "predicted": [HOSTILE], "fix_measured": [HOSTILE],
          "pictures": [HOSTILE], "captions": {HOSTILE: HOSTILE}, "formula": "", "threshold": None}
    html = card(e)
    assert raw_markup(html) == [] and html.count("&lt;script&gt;") >= 15
    assert raw_markup(card(e | {"playground": "", "playground_why": HOSTILE})) == []


def test_an_exercise_name_never_becomes_a_path(tmp_path, capsys):
    """DIR/NAME.glsl and DIR/NAME-report/: NAME is one of the exercises' own names."""
    for verb in ("start", "check"):
        assert main(["exercise", verb, "../lambert", str(tmp_path / "d")]) == 2
        assert "no exercise '../lambert'" in one_error_line(capsys.readouterr().err)
    assert list(tmp_path.iterdir()) == []


def test_a_bench_tables_scene_never_names_a_chart_outside_its_folder(tmp_path, capsys):
    """`shadelab chart --in DIR` names a chart error_vs_time_SCENE.png after each row's scene."""
    d = tmp_path / "bench"
    (d / "error_vs_time_x").mkdir(parents=True)
    columns = "scene,backend,shading,tessellation,width,height,ms_median,err_mean"
    (d / "bench.csv").write_text(f"{columns}\nx/../../victim_chart,gl,gouraud,50x50,64,64,1.0,0.01\n")
    assert main(["chart", "--in", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("shadelab: error: ") and "line 2: scene" in err and "not a plain name" in err, err
    assert not (tmp_path / "victim_chart.png").exists()
    assert sorted(p.name for p in d.iterdir()) == ["bench.csv", "error_vs_time_x"]


def test_a_manifest_entry_names_a_file_in_the_references_folder_only(tmp_path):
    from shadelab.qa import manifest
    (tmp_path / "secret.png").write_bytes(b"x")
    refs = tmp_path / "refs"
    refs.mkdir()
    new = np.zeros((4, 4, 4), np.uint8)
    with pytest.raises(UsageError, match="manifest.json: file '../secret.png' is not a plain name"):
        manifest.compare_with_reference_entry({"file": "../secret.png"}, new, refs)


def test_a_docs_glsl_directive_reads_inside_glsl_only(tmp_path):
    """`<!-- shadelab:glsl PATH -->` in a Markdown file shows a file of glsl/: a PATH that climbs out
    of it (to a file that exists) is refused before the site writes anything."""
    from shadelab import shaders
    from shadelab.teach import site
    secret = tmp_path / "secret.glsl"
    secret.write_text("precious, not for the site\n")
    climb = os.path.relpath(secret, shaders.glsl_dir())
    assert climb.startswith("..") and (shaders.glsl_dir() / climb).is_file()
    root = tmp_path / "repo"
    (root / "docs").mkdir(parents=True)
    (root / "README.md").write_text("# shadelab\n")
    (root / "docs" / "leak.md").write_text(f"# Leak\n\n<!-- shadelab:glsl {climb} -->\n")
    out = tmp_path / "site"
    with pytest.raises(UsageError, match=r"docs: the GLSL file .*secret\.glsl is outside glsl/"):
        site.build(out, root=root)
    assert not out.exists()                                  # refused before anything is written
    assert "float lambert(vec3 N, vec3 L)" in site.glsl_html("chunks/lambert.glsl")     # inside glsl/: shown


@pytest.mark.parametrize("link", ["lambert-report", "lambert-report/images"])
def test_a_report_folder_that_is_a_link_is_refused_before_the_check_runs(tmp_path, capsys, link):
    """`exercise check` writes DIR/NAME-report/images/*.png: a link there, in a folder handed in,
    would point the pictures anywhere."""
    d, victim = tmp_path / "work", tmp_path / "victim"
    victim.mkdir()
    (victim / "keep.png").write_bytes(b"precious")
    assert main(["exercise", "start", "lambert", str(d)]) == 0
    (d / link).parent.mkdir(parents=True, exist_ok=True)
    (d / link).symlink_to(victim)
    capsys.readouterr()
    assert main(["exercise", "check", "lambert", str(d)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("shadelab: error: ") and "is a symbolic link" in err, err
    assert sorted(p.name for p in victim.iterdir()) == ["keep.png"]
    assert (victim / "keep.png").read_bytes() == b"precious"
