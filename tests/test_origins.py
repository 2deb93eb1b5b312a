"""An error about a setting names where it came from (flag, scene file key) and the fix."""

from __future__ import annotations

from shadelab.cli.main import main


def run(capsys, *argv) -> tuple[int, str]:
    status = main([str(a) for a in argv])
    err = capsys.readouterr().err
    return status, err


def phong_scene(tmp_path):
    path = tmp_path / "my.toml"
    path.write_text('[toggles]\nshading = "phong"\n')
    return path


def test_check_names_the_scene_key_not_a_flag_and_the_backends_that_render_it(tmp_path, capsys):
    status, err = run(capsys, "check", phong_scene(tmp_path))
    assert status == 2 and len(err.splitlines()) == 1
    assert f'shading = "phong" in [toggles] of {tmp_path / "my.toml"}' in err
    assert "--shading" not in err and "--backends gl,numpy" in err
    assert not list(tmp_path.glob("*.png"))


def test_the_fix_it_names_passes(tmp_path, capsys):
    status, err = run(capsys, "check", phong_scene(tmp_path), "--backends", "gl,numpy", "--size", "32x32")
    assert status == 0, err


def test_a_flag_is_named_as_the_flag(capsys):
    status, err = run(capsys, "check", "sphere", "--shading", "phong")
    assert status == 2 and "cannot render --shading phong: use --backends gl,numpy" in err


def test_render_names_its_own_flag_for_the_fix(tmp_path, capsys):
    status, err = run(capsys, "render", phong_scene(tmp_path), "--backend", "legacy", "-o", tmp_path / "x.png")
    assert status == 2 and "use --backend gl or --backend numpy" in err
    assert not (tmp_path / "x.png").exists()


def test_only_the_refused_setting_is_named(tmp_path, capsys):
    """legacy draws the stencil fix and refuses the clip: the line names the clip alone."""
    status, err = run(capsys, "render", "shadow", "--backend", "legacy", "--shadow-stencil", "--shadow-clip",
                      "-o", tmp_path / "x.png")
    assert status == 2 and "cannot render --shadow-clip:" in err and "--shadow-stencil" not in err


def test_the_default_road_is_not_judged(tmp_path, capsys):
    """render without --backend takes gl, which renders every setting."""
    status, err = run(capsys, "render", phong_scene(tmp_path), "--size", "16x16", "-o", tmp_path / "x.png")
    assert status == 0 and "cannot render" not in err
