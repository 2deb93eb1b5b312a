"""The lesson export: what the playground's lesson mode needs to judge an exercise as the command does.

lesson_data gives one exercise's samples, expected values, mistake models and tolerance as plain
JSON lists, and states the judging rule for a port; judge_data runs that rule
(shadelab.teach.judging.judge, the command's own) on those lists, as the page does.
"""

from __future__ import annotations

import numpy as np

from shadelab.output.files import jsonable
from shadelab.teach import judging
from shadelab.teach.catalogue import exercise
from shadelab.teach.samples import FUNCTIONS, STAGES
from shadelab.teach.stubs import stub

LESSON_SCHEMA = 1


def _rows(a: np.ndarray) -> list:
    """(S, k) as a list of S lists of k floats, every one finite (JSON has no NaN)."""
    a = np.asarray(a, np.float64).reshape(len(a), -1)
    assert np.isfinite(a).all(), "a sampled value or a model output is not finite"
    return a.tolist()


def lesson_data(name: str) -> dict:
    """Everything a port (the playground's lesson mode) needs to judge exercise `name` as
    `shadelab exercise check` judges its sampled inputs; JSON-serialisable. Schema 1:

        schema       1
        name         "lambert"; section "5.1.1"; summary: one line
        formula      the formula to write, text ("max(N.L, 0)")
        why          [two lines of text]
        stub         the text `shadelab exercise start NAME` writes (the student's file)
        chunk        the glsl/ path the student's file replaces ("chunks/lambert.glsl")
        harness      the glsl/ path of the vertex shader that runs it ("harness/lambert.vert"), or
                     null (a stage, gouraud_shading or phong_shading: judged per pixel; samples is
                     null and `stage` says how)
        stage        (a stage only) {shading: the shading the student's chunk renders with,
                      words: what the pixels are of, requests: [{scene, width, height, shading,
                      slices, stacks, axes, marker, (shininess)}], models: [{id, edits: [[old,
                      new], ...]}]: a mistake as the real chunk with these edits, run for real,
                      shadings: {id: shading}: a mistake as the chapter's render with that shading}
        varying      the transform-feedback output of the harness ("result"), `components` floats
        source       where the expected values come from, in the check's words ("lighting.py")
        components   the floats of one result: 1 (a float), 3 (a vec3), 4 (a vec4) or 16 (a mat4,
                     column after column, as GLSL lays it out)
        tolerance    {"rtol": r, "atol": a}
        samples      {attributes: {"sample_N": [[x, y, z], ...], ...}  one row per input, S rows
                      category:   [S strings], the class of each input, for people
                      calls:      [S strings], the call in words ("lambert(N=(...), L=(...))")
                      batch:      [S ints] or null: input i runs under uniforms[batch[i]]
                      uniforms:   [{GLSL uniform name: number | bool | [numbers]}, ...] ([] if none)
                      expected:   [S lists of `components` floats], `source` in float64}
        mistakes     [{id, hint,
                       model:    [S lists of `components` floats]: what the mistake computes, or null
                       explains: [S bools] (model null): inputs where its undefined result may show}]

    The judging rule, with got[i] the harness's float32 output for input i, as float64:
      close(a, b) at i  <=>  for every component c: a[i][c] is finite and
                             |a[i][c] - b[i][c]| <= atol + rtol * |b[i][c]|
      ok[i]  = close(got, expected) at i; the exercise passes when ok[i] for every i; else the
      first failing input is the smallest i with not ok[i].
      A failing answer gets the hint of each mistake m, in list order, for which
        m.model is not null and close(got, m.model) at every i, or
        m.model is null and m.explains[i] for every i with not ok[i].
      A passing answer gets no hint. (This is shadelab.teach.judging.judge, which the command
      runs too; judge_data below runs it on these lists.)

    Running the harness in WebGL2: assemble `harness` for GLSL ES 3.00 with the student's text in
    place of `chunk` (the include rule of shadelab.shaders), link it with any fragment shader,
    capture `varying` by transform feedback (RASTERIZER_DISCARD, POINTS, one vertex per input)
    with each attribute from samples.attributes; with batch, draw each batch's inputs (they are
    consecutive) under its uniforms. A stage has no harness: its mistakes (model and explains
    null) are judged per pixel (shadelab.teach.steps.stage_samples), a mistake named where the
    student's pixels equal its model's on every request at the project's bar for equal images.
    """
    ex = exercise(name)
    out = {"schema": LESSON_SCHEMA, "name": ex.name, "section": ex.equation, "summary": ex.summary,
           "formula": ex.formula, "why": list(ex.why), "stub": stub(ex), "chunk": f"chunks/{ex.name}.glsl",
           "tolerance": {"rtol": judging.RTOL, "atol": judging.ATOL}}
    if name in STAGES:
        st = STAGES[name]
        stage = {"shading": st.shading, "words": st.words,
                 "requests": [{"scene": scene, **st.pixel_request, **extra} for scene, extra in st.requests],
                 "models": [{"id": m, "edits": [list(e) for e in edits]} for m, edits in st.models],
                 "shadings": dict(st.shadings)}
        return {**out, "harness": None, "varying": None, "components": None, "samples": None, "stage": stage,
                "mistakes": [{"id": i, "hint": h, "model": None, "explains": None} for i, h in st.mistakes]}
    fn = FUNCTIONS[name]
    s = fn.make()
    count = len(s.category)
    samples = {"attributes": {f"sample_{k}": _rows(v) for k, v in s.inputs.items()},
               "category": [str(c) for c in s.category], "calls": [fn.call(s, i) for i in range(count)],
               "batch": None if s.batch is None else [int(b) for b in s.batch],
               "uniforms": [{k: jsonable(v) for k, v in b.items()} for b in s.batches],
               "expected": _rows(fn.expected(s))}
    mistakes = [{"id": m.id, "hint": m.hint, "model": _rows(m.model(s)) if m.model is not None else None,
                 "explains": None if m.model is not None else [bool(x) for x in m.explains(s)]}
                for m in fn.mistakes]
    return {**out, "harness": f"harness/{ex.name}.vert", "varying": "result", "components": fn.components,
            "source": fn.source, "samples": samples, "mistakes": mistakes}


def judge_data(data: dict, got: list) -> dict:
    """lesson_data's judging rule on plain lists, as a port runs it: {passed, failed, first, mistakes}."""
    tol = data["tolerance"]
    v = judging.judge(got, data["samples"]["expected"],
                      [(m["id"], m["model"], m["explains"]) for m in data["mistakes"]], tol["rtol"], tol["atol"])
    return {"passed": v.passed, "failed": v.failed, "first": v.first_index, "mistakes": v.mistakes}
