"""Render-time warnings: one `shadelab: warning: MODE-ID: ...` line per known failure mode the
request falls into (shadelab.request.warnings), exit 0 with the image written, exit 3 with --strict;
numbers that do not survive float32 are bad input (exit 2)."""

from __future__ import annotations

import re

import pytest

from helpers import run_cli

pytestmark = pytest.mark.process


def warnings_of(r) -> list[str]:
    return re.findall(r"^shadelab: warning: ([\w-]+): ", r.stderr, re.M)


@pytest.mark.parametrize("name", ["sphere", "shadow"])
def test_the_chapters_sphere_and_shadow_print_nothing(tmp_path, name):
    r = run_cli("render", name, "--size", "256x256", "-o", tmp_path / "o.png")
    assert r.returncode == 0 and r.stderr == "", r.stderr


def test_the_specular_default_warns_of_the_gouraud_highlight_and_auto_clears_it(tmp_path):
    r = run_cli("render", "specular", "--size", "256x256", "-o", tmp_path / "o.png")
    assert r.returncode == 0 and warnings_of(r) == ["gouraud-highlight"], r.stderr
    assert "37/255" in r.stderr                      # 255 (1 - cos^64 of half the 50x50 quad's diagonal)
    r = run_cli("render", "specular", "--size", "256x256", "--shading", "phong", "-o", tmp_path / "p.png")
    assert warnings_of(r) == []
    r = run_cli("render", "specular", "--size", "256x256", "--tessellation", "auto", "-o", tmp_path / "a.png")
    assert warnings_of(r) == [], r.stderr


CASES = [
    ("shadow-light-height", ["shadow", "--light", "1,0.5,1"]),
    ("shadow-light-height", ["shadow", "--light", "2,-3,1"]),
    ("shadow-directional-plane", ["shadow", "--light", "1,0.02,1,0"]),
    ("shadow-off-floor", ["shadow", "--light", "6,1.6,6"]),
    ("outline-tessellation", ["sphere", "--size", "2048x2048", "--tessellation", "10", "--no-marker"]),
    ("shininess-zero", ["specular", "--shininess", "0", "--attenuation", "1,0,0.02", "--tessellation", "200"]),
    ("dark-side-highlight", ["specular", "--light", "-2,-1,-8,0", "--shininess", "2", "--shading", "phong"]),
]


@pytest.mark.parametrize("mode,args", CASES, ids=[f"{m}-{i}" for i, (m, _) in enumerate(CASES)])
def test_each_failure_mode_warns_once_and_strict_exits_3(tmp_path, mode, args):
    out = tmp_path / "o.png"
    size = [] if "--size" in args else ["--size", "128x128"]
    r = run_cli("render", *args, *size, "-o", out)
    assert r.returncode == 0, r.stderr
    assert mode in warnings_of(r) and warnings_of(r).count(mode) == 1, r.stderr
    assert all(line.startswith("shadelab: warning: ") for line in r.stderr.splitlines()), r.stderr
    assert out.exists()
    out.unlink()
    r = run_cli("render", *args, "--strict", "-o", out)
    assert r.returncode == 3 and out.exists(), r.stderr


def test_the_fix_silences_its_warning(tmp_path):
    r = run_cli("render", "shadow", "--light", "6,1.6,6", "--shadow-stencil", "--size", "128x128",
                "-o", tmp_path / "o.png")
    assert "shadow-off-floor" not in warnings_of(r), r.stderr


def test_depth_precision_warns_from_a_scene_file(tmp_path):
    p = tmp_path / "near.toml"
    p.write_text('[camera]\neye = [3.0, 2.5, 6.0]\nnear = 1e-6\nfar = 100.0\n[toggles]\naxes = false\nmarker = false\n')
    r = run_cli("render", p, "--size", "64x64", "-o", tmp_path / "o.png")
    assert r.returncode == 0 and warnings_of(r) == ["depth-precision"], r.stderr


@pytest.mark.parametrize("args", [["--light", "1e39,1,1"], ["--attenuation", "0,0,1e-46"],
                                  ["--shininess", "1e-45"], ["--light", "1,2,3,1e-40"]])
def test_numbers_that_do_not_survive_float32_are_bad_input(tmp_path, args):
    r = run_cli("render", "sphere", *args, "-o", tmp_path / "o.png")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith("shadelab: error: "), r.stderr
    assert "float32" in r.stderr and not (tmp_path / "o.png").exists()


@pytest.mark.parametrize("near,warned", [(1e-8, True), (1e-6, False)])
def test_the_eye_on_the_sphere_warns_of_a_near_plane_float32_cannot_resolve(tmp_path, near, warned):
    """The eye on a vertex of a 3x2 sphere: near 1e-8 gives NaN in gl and real fixed-function GL."""
    p = tmp_path / "eye.toml"
    p.write_text(f"[camera]\neye = [0.0, 0.0, 1.0]\ncenter = [0.0, 1.0, 0.0]\nnear = {near!r}\n"
                 "[sphere]\nslices = 3\nstacks = 2\n[output]\nsize = [16, 16]\n")
    r = run_cli("render", p, "-o", tmp_path / "o.png")
    assert r.returncode == 0, r.stderr
    assert ("near-plane-resolution" in warnings_of(r)) == warned, r.stderr
