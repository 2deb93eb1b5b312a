"""Every render flag, the output formats, --time, and bad input (exit 2, one line, no file)."""


import subprocess
import sys

import numpy as np
import pytest

from shadelab.cli.main import main

from helpers import read_png, run_cli


def cli(*args):
    return main([str(a) for a in args])


def png(tmp_path, *args, name="o.png"):
    out = tmp_path / name
    assert cli("render", *args, "-o", out) == 0
    return read_png(out).astype(int)


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    d = tmp_path_factory.mktemp("base")
    return {s: png(d, s) for s in ("sphere", "shadow", "specular")}


def differs(a, b, at_least=50):
    return a.shape == b.shape and int((np.abs(a - b).max(axis=-1) > 0).sum()) >= at_least


def test_defaults_are_512_rgb(base):
    for img in base.values():
        assert img.shape == (512, 512, 3)


def test_size(tmp_path):
    assert png(tmp_path, "sphere", "--size", "320x200").shape == (200, 320, 3)


@pytest.mark.parametrize("scene,flags", [
    ("sphere", ["--light", "-3,2,4"]),
    ("sphere", ["--light", "1,1,1,0"]),
    ("specular", ["--shininess", "8"]),
    ("specular", ["--no-specular"]),
    ("sphere", ["--no-lighting"]),
    ("sphere", ["--angle", "30"]),
    ("sphere", ["--no-axes"]),
    ("shadow", ["--light", "1,4,1", "--no-marker"]),
    ("specular", ["--shading", "phong"]),
    ("specular", ["--shading", "flat"]),
    ("specular", ["--specular-model", "phong"]),
    ("specular", ["--viewer", "local"]),
    ("sphere", ["--attenuation", "1,0.1,0.02"]),
    ("sphere", ["--tessellation", "8"]),
    ("sphere", ["--tessellation", "12x6"]),
])
def test_flag_changes_the_picture(tmp_path, base, scene, flags):
    assert differs(png(tmp_path, scene, *flags), base[scene])


def test_marker_is_drawn_at_the_light(tmp_path):
    on = png(tmp_path, "sphere", "--light", "1.5,1.5,1.5", "--no-axes", name="a.png")
    off = png(tmp_path, "sphere", "--light", "1.5,1.5,1.5", "--no-axes", "--no-marker", name="b.png")
    assert differs(on, off, at_least=20)


def test_explicit_defaults_change_nothing(tmp_path, base):
    same = png(tmp_path, "specular", "--specular", "--lighting", "--axes", "--marker", "--shading", "gouraud",
               "--specular-model", "blinn", "--viewer", "infinite", "--shininess", "64", "--angle", "0",
               "--light", "5,5,5,1", "--attenuation", "1,0,0", "--tessellation", "50x50",
               "--size", "512x512", "--backend", "gl", "--platform", "egl")
    assert np.array_equal(same, base["specular"])


def test_lighting_off_gives_flat_current_colours(tmp_path):
    img = png(tmp_path, "sphere", "--no-lighting", "--no-axes")
    colours = {tuple(c) for c in img.reshape(-1, 3)}
    assert colours == {(0, 0, 0), (255, 0, 0)}          # glColor3f(1, 0, 0), unlit


def test_shading_flat_has_one_colour_per_triangle(tmp_path):
    img = png(tmp_path, "specular", "--shading", "flat", "--tessellation", "6x4", "--no-axes", "--no-marker")
    assert 4 <= len({tuple(c) for c in img.reshape(-1, 3)}) <= 6 * 4 * 2 + 1


@pytest.mark.process
def test_time_prints_median_last_on_stdout(tmp_path):
    r = run_cli("render", "sphere", "--time", "3", "-o", tmp_path / "t.png")
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""                       # stdout: what was asked; stderr: diagnostics only
    last = r.stdout.strip().splitlines()[-1]
    assert last.startswith("median ") and last.endswith(" ms/frame")
    assert float(last.split()[1]) > 0


def test_time_without_o_writes_no_picture(tmp_path, monkeypatch, capsys):
    """A render for timing only leaves the sphere.png an earlier render made as it was."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sphere.png").write_bytes(b"earlier")
    assert cli("render", "sphere", "--time", "1", "--size", "32x32") == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1 and out[0].startswith("median ")
    assert (tmp_path / "sphere.png").read_bytes() == b"earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sphere.png"]


@pytest.mark.parametrize("name", ["outdir", "dir.png"])
def test_o_a_directory_says_so_whatever_its_name(tmp_path, capsys, name):
    (tmp_path / name).mkdir()
    assert cli("render", "sphere", "--size", "8x8", "-o", tmp_path / name) == 2
    err = capsys.readouterr().err
    assert err == f"shadelab: error: cannot write {tmp_path / name}: it is a directory (give a file, such as " \
                  f"{tmp_path / name / 'sphere.png'})\n"
    assert list((tmp_path / name).iterdir()) == []


def test_tif_and_exr_outputs(tmp_path, base):
    from shadelab.output.files import read_image
    assert cli("render", "sphere", "-o", tmp_path / "s.tif") == 0
    tif = read_image(str(tmp_path / "s.tif"))
    assert np.array_equal(np.rint(tif * 255).astype(int), base["sphere"])
    assert cli("render", "sphere", "-o", tmp_path / "s.exr") == 0
    exr = read_image(str(tmp_path / "s.exr"))
    assert exr.shape == (512, 512, 3) and exr.dtype == np.float32
    # a float target: values are not multiples of 1/255, yet round to the 8-bit render
    assert np.any(np.abs(exr * 255 - np.rint(exr * 255)) > 1e-3)
    assert np.abs(exr * 255 - base["sphere"]).max() <= 1.0


def test_default_output_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli("render", "sphere", "--size", "32x32") == 0
    assert (tmp_path / "sphere.png").is_file()


def test_user_scene_file(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text('[sphere]\nradius = 0.5\ncolor = [0.0, 1.0, 0.0]\n[camera]\neye = [0.0, 0.0, 4.0]\n')
    img = png(tmp_path, p, "--no-axes")
    assert img[256, 256, 1] > 100 and img[256, 256, 0] == 0


def test_shaders_command_splices_chunks(capsys):
    assert cli("shaders", "phong") == 0
    out = capsys.readouterr().out
    assert "#include" not in out and "float lambert(vec3 N, vec3 L)" in out and "5.4" in out


# ------------------------------------------------------------------------- bad input

BAD = [
    ["render", "nosuchscene"],
    ["render", "missing.toml"],
    ["render", "sphere", "--size", "0x512"],
    ["render", "sphere", "--size", "-5x5"],
    ["render", "sphere", "--size", "9000x100"],
    ["render", "sphere", "--size", "big"],
    ["render", "sphere", "--light", "1,2"],
    ["render", "sphere", "--light", "1,nan,3"],
    ["render", "sphere", "--light", "1,inf,3"],
    ["render", "sphere", "--light", "1,x,3"],
    ["render", "sphere", "--shininess", "129"],
    ["render", "sphere", "--shininess", "-1"],
    ["render", "sphere", "--shininess", "nan"],
    ["render", "sphere", "--angle", "inf"],
    ["render", "sphere", "--attenuation", "0,0,0"],
    ["render", "sphere", "--attenuation", "1,-1,0"],
    ["render", "sphere", "--tessellation", "2"],
    ["render", "sphere", "--tessellation", "5000"],
    ["render", "sphere", "--tessellation", "8x"],
    ["render", "sphere", "--shading", "toon"],
    ["render", "sphere", "--platform", "glx"],
    ["render", "sphere", "--time", "0"],
    ["render", "sphere", "--backend", "legacy", "--shading", "phong"],
    ["render", "shadow", "--polygon-offset", "1"],
    ["render", "shadow", "--polygon-offset", "nan,1"],
    ["render", "shadow", "--polygon-offset", "1e9,0"],
    ["render", "shadow", "--polygon-offset", "-1,x"],
    ["render", "shadow", "--depth-bits", "32"],
    ["render", "shadow", "--depth-bits", "24.0"],
    ["render", "sphere", "--shadow-stencil"],
    ["render", "sphere", "--shadow-blend"],
    ["render", "sphere", "--polygon-offset", "-1,-1"],
    ["render", "specular", "--shadow-clip"],
    ["render", "shadow", "--shadow-stencil", "--depth-bits", "16"],
    ["render", "shadow", "--shadow-clip", "--backend", "legacy"],
    ["render"],
    ["frobnicate"],
]


def _no_files(d):
    return [p.name for p in d.iterdir()]


@pytest.mark.parametrize("args", BAD, ids=lambda a: " ".join(a[1:]) or a[0])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, args):
    out = tmp_path / "o.png"
    argv = args + (["-o", str(out)] if args[0] == "render" and len(args) > 1 else [])
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert _no_files(tmp_path) == []


BAD_FILES = {
    "malformed.toml": "[camera\neye = [1, 2, 3]\n",
    "unknown-key.toml": "[camera]\neye = [1.0, 2.0, 3.0]\nzoom = 2\n",
    "unknown-table.toml": "[lights]\nposition = [1, 2, 3, 1]\n",
    "wrong-type.toml": '[sphere]\nradius = "big"\n',
    "nan.toml": "[light0]\nposition = [nan, 1.0, 1.0, 1.0]\n",
    "colour-range.toml": "[sphere]\ncolor = [2.0, 0.0, 0.0]\n",
    "shadow-without-floor.toml": "[shadow]\nlift = 0.01\n",
    "eye-at-center.toml": "[camera]\neye = [0.0, 0.0, 0.0]\n",
    "near-far.toml": "[camera]\nnear = 10.0\nfar = 1.0\n",
    "binary.toml": b"\xff\xfe\x00garbage",
    "stencil-not-bool.toml": '[toggles]\nshadow_stencil = "yes"\n',
    "depth-bits-8.toml": "[output]\ndepth_bits = 8\n",
    "offset-one-number.toml": "[toggles]\npolygon_offset = [1.0]\n",
    "blend-without-shadow.toml": "[toggles]\nshadow_blend = true\n",
    "stencil-16-bits.toml": "[floor]\nheight = -1.5\n[shadow]\nlift = 0.01\n[toggles]\nshadow_stencil = true\n"
                            "[output]\ndepth_bits = 16\n",
}


@pytest.mark.parametrize("name", BAD_FILES)
def test_bad_scene_files(tmp_path, capsys, name):
    src = tmp_path / "in"
    src.mkdir()
    p = src / name
    content = BAD_FILES[name]
    p.write_bytes(content) if isinstance(content, bytes) else p.write_text(content)
    outdir = tmp_path / "out"
    outdir.mkdir()
    assert main(["render", str(p), "-o", str(outdir / "o.png")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert _no_files(outdir) == []


@pytest.mark.parametrize("target", ["nodir/o.png", "o.jpg", "o", "."])
def test_unwritable_or_unknown_outputs(tmp_path, capsys, target):
    assert main(["render", "sphere", "-o", str(tmp_path / target)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("shadelab: error: "), err
    assert _no_files(tmp_path) == []


def test_read_only_filesystem_output(capsys):
    assert main(["render", "sphere", "-o", "/proc/shadelab.png"]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_existing_output_survives_a_failed_render(tmp_path):
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    assert main(["render", "sphere", "--shininess", "200", "-o", str(out)]) == 2
    assert out.read_bytes() == b"precious"


@pytest.mark.process
def test_bad_input_in_a_subprocess_has_no_traceback(tmp_path):
    r = run_cli("render", "sphere", "--light", "1,nan,2", "-o", tmp_path / "o.png")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1 and r.stdout == ""


@pytest.mark.process
def test_missing_osmesa_library_is_one_line(tmp_path):
    """With the OSMesa library hidden (an empty library path and a bogus name), one line says what to install."""
    code = ("import ctypes, sys\n"
            "from shadelab.backends import contexts\n"
            "orig = ctypes.CDLL\n"
            "def fake(name, *a, **k):\n"
            "    if 'OSMesa' in str(name): raise OSError('not found')\n"
            "    return orig(name, *a, **k)\n"
            "ctypes.CDLL = fake\n"
            "from shadelab.cli.main import main\n"
            "sys.exit(main(sys.argv[1:]))\n")
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", code, "render", "sphere", "--platform", "osmesa",
                        "-o", str(tmp_path / "o.png")], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [
        "shadelab: error: cannot create an OSMesa context: libOSMesa.so.8 cannot be loaded (dlopen: not found); "
        "reinstall it: sudo apt-get install --reinstall libosmesa6"]
    assert not (tmp_path / "o.png").exists()


def test_output_file_gets_the_usual_permissions(tmp_path):
    import os
    import stat
    out = tmp_path / "p.png"
    assert cli("render", "sphere", "--size", "16x16", "-o", out) == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask


@pytest.mark.process
def test_version():
    from shadelab import __version__
    r = run_cli("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"shadelab {__version__}"


@pytest.mark.process
def test_every_render_flag_has_help_with_its_units_or_range():
    """Each flag of `shadelab render` has a one-line help; the numeric ones name their unit or
    range (degrees, 0..128, WxH up to 8192)."""
    from shadelab.cli.main import build_parser
    commands = build_parser()._subparsers._group_actions[0].choices
    render = commands["render"]
    flags = [a for a in render._actions if a.option_strings and a.dest != "help"]
    missing = [a.option_strings[0] for a in flags if not a.help]
    assert not missing, missing
    helps = {a.option_strings[0]: a.help for a in flags}
    assert "degrees" in helps["--angle"] and "0..128" in helps["--shininess"] and "8192" in helps["--size"]
    assert "degrees" in helps["--sweep-angle"] and "3..1024" in helps["--tessellation"]
    r = run_cli("render", "--help")
    assert r.returncode == 0 and "--attenuation KC,KL,KQ" in r.stdout


def test_each_command_word_is_where_cli_commands_says():
    """build_parser(command) imports only that command's module: COMMANDS must name, for every
    command word of COMMAND_MODULES, the module whose add_parser adds it."""
    import argparse
    import importlib

    from shadelab.cli.main import COMMAND_MODULES, COMMANDS
    found = {}
    for module in COMMAND_MODULES:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(module).add_parser(sub)
        found.update({word: module for word in sub.choices})
    assert found == COMMANDS


@pytest.mark.process
def test_render_does_not_import_the_other_commands(tmp_path):
    """Cold start: `shadelab render` builds its parser without bench, the atlas, the teaching
    tools, trimesh or matplotlib, and imports OpenImageIO only to write."""
    code = ("import sys; from shadelab.cli.main import main; rc = main(['render', 'sphere', '--size', '32x32', '-o', "
            f"{str(tmp_path / 's.png')!r}]); "
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('shadelab', 'trimesh', 'matplotlib', 'tqdm', 'OpenGL', 'scipy')))); sys.exit(rc)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    loaded = set(r.stdout.split())
    unwanted = {m for m in loaded if m.split(".")[0] in ("trimesh", "matplotlib", "tqdm", "OpenGL", "scipy")
                or m.startswith(("shadelab.bench", "shadelab.atlas", "shadelab.teach", "shadelab.qa.check",
                                 "shadelab.qa.compare", "shadelab.qa.references", "shadelab.rasterizer"))}
    assert not unwanted, sorted(unwanted)


@pytest.mark.process
def test_a_closed_stdout_ends_quietly():
    """`shadelab ... | head` whose reader has gone: exit 141 (128 + SIGPIPE), no traceback."""
    import os
    r, w = os.pipe()
    os.close(r)
    try:
        p = subprocess.run([sys.executable, "-m", "shadelab", "scenes"], stdout=w, stderr=subprocess.PIPE, text=True)
    finally:
        os.close(w)
    assert p.returncode == 141 and p.stderr == "", (p.returncode, p.stderr)
