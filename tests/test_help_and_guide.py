"""The help texts and the user guide say the same thing: the pass rules of check and compare,
what a SCENE may be, which stream each line goes to; and compare's hint for a rounding step."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from shadelab.cli.main import build_parser, main
from shadelab.meshes.reader import MESH_SUFFIXES
from shadelab.qa import check, compare

from helpers import ROOT

GUIDE = " ".join((ROOT / "docs" / "user-guide.md").read_text().split())


def help_text(command: str, capsys) -> str:
    with pytest.raises(SystemExit):
        build_parser(command).parse_args([command, "--help"])
    return " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("command, rule", [("check", check.PASS_RULE), ("compare", compare.PASS_RULE)])
def test_the_pass_rule_is_one_sentence_in_the_help_and_the_guide(command, rule, capsys):
    assert rule.count(". ") == 0 and rule.endswith(".")
    assert rule in help_text(command, capsys)
    assert rule in GUIDE


@pytest.mark.parametrize("command", ["render", "check"])
def test_scene_help_names_mesh_files_and_samples(command, capsys):
    text = help_text(command, capsys)
    assert "sample:NAME" in text and all(suffix in text for suffix in MESH_SUFFIXES)
    assert "sample:NAME" in GUIDE and "or a mesh file" in GUIDE


def pictures(tmp_path, steps: int):
    a = np.zeros((16, 16, 3), np.uint8)
    b = a.copy()
    b[3, 4, 0] = steps
    for name, x in (("a.png", a), ("b.png", b)):
        Image.fromarray(x).save(tmp_path / name)
    return tmp_path / "a.png", tmp_path / "b.png"


def test_a_failure_one_rounding_step_explains_names_the_fail_that_passes(tmp_path, capsys):
    a, b = pictures(tmp_path, 1)
    assert main(["compare", str(a), str(b)]) == 1
    out, err = capsys.readouterr()
    assert err.startswith("FAIL: ") and "--fail 0.004 passes" in err and "maxerror" in out
    assert main(["compare", str(a), str(b), "--fail", "0.004"]) == 0


def test_two_steps_get_no_hint(tmp_path, capsys):
    a, b = pictures(tmp_path, 2)
    assert main(["compare", str(a), str(b)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("FAIL: ") and "--fail" not in err


def test_pass_warn_and_fail_lines_share_stderr(tmp_path, capsys):
    """One stream per kind of line: the verdicts on stderr, the figures on stdout (the guide's Outputs)."""
    a, b = pictures(tmp_path, 1)
    for argv, verdict in (([a, a], "PASS"), ([a, b, "--fail", "0.004"], "WARN"), ([a, b], "FAIL")):
        main(["compare", *map(str, argv)])
        out, err = capsys.readouterr()
        assert err.startswith(f"{verdict}: ") and verdict not in out and "maxerror" in out
    assert "`PASS: ...`, `WARN: ...`, `FAIL: ...`, all three on stderr" in GUIDE
