"""Variants (shadelab.teach.variants): each student's inputs and scene seeded from their id by a
stable hash, the same in every process; `exercise grade --variants` records the seed in
grades.csv and the report and renders the variant's scenes against the exact profile;
`exercise start NAME --variant ID` names the variant in the file, and `exercise check NAME
--variant ID` on that file gives the grader's verdict: the same steps, inputs, scenes and mistakes."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from shadelab import shaders
from shadelab.teach import answers, grade, variants

from helpers import run_cli

CHUNKS = Path(shaders.glsl_dir()) / "chunks"


@pytest.mark.process
def test_the_seed_is_a_stable_hash_of_the_id():
    assert variants.seed_of("zoe") == 3528142670          # SHA-256, not the salted hash() of a str
    other = subprocess.run([sys.executable, "-c", "from shadelab.teach import variants; "
                            "print(variants.seed_of('zoe'))"], capture_output=True, text=True,
                           env={**os.environ, "PYTHONHASHSEED": "12345"}, check=True)
    assert int(other.stdout) == variants.seed_of("zoe")
    seeds = {variants.seed_of(f"student{i:03d}") for i in range(200)}
    assert len(seeds) == 200


def test_a_variants_scene_is_in_the_chapters_range():
    scenes = [variants.scene_changes(variants.seed_of(f"s{i}")) for i in range(300)]
    for ch in scenes:
        x, y, z, w = ch["light_position"]
        assert 3.9 <= (x * x + y * y + z * z) ** 0.5 <= 7.1 and y >= 2.0 and z >= 1.0 and w == 1.0
        assert ch["shininess"] in variants.SHININESS
    assert len({ch["light_position"] for ch in scenes}) == 300
    assert variants.scene_changes(5) == variants.scene_changes(5)


def test_a_variant_is_a_student_id(tmp_path, capsys):
    from shadelab.cli.main import main
    for bad in ("../x", "", "-rm"):
        assert main(["exercise", "start", "lambert", str(tmp_path), "--variant", bad]) == 2, bad
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--variant" in err[0] and "Traceback" not in err[0], err
    assert not (tmp_path / "lambert.glsl").exists()


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    """zoe starts specular_blinn on her variant and writes the chapter's answer; bo writes H
    unnormalised (answers.MISTAKES); the class graded with --variants."""
    root = tmp_path_factory.mktemp("variants")
    zoe, bo = root / "class" / "zoe" / "exercises", root / "class" / "bo" / "exercises"
    start = run_cli("exercise", "start", "specular_blinn", zoe, "--variant", "zoe")
    started = (zoe / "specular_blinn.glsl").read_text()
    right = (CHUNKS / "specular_blinn.glsl").read_text()
    (zoe / "specular_blinn.glsl").write_text(started.splitlines()[0] + "\n" + right)
    bo.mkdir(parents=True)
    edits = next(e for n, m, e in answers.MISTAKES if (n, m) == ("specular_blinn", "unnormalised_H"))
    (bo / "specular_blinn.glsl").write_text(answers.answer("specular_blinn", edits))
    g = run_cli("exercise", "grade", root / "class", "-o", root / "out", "--exercises", "specular_blinn",
                "--variants")
    checks, reports = {}, {}
    for s, f in (("zoe", zoe), ("bo", bo)):
        checks[s] = run_cli("exercise", "check", "specular_blinn", f, "--variant", s, "--json")
        reports[s] = (f / "specular_blinn-report" / "report.html").read_text()
    return root, start, started, g, (checks, reports)


@pytest.mark.process
def test_start_names_the_variant_and_how_to_check_it(graded):
    _, start, started, _, _ = graded
    assert start.returncode == 0, start.stderr
    assert "--variant zoe" in start.stdout
    assert started.startswith(f"// your variant of zoe (seed {variants.seed_of('zoe')})")


@pytest.mark.process
def test_the_check_with_the_variant_agrees_with_the_grader(graded):
    root, _, _, g, (checks, reports) = graded
    assert g.returncode == 1, g.stderr
    rows = {r["student"]: r for r in csv.DictReader((root / "out" / "grades.csv").open())
            if r["exercise"] == "specular_blinn"}
    assert (rows["zoe"]["status"], rows["bo"]["status"], rows["bo"]["mistakes"]) == ("pass", "fail", "unnormalised_H")
    for student, p in checks.items():
        mine = json.loads(p.stdout)
        assert p.returncode == (0 if student == "zoe" else 1), p.stderr
        row = rows[student]
        assert int(row["variant_seed"]) == mine["variant"]["seed"] == variants.seed_of(student)
        assert [s["passed"] for s in mine["steps"]] == [row[s] == "pass" for s in grade.STEPS]
        assert " ".join(mine["samples"]["mistakes"]) == row["mistakes"]
        # the same scenes, the variant's: its light and shininess in every render's command
        ch = variants.scene_changes(variants.seed_of(student))
        light = ",".join(f"{x:g}" for x in ch["light_position"])
        assert mine["renders"] and all(f"--light {light} --shininess {ch['shininess']:g}" in r["command"]
                                       for r in mine["renders"])
        # the same report, word for word and figure for figure, but for the file's path
        graders = (root / "out" / "students" / student / "specular_blinn-report" / "report.html").read_text()
        own = reports[student]
        assert mine["variant"]["line"] in graders
        assert graders.replace(str(root / "class" / student / "exercises"), "F") == own.replace(
            str(root / "class" / student / "exercises"), "F")


@pytest.mark.process
def test_another_variants_inputs_and_scene_differ(graded, tmp_path):
    root, _, _, _, (checks, _) = graded
    bo = root / "class" / "bo" / "exercises"
    other = run_cli("exercise", "check", "specular_blinn", bo, "--variant", "zoe", "--json")
    plain = run_cli("exercise", "check", "specular_blinn", bo, "--json")
    mine, theirs, none = (json.loads(p.stdout) for p in (checks["bo"], other, plain))
    assert mine["samples"]["mistakes"] == theirs["samples"]["mistakes"] == none["samples"]["mistakes"]
    assert (mine["samples"]["first"], mine["samples"]["failed"]) != (theirs["samples"]["first"],
                                                                   theirs["samples"]["failed"])
    assert [r["command"] for r in mine["renders"]] != [r["command"] for r in theirs["renders"]]
    assert none["variant"] is None and all("--light" not in r["command"] or "-3,4,5" in r["command"]
                                           for r in none["renders"])
