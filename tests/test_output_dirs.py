"""`-o` naming an existing directory: "it is a directory" before any judgement of its extension
(`-o outdir` as `-o dir.png`), for a single render, a sweep and an image writer, with exit 2,
one line, and nothing written into the directory."""

from __future__ import annotations

import pytest

from shadelab.errors import UsageError
from shadelab.output import animate, files

from helpers import run_cli


@pytest.mark.parametrize("name", ["outdir", "d.png", "a.gif", "v.mp4", "x.exr"])
def test_an_image_writer_and_a_sweep_output_refuse_a_directory_by_what_it_is(tmp_path, name):
    d = tmp_path / name
    d.mkdir()
    with pytest.raises(UsageError, match=r"it is a directory") as e:
        files.AtomicOutput(d)
    assert "extension" not in str(e.value)
    with pytest.raises(UsageError, match=r"it is a directory \(give a frame pattern such as .*%03d\.png"):
        animate.open_output(str(d), 64, 64, 2)
    assert list(d.iterdir()) == []


def test_a_frame_patterns_first_file_that_is_a_directory_is_refused_as_one(tmp_path):
    (tmp_path / "f000").mkdir()
    with pytest.raises(UsageError, match=r"f000: it is a directory"):
        animate.open_output(str(tmp_path / "f%03d"), 64, 64, 2)


@pytest.mark.process
@pytest.mark.parametrize("sweep", [False, True], ids=["render", "sweep"])
def test_render_o_outdir_says_it_is_a_directory_exit_2_one_line(tmp_path, sweep):
    d = tmp_path / "outdir"
    d.mkdir()
    r = run_cli("render", "sphere", "--size", "32x32", *(["--sweep-angle", "0:10:5"] if sweep else []), "-o", d)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1, r.stderr
    assert r.stderr.startswith(f"shadelab: error: cannot write {d}: it is a directory ("), r.stderr
    assert "extension" not in r.stderr and r.stdout == ""
    assert list(d.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["outdir"]
