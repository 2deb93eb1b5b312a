"""shadelab check: agreement figures between two backends, exit 1 under the thresholds."""

import json

import pytest

from shadelab.cli.main import main

from helpers import run_cli


def test_check_passes_and_prints_figures(capsys):
    assert main(["check", "sphere", "--size", "128x128"]) == 0
    out = capsys.readouterr().out
    assert "gl vs legacy" in out and "within 1/255 100.0000%" in out and "coverage differs on 0 pixels" in out


def test_check_json_fields(capsys):
    assert main(["check", "shadow", "--size", "160x120", "--angle", "20", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    for key in ("within1", "within2", "max_diff", "max_at", "coverage_diff", "histogram", "pass"):
        assert key in r
    assert r["pass"] and r["size"] == [160, 120] and r["backends"] == ["gl", "legacy"]
    assert sum(r["histogram"].values()) == 160 * 120


def test_check_detects_a_real_difference(capsys, monkeypatch):
    """A light moved by a tenth of a unit on the witness side only: check must fail (exit 1)."""
    import dataclasses

    from shadelab.qa import check as check_mod
    real = check_mod.render_with_coverage

    def shifted(backend, platform, scene):
        if backend == "legacy":
            scene = dataclasses.replace(scene, light_position=(5.1, 5.0, 5.0, 1.0))
        return real(backend, platform, scene)

    monkeypatch.setattr(check_mod, "render_with_coverage", shifted)
    assert main(["check", "sphere", "--size", "128x128", "--max-diff", "0", "--min-within1", "1"]) == 1
    assert "FAIL: " in capsys.readouterr().err


@pytest.mark.parametrize("args", [["check", "sphere", "--backends", "gl"],
                                  ["check", "sphere", "--backends", "gl,vulkan"],
                                  ["check", "sphere", "--min-within1", "2"],
                                  ["check", "nosuch"]])
def test_check_bad_input(capsys, args):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: ")


@pytest.mark.process
def test_check_on_osmesa():
    r = run_cli("check", "specular", "--platform", "osmesa", "--size", "200x150", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["platform"] == "osmesa" and json.loads(r.stdout)["max_diff"] <= 1


def test_coverage_mask_marks_the_drawn_pixels():
    from shadelab.qa.check import render_with_coverage

    from helpers import scene
    img, covered = render_with_coverage("gl", "egl", scene("sphere", width=64, height=64, axes=False,
                                                             marker=False))
    assert covered[32, 32] and not covered[0, 0]
    assert 0.05 < covered.mean() < 0.5          # the sphere, not the background


@pytest.fixture(scope="module")
def gl_png(tmp_path_factory):
    from shadelab.output.files import AtomicOutput

    from helpers import render
    path = tmp_path_factory.mktemp("against") / "gl.png"
    AtomicOutput(str(path)).commit(render("sphere", width=128, height=96)[..., :3].copy())
    return path


def test_check_against_a_file(gl_png, capsys):
    """--against: each named backend against an image file (the literal run's, in the issue)."""
    assert main(["check", "sphere", "--size", "128x96", "--backends", "legacy,gl", "--against", str(gl_png)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and out[0].startswith("sphere 128x96 legacy vs ") and "max 0/255" in out[1]
    assert main(["check", "sphere", "--size", "128x96", "--backends", "gl", "--light", "5.1,5,5",
                 "--against", str(gl_png), "--max-diff", "0"]) == 1


@pytest.mark.parametrize("args", [["--size", "64x64"], ["--backends", "gl,nosuch"]])
def test_check_against_bad_input(gl_png, capsys, args):
    assert main(["check", "sphere", "--against", str(gl_png), *args]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: ")


def test_check_against_a_missing_file(tmp_path, capsys):
    assert main(["check", "sphere", "--against", str(tmp_path / "none.png")]) == 2
    assert "no such file" in capsys.readouterr().err
