"""The grader's scores as an instructor reads them (shadelab.teach.grade): an exercise earns each
passing step's weight and no other (partial credit, docs/instructors.md), out of the weights' sum
whatever happened; a student's summary row adds the exercises up and counts the passes; a
Gradescope results.json gives the points earned, a test passed only when its exercise passed;
fractions are kept. Judged on verdicts made by hand, so each figure has one right value."""

from __future__ import annotations

import csv
import io

import pytest

from shadelab.errors import UsageError
from shadelab.teach import grade

WEIGHTS = {"compile": 1.0, "samples": 2.5, "renders": 0.5}        # a fraction on purpose


def verdict(tmp_path, *steps: bool | None, limit: dict | None = None) -> dict:
    """check_result's keys: the steps that ran (True passed, False failed; None: not run, as
    after a step that failed), the report under tmp_path."""
    ran = [{"name": s, "passed": p, "lines": [] if p else [f"{s} failed"]}
           for s, p in zip(grade.STEPS, steps) if p is not None]
    return {"steps": ran, "passed": all(steps) and len(steps) == len(grade.STEPS) and not limit,
            "report": str(tmp_path / "students" / "ada" / "report.html"), "limit": limit,
            "samples": {"mistakes": ["m1"], "hints": ["h1"]}}


def row(tmp_path, *steps, weights=WEIGHTS, limit=None, name="lambert", student="ada") -> grade.Row:
    s = grade.Student(student, student, tmp_path)
    return grade.row_of(s, name, verdict(tmp_path, *steps, limit=limit), weights, 1.25, "", tmp_path)


@pytest.mark.parametrize("steps, score", [
    ((True, True, True), 4.0), ((True, True, False), 3.5), ((True, False, None), 1.0), ((True, False, True), 1.5),
    ((False, None, None), 0.0), ((True, None, None), 1.0), ((False, True, True), 3.0)])
def test_an_exercise_earns_each_passing_steps_weight_out_of_their_sum(tmp_path, steps, score):
    r = row(tmp_path, *steps)
    assert (r.score, r.max_score) == (score, 4.0)
    assert r.steps == {s: ("" if p is None else "pass" if p else "fail") for s, p in zip(grade.STEPS, steps)}


def test_a_limit_keeps_the_points_of_the_steps_that_passed_before_it(tmp_path):
    r = row(tmp_path, True, True, False, limit={"kind": "time", "line": "FAIL: time limit"})
    assert (r.status, r.score, r.max_score, r.detail) == ("time", 3.5, 4.0, "FAIL: time limit")


def test_an_answer_fitted_to_the_shown_inputs_fails_without_the_samples_points(tmp_path):
    """Every step passes on the shown inputs, 3 of 40 hidden inputs differ: a fail, worth the
    compile and renders steps only; hidden inputs that all pass take nothing away."""
    s = grade.Student("ada", "ada", tmp_path)
    fitted = {**verdict(tmp_path, True, True, True), "hidden": {"failed": 3, "count": 40}}
    r = grade.row_of(s, "lambert", fitted, WEIGHTS, 1.0, "", tmp_path)
    assert (r.status, r.score, r.max_score) == ("fail", 1.5, 4.0)
    assert r.detail.startswith("3 of 40 hidden inputs differ")
    honest = {**verdict(tmp_path, True, True, True), "hidden": {"failed": 0, "count": 40}}
    r = grade.row_of(s, "lambert", honest, WEIGHTS, 1.0, "", tmp_path)
    assert (r.status, r.score) == ("pass", 4.0)


def test_the_default_weights_are_the_guides():
    """docs/instructors.md, Partial credit: compile 1, samples 2, renders 1."""
    assert grade.DEFAULT_WEIGHTS == {"compile": 1.0, "samples": 2.0, "renders": 1.0}
    assert grade.read_weights(None) == grade.DEFAULT_WEIGHTS


def test_a_missing_exercise_scores_0_out_of_the_full_weights(tmp_path):
    s = grade.Student("ada", "ada", tmp_path)
    r = grade.check_one(None, s, "lambert", tmp_path, WEIGHTS, "egl", 10.0)
    assert (r.status, r.score, r.max_score) == ("missing", 0.0, 4.0)


def students_rows(tmp_path):
    ada = [row(tmp_path, True, True, True), row(tmp_path, True, False, True, name="blinn"),
           row(tmp_path, True, True, False, name="phong")]
    bo = [row(tmp_path, False, None, None, student="bo"), row(tmp_path, True, True, True, name="blinn", student="bo")]
    return [grade.Student("ada", "ada", tmp_path), grade.Student("bo", "bo", tmp_path)], ada + bo


def test_the_summary_row_adds_the_exercises_and_counts_the_passes(tmp_path):
    students, rows = students_rows(tmp_path)
    ada, bo = (grade.summary(s, rows) for s in students)
    assert (ada["status"], ada["score"], ada["max_score"]) == ("1 of 3 passed", 9, 12)    # 4 + 1.5 + 3.5
    assert (bo["status"], bo["score"], bo["max_score"]) == ("1 of 2 passed", 4, 8)
    table = list(csv.DictReader(io.StringIO(grade.csv_text(students, rows))))
    assert [(r["student"], r["exercise"], r["score"], r["max_score"]) for r in table] == [
        ("ada", "lambert", "4", "4"), ("ada", "blinn", "1.5", "4"), ("ada", "phong", "3.5", "4"),
        ("ada", grade.SUMMARY, "9", "12"), ("bo", "lambert", "0", "4"), ("bo", "blinn", "4", "4"),
        ("bo", grade.SUMMARY, "4", "8")]


def test_results_json_gives_the_points_earned_and_passes_only_what_passed(tmp_path):
    _, rows = students_rows(tmp_path)
    data = grade.results_json([r for r in rows if r.student == "ada"])
    assert data["score"] == 9
    assert [(t["name"], t["score"], t["max_score"], t["status"]) for t in data["tests"]] == [
        ("lambert", 4, 4, "passed"), ("blinn", 1.5, 4, "failed"), ("phong", 3.5, 4, "failed")]
    assert "samples: fail" in data["tests"][1]["output"] and "hint: h1" in data["tests"][1]["output"]


def test_a_fraction_is_written_as_a_fraction():
    assert [grade._number(x) for x in (4.0, 1.5, 0.25, 2 / 3)] == [4, 1.5, 0.25, 0.6667]


def test_a_weight_of_0_is_a_step_that_counts_for_nothing_and_all_0_is_refused(tmp_path):
    w = tmp_path / "w.toml"
    w.write_text("compile = 0\nrenders = 0\n")
    assert grade.read_weights(w) == {"compile": 0.0, "samples": 2.0, "renders": 0.0}
    assert row(tmp_path, True, True, True, weights=grade.read_weights(w)).score == 2.0
    w.write_text("compile = 0\nsamples = 0\nrenders = 0\n")
    with pytest.raises(UsageError, match="every weight is 0"):
        grade.read_weights(w)
