"""--json: exactly one JSON object on stdout on every path of every command that has it (its figures,
an error, an interrupt, a fault), with "status" equal to the process's exit status."""

import json
import signal
import subprocess
import sys

import numpy as np
import pytest

from shadelab.cli.main import build_parser, main

from helpers import first_line, run_cli

# the commands whose parser takes --json, each with its paths provoked below
JSON_COMMANDS = {"check", "compare", "doctor", "exercise check"}


def answer(r: subprocess.CompletedProcess) -> dict:
    """The whole of stdout as one JSON object (json.loads refuses two, or none), its status the process's."""
    obj = json.loads(r.stdout)
    assert isinstance(obj, dict), r.stdout
    assert obj["status"] == r.returncode, (obj["status"], r.returncode, r.stderr)
    assert obj["warnings"] == [line.removeprefix("shadelab: warning: ") for line in r.stderr.splitlines()
                               if line.startswith("shadelab: warning: ")]
    return obj


def refused(r: subprocess.CompletedProcess) -> dict:
    """Exit 2: the object carries the message of the one error line, which stderr still has."""
    obj = answer(r)
    assert r.returncode == 2 and set(obj) == {"status", "error", "warnings"}, obj
    errors = [line for line in r.stderr.splitlines() if line.startswith("shadelab: ")
              and not line.startswith("shadelab: warning: ")]
    assert errors == [f"shadelab: error: {obj['error']}"], r.stderr
    assert "Traceback" not in r.stderr
    return obj


def json_commands(parser, prefix=()) -> set:
    """Every command (and verb) whose parser has a --json option."""
    import argparse

    found = set()
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                found |= json_commands(sub, (*prefix, name))
        elif "--json" in action.option_strings:
            found.add(" ".join(prefix))
    return found


def test_every_json_command_is_covered_here_and_named_in_the_guide():
    from pathlib import Path

    assert json_commands(build_parser()) == JSON_COMMANDS
    guide = (Path(__file__).resolve().parent.parent / "docs" / "user-guide.md").read_text()
    named = guide.split("## Exit statuses", 1)[1].split("`--json` (", 1)[1].split(")", 1)[0]
    assert set(named.split(", ")) == JSON_COMMANDS


@pytest.fixture(scope="module")
def images(tmp_path_factory):
    """Two 32x32 images: grey, and grey with a white block."""
    from shadelab.qa.compare import write_pixels

    d = tmp_path_factory.mktemp("json")
    grey = np.full((32, 32, 3), 128, np.uint8)
    block = grey.copy()
    block[8:16, 8:16] = 255
    write_pixels(d / "grey.png", grey)
    write_pixels(d / "block.png", block)
    return d


REFUSALS = {   # a command line with --json that shadelab refuses, and words of its message
    "exercise, no such file": (["exercise", "check", "lambert", "{d}/none", "--json"], "does not exist"),
    "exercise, unknown name": (["exercise", "check", "nosuch", "--json"], "no exercise 'nosuch'"),
    "exercise, bad --platform": (["exercise", "check", "lambert", "--platform", "vulkan", "--json"], "invalid choice"),
    "compare, no such file": (["compare", "{d}/none.png", "{d}/grey.png", "--json"], "no such file"),
    "compare, bad --fail": (["compare", "{d}/grey.png", "{d}/grey.png", "--fail", "-1", "--json"], "--fail"),
    "compare, no images": (["compare", "--json"], "required: A, B"),
    "check, unknown backend": (["check", "sphere", "--backends", "gl,vulkan", "--json"], "got 'gl,vulkan'"),
    "check, unknown scene": (["check", "nosuch", "--json"], "nosuch"),
    "doctor, unknown flag": (["doctor", "--json", "--bogus"], "unrecognized arguments: --bogus"),
    "render, which has no --json": (["render", "sphere", "--json"], "unrecognized arguments: --json"),
}


@pytest.mark.process
@pytest.mark.parametrize("case", REFUSALS)
def test_a_refusal_is_one_object_with_its_message(images, case):
    argv, words = REFUSALS[case]
    obj = refused(run_cli(*[a.format(d=images) for a in argv]))
    assert words in obj["error"], obj


@pytest.mark.process
def test_compare_pass_and_fail_are_one_object_each(images):
    same = answer(run_cli("compare", images / "grey.png", images / "grey.png", "--json"))
    assert same["status"] == 0 and same["passed"] is True and same["maxerror"] == 0
    r = run_cli("compare", images / "grey.png", images / "block.png", "--json")
    differ = answer(r)
    assert differ["status"] == 1 and differ["passed"] is False and differ["nfail"] == 64
    assert f"FAIL: {differ['reason']}" in r.stderr           # the verdict's line stays on stderr


@pytest.mark.process
def test_check_passes_with_its_warnings_in_the_object():
    r = run_cli("check", "sphere", "--size", "32x32", "--shininess", "20", "--json")
    obj = answer(r)
    assert obj["status"] == 0 and obj["pass"] is True and obj["size"] == [32, 32]
    assert [w.split(":")[0] for w in obj["warnings"]] == ["flag-no-specular-material"]


@pytest.mark.process
def test_check_against_an_image_with_two_backends_is_one_object(images):
    target = images / "grey.png"
    obj = answer(run_cli("check", "sphere", "--size", "32x32", "--backends", "gl,numpy", "--against", target,
                         "--json"))
    assert obj["status"] == 1 and obj["pass"] is False
    assert [x["backends"] for x in obj["results"]] == [["gl", str(target)], ["numpy", str(target)]]
    assert all(not x["pass"] and x["failures"] for x in obj["results"])


@pytest.mark.process
def test_doctor_is_one_object_with_its_status():
    obj = answer(run_cli("doctor", "--json"))
    assert obj["status"] == (0 if obj["default_render"]["ok"] else 1)


@pytest.mark.process
def test_exercise_check_of_the_stub_is_one_object(tmp_path):
    assert run_cli("exercise", "start", "lambert", tmp_path).returncode == 0
    obj = answer(run_cli("exercise", "check", "lambert", tmp_path, "--json"))
    assert obj["status"] == 1 and obj["passed"] is False and obj["exercise"] == "lambert"


@pytest.mark.process
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_during_check_is_one_object(sig):
    """A check of a few seconds, signalled once it renders: its warning line is printed (on stderr)
    just before the first backend starts."""
    p = subprocess.Popen([sys.executable, "-m", "shadelab", "check", "sphere", "--size", "4096x4096",
                          "--shininess", "20", "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = first_line(p.stderr)
    assert first.startswith("shadelab: warning: flag-no-specular-material"), first
    p.send_signal(sig)
    out, err = p.communicate(timeout=120)
    obj = answer(subprocess.CompletedProcess(p.args, p.returncode, out, first + err))
    assert obj["status"] == 128 + sig and obj["error"] == f"interrupted by {signal.Signals(sig).name}"
    assert err.splitlines() == [f"shadelab: interrupted by {signal.Signals(sig).name}"]


# ------------------------------------------------------------------ in this process: faults

def test_a_fault_is_one_object_with_status_70(images, monkeypatch, capsys):
    from shadelab.qa import compare

    def fault(path):
        raise RuntimeError("a fault")

    monkeypatch.setattr(compare, "open_image", fault)
    assert main(["compare", str(images / "grey.png"), str(images / "grey.png"), "--json"]) == 70
    out, err = capsys.readouterr()
    assert json.loads(out) == {"status": 70, "error": "internal error: RuntimeError: a fault", "warnings": []}
    assert "Traceback" in err and err.rstrip().endswith("RuntimeError: a fault")


def test_output_that_is_not_one_object_is_a_fault_and_goes_to_stderr(monkeypatch, capsys):
    """A command that prints a line before its object would give a reader two things to parse."""
    from shadelab.cli import doctor

    monkeypatch.setattr(doctor, "facts", lambda: print("tessellation 8x8") or {"default_render": {"ok": True}})
    assert main(["doctor", "--json"]) == 70
    out, err = capsys.readouterr()
    obj = json.loads(out)
    assert obj["status"] == 70 and "not one JSON object" in obj["error"]
    assert err.splitlines()[0] == f"shadelab: error: {obj['error']}" and "tessellation 8x8" in err.splitlines()


def test_help_stays_text(capsys):
    with pytest.raises(SystemExit) as e:
        main(["doctor", "--json", "--help"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("usage: shadelab doctor")


def test_streams_are_given_back():
    before = sys.stdout, sys.stderr
    assert main(["compare", "--json"]) == 2
    assert (sys.stdout, sys.stderr) == before
