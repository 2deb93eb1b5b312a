"""`shadelab exercise grade`: a class of submissions, as `exercise start` writes them and as GitHub
Classroom clones them, graded on sandbox workers; every row's status, score and mistake ids as
the submission was made; a refused folder, a symbolic link out, a missing file, a compile error
and a shader that loops each a row and never the end of the batch; each student's results.json
in Gradescope's documented format; the class page ranks the mistakes and lays out at 1280 px."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

import numpy as np
import pytest

from shadelab import shaders
from shadelab.errors import UsageError
from shadelab.teach import grade

from helpers import run_cli

CHUNKS = Path(shaders.glsl_dir()) / "chunks"
LAMBERT = "return max(dot(N, L), 0.0);"
DIST = "return k.x + k.y * dist + k.z * dist * dist;"

# Gradescope's autograder output, results.json, as documented
# (https://gradescope-autograders.readthedocs.io/en/latest/specs/, "Output format"): every key is
# optional but `tests` (or a top-level score); a test's score and max_score are numbers.
FORMATS = {"text", "html", "simple_format", "md", "ansi"}
VISIBILITY = {"hidden", "after_due_date", "after_published", "visible"}
TOP = {"score": (int, float), "execution_time": (int, float), "output": str, "output_format": FORMATS,
       "test_output_format": FORMATS, "test_name_format": FORMATS, "visibility": VISIBILITY,
       "stdout_visibility": VISIBILITY, "extra_data": dict, "tests": list, "leaderboard": list}
TEST = {"score": (int, float), "max_score": (int, float), "status": {"passed", "failed"}, "name": str,
        "name_format": FORMATS, "number": str, "output": str, "output_format": FORMATS, "tags": list,
        "visibility": VISIBILITY, "extra_data": dict}


def format_problems(data: object) -> list[str]:
    """Where `data` departs from Gradescope's results.json format ([] when it follows it)."""
    def check(obj, schema, where):
        if not isinstance(obj, dict):
            return [f"{where} is not an object"]
        out = []
        for k, v in obj.items():
            want = schema.get(k)
            if want is None:
                out.append(f"{where}.{k} is no key of the format")
            elif isinstance(want, set):
                if v not in want:
                    out.append(f"{where}.{k} = {v!r} is not one of {sorted(want)}")
            elif isinstance(v, bool) or not isinstance(v, want):
                out.append(f"{where}.{k} = {v!r} has the wrong type")
        return out
    problems = check(data, TOP, "results")
    if not problems and "score" not in data and not all("score" in t for t in data.get("tests", [])):
        problems.append("no score: neither the results nor every test has one")
    for i, t in enumerate(data.get("tests", []) if isinstance(data, dict) else []):
        problems += check(t, TEST, f"tests[{i}]")
    return problems


def test_the_format_check_can_fail():
    assert format_problems({"score": 1, "tests": [{"name": "a", "score": 1, "max_score": 1}]}) == []
    assert format_problems({"score": "1"})
    assert format_problems({"tests": [{"name": "a", "visibility": "secret"}]})
    assert format_problems({"score": 1, "tests": [{"name": "a", "points": 1}]})


def edited(name: str, old: str, new: str) -> str:
    text = (CHUNKS / f"{name}.glsl").read_text()
    assert old in text
    return text.replace(old, new)


def write(folder: Path, name: str, text: str) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{name}.glsl").write_text(text)


def make_class(root: Path, outside: Path) -> dict:
    """The class, and what each (student, exercise) row must say: (status, score, mistakes)."""
    right_l, right_d = (CHUNKS / "lambert.glsl").read_text(), (CHUNKS / "distance_factor.glsl").read_text()
    write(root / "ada" / "exercises", "lambert", right_l)                       # exercise start's layout
    write(root / "ada" / "exercises", "distance_factor", edited("distance_factor", DIST,
                                                                "return dot(k, vec3(1.0, dist, dist * dist));"))
    write(root / "lambert-bo", "lambert", edited("lambert", LAMBERT, "return dot(N, L);  // by lambert-bo"))  # a clone
    (root / "lambert-bo" / ".git").mkdir()
    write(root / "lambert-bo", "distance_factor", edited("distance_factor", DIST, "return 1.0 / (" + DIST[7:-1] + ");"))
    write(root / "cy" / "exercises", "lambert", edited("lambert", LAMBERT, "return max(dot(N, L), 0.0)"))
    write(root / "cy" / "exercises", "distance_factor", edited("distance_factor", DIST, "return k.x * dist;"))
    write(root / "di" / "exercises", "lambert", edited(
        "lambert", LAMBERT, "float x = 0.0;\n    for (int i = 0; i >= 0; i++) { x += 1.0; }\n    return x;"))
    write(outside, "distance_factor", right_d)
    os.symlink(outside / "distance_factor.glsl", root / "di" / "exercises" / "distance_factor.glsl")
    os.symlink(outside, root / "ev")
    (root / "-rm").mkdir()
    (root / "roster.csv").write_text("not a student\n")
    return {("ada", "lambert"): ("pass", 4, []), ("ada", "distance_factor"): ("pass", 4, []),
            ("lambert-bo", "lambert"): ("fail", 1, ["no_guard"]),
            ("lambert-bo", "distance_factor"): ("fail", 1, ["reciprocal"]),
            ("cy", "lambert"): ("compile_error", 0, []), ("cy", "distance_factor"): ("fail", 1, []),
            ("di", "lambert"): ("time", None, []), ("di", "distance_factor"): ("refused", 0, [])}


def test_the_layouts_and_the_refused_folders(tmp_path):
    expected = make_class(tmp_path / "class", tmp_path / "elsewhere")
    found = {s.name: s for s in grade.find_students(tmp_path / "class")}
    assert sorted(found) == sorted({s for s, _ in expected} | {"ev", "-rm"})
    assert found["ada"].folder == tmp_path / "class" / "ada" / "exercises"
    assert found["lambert-bo"].folder == tmp_path / "class" / "lambert-bo"
    assert "symbolic link" in found["ev"].problem and found["ev"].folder is None
    assert found["-rm"].id is None and "plain name" in found["-rm"].problem


def test_weights_from_toml(tmp_path):
    assert grade.read_weights(None) == grade.DEFAULT_WEIGHTS
    w = tmp_path / "w.toml"
    w.write_text("samples = 5\nrenders = 0\n")
    assert grade.read_weights(w) == {"compile": 1.0, "samples": 5.0, "renders": 0.0}
    for bad in ("sample = 1\n", "samples = -1\n", "samples = 'x'\n", "compile = 0\nsamples = 0\nrenders = 0\n",
                "samples = nan\n", "samples = true\n", "[x\n"):
        w.write_text(bad)
        with pytest.raises(UsageError):
            grade.read_weights(w)


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("grade")
    expected = make_class(root / "class", root / "elsewhere")
    p = run_cli("exercise", "grade", root / "class", "-o", root / "out", "--exercises", "lambert",
                "distance_factor", "--time-limit", "3", "--jobs", "2")
    return root / "out", expected, p


@pytest.mark.process
def test_every_row_as_the_class_was_made(graded):
    out, expected, p = graded
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr and "grade:" in p.stderr       # the progress bar
    rows = list(csv.DictReader((out / "grades.csv").open()))
    got = {(r["student"], r["exercise"]): r for r in rows if r["exercise"] != grade.SUMMARY}
    assert set(got) == set(expected)
    for key, (status, score, mistakes) in expected.items():
        r = got[key]
        assert r["status"] == status, (key, r)
        assert r["mistakes"].split() == mistakes, (key, r)
        if score is not None:
            assert float(r["score"]) == score, (key, r)
        assert float(r["max_score"]) == 4
    assert got[("lambert-bo", "lambert")]["hint"] and got[("lambert-bo", "lambert")]["samples"] == "fail"
    # the hidden inputs: judged where the function ran, none failed by a right answer; no variants
    assert got[("ada", "lambert")]["hidden_failed"] == got[("ada", "distance_factor")]["hidden_failed"] == "0"
    assert int(got[("lambert-bo", "lambert")]["hidden_failed"]) > 0
    assert got[("cy", "lambert")]["hidden_failed"] == got[("di", "distance_factor")]["hidden_failed"] == ""
    assert {r["variant_seed"] for r in rows} == {""}
    assert (out / grade.HIDDEN_SEED_FILE).read_text().strip().isdigit()
    assert "time limit" in got[("di", "lambert")]["detail"]
    summaries = {r["student"]: r for r in rows if r["exercise"] == grade.SUMMARY}
    assert summaries["ada"]["status"] == "2 of 2 passed" and float(summaries["ada"]["score"]) == 8
    assert summaries["ev"]["status"] == summaries["'-rm'"]["status"] == "refused"
    assert not (out / "students" / "ev").exists() and not (out / "students" / "-rm").exists()
    for student in ("ada", "lambert-bo", "cy"):
        assert (out / "students" / student / "lambert-report" / "report.html").is_file()


@pytest.mark.process
def test_results_json_is_gradescopes_format(graded):
    out, expected, _ = graded
    for student in {s for s, _ in expected}:
        data = json.loads((out / "students" / student / "results.json").read_text())
        assert format_problems(data) == [], student
        assert data["score"] == sum(t["score"] for t in data["tests"])
        visible = [t for t in data["tests"] if t["visibility"] == "visible"]
        assert {t["name"] for t in visible} == {"lambert", "distance_factor"}
        for t in data["tests"]:         # a hidden test holds no points: they are its exercise's samples step's
            assert t["visibility"] == "visible" or (t["visibility"] == "hidden" and t["max_score"] == 0), t
    bo = json.loads((out / "students" / "lambert-bo" / "results.json").read_text())
    assert [(t["name"], t["status"], t["visibility"]) for t in bo["tests"]] == [
        ("lambert", "failed", "visible"), ("lambert: hidden inputs", "failed", "hidden"),
        ("distance_factor", "failed", "visible"), ("distance_factor: hidden inputs", "failed", "hidden")]
    assert "hint: " in bo["tests"][0]["output"]
    ada = json.loads((out / "students" / "ada" / "results.json").read_text())
    assert [t["status"] for t in ada["tests"]] == ["passed"] * 4


@pytest.mark.process
@pytest.mark.browser
def test_the_class_page_ranks_the_mistakes(graded, browser):
    from shadelab.teach.browser import png_pixels
    out, _, _ = graded
    page = browser.open((out / "class.html").as_uri(), 1280, 900)
    ranked = page.evaluate("[...document.querySelectorAll('[data-mistake]')].map(e => e.dataset.mistake)")
    assert sorted(ranked) == ["distance_factor/reciprocal", "lambert/no_guard"]
    assert page.evaluate("document.documentElement.scrollWidth") <= 1280
    text = page.evaluate("document.body.innerText")
    assert "lambert-bo" not in text.split("Per exercise")[0]           # the examples are anonymous
    assert "time limit" in text and "symbolic link" in text
    assert "No submission passed the shown inputs and failed hidden ones." in text     # the fitted answers' section
    shot = png_pixels(page.screenshot(1280, 900))
    assert shot.shape == (900, 1280, 3) and len(np.unique(shot.reshape(-1, 3), axis=0)) > 50
    assert not page.console()
    page.close()


def classroom_commands() -> list[str]:
    """The commands of the GitHub Classroom workflow in docs/instructors.md, in its order."""
    doc = (Path(__file__).resolve().parents[1] / "docs" / "instructors.md").read_text()
    block = doc.split("```yaml\n", 1)[1].split("```", 1)[0]
    return [line.split("command:", 1)[1].strip() for line in block.splitlines() if line.strip().startswith("command:")]


@pytest.mark.process
def test_the_classroom_workflows_commands_on_a_right_and_a_wrong_repository(tmp_path):
    commands = classroom_commands()
    assert [c.split()[:3] for c in commands] == [["shadelab", "exercise", "check"]] * 2
    names = [c.split()[3] for c in commands]
    right, wrong = tmp_path / "right", tmp_path / "wrong"
    for n in names:
        write(right / "exercises", n, (CHUNKS / f"{n}.glsl").read_text())
    write(wrong / "exercises", names[0], edited(names[0], LAMBERT, "return dot(N, L);"))
    for repo, statuses in ((right, [0, 0]), (wrong, [1, 2])):
        got = [run_cli(*c.split()[1:], cwd=repo).returncode for c in commands]
        assert got == statuses, (repo.name, got)


def test_bad_input_is_one_line_and_status_2(tmp_path, capsys):
    from shadelab.cli.main import main
    (tmp_path / "class").mkdir()
    (tmp_path / "w.toml").write_text("samples = -2\n")
    for args in ([tmp_path / "none", "-o", tmp_path / "out"],
                 [tmp_path / "class", "-o", tmp_path / "class" / "out"],
                 [tmp_path / "class", "-o", tmp_path / "out", "--weights", tmp_path / "w.toml"],
                 [tmp_path / "class", "-o", tmp_path / "out", "--jobs", "0"]):
        assert main(["exercise", "grade", *map(str, args)]) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "error:" in err[0] and "Traceback" not in err[0], err
    assert not (tmp_path / "out").exists() and not (tmp_path / "class" / "out").exists()
