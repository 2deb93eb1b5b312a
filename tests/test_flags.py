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
