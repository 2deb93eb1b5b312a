"""The GLSL in glsl/: every program and stage validates with glslangValidator (Khronos' reference
front end) as GLSL 3.30 and as GLSL ES 3.00, in both profiles; every file names what it
implements; the loader splices each chunk once, keeps where every line came from, and reports
compile errors as chunk.glsl:LINE; the dialect and profile overlays work as shadelab.shaders says."""

import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from shadelab import shaders
from shadelab.teach import dialects

GLSL = Path(shaders.glsl_dir())


def test_glslang_validator_is_installed():
    assert shutil.which("glslangValidator"), "scripts/setup installs glslang-tools"


@pytest.mark.parametrize("profile", shaders.PROFILES)
@pytest.mark.parametrize("dialect", shaders.DIALECTS)
@pytest.mark.parametrize("program", sorted(shaders.PROGRAMS))
def test_programs_validate(program, dialect, profile):
    for stage, shader in zip(shaders.STAGES, shaders.program_shaders(program, dialect, profile)):
        ok, log = dialects.validate(shader, stage)
        assert ok, f"{program} {stage} ({dialect}, {profile}):\n{log}"
        first = shader.text.splitlines()[0]
        assert first == {"330": "#version 330 core", "es300": "#version 300 es"}[dialect]


def test_only_the_preludes_say_version():
    for p in GLSL.rglob("*"):
        if p.suffix in (".vert", ".frag", ".glsl") and p.parent.name != "preludes":
            assert "#version" not in p.read_text(), p


@pytest.mark.parametrize("path", sorted(p.relative_to(GLSL).as_posix() for p in GLSL.rglob("*")
                                        if p.suffix in (".vert", ".frag", ".glsl")))
def test_each_file_cites_what_it_implements(path):
    text = (GLSL / path).read_text()
    assert re.search(r"\b5\.\d(\.\d)?\b|GL_FLAT|shadow matrix|Lighting disabled|OpenGL 2\.1|vertex transform|"
                     r"GLSL( ES)? 3\.|stage", text), path


def test_chunks_are_spliced_once():
    vert, frag = shaders.program_sources("gouraud")
    assert vert.count("float lambert(") == 1 and "#include" not in vert
    assert vert.count("uniform Light0 light0;") == 1


@pytest.mark.parametrize("profile", shaders.PROFILES)
def test_every_line_maps_back_to_its_file(profile):
    for program in shaders.PROGRAMS:
        for shader in shaders.program_shaders(program, "es300", profile):
            for line, (f, k) in zip(shader.text.splitlines(), shader.origins):
                assert (GLSL / f).read_text().splitlines()[k - 1] == line


def test_the_exact_profile_replaces_three_chunks_and_nothing_else():
    exact = {p.relative_to(GLSL / "exact").as_posix() for p in (GLSL / "exact").rglob("*.glsl")}
    assert exact == {"chunks/basic_lighting.glsl", "chunks/light0.glsl", "chunks/transform.glsl"}
    plain_v, _ = shaders.program_shaders("gouraud", "330", "plain")
    exact_v, _ = shaders.program_shaders("gouraud", "330", "exact")
    assert "exact/chunks/basic_lighting.glsl" in exact_v.files and "chunks/basic_lighting.glsl" in plain_v.files
    # the chapter's chunks carry none of Mesa's exactness
    for name in ("basic_lighting", "light0", "transform", "specular_blinn", "specular_phong", "distance_factor"):
        text = (GLSL / "chunks" / f"{name}.glsl").read_text()
        assert not re.search(r"mesa_shininess0_quirk|object_space|light0\.L\b|light0\.H\b|inv_dist", text), name


def test_the_gl_backend_renders_the_exact_profile():
    from shadelab.backends import get_backend
    assert get_backend("gl", "egl").profile == "exact"


def _broken_lambert():
    text = (GLSL / "chunks" / "lambert.glsl").read_text().replace("max(dot(N, L), 0.0)", "max(dot(N, L), zero)")
    return {"chunks/lambert.glsl": ("my_lambert.glsl", text)}


def test_compile_errors_name_the_chunk_and_its_line_in_the_gl_backend():
    from shadelab.backends.gl import GLBackend
    gl = GLBackend("egl", "plain", _broken_lambert())
    with pytest.raises(shaders.ShaderError) as e:
        with gl.ctx:
            gl.program("gouraud")
    assert "my_lambert.glsl:4" in str(e.value), str(e.value)


def test_compile_errors_name_the_chunk_and_its_line_in_glslang():
    vert, _ = shaders.program_shaders("gouraud", "es300", "plain", _broken_lambert())
    ok, log = dialects.validate(vert, "vertex")
    assert not ok and "my_lambert.glsl:4" in log, log


def test_a_330_only_piece_gets_an_es_replacement(tmp_path):
    """The dialect overlay, on the case it is for: gl_ClipDistance (GLSL 3.30) has no GLSL ES 3.00
    counterpart; glsl/es300/chunks/x.glsl replaces chunks/x.glsl there (here in a scratch glsl/)."""
    root = tmp_path / "glsl"
    for rel in ("preludes/330.glsl", "preludes/es300.glsl", "preludes/vertex.glsl"):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text((GLSL / rel).read_text())
    (root / "chunks").mkdir()
    (root / "chunks" / "clip.glsl").write_text(
        "uniform vec4 clip_plane;\nvoid clip(vec4 P_eye) { gl_ClipDistance[0] = dot(clip_plane, P_eye); }\n")
    (root / "es300" / "chunks").mkdir(parents=True)
    (root / "es300" / "chunks" / "clip.glsl").write_text(
        "uniform vec4 clip_plane;\nout float v_clip_distance;   // the fragment stage discards where < 0\n"
        "void clip(vec4 P_eye) { v_clip_distance = dot(clip_plane, P_eye); }\n")
    (root / "x.vert").write_text('#include "chunks/clip.glsl"\nin vec4 P;\nvoid main() { clip(P); gl_Position = P; }\n')
    for dialect in shaders.DIALECTS:
        shader = shaders.assemble("x.vert", "vertex", dialect, "plain", root=root)
        ok, log = dialects.validate(shader, "vertex")
        assert ok, (dialect, log)
        assert ("es300/chunks/clip.glsl" in shader.files) == (dialect == "es300")
    # without its replacement the 330 line fails as GLSL ES, and the log says where
    (root / "es300" / "chunks" / "clip.glsl").unlink()
    ok, log = dialects.validate(shaders.assemble("x.vert", "vertex", "es300", "plain", root=root), "vertex")
    assert not ok and "chunks/clip.glsl:2" in log, log


def test_uniforms_are_the_ones_the_gl_backend_sets(capsys):
    from shadelab.cli.main import main
    assert main(["shaders", "gouraud", "--uniforms", "specular", "--light", "2,3,4", "--no-axes"]) == 0
    import json
    data = json.loads(capsys.readouterr().out)
    assert [d["name"] for d in data["draws"]] == ["sphere", "marker"]
    u = data["draws"][0]["uniforms"]
    assert u["n"] == 64.0 and u["Ks"] == [1.0, 1.0, 1.0] and "light0.L" not in u   # plain: no CPU-made L
    from shadelab.maths import glmath
    view = glmath.look_at((4.0, 3.0, 9.0), (0, 0, 0), (0, 1, 0))
    assert np.array_equal(np.float32(u["light0.position"]), glmath.transform_point(view, (2, 3, 4, 1)))


def test_profiles_differ_where_mesa_is_exact_only():
    """The chapter's scenes: the plain profile is within gl-vs-legacy's bar of the exact one;
    shininess 0 with an attenuated light is where Mesa's quirk shows (the README's table)."""
    from shadelab.scene import load_scene, with_overrides
    for name in ("sphere", "specular"):
        r = dialects.profile_difference(with_overrides(load_scene(name), width=256, height=256))
        assert r["within1"] >= 0.999 and r["max_steps"] <= 1, (name, r)
    quirk = with_overrides(load_scene("specular"), width=256, height=256, attenuation=(1.0, 0.1, 0.05), shininess=0.0)
    r = dialects.profile_difference(quirk)
    assert r["max_steps"] > 3 and r["differ"] > 1000, r
