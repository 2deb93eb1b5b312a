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

CHUNKS = Path(shaders.glsl_dir()) / "chunks"

LAMBERT = "return max(dot(N, L), 0.0);"
DIST = "return k.x + k.y * dist + k.z * dist * dist;"
GUARD = "    if (dot(N, L) <= 0.0)\n        return 0.0;\n"
H = "vec3 H = normalize(L + V);"
NDOTH = "float NdotH = max(dot(N, H), 0.0);"
POW_B = "return n == 0.0 ? 1.0 : pow(NdotH, n);"
R = "vec3 R = reflect(-L, N);"
RDOTV = "float RdotV = max(dot(R, V), 0.0);"
POW_P = "return n == 0.0 ? 1.0 : pow(RdotV, n);"
BL_L = "L = normalize(VP);"
BL_V = "vec3 V = local_viewer ? normalize(-P) : vec3(0.0, 0.0, 1.0);"
BL_I = "           + (1.0 / d) * (ambient(Ka.rgb, light0.Ia) + Id + Ks * light0.Is * highlight);"
BL_IA = "    vec3 I = Ke + ambient(Ka.rgb, Ia_model)"
BL_RET = "return clamp(vec4(I, Kd.a), 0.0, 1.0);"
BL_H = "float highlight = specular_model == PHONG ? specular_phong(N, L, V, n) : specular_blinn(N, L, V, n);"
BL_D = "d = distance_factor(light0.k, length(VP));"

# (exercise, mistake id, [(old, new), ...]): the mistake as a student writes it
MISTAKES = [
    ("lambert", "no_guard", [(LAMBERT, "return dot(N, L);")]),
    ("lambert", "abs", [(LAMBERT, "return abs(dot(N, L));")]),
    ("lambert", "flipped", [(LAMBERT, "return max(dot(N, -L), 0.0);")]),
    ("lambert", "flipped", [(LAMBERT, "vec3 toLight = -L;  // from the light to the point\n"
                                      "    return max(dot(N, toLight), 0.0);")]),
    ("lambert", "flipped", [(LAMBERT, "return max(dot(-N, L), 0.0);")]),
    ("lambert", "min", [(LAMBERT, "return min(dot(N, L), 0.0);")]),
    ("lambert", "half_lambert", [(LAMBERT, "return 0.5 * dot(N, L) + 0.5;")]),
    ("lambert", "step", [(LAMBERT, "return dot(N, L) > 0.0 ? 1.0 : 0.0;")]),
    ("distance_factor", "reciprocal", [(DIST, "return 1.0 / (k.x + k.y * dist + k.z * dist * dist);")]),
    ("distance_factor", "kq_dist", [(DIST, "return k.x + k.y * dist + k.z * dist;")]),
    ("distance_factor", "k_order", [(DIST, "return k.z + k.y * dist + k.x * dist * dist;")]),
    ("distance_factor", "no_linear", [(DIST, "return k.x + k.z * dist * dist;")]),
    ("specular_blinn", "no_guard", [(GUARD, "")]),
    ("specular_blinn", "unnormalised_H", [(H, "vec3 H = L + V;")]),
    ("specular_blinn", "flipped_V", [(H, "vec3 H = normalize(L - V);")]),
    ("specular_blinn", "phong", [(H, "vec3 H = reflect(-L, N);"), (NDOTH, "float NdotH = max(dot(H, V), 0.0);")]),
    ("specular_blinn", "flipped_L", [(GUARD, "    if (dot(N, -L) <= 0.0)\n        return 0.0;\n"),
                                     (H, "vec3 H = normalize(V - L);")]),
    ("specular_blinn", "flipped_N", [(GUARD, "    vec3 Nin = -N;\n    if (dot(Nin, L) <= 0.0)\n        return 0.0;\n"),
                                     (NDOTH, "float NdotH = max(dot(Nin, H), 0.0);")]),
    ("specular_blinn", "swapped_pow", [(POW_B, "return n == 0.0 ? 1.0 : pow(n, NdotH);")]),
    ("specular_blinn", "pow00", [(POW_B, "return pow(NdotH, n);")]),
    ("specular_blinn", "pow_negative", [(NDOTH, "float NdotH = dot(N, H);")]),
    ("specular_phong", "no_guard", [(GUARD, "")]),
    ("specular_phong", "reflect_sign", [(R, "vec3 R = reflect(L, N);")]),
    ("specular_phong", "reflect_sign", [(RDOTV, "float RdotV = max(dot(R, -V), 0.0);")]),
    ("specular_phong", "blinn", [(R, "vec3 R = normalize(L + V);"), (RDOTV, "float RdotV = max(dot(N, R), 0.0);")]),
    ("specular_phong", "flipped_L", [(GUARD, "    vec3 toLight = -L;\n    if (dot(N, toLight) <= 0.0)\n"
                                             "        return 0.0;\n"), (R, "vec3 R = reflect(-toLight, N);")]),
    ("specular_phong", "flipped_N", [(GUARD, "    if (dot(-N, L) <= 0.0)\n        return 0.0;\n"),
                                     (R, "vec3 R = reflect(-L, -N);")]),
    ("specular_phong", "swapped_pow", [(POW_P, "return n == 0.0 ? 1.0 : pow(n, RdotV);")]),
    ("specular_phong", "pow00", [(POW_P, "return pow(RdotV, n);")]),
    ("specular_phong", "pow_negative", [(RDOTV, "float RdotV = dot(R, V);")]),
    ("basic_lighting", "no_clamp", [(BL_RET, "return vec4(I, Kd.a);")]),
    ("basic_lighting", "d_on_all", [(BL_IA, "    vec3 I = (Ke + ambient(Ka.rgb, Ia_model)) / d")]),
    ("basic_lighting", "no_model_ambient", [(BL_IA, "    vec3 I = Ke")]),
    ("basic_lighting", "no_light_ambient", [("(1.0 / d) * (ambient(Ka.rgb, light0.Ia) + ", "(1.0 / d) * (")]),
    ("basic_lighting", "blinn_only", [(BL_H, "float highlight = specular_blinn(N, L, V, n);")]),
    ("basic_lighting", "infinite_viewer", [(BL_V, "vec3 V = vec3(0.0, 0.0, 1.0);")]),
    ("basic_lighting", "unnormalised_L", [(BL_L, "L = VP;")]),
    ("basic_lighting", "d_multiplies", [(BL_I, BL_I.replace("+ (1.0 / d) * (", "+ d * ("))]),
    ("basic_lighting", "flipped_L", [(BL_L, "L = normalize(P - light0.position.xyz / light0.position.w);"),
                                     ("L = normalize(light0.position.xyz);", "L = -normalize(light0.position.xyz);")]),
    ("basic_lighting", "flipped_V", [(BL_V, "vec3 V = local_viewer ? normalize(P) : vec3(0.0, 0.0, -1.0);")]),
    ("basic_lighting", "position_as_direction", [(BL_L, "L = normalize(light0.position.xyz);")]),
    ("basic_lighting", "alpha_one", [(BL_RET, "return clamp(vec4(I, 1.0), 0.0, 1.0);")]),
    ("basic_lighting", "clamp_light_only", [(BL_IA, "    vec3 I = Ke + ambient(Ka.rgb, Ia_model) + clamp("),
                                            (BL_I, BL_I.replace("+ (1.0 / d) * (", "(").replace(
                                                "highlight);", "highlight) / d, 0.0, 1.0);")),
                                            (BL_RET, "return vec4(I, Kd.a);")]),
]

# (exercise, [(old, new), ...]): rewrites that compute the same function
EQUIVALENT = [
    ("lambert", [(LAMBERT, "return clamp(dot(N, L), 0.0, 1.0);")]),
    ("lambert", [(LAMBERT, "return max(0.0, dot(L, N));")]),
    ("lambert", [(LAMBERT, "float NdotL = dot(N, L);\n    if (NdotL < 0.0)\n        NdotL = 0.0;\n"
                           "    return NdotL;")]),
    ("lambert", [(LAMBERT, "float c = dot(L, N);\n    return 0.5 * (c + abs(c));")]),
    ("lambert", [(LAMBERT, "return N.x * L.x + N.y * L.y + N.z * L.z > 0.0 ? N.x * L.x + N.y * L.y + N.z * L.z "
                           ": 0.0;")]),
    ("lambert", [(LAMBERT, "return max(-dot(-N, L), 0.);")]),
    ("distance_factor", [(DIST, "return dot(k, vec3(1.0, dist, dist * dist));")]),
    ("distance_factor", [(DIST, "float a = k.x + k.y * dist + k.z * dist * dist;\n    return a;")]),
    ("distance_factor", [(DIST, "return k[0] + dist * (k[1] + k[2] * dist);")]),
    ("distance_factor", [(DIST, "return k.x + k.y * dist + k.z * pow(dist, 2.0);")]),
    ("distance_factor", [(DIST, "float kc = k.x, kl = k.y, kq = k.z;\n"
                                "    return kc + kl * dist + kq * dist * dist;")]),
    ("distance_factor", [(DIST, "return k.z * dist * dist + k.y * dist + k.x;")]),
    ("specular_blinn", [(H, "vec3 H = (L + V) / length(L + V);")]),
    ("specular_blinn", [(H, "vec3 H = (L + V) * inversesqrt(dot(L + V, L + V));"),
                        (POW_B, "return n > 0.0 ? exp(n * log(NdotH)) : 1.0;")]),
    ("specular_blinn", [(NDOTH, "float NdotH = clamp(dot(H, N), 0.0, 1.0);")]),
    ("specular_blinn", [(GUARD, "    if (!(dot(L, N) > 0.0)) { return 0.0; }\n")]),
    ("specular_blinn", [(POW_B, "if (n == 0.0)\n        return 1.0;\n    return pow(NdotH, n);")]),
    ("specular_blinn", [(GUARD, ""), (POW_B, "float f = dot(N, L) > 0.0 ? 1.0 : 0.0;\n"
                                            "    return f * (n == 0.0 ? 1.0 : pow(NdotH, n));")]),
    ("specular_phong", [(R, "vec3 R = 2.0 * dot(N, L) * N - L;")]),
    ("specular_phong", [(R, "vec3 R = -reflect(L, N);")]),
    ("specular_phong", [(R, "vec3 R = reflect(-V, N);"), (RDOTV, "float RdotV = max(dot(R, L), 0.0);")]),
    ("specular_phong", [(RDOTV, "float RdotV = clamp(dot(V, R), 0.0, 1.0);")]),
    ("specular_phong", [(POW_P, "if (n == 0.0)\n        return 1.0;\n    return pow(RdotV, n);")]),
    ("specular_phong", [(GUARD, "    float NdotL = dot(N, L);\n    if (NdotL <= 0.0)\n        return 0.0;\n"),
                        (R, "vec3 R = 2.0 * NdotL * N - L;")]),
    ("basic_lighting", [(BL_IA, "    vec3 diffuse = Kd.rgb * light0.Ii * max(dot(N, L), 0.0);\n"
                                "    vec3 specular = Ks * light0.Is * highlight;\n"
                                "    vec3 I = (Ka.rgb * light0.Ia + diffuse + specular) / d + Ka.rgb * Ia_model + Ke;\n"
                                "    vec3 unused = Ke"),
                        ]),
    ("basic_lighting", [(BL_RET, "return vec4(clamp(I, 0.0, 1.0), Kd.a);")]),
    ("basic_lighting", [(BL_RET, "return vec4(min(max(I, vec3(0.0)), vec3(1.0)), clamp(Kd.a, 0.0, 1.0));")]),
    ("basic_lighting", [(BL_V, "vec3 V = vec3(0.0, 0.0, 1.0);\n    if (local_viewer)\n        V = -normalize(P);")]),
    ("basic_lighting", [(BL_L, "L = VP / length(VP);"), (BL_D, "d = light0.k.x + light0.k.y * length(VP) "
                                                              "+ light0.k.z * dot(VP, VP);")]),
    ("basic_lighting", [(BL_H, "float highlight = specular_blinn(N, L, V, n);\n"
                               "    if (specular_model == PHONG)\n        highlight = specular_phong(N, L, V, n);")]),
    ("phong_shading", [("return light0_color(v_P, normalize(v_N));",
                        "vec3 N = v_N / length(v_N);\n    return light0_color(v_P, N);")]),
    ("phong_shading", [("return light0_color(v_P, normalize(v_N));",
                        "return light0_color(v_P, v_N * inversesqrt(dot(v_N, v_N)));")]),
    ("phong_shading", [("return light0_color(v_P, normalize(v_N));",
                        "vec3 N = normalize(v_N);\n    vec4 I = light0_color(v_P, N);\n    return I;")]),
    ("phong_shading", [("return light0_color(v_P, normalize(v_N));",
                        "return light0_color(v_P, normalize(2.0 * v_N));")]),
    ("phong_shading", [("v_P = P;", "v_P = vec3(P);")]),
    ("phong_shading", [("return light0_color(v_P, normalize(v_N));",
                        "return light0_color(v_P, normalize(v_N)).rgba;")]),
]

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
    if name == "phong_shading":
        step = phong_step(text)
        assert step.passed, step.lines
        return
    verdict, _, _ = run(gl, name, text)
    assert verdict.passed and not verdict.hints


def phong_step(text: str):
    from shadelab.backends.gl import GLBackend
    overrides = {"chunks/phong_shading.glsl": ("exercises/phong_shading.glsl", text)}
    return steps.samples_step(catalogue.exercise("phong_shading"), overrides, GLBackend("egl", "plain", overrides))


@pytest.mark.parametrize("name,edits", EQUIVALENT, ids=[f"{e[0]}:{i}" for i, e in enumerate(EQUIVALENT)])
def test_an_equivalent_rewrite_passes_with_no_hint(gl, name, edits):
    text = variant(name, edits)
    if name == "phong_shading":
        step = phong_step(text)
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
    ("specular_blinn", [(GUARD, ""), (H, "vec3 H = L + V;")]),           # two mistakes at once
    ("specular_phong", [(POW_P, "return pow(RdotV, n + 1.0);")]),
    ("distance_factor", [(DIST, "return k.x + k.y * dist + k.z * dist * dist + 0.01;")]),
    ("basic_lighting", [(BL_RET, "return clamp(vec4(I * 0.98, Kd.a), 0.0, 1.0);")]),
]


@pytest.mark.parametrize("name,edits", UNKNOWN, ids=[f"{e[0]}:{i}" for i, e in enumerate(UNKNOWN)])
def test_a_wrong_answer_that_is_no_listed_mistake_gets_no_hint(gl, name, edits):
    verdict, _, _ = run(gl, name, variant(name, edits))
    assert not verdict.passed and verdict.mistakes == [], verdict.mistakes
