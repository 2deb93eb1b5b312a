"""The class benchmark in small: a class of 12 generated (right answers and rewrites, known
mistakes, answers no mistake explains, compile and GLSL ES errors, a loop), graded by `exercise
grade` on every exercise (on hidden inputs too, and once more each student on their variant), and
every row's status and mistake ids as generated; the catalogue holds every mistake the checker
knows."""

from __future__ import annotations

import csv

import pytest

from shadelab.teach import answers, classbench, samples
from shadelab.teach.catalogue import EXERCISES


def test_the_catalogue_holds_every_known_mistake_and_every_kind():
    known = {(n, m.id) for n, f in samples.FUNCTIONS.items() for m in f.mistakes}
    known |= {(n, m) for n, st in samples.STAGES.items() for m, _ in st.mistakes}
    made = {(n, m) for n in EXERCISES for _, ids, _ in classbench.catalogue(n) for m in ids}
    assert made == known
    for n in EXERCISES:
        kinds = [(s, bool(ids)) for s, ids, _ in classbench.catalogue(n)]
        assert {("pass", False), ("fail", True), ("fail", False), ("compile_error", False)} <= set(kinds), n
    assert set(answers.LOOPS) <= set(EXERCISES)


def test_a_row_that_differs_is_named():
    from shadelab.teach.grade import Row
    rows = [Row("s", "lambert", "fail", mistakes=["abs"]), Row("s", "distance_factor", "pass")]
    assert classbench.differences({("s", "lambert"): ("fail", ["abs"]), ("s", "distance_factor"): ("pass", [])},
                                  rows) == []
    assert len(classbench.differences({("s", "lambert"): ("fail", ["min"]), ("t", "lambert"): ("pass", [])},
                                      rows)) == 2


@pytest.mark.process
def test_a_class_of_12_is_graded_as_it_was_generated(tmp_path):
    r = classbench.bench(12, tmp_path, time_limit=3.0, progress=False)
    assert r["checks"] == 12 * len(EXERCISES)
    assert r["differences"] == []
    assert r["time_limits"] == 1
    assert 0 < r["hidden"] < r["checks"] and r["fitted"] == 0        # judged on hidden inputs; none fitted


@pytest.mark.process
def test_a_class_of_12_on_their_variants_is_graded_as_it_was_generated(tmp_path):
    """Each student's own inputs and scenes (--variants): the same verdicts and mistake ids, the
    seed in every row."""
    from shadelab.teach import variants
    r = classbench.bench(12, tmp_path, time_limit=3.0, progress=False, variants=True)
    assert r["differences"] == [] and r["time_limits"] == 1 and r["fitted"] == 0
    rows = list(csv.DictReader((tmp_path / "graded" / "grades.csv").open()))
    seeds = {(r["student"], r["variant_seed"]) for r in rows if r["exercise"] != "(total)"}
    assert seeds == {(f"student{i:03d}", str(variants.seed_of(f"student{i:03d}"))) for i in range(12)}
