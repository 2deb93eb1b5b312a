"""The checker's hints: each classic mistake, written as a student writes it, gets exactly its own
hint; the real chunk and equivalent rewrites of it pass with none; the playground's judging rule
(lesson_data + judge_data, plain lists) gives the same verdict as judge(). The functions run for
real on llvmpipe (transform feedback)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from shadelab import shaders
from shadelab.teach import catalogue, lessons, samples, steps, stubs
from shadelab.teach.answers import AMB, BL_RET, DIST, EQUIVALENT, GUARD, LAMBERT, POW_P, SM, SM_DOT, H
from shadelab.teach.answers import MISTAKES as ALL_MISTAKES

CHUNKS = Path(shaders.glsl_dir()) / "chunks"

# the answers a student might write, as the class benchmark generates them: the stages' (5.3, 5.4) below, judged
# per pixel, with tests of their own
MISTAKES = [m for m in ALL_MISTAKES if m[0] not in samples.STAGES]
STAGE_MISTAKES = [m for m in ALL_MISTAKES if m[0] in samples.STAGES]

PHONG_MISTAKES = [   # (mistake id, edits): 5.4 as a student gets it wrong
    ("unnormalised_N", [("return light0_color(v_P, normalize(v_N));", "return light0_color(v_P, v_N);")]),
    ("object_space", [("v_P = P;", "v_P = in_P;"), ("v_N = N;", "v_N = in_N;")]),
]


@pytest.mark.parametrize("mistake,edits", PHONG_MISTAKES, ids=[m[0] for m in PHONG_MISTAKES])
def test_a_phong_shading_mistake_gets_its_hint_and_no_other(mistake, edits):
    step = phong_step(variant("phong_shading", edits))
    hints = dict(samples.PHONG_SHADING_MISTAKES)
    assert not step.passed
    assert [x for x in step.lines if x.startswith("hint:")] == [f"hint: {hints[mistake]}"], step.lines


@pytest.mark.parametrize("name,mistake,edits", STAGE_MISTAKES,
                         ids=[f"{m[0]}:{m[1]}:{i}" for i, m in enumerate(STAGE_MISTAKES)])
def test_a_stage_mistake_written_as_a_student_writes_it_gets_its_hint_and_no_other(name, mistake, edits):
    step = stage_step(name, variant(name, edits))
    hints = dict(samples.STAGES[name].mistakes)
    assert not step.passed
    assert [x for x in step.lines if x.startswith("hint:")] == [f"hint: {hints[mistake]}"], step.lines


def test_every_stage_mistake_has_a_written_variant():
    written = {(m[0], m[1]) for m in STAGE_MISTAKES}
    assert {(n, m) for n, st in samples.STAGES.items() for m, _ in st.mistakes if m != "per_vertex"} == written


def test_the_gouraud_shading_stub_is_no_mistake():
    step = stage_step("gouraud_shading", stubs.stub(catalogue.exercise("gouraud_shading")))
    assert not step.passed and not any(x.startswith("hint:") for x in step.lines), step.lines


def test_the_phong_shading_stub_is_lighting_per_vertex():
    step = phong_step(stubs.stub(catalogue.exercise("phong_shading")))
    hints = dict(samples.PHONG_SHADING_MISTAKES)
    assert [x for x in step.lines if x.startswith("hint:")] == [f"hint: {hints['per_vertex']}"], step.lines


def variant(name: str, edits: list) -> str:
    text = (CHUNKS / f"{name}.glsl").read_text()
    for old, new in edits:
        if old.startswith("L = normalize(light0.position.xyz);") and old not in text:
            continue
        assert old in text, (name, old)
        text = text.replace(old, new)
    return text


@pytest.fixture(scope="module")
def gl():
    from shadelab.backends.gl import GLBackend
    return GLBackend("egl", "plain")


def run(gl, name: str, text: str):
    overrides = {f"chunks/{name}.glsl": (f"exercises/{name}.glsl", text)}
    return steps.sampled(name, gl.ctx, overrides)


@pytest.mark.parametrize("name,mistake,edits", MISTAKES, ids=[f"{m[0]}:{m[1]}:{i}" for i, m in enumerate(MISTAKES)])
def test_a_mistake_written_as_a_student_writes_it_gets_its_hint_and_no_other(gl, name, mistake, edits):
    verdict, _, _ = run(gl, name, variant(name, edits))
    assert not verdict.passed
    assert verdict.mistakes == [mistake], (verdict.mistakes, verdict.first)


@pytest.mark.parametrize("name", list(samples.FUNCTIONS))
def test_each_mistakes_model_fed_as_the_answer_gets_exactly_its_hint(name):
    ex = samples.FUNCTIONS[name]
    s = ex.make()
    for m in ex.mistakes:
        if m.model is None:
            continue
        v = steps.verdict(ex, s, m.model(s).reshape(len(s.category), -1))
        assert not v.passed and v.mistakes == [m.id], (m.id, v.mistakes)


def test_every_mistake_has_a_written_variant():
    written = {(m[0], m[1]) for m in MISTAKES}
    assert {(n, m.id) for n, ex in samples.FUNCTIONS.items() for m in ex.mistakes} == written


@pytest.mark.parametrize("name", list(catalogue.EXERCISES))
def test_the_real_chunk_passes_with_no_hint(gl, name):
    text = (CHUNKS / f"{name}.glsl").read_text()
    if name in samples.STAGES:
        step = stage_step(name, text)
        assert step.passed, step.lines
        return
    verdict, _, _ = run(gl, name, text)
    assert verdict.passed and not verdict.hints


def stage_step(name: str, text: str):
    from shadelab.backends.gl import GLBackend
    overrides = {f"chunks/{name}.glsl": (f"exercises/{name}.glsl", text)}
    return steps.samples_step(catalogue.exercise(name), overrides, GLBackend("egl", "plain", overrides))


def phong_step(text: str):
    return stage_step("phong_shading", text)


@pytest.mark.parametrize("name,edits", EQUIVALENT, ids=[f"{e[0]}:{i}" for i, e in enumerate(EQUIVALENT)])
def test_an_equivalent_rewrite_passes_with_no_hint(gl, name, edits):
    text = variant(name, edits)
    if name in samples.STAGES:
        step = stage_step(name, text)
        assert step.passed and not any(x.startswith("hint:") for x in step.lines), step.lines
        return
    verdict, _, _ = run(gl, name, text)
    assert verdict.passed and not verdict.hints, (verdict.first, verdict.hints)


def test_six_equivalent_rewrites_per_function():
    counts = {n: sum(e[0] == n for e in EQUIVALENT) for n in catalogue.EXERCISES}
    assert min(counts.values()) >= 6, counts


@pytest.mark.parametrize("name,mistake,edits", MISTAKES[::4], ids=[f"{m[0]}:{m[1]}" for m in MISTAKES[::4]])
def test_the_ports_rule_on_plain_lists_gives_the_same_verdict(gl, name, mistake, edits):
    data = json.loads(json.dumps(lessons.lesson_data(name), allow_nan=False))
    verdict, _, got = run(gl, name, variant(name, edits))
    ported = lessons.judge_data(data, got.astype(float).tolist())
    assert ported == {"passed": verdict.passed, "failed": verdict.failed, "first": verdict.first_index,
                      "mistakes": verdict.mistakes}


def test_lesson_data_holds_what_the_harness_feeds():
    for name in catalogue.EXERCISES:
        d = lessons.lesson_data(name)
        assert d["formula"] and len(d["why"]) == 2 and "TODO" in d["stub"]
        if d["samples"] is None:
            continue
        s = d["samples"]
        rows = {len(v) for v in s["attributes"].values()} | {len(s["expected"]), len(s["category"])}
        assert len(rows) == 1
        harness = (Path(shaders.glsl_dir()) / d["harness"]).read_text()
        assert all(f"in {'float' if len(v[0]) == 1 else f'vec{len(v[0])}'} {k};" in harness
                   for k, v in s["attributes"].items())


UNKNOWN = [   # wrong answers that are no listed mistake: a wrong diagnosis is worse than none
    ("lambert", [(LAMBERT, "return 0.5 * max(dot(N, -L), 0.0);")]),
    ("lambert", [(LAMBERT, "return max(dot(N, L), 0.0) * 0.9;")]),
    ("lambert", [(LAMBERT, "return max(dot(N, L), 0.1);")]),
    ("ambient", [(AMB, "return Ka * Ia + 0.01;")]),
    ("ambient", [(AMB, "return max(Ka, Ia);")]),
    ("ambient", [(AMB, "return Ka * Ia.r;")]),
    ("shadow_matrix", [(SM, "return mat4(1.0);")]),
    ("gouraud_shading", [("return v_color;", "return vec4(v_color.rgb, 0.5 * v_color.a) + vec4(0.1, 0.0, 0.0, 0.0);")]),
    ("gouraud_shading", [("v_color = light0_color(P, N);", "v_color = light0_color(P, -N);")]),
    ("shadow_matrix", [(SM, "return outerProduct(light, plane);")]),
    ("shadow_matrix", [(SM_DOT, "float PdotL = dot(plane.xyz, light.xyz);"),      # two mistakes at once
                       (SM, "return PdotL * mat4(1.0) - outerProduct(plane, light);")]),
    ("specular_blinn", [(GUARD, ""), (H, "vec3 H = L + V;")]),           # two mistakes at once
    ("specular_phong", [(POW_P, "return pow(RdotV, n + 1.0);")]),
    ("distance_factor", [(DIST, "return k.x + k.y * dist + k.z * dist * dist + 0.01;")]),
    ("basic_lighting", [(BL_RET, "return clamp(vec4(I * 0.98, Kd.a), 0.0, 1.0);")]),
]


@pytest.mark.parametrize("name,edits", UNKNOWN, ids=[f"{e[0]}:{i}" for i, e in enumerate(UNKNOWN)])
def test_a_wrong_answer_that_is_no_listed_mistake_gets_no_hint(gl, name, edits):
    if name in samples.STAGES:
        step = stage_step(name, variant(name, edits))
        assert not step.passed and not any(x.startswith("hint:") for x in step.lines), step.lines
        return
    verdict, _, _ = run(gl, name, variant(name, edits))
    assert not verdict.passed and verdict.mistakes == [], verdict.mistakes
