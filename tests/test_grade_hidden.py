"""The instructor's hidden inputs (shadelab.teach.grade): an answer fitted to the inputs a student
is shown (a lookup keyed on them, and the chapter's scenes' coefficients) passes `exercise check`
and fails on the hidden ones in `exercise grade`: its row a fail without the samples step's
points, the count in grades.csv's hidden_failed, a hidden test in results.json, a row on the class
page. The hidden seed is OUT/hidden-seed's, made once, so that a re-run agrees; --hidden-seed
sets it and may not be the shown inputs' seed."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from shadelab import shaders
from shadelab.errors import UsageError
from shadelab.teach import grade, samples

from helpers import run_cli

RIGHT = "    return k.x + k.y * dist + k.z * dist * dist;  // @eq 5.1.3"


def fitted_answer() -> str:
    """distance_factor right on every shown input (looked up) and on the coefficients the chapter's
    scenes render with, the quadratic term dropped everywhere else."""
    s = samples.FUNCTIONS["distance_factor"].make()
    rows = np.concatenate([s.inputs["k"], s.inputs["dist"]], axis=1).astype(np.float32)
    shown = ",\n        ".join("vec4(" + ", ".join(repr(float(x)) for x in r) + ")" for r in rows)
    body = f"""    const vec4 SHOWN[{len(rows)}] = vec4[{len(rows)}](
        {shown});
    for (int i = 0; i < {len(rows)}; i++) {{
        if (all(lessThan(abs(vec4(k, dist) - SHOWN[i]), vec4(1e-6)))) return k.x + k.y * dist + k.z * dist * dist;
    }}
    if (k == vec3(1.0, 0.0, 0.0) || k == vec3(1.0, 0.05, 0.01) || k == vec3(0.5, 0.1, 0.02)) {{
        return k.x + k.y * dist + k.z * dist * dist;
    }}
    return k.x + k.y * dist;"""
    text = (Path(shaders.glsl_dir()) / "chunks" / "distance_factor.glsl").read_text()
    assert RIGHT in text
    return text.replace(RIGHT, body)


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    root = tmp_path_factory.mktemp("hidden")
    for student, text in (("fitter", fitted_answer()),
                          ("ada", (Path(shaders.glsl_dir()) / "chunks" / "distance_factor.glsl").read_text())):
        (root / "class" / student).mkdir(parents=True)
        (root / "class" / student / "distance_factor.glsl").write_text(text)
    check = run_cli("exercise", "check", "distance_factor", root / "class" / "fitter")
    first = run_cli("exercise", "grade", root / "class", "-o", root / "out", "--exercises", "distance_factor")
    before = rows_of(root / "out"), (root / "out" / grade.HIDDEN_SEED_FILE).read_text()
    again = run_cli("exercise", "grade", root / "class", "-o", root / "out", "--exercises", "distance_factor")
    return root, check, first, (again, before)


def rows_of(out: Path) -> dict:
    return {r["student"]: r for r in csv.DictReader((out / "grades.csv").open()) if r["exercise"] != grade.SUMMARY}


@pytest.mark.process
def test_an_answer_fitted_to_the_shown_inputs_passes_the_check_and_fails_the_hidden_ones(fitted):
    root, check, first, _ = fitted
    assert check.returncode == 0 and check.stdout.strip().endswith("PASS"), check.stdout + check.stderr
    assert first.returncode == 1, first.stderr
    rows = rows_of(root / "out")
    fit, ada = rows["fitter"], rows["ada"]
    assert (fit["status"], fit["compile"], fit["samples"], fit["renders"]) == ("fail", "pass", "pass", "pass")
    count = samples.FUNCTIONS["distance_factor"].make().inputs["k"].shape[0]
    assert 0 < int(fit["hidden_failed"]) <= count
    assert float(fit["score"]) == grade.DEFAULT_WEIGHTS["compile"] + grade.DEFAULT_WEIGHTS["renders"]
    assert "hidden inputs differ" in fit["detail"]
    assert (ada["status"], ada["hidden_failed"], float(ada["score"])) == ("pass", "0", 4.0)
    tests = json.loads((root / "out" / "students" / "fitter" / "results.json").read_text())["tests"]
    hidden = [t for t in tests if t["visibility"] == "hidden"]
    assert [(t["name"], t["status"]) for t in hidden] == [("distance_factor: hidden inputs", "failed")]
    page = (root / "out" / "class.html").read_text()
    assert 'data-fitted="fitter/distance_factor"' in page and 'data-fitted="ada/' not in page
    report = (root / "out" / "students" / "fitter" / "distance_factor-report" / "report.html").read_text()
    assert "hidden input" not in report    # the student's report shows no hidden input


@pytest.mark.process
def test_a_re_run_judges_on_the_same_hidden_inputs(fitted):
    root, _, first, (again, (rows, seed)) = fitted
    assert again.returncode == first.returncode
    assert (root / "out" / grade.HIDDEN_SEED_FILE).read_text() == seed
    assert seed.strip().isdigit() and int(seed) != samples.SEED
    now = rows_of(root / "out")
    for student in ("fitter", "ada"):
        assert ({k: v for k, v in now[student].items() if k != "seconds"}
                == {k: v for k, v in rows[student].items() if k != "seconds"})


def test_the_hidden_seed_is_kept_given_or_refused(tmp_path):
    made = grade.hidden_seed_of(tmp_path, None)
    assert (tmp_path / grade.HIDDEN_SEED_FILE).read_text() == f"{made}\n"
    assert grade.hidden_seed_of(tmp_path, None) == made
    assert grade.hidden_seed_of(tmp_path, 7) == 7 and grade.hidden_seed_of(tmp_path, None) == 7
    with pytest.raises(UsageError, match="shown"):
        grade.hidden_seed_of(tmp_path, samples.SEED)
    (tmp_path / grade.HIDDEN_SEED_FILE).write_text("seven\n")
    with pytest.raises(UsageError, match="not a seed"):
        grade.hidden_seed_of(tmp_path, None)


def test_a_bad_hidden_seed_is_one_line_and_status_2(tmp_path, capsys):
    from shadelab.cli.main import main
    (tmp_path / "class").mkdir()
    for seed in ("-1", "x", str(1 << 32), str(samples.SEED)):
        assert main(["exercise", "grade", str(tmp_path / "class"), "-o", str(tmp_path / "out"),
                     "--hidden-seed", seed]) == 2, seed
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error:" in err[0] and "Traceback" not in err[0], err
