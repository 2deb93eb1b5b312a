"""The GLSL in glsl/: every program and stage validates with glslangValidator (Khronos' reference
front end) as GLSL 3.30 and as GLSL ES 3.00, in both profiles; every file names what it
implements; the loader splices each chunk once, keeps where every line came from, and reports
compile errors as chunk.glsl:LINE; the dialect and profile overlays work as shadelab.shaders says."""

import itertools
import re
from pathlib import Path

import numpy as np
import pytest

from shadelab import shaders
from shadelab.teach import dialects

GLSL = Path(shaders.glsl_dir())


@pytest.mark.process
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


# a source: the chapter's section, a GL call or state, a spec's version or section, the chunk it overlays
CITATION = re.compile(r"\b5\.\d(\.\d)?\b|\bGL_[A-Z_]+\b|\bgl[A-Z]\w*\(|\bGL \d\.\d section \d|GLSL( ES)? \d\.\d\d|"
                      r"chunks/\w+\.glsl|myShadowMatrix")


def opening_comment(text: str) -> str:
    lines = text.splitlines()
    start = next((k for k, line in enumerate(lines) if line.startswith("//")), len(lines))
    return "\n".join(itertools.takewhile(lambda line: line.startswith("//"), lines[start:]))


@pytest.mark.parametrize("path", sorted(p.relative_to(GLSL).as_posix() for p in GLSL.rglob("*")
                                        if p.suffix in (".vert", ".frag", ".glsl") and p.parent.name != "preludes"))
def test_each_file_cites_what_it_implements(path):
    """A chunk's opening comment names its source; a program stage names it or includes a chunk
    that does (unlit.vert is chunks/unlit.glsl's glDisable(GL_LIGHTING)). The preludes are the
    dialect's and the stage's headers, with nothing of the chapter in them."""
    text = (GLSL / path).read_text()
    sources = [opening_comment(text)] + [opening_comment((GLSL / r).read_text()) for r in shaders.includes(text)
                                         if path.endswith((".vert", ".frag"))]
    assert any(CITATION.search(c) for c in sources), (path, sources[0])


def test_an_uncited_file_is_caught():
    assert not CITATION.search(opening_comment("#version 330 core\n// The vertex stage: a header\nvoid main() {}\n"))
    assert CITATION.search(opening_comment((GLSL / "chunks" / "unlit.glsl").read_text()))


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


def test_the_exact_overlay_replaces_a_chunk_in_the_exact_profile_only():
    """A file under glsl/exact/ that has a namesake replaces it wherever a program splices it,
    in the exact profile; the plain profile splices nothing from exact/."""
    exact = {p.relative_to(GLSL / "exact").as_posix() for p in (GLSL / "exact").rglob("*.glsl")}
    replaced = {rel for rel in exact if (GLSL / rel).is_file()}
    swapped = 0
    for program in shaders.PROGRAMS:
        for plain, exact_shader in zip(*(shaders.program_shaders(program, "330", p) for p in ("plain", "exact"))):
            assert not any(f.startswith("exact/") for f in plain.files), (program, plain.files)
            for rel in replaced & set(plain.files):
                assert f"exact/{rel}" in exact_shader.files and rel not in exact_shader.files, (program, rel)
                swapped += 1
    assert swapped, "Mesa's exactness replaces at least the chapter's sum in the lit programs"
    # the chapter's chunks carry none of Mesa's exactness, nor any dialect's piece
    for path in (GLSL / "chunks").glob("*.glsl"):
        text = path.read_text()
        assert not re.search(r"mesa_shininess0_quirk|object_space|light0_[LH]\b|inv_dist|discard;", text), path.name


def test_a_layers_addition_is_spliced_where_that_layer_is_in_force_only():
    for dialect in shaders.DIALECTS:
        for profile in shaders.PROFILES:
            vert, frag = shaders.program_shaders("gouraud", dialect, profile)
            assert ("exact/chunks/light0_cpu.glsl" in vert.files) == (profile == "exact")
            _, shadow_frag = shaders.program_shaders("shadow", dialect, profile)
            assert ("es300/chunks/clip_discard.glsl" in shadow_frag.files) == (dialect == "es300")
            assert ("discard;" in shadow_frag.text) == (dialect == "es300")


def _stage_files():
    return sorted({f for pair in shaders.PROGRAMS.values() for f in pair}
                  | {p.relative_to(GLSL).as_posix() for p in (GLSL / "harness").glob("*.vert")})


@pytest.mark.parametrize("path", sorted(p.relative_to(GLSL).as_posix() for p in GLSL.rglob("*.glsl")))
def test_a_chunk_includes_nothing(path):
    assert not shaders.includes((GLSL / path).read_text()), path


@pytest.mark.parametrize("profile", shaders.PROFILES)
@pytest.mark.parametrize("dialect", shaders.DIALECTS)
def test_a_program_names_every_chunk_it_uses_in_order(dialect, profile):
    """Flat include lists: what a stage splices is its preludes, itself and the chunks it names."""
    for stage_file in _stage_files():
        stage = "vertex" if stage_file.endswith(".vert") else "fragment"
        shader = shaders.assemble(stage_file, stage, dialect, profile)
        named = [shaders.resolve(r, dialect, profile) for r in shaders.includes((GLSL / stage_file).read_text())]
        assert list(shader.files[3:]) == [label for label, _ in filter(None, named)], (stage_file, shader.files)


def test_a_nested_include_is_refused_with_its_file_and_line():
    text = '#include "chunks/ambient.glsl"\n' + (GLSL / "chunks" / "lambert.glsl").read_text()
    with pytest.raises(shaders.ShaderError, match=r"my_lambert\.glsl:1: a chunk includes nothing"):
        shaders.program_shaders("gouraud", "330", "plain", {"chunks/lambert.glsl": ("my_lambert.glsl", text)})


def test_every_program_is_in_the_same_pattern():
    """Each stage's main hands the work to a shading chunk, shade_vertex and shade_fragment, and
    the varyings are the shading chunk's (the debug program lights phong_shading.glsl's
    unnormalised v_P, v_N itself)."""
    for program, (vert, frag) in shaders.PROGRAMS.items():
        v, f = ((GLSL / x).read_text() for x in (vert, frag))
        assert re.search(r"^    shade_vertex\(", v, re.M) and "    gl_Position = MVP * vec4(in_P, 1.0);" in v, vert
        if program not in shaders.DEBUG_PROGRAMS:
            assert "    frag_color = shade_fragment();" in f, frag
        declared = re.findall(r"^(?:flat\s+)?(?:in|out|uniform)\s+\w+\s+(\w+)", v + f, re.M)
        assert declared == ["frag_color"], (program, declared)


def test_a_chunk_to_paste_comes_with_the_chunks_it_needs():
    assert shaders.chunk("lambert").files == ("chunks/lambert.glsl",)
    assert shaders.chunk("basic_lighting").files == tuple(f"chunks/{x}.glsl" for x in (
        "light0", "ambient", "lambert", "distance_factor", "specular_blinn", "specular_phong", "basic_lighting"))
    assert shaders.chunk("basic_lighting", profile="exact").files == (
        "chunks/light0.glsl", "exact/chunks/light0_cpu.glsl", "chunks/ambient.glsl", "chunks/lambert.glsl",
        "exact/chunks/basic_lighting.glsl")
    assert shaders.chunk("gouraud_shading").files[-2:] == ("chunks/basic_lighting.glsl", "chunks/gouraud_shading.glsl")
    for name in shaders.chunk_names():          # each one compiles as a stage of its own would see it
        assert shaders.chunk(name).text.count("#include") == 0


def test_the_specular_model_has_one_encoding_on_both_sides():
    from shadelab.frame import build_frame
    from shadelab.maths import lighting
    from shadelab.scene import SPECULAR_MODELS, load_scene, with_overrides
    text = (GLSL / "chunks" / "light0.glsl").read_text()
    glsl = {m.group(1): int(m.group(2)) for m in re.finditer(r"const int (BLINN|PHONG) = (\d+);", text)}
    assert glsl == {"BLINN": lighting.BLINN, "PHONG": lighting.PHONG}
    assert [SPECULAR_MODELS.index(w) for w in ("blinn", "phong")] == [lighting.BLINN, lighting.PHONG]
    frame = build_frame(with_overrides(load_scene("specular"), specular_model="phong"))
    assert frame.specular_model == lighting.PHONG
    from shadelab.backends.gl import uniform_values
    assert uniform_values(frame, frame.draws[0])["specular_model"] == lighting.PHONG


def test_an_object_space_draw_gets_the_identity_normal_matrix_in_the_exact_profile_only():
    from shadelab.backends.gl import uniform_values
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides
    frame = build_frame(with_overrides(load_scene("sphere"), light_position=(1.0, 2.0, 3.0, 0.0), shading="gouraud"))
    d = frame.draws[0]
    assert d.light_space == "object" and not np.array_equal(d.normal_matrix, np.eye(3))
    assert np.array_equal(uniform_values(frame, d, "exact")["normal_matrix"], np.eye(3))
    assert uniform_values(frame, d, "plain")["normal_matrix"] is d.normal_matrix
    assert np.array_equal(uniform_values(frame, d, "exact")["light0_L"], d.light0.L)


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


@pytest.mark.process
def test_compile_errors_name_the_chunk_and_its_line_in_glslang():
    vert, _ = shaders.program_shaders("gouraud", "es300", "plain", _broken_lambert())
    ok, log = dialects.validate(vert, "vertex")
    assert not ok and "my_lambert.glsl:4" in log, log


@pytest.mark.process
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
    assert u["n"] == 64.0 and u["Ks"] == [1.0, 1.0, 1.0] and "light0_L" not in u   # plain: no CPU-made L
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
