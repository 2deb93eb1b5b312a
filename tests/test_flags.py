"""No control does nothing: every flag of `shadelab render`, set to a value other than the scene's,
either changes the picture or says why it cannot (a `shadelab: warning:` line, or a
`shadelab: error:` for a flag that does not apply). The flags are read from the argparse parser,
so a new flag is tested (or must be named here) the day it is added. Rendered in-process on one
gl context at 64 x 64."""

from __future__ import annotations

import contextlib
import io

import numpy as np
import pytest

from shadelab.cli.main import build_parser
from shadelab.errors import UsageError
from shadelab.request.flags import resolve_backend_flags, scene_for

SCENES = ("sphere", "shadow", "specular")
SIZE = ["--size", "64x64"]

# flags that choose where the picture goes or how the command runs, not what it shows
NOT_PICTURE = {
    "--output": "the output file's name",
    "--sweep-angle": "a series of --angle renders (each frame is --angle's picture)",
    "--time": "timing: renders the same picture again",
    "--strict": "the exit status when a warning is printed",
    "--platform": "the headless Mesa context (egl or osmesa): the same picture by design",
    "--backend": "the renderer: the backends are meant to agree on the picture",
    "--size": "the picture's size: every request of this test sets it",
}

# a value other than the scene's default for each picture flag, given as the command line words
VALUES = {
    "--light": [["--light=-3,4,5"]],
    "--shininess": [["--shininess", "17"]],
    "--specular": [["--no-specular"]],          # every chapter scene has the box checked (specular = true)
    "--lighting": [["--no-lighting"]],
    "--angle": [["--angle", "30"]],
    "--axes": [["--no-axes"]],
    "--marker": [["--no-marker"]],
    "--shading": [["--shading", "phong"], ["--shading", "flat"]],
    "--specular-model": [["--specular-model", "phong"]],
    "--viewer": [["--viewer", "local"]],
    "--attenuation": [["--attenuation", "1,0.1,0.05"]],
    "--tessellation": [["--tessellation", "12x8"]],
    "--error-budget": [["--tessellation", "auto", "--error-budget", "5"]],
    "--interpolation": [["--interpolation", "scanline"]],
    "--normals": [["--normals", "face"]],
    "--crease": [["--crease", "30"]],
    "--depth-bits": [["--depth-bits", "16"]],
    "--shadow-stencil": [["--shadow-stencil"]],
    "--shadow-blend": [["--shadow-blend"]],
    "--polygon-offset": [["--polygon-offset=-1,-1"]],
    "--shadow-clip": [["--shadow-clip"]],
}


def render_flags() -> list[str]:
    parser = build_parser("render")
    render = next(a for a in parser._actions if a.dest == "command").choices["render"]
    return [next(o for o in a.option_strings if o.startswith("--"))
            for a in render._actions if a.option_strings and a.dest != "help"]


def test_every_render_flag_is_tested_or_named_as_no_picture_control():
    missing = set(render_flags()) - set(VALUES) - set(NOT_PICTURE)
    assert not missing, f"a render flag this test does not know: {sorted(missing)}"


@pytest.fixture(scope="module")
def render():
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    parser = build_parser("render")
    backend = get_backend("gl", "egl")

    def run(scene: str, words: list[str]) -> tuple[bytes | None, str]:
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            args = parser.parse_args(["render", scene, *SIZE, *words])
            resolve_backend_flags(args)          # as cli.main does: the default backend filled in
            try:
                s = scene_for(args)
            except UsageError as e:
                return None, f"shadelab: error: {e}"
            from shadelab.cli.main import warn
            warn(s)
            image = backend.render(build_frame(s)).to_uint8()
        return np.ascontiguousarray(image).tobytes(), err.getvalue()
    return run


CASES = [(scene, flag, words) for scene in SCENES for flag, values in VALUES.items() for words in values]


@pytest.mark.parametrize("scene,flag,words", CASES, ids=[f"{c[0]}:{' '.join(c[2])}" for c in CASES])
def test_a_flag_changes_the_picture_or_says_why_not(render, scene, flag, words):
    base, base_err = render(scene, [])
    assert base is not None
    got, err = render(scene, words)
    new = [x for x in err.splitlines() if x not in base_err.splitlines()]
    said = any(x.startswith(("shadelab: warning:", "shadelab: error:")) for x in new)
    assert said or got != base, f"{scene} {' '.join(words)} gives the default's bytes and no warning"
    if any(x.startswith("shadelab: warning: flag-") for x in new):     # "changes nothing" must be true
        assert got == base, new


COMBINATIONS = [   # (scene, flags, the warning's mode): a flag that another flag makes moot
    ("specular", ["--no-specular", "--shininess", "10"], "flag-specular-off"),
    ("specular", ["--no-specular", "--specular-model", "phong"], "flag-specular-off"),
    ("specular", ["--no-lighting", "--light=1,2,3"], "flag-lighting-off"),
    ("shadow", ["--no-lighting", "--shadow-blend"], "flag-lighting-off"),
    ("sphere", ["--no-lighting", "--shading", "phong"], "flag-lighting-off"),
    ("specular", ["--no-lighting", "--no-marker"], "flag-lighting-off"),
    ("specular", ["--no-lighting", "--light=1,2,3", "--marker"], "flag-lighting-off"),
    ("specular", ["--light=1,2,3,0", "--attenuation", "1,0.1,0.01"], "flag-directional-light"),
    ("sphere", ["--light=-1,1,2,0", "--attenuation", "0.5,0,0"], "flag-directional-light"),
]


@pytest.mark.parametrize("scene,words,mode", COMBINATIONS, ids=[" ".join(c[1]) for c in COMBINATIONS])
def test_a_flag_made_moot_by_another_says_so_and_changes_nothing(render, scene, words, mode):
    alone, _ = render(scene, words[:1])
    got, err = render(scene, words)
    assert f"shadelab: warning: {mode}: " in err, err
    assert got == alone


def test_boolean_flags_are_tried_at_the_value_the_scene_lacks():
    from shadelab.scene import load_scene

    for scene in SCENES:
        s = load_scene(scene)
        for values in VALUES.values():
            for words in values:
                if words[0].startswith("--no-"):
                    assert getattr(s, words[0][5:].replace("-", "_")) is True, (scene, words)


@pytest.mark.parametrize("scene", ["sphere", "shadow"])
def test_the_highlight_flags_on_a_scene_without_the_especular_box_say_why(render, scene):
    base, _ = render(scene, [])
    got, err = render(scene, ["--specular", "--shininess", "64"])
    assert got == base
    assert "shadelab: warning: flag-no-specular-material: --specular and --shininess change nothing" in err, err
    assert "no Especular box" in err and "shadelab render specular" in err


def test_shading_blinn_names_the_specular_model_flag(capsys):
    from shadelab.cli.main import main

    assert main(["render", "sphere", "--shading", "blinn"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("shadelab: error: ") and "--specular-model blinn" in err[0], err


def test_strict_counts_a_flag_that_changes_nothing(tmp_path):
    from shadelab.cli.main import main

    assert main(["render", "sphere", "--size", "16x16", "--shininess", "64", "-o", str(tmp_path / "a.png")]) == 0
    assert main(["render", "sphere", "--size", "16x16", "--shininess", "64", "--strict",
                 "-o", str(tmp_path / "b.png")]) == 3
    assert (tmp_path / "b.png").read_bytes() == (tmp_path / "a.png").read_bytes()


# ------------------------------------------------------------------ every command, not only render

def command_options(command: str) -> list[str]:
    """The options (long form) and positionals of one command, less the render flags it shares
    with render (held above) and --help."""
    import argparse

    from shadelab.cli.ignored import render_dests

    parser = build_parser(command)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    shared = set(render_dests()) | {"backend"}
    return [next((o for o in a.option_strings if o.startswith("--")), a.option_strings[0]) if a.option_strings
            else a.dest for a in sub._actions if a.dest != "help" and a.dest not in shared]


# (a command line, the same with the flag): the second's outcome differs (status, stdout, stderr, files)
ACTS = {
    "shaders": {
        "program": (["shaders", "--list"], ["shaders", "gouraud", "--list"]),
        "--stage": (["shaders", "gouraud"], ["shaders", "gouraud", "--stage", "vertex"]),
        "--dialect": (["shaders", "gouraud"], ["shaders", "gouraud", "--dialect", "es300"]),
        "--profile": (["shaders", "gouraud"], ["shaders", "gouraud", "--profile", "exact"]),
        "--chunk": (["shaders"], ["shaders", "--chunk", "ambient"]),
        "--uniforms": (["shaders", "gouraud"], ["shaders", "gouraud", "--uniforms", "sphere"]),
        "--list": (["shaders", "gouraud"], ["shaders", "gouraud", "--list"]),
        "--line-map": (["shaders", "gouraud"], ["shaders", "gouraud", "--line-map"]),
    },
    "compare": {
        "a": (["compare", "a.png", "b.png"], ["compare", "b.png", "b.png"]),
        "b": (["compare", "a.png", "b.png"], ["compare", "a.png", "a.png"]),
        "--fail": (["compare", "a.png", "b.png"], ["compare", "a.png", "b.png", "--fail", "0.004"]),
        "--failpercent": (["compare", "a.png", "b.png"], ["compare", "a.png", "b.png", "--failpercent", "50"]),
        "--hardfail": (["compare", "a.png", "b.png", "--fail", "0.5"],
                       ["compare", "a.png", "b.png", "--fail", "0.5", "--hardfail", "0.001"]),
        "--warn": (["compare", "a.png", "b.png", "--fail", "0.5"],
                   ["compare", "a.png", "b.png", "--fail", "0.5", "--warn", "0.5"]),
        "--diff": (["compare", "a.png", "b.png"], ["compare", "a.png", "b.png", "--diff", "d.png"]),
        "--flip": (["compare", "a.png", "b.png", "--diff", "d.png"],
                   ["compare", "a.png", "b.png", "--diff", "d.png", "--flip"]),
        "--json": (["compare", "a.png", "b.png"], ["compare", "a.png", "b.png", "--json"]),
        "--edges": (["compare", "a.png", "b.png"], ["compare", "a.png", "b.png", "--edges", "1"]),
        "--edge-contrast": (["compare", "a.png", "b.png", "--edges", "1"],
                            ["compare", "a.png", "b.png", "--edges", "1", "--edge-contrast", "0.001"]),
        "--edge-failpercent": (["compare", "a.png", "b.png", "--edges", "1"],
                               ["compare", "a.png", "b.png", "--edges", "1", "--edge-failpercent", "0"]),
    },
    "check": {
        "scene": (["check", "sphere", "--size", "16x16"], ["check", "shadow", "--size", "16x16"]),
        "--backends": (["check", "sphere", "--size", "16x16"],
                       ["check", "sphere", "--size", "16x16", "--backends", "gl,numpy"]),
        "--against": (["check", "sphere", "--size", "16x16", "--backends", "gl"],
                      ["check", "sphere", "--size", "16x16", "--backends", "gl", "--against", "a.png"]),
        "--json": (["check", "sphere", "--size", "16x16"], ["check", "sphere", "--size", "16x16", "--json"]),
        **{flag: (["check", "sphere", "--size", "16x16", "--backends", "gl", "--against", "a.png",
                   "--min-within1", "0", "--max-diff", "255"],
                  ["check", "sphere", "--size", "16x16", "--backends", "gl", "--against", "a.png",
                   "--min-within1", "0", "--max-diff", "255", *words])
           for flag, words in (("--min-within1", ["--min-within1", "1"]), ("--min-within2", ["--min-within2", "1"]),
                               ("--max-diff", ["--max-diff", "0"]))},
        "--max-coverage-diff": (["check", "sphere", "--size", "32x32", "--backends", "gl,analytic", "--no-axes",
                                 "--tessellation", "6x4", "--min-within1", "0", "--max-diff", "255"],
                                ["check", "sphere", "--size", "32x32", "--backends", "gl,analytic", "--no-axes",
                                 "--tessellation", "6x4", "--min-within1", "0", "--max-diff", "255",
                                 "--max-coverage-diff", "0"]),
    },
    "explain": {"equation": (["explain"], ["explain", "5.2"])},
    "playground": {"--output": (["playground"], ["playground", "-o", "other.html"])},
}

# a flag whose effect needs a run too long for this test: the test that shows it acting
ELSEWHERE = {
    "bench": {flag: "tests/test_bench.py" for flag in ("--quick", "--out", "--scenes", "--backends", "--sizes",
                                                      "--no-progress", "--meshes", "--sensitivity", "--references",
                                                      "--stacks")},
    "chart": {"--in": "tests/test_bench.py (chart --in DIR)"},
    "atlas": {"modes": "tests/test_atlas.py", "--list": "tests/test_atlas.py (atlas --list)",
              "--quick": "tests/test_atlas.py", "--out": "tests/test_atlas.py"},
    "exercise": {"verb": "tests/test_teach_exercises.py (list, start, check)"},
    "docs": {"--output": "tests/test_docs.py (the site it builds)", "--atlas": "tests/test_docs.py"},
    "playground": {"--measure": "tests/test_teach_browser.py (Chromium against shadelab render)",
                   "--record": "tests/test_teach_browser.py (the manifest's playground_drift it reads)"},
    "doctor": {"--json": "tests/test_json_everywhere.py (doctor --json prints one object)"},
}

# a command line whose mode leaves the flag (the last word or words) with nothing to act on
IGNORED = [
    (["shaders", "gouraud", "--size", "64x64"], "--size"),
    (["shaders", "gouraud", "--no-axes"], "--no-axes"),
    (["shaders", "--list", "--dialect", "es300"], "--dialect"),
    (["shaders", "--chunk", "ambient", "--stage", "vertex"], "--stage"),
    (["shaders", "gouraud", "--uniforms", "sphere", "--line-map"], "--line-map"),
    (["shaders", "gouraud", "--uniforms", "shadow", "--interpolation", "scanline"], "--interpolation"),
    (["shaders", "gouraud", "--uniforms", "shadow", "--polygon-offset=-1,-1"], "--polygon-offset"),
    (["compare", "a.png", "b.png", "--flip"], "--flip"),
    (["compare", "a.png", "b.png", "--edge-contrast", "0.2"], "--edge-contrast"),
    (["check", "sphere", "--size", "16x16", "--backends", "gl", "--against", "a.png", "--max-diff", "255",
      "--min-within1", "0", "--max-coverage-diff", "0"], "--max-coverage-diff"),
]
# the same, for commands too long to run here: the warning is printed before the command runs
IGNORED_UNRUN = [
    (["atlas", "--list", "--quick"], "--quick"),
    (["atlas", "--list", "shadow-light-height"], "MODE"),
    (["bench", "--references", "sphere-gouraud"], "--references"),
    (["bench", "--meshes", "--sizes", "256"], "--sizes"),
    (["bench", "--sensitivity", "--backends", "gl"], "--backends"),
    (["playground", "--measure", "-o", "x.html"], "--output"),
    (["playground", "--record"], "--record"),
]


def test_every_flag_of_every_command_is_tested_here_or_named_with_its_test():
    from shadelab.cli.main import COMMANDS

    for command in COMMANDS:
        known = set(ACTS.get(command, {})) | set(ELSEWHERE.get(command, {}))
        missing = set(command_options(command)) - known
        assert not missing, f"{command}: flags this test does not know: {sorted(missing)}"


@pytest.fixture
def images(tmp_path, monkeypatch):
    """a.png black, b.png one channel of one pixel a step up; the command runs in their folder."""
    from PIL import Image

    a = np.zeros((16, 16, 3), np.uint8)
    b = a.copy()
    b[3, 4, 0] = 1
    Image.fromarray(a).save(tmp_path / "a.png")
    Image.fromarray(b).save(tmp_path / "b.png")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def outcome(argv: list[str], folder) -> tuple:
    """(status, stdout, stderr without warnings, the files the run wrote)."""
    from shadelab.cli.main import main

    before = {p.name for p in folder.iterdir()}
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    made = sorted(p.name for p in folder.iterdir() if p.name not in before)
    for name in made:
        (folder / name).unlink()
    kept = [x for x in err.getvalue().splitlines() if not x.startswith("shadelab: warning:")]
    return status, out.getvalue(), kept, made, err.getvalue()


ACT_CASES = [(c, f, *argvs) for c, flags in ACTS.items() for f, argvs in flags.items()]


@pytest.mark.slow
@pytest.mark.parametrize("command,flag,base,given", ACT_CASES, ids=[f"{c[0]}:{c[1]}" for c in ACT_CASES])
def test_a_commands_flag_changes_its_outcome(images, command, flag, base, given):
    a, b = outcome(base, images)[:4], outcome(given, images)
    assert "flag-ignored" not in b[4], b[4]
    assert a != b[:4], f"{' '.join(given)} gives what {' '.join(base)} gives"


@pytest.mark.slow
@pytest.mark.parametrize("argv,flag", IGNORED, ids=[" ".join(c[0]) for c in IGNORED])
def test_a_flag_a_mode_leaves_idle_says_so_and_changes_nothing(images, argv, flag):
    got = outcome(argv, images)
    assert f"shadelab: warning: flag-ignored: {flag} changes nothing here: " in got[4], got[4]
    words = argv[:argv.index(next(w for w in argv if w.startswith(flag)))]
    assert got[:4] == outcome(words, images)[:4]


@pytest.mark.parametrize("argv,flag", IGNORED_UNRUN, ids=[" ".join(c[0]) for c in IGNORED_UNRUN])
def test_a_long_commands_idle_flag_is_named(argv, flag):
    from shadelab.cli import ignored

    parser = build_parser(argv[0])
    lines = ignored.findings(parser, parser.parse_args(argv))
    assert any(f"flag-ignored: {flag} changes nothing here: " in x for x in lines), lines


def test_a_flag_at_its_default_is_not_warned():
    from shadelab.cli import ignored

    parser = build_parser("bench")
    assert ignored.findings(parser, parser.parse_args(["bench", "--meshes", "--out", "bench"])) == []


def test_with_uniforms_every_render_flag_changes_the_json_or_says_why_not(images):
    """shaders --uniforms SCENE takes the render flags: each changes the uniforms or is warned of."""
    for scene, program in (("shadow", "gouraud"), ("specular", "phong")):
        base = outcome(["shaders", program, "--uniforms", scene], images)
        for flag, values in VALUES.items():
            if flag in ("--normals", "--crease"):
                continue                        # a mesh's: refused on these scenes, held by render's test
            for words in values:
                got = outcome(["shaders", program, "--uniforms", scene, *words], images)
                said = "shadelab: warning:" in got[4] or "shadelab: error:" in got[4]
                if program == "phong" and words == ["--shading", "phong"]:
                    continue                    # the program's own shading: the default here
                assert said or got[1] != base[1], (scene, words)
