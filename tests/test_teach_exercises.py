"""shadelab exercise: the real chunk passes, the stub fails, the classic mistakes fail with a hint that
names them, an algebraically equivalent rewrite passes; compile errors come in the student's own
line numbers; bad input exits 2. The functions run for real on llvmpipe (transform feedback)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shadelab import shaders
from shadelab.cli.main import main
from shadelab.maths import lighting
from shadelab.teach import catalogue, samples, steps, stubs

CHUNKS = Path(shaders.glsl_dir()) / "chunks"


@pytest.fixture(scope="module")
def gl():
    from shadelab.backends.gl import GLBackend
    return GLBackend("egl", "plain")


def variant(name: str, old: str, new: str) -> str:
    text = (CHUNKS / f"{name}.glsl").read_text()
    assert old in text, (name, old)
    return text.replace(old, new)


def samples_of(gl, name: str, text: str) -> steps.Step:
    overrides = {f"chunks/{name}.glsl": (f"exercises/{name}.glsl", text)}
    from shadelab.backends.gl import GLBackend
    student = GLBackend("egl", "plain", overrides) if name in samples.STAGES else gl
    return steps.samples_step(catalogue.exercise(name), overrides, student)


def test_the_list_names_every_exercise_the_issue_asks_for(capsys):
    assert main(["exercise", "list"]) == 0
    names = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert {"lambert", "ambient", "distance_factor", "specular_blinn", "specular_phong", "basic_lighting",
            "phong_shading", "gouraud_shading", "shadow_matrix"} <= set(names)


def test_start_writes_the_stub_with_a_todo_and_refuses_to_overwrite(tmp_path, capsys):
    assert main(["exercise", "start", "specular_blinn", str(tmp_path)]) == 0
    text = (tmp_path / "specular_blinn.glsl").read_text()
    assert "TODO 5.2" in text and "(N.H)^n" in text and "H = (L + V) / |L + V|" in text
    body = text[text.index("float specular_blinn("):]
    assert "pow(" not in body and "normalize(" not in body           # the body is gone
    assert main(["exercise", "start", "specular_blinn", str(tmp_path)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["exercise", "start", "specular_blinn", str(tmp_path), "--force"]) == 0


@pytest.mark.parametrize("name", list(catalogue.EXERCISES))
def test_the_real_chunk_passes_and_the_stub_fails(gl, name):
    real = (CHUNKS / f"{name}.glsl").read_text()
    assert samples_of(gl, name, real).passed
    stub = samples_of(gl, name, stubs.stub(catalogue.exercise(name)))
    assert not stub.passed and "differ" in stub.lines[0], stub.lines


def test_the_first_failing_input_is_named_in_words(gl):
    step = samples_of(gl, "lambert", variant("lambert", "max(dot(N, L), 0.0)", "abs(dot(N, L))"))
    assert "N.L < 0 gives 0.3762, expected 0: lambert(N=(" in step.lines[0], step.lines


MISTAKES = [   # (exercise, old, new, words the hint must hold)
    ("lambert", "max(dot(N, L), 0.0)", "dot(N, L)", "no N.L > 0 guard"),
    ("lambert", "max(dot(N, L), 0.0)", "abs(dot(N, L))", "abs(N.L)"),
    ("specular_blinn", "    if (dot(N, L) <= 0.0)\n        return 0.0;\n", "", "no N.L > 0 guard"),
    ("specular_blinn", "vec3 H = normalize(L + V);", "vec3 H = L + V;", "un-normalised H"),
    ("specular_blinn", "return n == 0.0 ? 1.0 : pow(NdotH, n);", "return pow(NdotH, n);", "pow(0, 0)"),
    ("specular_phong", "vec3 R = reflect(-L, N);", "vec3 R = reflect(L, N);", "the sign of R"),
    ("specular_phong", "return n == 0.0 ? 1.0 : pow(RdotV, n);", "return pow(RdotV, n);", "pow(0, 0)"),
    ("specular_phong", "    if (dot(N, L) <= 0.0)\n        return 0.0;\n", "", "no N.L > 0 guard"),
    ("distance_factor", "k.x + k.y * dist + k.z * dist * dist", "1.0 / (k.x + k.y * dist + k.z * dist * dist)",
     "OpenGL's multiplier 1 / d"),
    ("ambient", "return Ka * Ia;", "return Ka + Ia;", "Ka + Ia"),
    ("ambient", "return Ka * Ia;", "return vec3(dot(Ka, Ia));", "per RGB channel"),
    ("ambient", "return Ka * Ia;", "return Ka * Ia_model;", "the light model's Ia_model in place of the Ia"),
    ("shadow_matrix", "outerProduct(light, plane)", "outerProduct(plane, light)", "the transpose"),
    ("shadow_matrix", "dot(plane, light)", "dot(plane.xyz, light.xyz)", "P.L without the w terms"),
    ("basic_lighting", "return clamp(vec4(I, Kd.a), 0.0, 1.0);", "return vec4(I, Kd.a);", "no clamp"),
    ("basic_lighting",
     "float highlight = specular_model == PHONG ? specular_phong(N, L, V, n) : specular_blinn(N, L, V, n);",
     "float highlight = specular_blinn(N, L, V, n);", "specular_model == PHONG"),
    ("basic_lighting", "L = normalize(VP);", "L = VP;", "L is a unit vector"),
    ("phong_shading", "return light0_color(v_P, normalize(v_N));", "return light0_color(v_P, v_N);",
     "normalize(v_N)"),
    ("gouraud_shading", "v_color = light0_color(P, N);", "v_color = light0_color(in_P, in_N);", "the wrong space"),
]


@pytest.mark.parametrize("name,old,new,words", MISTAKES, ids=[f"{m[0]}:{m[3]}" for m in MISTAKES])
def test_a_classic_mistake_fails_with_a_hint_that_names_it(gl, name, old, new, words):
    step = samples_of(gl, name, variant(name, old, new))
    assert not step.passed
    hints = [x for x in step.lines if x.startswith("hint:")]
    assert len(hints) == 1 and words in hints[0], step.lines


def test_lighting_per_vertex_where_per_fragment_was_asked_is_named(gl):
    step = samples_of(gl, "phong_shading", stubs.stub(catalogue.exercise("phong_shading")))
    assert not step.passed
    assert any(x.startswith("hint: lighting per vertex where per fragment was asked") for x in step.lines), step.lines


EQUIVALENT = [
    ("lambert", "return max(dot(N, L), 0.0);", "float c = dot(L, N);\n    return 0.5 * (c + abs(c));"),
    ("distance_factor", "return k.x + k.y * dist + k.z * dist * dist;", "return dot(k, vec3(1.0, dist, dist * dist));"),
    ("ambient", "return Ka * Ia;", "return vec3(Ka.r * Ia.r, Ka.g * Ia.g, Ka.b * Ia.b);"),
    ("shadow_matrix", "return PdotL * mat4(1.0) - outerProduct(light, plane);",
     "return transpose(PdotL * mat4(1.0) - outerProduct(plane, light));"),
    ("specular_blinn", "    vec3 H = normalize(L + V);  // @eq 5.2.H\n    float NdotH = max(dot(N, H), 0.0);\n"
     "    return n == 0.0 ? 1.0 : pow(NdotH, n);",
     "    vec3 H = (L + V) * inversesqrt(dot(L + V, L + V));\n    float c = max(dot(H, N), 0.0);\n"
     "    return n > 0.0 ? exp(n * log(c)) : 1.0;"),
    ("specular_phong", "vec3 R = reflect(-L, N);", "vec3 R = 2.0 * dot(N, L) * N - L;"),
    ("basic_lighting", "    vec3 Id = Kd.rgb * light0.Ii * lambert(N, L);  // @eq 5.1.1 the reflected diffuse\n"
     "    vec3 I = Ke + ambient(Ka.rgb, Ia_model)  // @eq 5.2.H 5.2.R\n"
     "           + (1.0 / d) * (ambient(Ka.rgb, light0.Ia) + Id + Ks * light0.Is * highlight);",
     "    vec3 diffuse = Kd.rgb * light0.Ii * lambert(N, L);\n    vec3 specular = Ks * light0.Is * highlight;\n"
     "    vec3 I = (Ka.rgb * light0.Ia + diffuse + specular) / d + Ka.rgb * Ia_model + Ke;"),
    ("phong_shading", "return light0_color(v_P, normalize(v_N));", "vec3 N = v_N / length(v_N);\n"
     "    return light0_color(v_P, N);"),
    ("gouraud_shading", "return v_color;", "vec4 I = v_color;\n    return I;"),
]


@pytest.mark.parametrize("name,old,new", EQUIVALENT, ids=[e[0] for e in EQUIVALENT])
def test_an_algebraically_equivalent_rewrite_passes(gl, name, old, new):
    step = samples_of(gl, name, variant(name, old, new))
    assert step.passed, step.lines


@pytest.mark.process
def test_check_renders_against_the_references_and_writes_the_report(tmp_path, capsys):
    (tmp_path / "lambert.glsl").write_text((CHUNKS / "lambert.glsl").read_text())
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "pass sphere-gouraud" in out and out.rstrip().endswith("PASS")
    report = tmp_path / "lambert-report"
    page = (report / "report.html").read_text()
    for kind in ("yours", "chapter"):
        assert (report / "images" / f"sphere-gouraud.{kind}.png").is_file()
        assert f"images/sphere-gouraud.{kind}.png" in page
    assert not (report / "images" / "sphere-gouraud.difference.png").exists()     # equal: nothing to show
    assert "no pixel differs" in page
    assert "reference_images/sphere-gouraud.png" in page and "<details>" in page


@pytest.mark.process
def test_check_of_the_stub_exits_1_and_says_it_is_the_stub(tmp_path, capsys):
    assert main(["exercise", "start", "basic_lighting", str(tmp_path)]) == 0
    assert main(["exercise", "check", "basic_lighting", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "FAIL sphere-gouraud" in out and "note: light0_color in basic_lighting.glsl is still the stub" in out


@pytest.mark.process
def test_no_stub_note_once_the_body_is_written_though_the_todo_comment_stays(tmp_path, capsys):
    assert main(["exercise", "start", "lambert", str(tmp_path)]) == 0
    path = tmp_path / "lambert.glsl"
    path.write_text(path.read_text().replace("return 0.0;", "return max(dot(N, -L), 0.0);"))
    assert "TODO" in path.read_text()
    capsys.readouterr()
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "still the stub" not in out and "TODO" not in out and "hint: the sign of N or of L is flipped" in out


@pytest.mark.process
def test_code_that_is_not_glsl_es_300_fails_at_the_students_line(tmp_path, capsys):
    """max(float, int) compiles on desktop GLSL 3.30 (implicit conversion) but not in GLSL ES 3.00."""
    text = (CHUNKS / "lambert.glsl").read_text().replace("max(dot(N, L), 0.0)", "max(dot(N, L), 0)")
    (tmp_path / "lambert.glsl").write_text(text)
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    line = 1 + text.splitlines().index(next(x for x in text.splitlines() if "max(dot(N, L), 0)" in x))
    assert "compile: FAIL" in out and f"{tmp_path}/lambert.glsl:{line}: 'max'" in out, out
    assert "not as GLSL ES 3.00" in out and "samples:" not in out


@pytest.mark.process
def test_json_gives_the_verdict_as_data(tmp_path, capsys):
    import json

    text = (CHUNKS / "lambert.glsl").read_text().replace("max(dot(N, L), 0.0)", "abs(dot(N, L))")
    (tmp_path / "lambert.glsl").write_text(text)
    assert main(["exercise", "check", "lambert", str(tmp_path), "--json"]) == 1
    r = json.loads(capsys.readouterr().out)
    assert r["passed"] is False and r["samples"]["mistakes"] == ["abs"] and r["samples"]["failed"] == 40
    assert r["samples"]["first_index"] == 40 and [s["name"] for s in r["steps"]] == ["compile", "samples", "renders"]
    assert all(not x["passed"] for x in r["renders"]) and r["report"].endswith("report.html")


@pytest.mark.browser
@pytest.mark.process
def test_the_student_report_fits_a_1280_px_window(tmp_path):
    from shadelab.teach.browser import Browser

    text = (CHUNKS / "lambert.glsl").read_text().replace("max(dot(N, L), 0.0)", "max(dot(N, -L), 0.0)")
    (tmp_path / "lambert.glsl").write_text(text)
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 1
    assert (tmp_path / "lambert-report" / "images" / "sphere-gouraud.difference.png").is_file()
    with Browser() as b:
        page = b.open((tmp_path / "lambert-report" / "report.html").as_uri(), 1280, 900)
        width = page.evaluate("document.documentElement.scrollWidth")
        images = page.evaluate("Array.from(document.images).map(i => i.complete && i.naturalWidth > 0)")
        hint = page.evaluate("document.querySelector('.hint').innerText")
    assert width <= 1280 and images and all(images)
    assert "sign of N or of L is flipped" in hint


@pytest.mark.process
def test_compile_errors_come_in_the_students_own_line_numbers(tmp_path, capsys):
    (tmp_path / "lambert.glsl").write_text("// my Lambert\nfloat lambert(vec3 N, vec3 L) {\n"
                                           "    return max(dot(N, L), 0.0)\n}\n")
    assert main(["exercise", "check", "lambert", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert f"{tmp_path}/lambert.glsl:4" in out, out


def test_bad_input_exits_2_with_one_line(tmp_path, capsys):
    assert main(["exercise", "check", "no_such_exercise", str(tmp_path)]) == 2
    assert main(["exercise", "check", "lambert", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(x.startswith("shadelab: error: ") for x in err)


def test_each_lambert_input_is_of_its_class():
    s = samples.lambert_samples()
    NL = samples.NL(s)
    for label, ok in (("N.L > 0", NL > 0.02), ("N.L < 0", NL < -0.02), ("N.L = 0", NL == 0),
                      ("N = L", np.isclose(NL, 1.0, atol=1e-6))):
        assert ok[s.category == label].all() and (s.category == label).sum() >= 2, label


def test_samples_cover_the_cases_the_hints_need():
    s = samples.specular_samples("blinn")
    N, L, V, n = s.inputs["N"], s.inputs["L"], s.inputs["V"], s.inputs["n"][:, 0]
    NH = lighting.dot(N, lighting.normalize(L + V))
    NL = lighting.dot(N, L)
    assert ((n == 0) & (NL > 0) & (NH < 0)).sum() >= 4        # pow(0, 0) shows there
    assert ((NL < 0) & (NH > 0.3)).sum() >= 4                 # an unguarded highlight shows there


def test_the_ambient_samples_tell_every_mistake_apart_from_the_answer_and_each_other():
    """Each ambient input is of its class, and the uniforms a mistake reads instead of the argument
    (Ia_model, light0.Ia) differ from the Ia of most inputs, so that no model equals another."""
    ex = samples.FUNCTIONS["ambient"]
    s = ex.make()
    Ka, Ia = s.inputs["Ka"], s.inputs["Ia"]
    assert (Ia[s.category == "Ia = 0 (no ambient light)"] == 0).all()
    assert (Ka[s.category == "Ka = 0 (no ambient reflection)"] == 0).all()
    assert (Ia[s.category == "white Ia: I = Ka"] == 1).all() and (Ka[s.category == "Ka = 1: I = Ia"] == 1).all()
    models = [ex.expected(s)] + [m.model(s) for m in ex.mistakes]
    for i, a in enumerate(models):
        for b in models[i + 1:]:
            assert (np.abs(a - b) > 1e-3).any(axis=1).sum() >= 20


def test_the_shadow_matrix_samples_hold_directional_lights_and_the_demos_own():
    """The sampled planes and lights: the demo's floor and lightPos, directional lights (w = 0) and
    points written with w != 1; every expected matrix flattens a point onto its plane."""
    from shadelab.maths import geometry

    ex = samples.FUNCTIONS["shadow_matrix"]
    s = ex.make()
    P, L = s.inputs["plane"], s.inputs["light"]
    assert tuple(P[0]) == pytest.approx(samples.SHADOW_PLANE) and tuple(L[0]) == (5.0, 5.0, 5.0, 1.0)
    assert (L[:, 3] == 0).sum() >= 8 and ((L[:, 3] != 0) & (L[:, 3] != 1)).sum() >= 4
    M = ex.expected(s).reshape(-1, 4, 4).transpose(0, 2, 1)          # column after column -> [row, col]
    np.testing.assert_array_equal(M[0], geometry.shadow_matrix(P[0], L[0]))
    X = np.array([0.3, 0.7, -0.2, 1.0])
    flat = np.einsum("sij,j->si", M, X)
    lit = np.abs(flat[:, 3]) > 1e-3                                 # the point is not at the light's height
    assert np.abs(np.einsum("si,si->s", P, flat)[lit]).max() < 1e-3 * np.abs(flat[lit]).max()


@pytest.mark.parametrize("light", [(5.0, 5.0, 5.0, 1.0), (1.0, 2.0, 1.5, 0.0)])
def test_the_shadow_matrix_renders_draw_the_shadow_through_the_students_matrix(light):
    """steps.students_shadow: the shadow draw takes the matrix the student's function returns for
    the scene's plane and light (the real chunk's equals geometry.shadow_matrix's; a transposed
    one does not); every other draw is the frame's own."""
    from shadelab.backends.gl import GLBackend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides

    scene = with_overrides(load_scene("shadow"), light_position=light)
    frame = build_frame(scene)
    real = (CHUNKS / "shadow_matrix.glsl").read_text()
    transposed = real.replace("outerProduct(light, plane)", "outerProduct(plane, light)")
    for text, equal in ((real, True), (transposed, False)):
        overrides = {"chunks/shadow_matrix.glsl": ("exercises/shadow_matrix.glsl", text)}
        drawn = steps.students_shadow(frame, scene, GLBackend("egl", "plain", overrides))
        for mine, theirs in zip(drawn.draws, frame.draws):
            if theirs.program != "shadow":
                assert mine is theirs
                continue
            assert np.allclose(mine.mvp, theirs.mvp, rtol=1e-6, atol=1e-6) == equal
            assert np.allclose(mine.modelview, theirs.modelview, rtol=1e-6, atol=1e-6) == equal


@pytest.mark.process
def test_a_compile_error_in_a_function_no_program_includes_is_one_line_at_the_students_line(tmp_path, capsys):
    """shadow_matrix is compiled in its harness only (no program includes it): its error is one
    line, in the student's line numbers, as a program's is."""
    text = (CHUNKS / "shadow_matrix.glsl").read_text().replace("dot(plane, light);", "dot(plane, light)")
    (tmp_path / "shadow_matrix.glsl").write_text(text)
    assert main(["exercise", "check", "shadow_matrix", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if "does not build" in x)
    assert line.strip().startswith("the sample harness does not build: ")
    assert f"{tmp_path}/shadow_matrix.glsl:8(2): error: syntax error" in line and "samples:" not in out, out
