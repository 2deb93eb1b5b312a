"""The read-outs' mutation campaign (scripts/mutation --readout, shadelab.bench.mutation_readout):
its catalogue is anchored in today's code and covers every area that computes what a person
reads, its generated operator mutants sit inside the functions named, the per-area report counts
what it is given, and one mutant (the issue's: compare letting one pixel more through than
--failpercent allows) is killed end to end by the boundary tests in a copy of the tree."""

from __future__ import annotations

import json
import subprocess

import pytest

from shadelab.bench import mutation
from shadelab.bench import mutation_readout as MR
from shadelab.bench.mutants import READOUT, READOUT_FUNCTIONS, Mutant, function_lines, readout_catalogue
from shadelab.bench.mutation_copies import MutantError, clean_copy, locate, two_copies

from helpers import ROOT

AREAS = {"compare", "check", "inspector", "judging", "lesson-judging", "bench-headline", "grade", "atlas"}


def test_readout_catalogue_is_anchored_and_covers_every_area():
    mutants = readout_catalogue(ROOT)
    assert len({m.name for m in mutants}) == len(mutants)
    assert {m.area for m in READOUT} == AREAS
    assert {m.area for m in mutants if m.generated} <= AREAS and any(m.generated for m in mutants)
    for m in mutants:
        locate(ROOT, m)
        assert all(original != replacement for _, original, replacement in m.edits), m.name
        assert m.tests and all((ROOT / t).exists() for t in m.tests), m.name


def test_generated_readout_mutants_sit_in_their_functions():
    bodies = {(p, o): function_lines((ROOT / p).read_text(), o) for p, o, _, _ in READOUT_FUNCTIONS}
    hand = {(p, r) for m in READOUT for p, _, r in m.edits}
    for m in readout_catalogue(ROOT):
        if m.generated:
            ((path, line, new),) = m.edits
            assert any(line in body for (p, _), body in bodies.items() if p == path), m.name
            assert (path, new) not in hand


def test_function_lines_ends_at_the_dedent():
    text = "def f(x):\n    a = 1\n\n    return a\n\ndef g():\n    pass\n"
    assert function_lines(text, "def f(") == ["    a = 1\n", "\n", "    return a\n", "\n"]
    js = "  judge(l, got) {\n    const a = 1;\n  },\n  check() {\n"
    assert function_lines(js, "  judge(l, got) {") == ["    const a = 1;\n"]


def test_by_area_counts_and_the_page_shows_them():
    rows = [{"name": "a", "area": "compare", "status": "killed", "mistake": "m<1>", "where": [], "killed_by": "t",
             "seconds": 1.0},
            {"name": "b", "area": "compare", "status": "survived", "mistake": "m", "where": [], "killed_by": None,
             "seconds": 1.0},
            {"name": "c", "area": "judging", "status": "equivalent", "equivalent_because": "NaN <compares> false",
             "mistake": "m", "where": [], "killed_by": None, "seconds": 1.0}]
    areas = MR.by_area(rows)
    assert areas["compare"] == {"mutants": 2, "killed": 1, "equivalent": [], "survived": ["b"], "not_judged": [],
                                "not_found": []}
    assert areas["judging"]["equivalent"] == [{"name": "c", "because": "NaN <compares> false"}]
    html = MR.page({"done": True, "seconds": 60.0, "cores": 2, "full_suite": True, "areas": areas, "mutants": rows,
                    "survived": ["b"]})
    assert "NaN &lt;compares&gt; false" in html and "m&lt;1&gt;" in html and "<td>compare</td><td>2</td>" in html


@pytest.mark.process
def test_the_issues_compare_mutant_is_killed_in_a_copy():
    (mm,) = [m for m in READOUT if m.name == "compare-failpercent-one-more"]
    with two_copies() as (_, clean, copy):
        row = MR.judge_readout(mm, copy, clean, full_suite=False)
        assert (copy / mm.edits[0][0]).read_text() == (clean / mm.edits[0][0]).read_text()   # undone
    assert row["status"] == "killed" and "test_compare_boundaries.py" in row["killed_by"], row


@pytest.mark.process
def test_each_copy_is_a_git_checkout_of_the_tree(tmp_path):
    """The copy lists what the tree lists (git ls-files), nothing is left to commit, and the
    linked .venv is not an untracked file; with committed, it holds the last commit's files; its
    pyproject.toml is older than the shared .venv's install stamp, so that scripts/setup run in
    the copy leaves the .venv pointing at the tree."""
    tree = set(subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.split("\n")) - {""}
    tree = {f for f in tree if (ROOT / f).is_file()}
    head = set(subprocess.run(["git", "ls-tree", "-r", "--name-only", "HEAD"], cwd=ROOT, capture_output=True,
                              text=True, check=True).stdout.split("\n")) - {""}
    for committed, expected in ((False, tree), (True, head)):
        dest = clean_copy(ROOT, tmp_path / str(committed), committed)
        git = ["git", "-C", str(dest)]
        listed = subprocess.run([*git, "ls-files"], capture_output=True, text=True, check=True).stdout.split("\n")
        assert set(listed) - {""} == expected, committed
        assert subprocess.run([*git, "status", "--porcelain"], capture_output=True, text=True,
                              check=True).stdout == ""
        assert (dest / ".venv").is_symlink()
        stamp = ROOT / ".venv" / ".shadelab-installed"     # scripts/setup in the copy reinstalls nothing
        if stamp.exists():
            made = stamp.stat().st_mtime
            assert all((dest / f).stat().st_mtime < made for f in ("pyproject.toml", "constraints.txt"))


@pytest.mark.process
def test_a_mutant_whose_text_is_gone_is_named_and_not_run(tmp_path, monkeypatch, capsys):
    gone = Mutant("gone", "a mistake", "grade", (("src/shadelab/teach/grade.py", "no such text\n", "x"),),
                  ("tests/test_grade_scores.py",))
    monkeypatch.setattr(MR, "readout_catalogue", lambda root, generate: [gone])
    assert mutation.main(["--readout", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "shadelab: error: 1 mutants not found, re-anchor them in the catalogue: gone" in err
    data = json.loads((tmp_path / "readout.json").read_text())
    assert data["not_found"] == ["gone"] and data["areas"]["grade"]["not_found"] == ["gone"]
    assert data["mutants"][0]["status"] == "not found" and "occurs 0 times" in data["mutants"][0]["not_found"]
    assert "occurs 0 times in src/shadelab/teach/grade.py" in (tmp_path / "readout.html").read_text()


def test_merged_runs_keep_the_last_verdict_and_drop_what_left_the_catalogue():
    cat = [Mutant("a", "the mistake now", "grade", ()), Mutant("b", "b", "atlas", (), equivalent="because now")]
    first = {"done": True, "seconds": 60.0, "full_suite": True, "mutants": [
        {"name": "a", "area": "grade", "status": "survived", "mistake": "old", "killed_by": None},
        {"name": "gone", "area": "grade", "status": "killed", "mistake": "g", "killed_by": "t"}]}
    second = {"done": True, "seconds": 30.0, "full_suite": True, "mutants": [
        {"name": "b", "area": "atlas", "status": "equivalent", "mistake": "b", "killed_by": None,
         "equivalent_because": "because then"},
        {"name": "a", "area": "grade", "status": "killed", "mistake": "old", "killed_by": "tests/t.py::x"}]}
    data = MR.merge([first, second], cat)
    assert [(r["name"], r["status"], r["mistake"]) for r in data["mutants"]] == [
        ("a", "killed", "the mistake now"), ("b", "equivalent", "b")]
    assert data["areas"]["atlas"]["equivalent"] == [{"name": "b", "because": "because now"}]
    assert (data["seconds"], data["dropped"], data["survived"]) == (90.0, ["gone"], [])


def test_mutants_judged_together_edit_different_files():
    a = Mutant("a", "ma", "judging", (("x.py", "1", "2"),), ("t1.py", "t2.py"), equivalent="ea")
    b = Mutant("b", "mb", "lesson-judging", (("y.js", "3", "4"),), ("t2.py", "t3.py"), equivalent="eb")
    both = MR.together([a, b])
    assert (both.name, both.edits, both.tests) == ("a + b", a.edits + b.edits, ("t1.py", "t2.py", "t3.py"))
    with pytest.raises(MutantError, match="different files"):
        MR.together([a, Mutant("c", "mc", "judging", (("x.py", "5", "6"),), ("t1.py",))])
