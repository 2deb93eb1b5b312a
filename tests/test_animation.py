"""--sweep-angle: the chapter's rotating angulo as frames, a GIF or an MP4."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from shadelab.request.flags import parse_sweep

from helpers import read_png, render, run_cli, scene


@pytest.mark.process
def test_frames_are_the_renders_at_each_angle(tmp_path):
    r = run_cli("render", "sphere", "--size", "128x128", "--sweep-angle", "-30:30:20",
                "-o", tmp_path / "f%03d.png")
    assert r.returncode == 0, r.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["f000.png", "f001.png", "f002.png"]        # -30, -10, 10 (30 excluded)
    for k, angle in enumerate((-30.0, -10.0, 10.0)):
        want = render("sphere", width=128, height=128, angle=angle)[..., :3]
        assert np.array_equal(read_png(tmp_path / f"f{k:03d}.png"), want), angle
    assert r.stdout.strip().splitlines()[-1].startswith("sweep 3 frames: ") and r.stderr == ""


@pytest.mark.process
@pytest.mark.parametrize("ext,tolerance", [(".gif", 12.0), (".mp4", 6.0)])
def test_animation_files_hold_every_frame(tmp_path, ext, tolerance):
    import imageio.v2 as iio
    out = tmp_path / f"spin{ext}"
    r = run_cli("render", "shadow", "--size", "128x96", "--sweep-angle", "0:90:15", "-o", out)
    assert r.returncode == 0, r.stderr
    assert [p.name for p in tmp_path.iterdir()] == [out.name]     # no temporary file left
    frames = [np.asarray(f)[..., :3] for f in iio.get_reader(out)]
    assert len(frames) == 6
    for k, f in enumerate(frames):                                # GIF palette, H.264: lossy
        want = render("shadow", width=128, height=96, angle=15.0 * k)[..., :3]
        assert f.shape == want.shape
        assert np.abs(f.astype(float) - want).mean() < tolerance, k


def test_each_frame_is_written_while_the_next_renders(tmp_path):
    # A slow writer (20 ms a frame) must not hold the render loop: frame k + 1 starts
    # rendering before frame k is written, and the sweep takes about the writer's time,
    # not the render time plus the writer's time.
    from shadelab.backends import get_backend
    from shadelab.output.animate import sweep

    events = []

    class SlowOutput:
        float = False

        def write(self, k, rgb):
            events.append(("write-start", k, time.perf_counter()))
            time.sleep(0.02)
            events.append(("write-end", k, time.perf_counter()))

    class Recorded:
        def __init__(self, backend):
            self.backend = backend

        def render(self, frame, float_target=False):
            events.append(("render-start", frame.draws[0].calls[0][1], time.perf_counter()))
            return self.backend.render(frame, float_target)

    angles = parse_sweep("0:100:10")
    stats = sweep(scene("sphere", width=64, height=64), angles, Recorded(get_backend("gl")), SlowOutput(),
                  progress=False)
    assert stats["frames"] == 10
    write_end = {k: t for e, k, t in events if e == "write-end"}
    render_start = [t for e, _, t in events if e == "render-start"]
    overlapped = sum(render_start[k + 1] < write_end[k] for k in range(len(angles) - 1))
    assert overlapped >= 8, events
    assert not any(t.name == "shadelab-writer" for t in threading.enumerate())   # joined


@pytest.mark.process
@pytest.mark.parametrize("value", ["0:360", "0:360:0", "a:b:c", "0:10:-1", "0:nan:1", "0:100000:1"])
def test_malformed_sweeps_are_refused(tmp_path, value):
    r = run_cli("render", "sphere", "--sweep-angle", value, "-o", tmp_path / "f%03d.png")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "--sweep-angle" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
@pytest.mark.parametrize("out", ["frames.png", "f%d%d.png", "missing/f%03d.png", "f%03d.bmp", "nodir/a.gif"])
def test_bad_outputs_are_refused_before_rendering(tmp_path, out):
    r = run_cli("render", "sphere", "--sweep-angle", "0:30:10", "-o", tmp_path / out)
    assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
def test_a_failed_sweep_leaves_no_animation_file(tmp_path):
    # the analytic backend refuses the axes: the first frame fails, nothing is left behind
    r = run_cli("render", "sphere", "--backend", "analytic", "--sweep-angle", "0:30:10", "-o", tmp_path / "a.mp4")
    assert r.returncode == 2 and "--no-axes" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
def test_odd_sizes_are_refused_for_mp4(tmp_path):
    r = run_cli("render", "sphere", "--size", "101x100", "--sweep-angle", "0:30:10", "-o", tmp_path / "a.mp4")
    assert r.returncode == 2 and "even" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_parse_sweep_counts_like_range():
    assert parse_sweep("0:360:90") == (0.0, 90.0, 180.0, 270.0)
    assert parse_sweep("10:-20:-10") == (10.0, 0.0, -10.0)
    assert len(parse_sweep("0:1:0.1")) == 10


@pytest.mark.parametrize("size", [(1, 1), (97, 61), (512, 512)])
def test_sweep_png_frames_decode_to_the_framebuffer(tmp_path, size):
    """The sweep's own PNG writer (ISA-L's deflate, rows unfiltered): a valid 8-bit RGB PNG that
    OpenImageIO (libpng) reads back to the framebuffer's exact RGB, with the Software text."""
    import OpenImageIO as oiio

    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.output import animate

    w, h = size
    image = get_backend("gl").render(build_frame(scene("shadow", width=w, height=h, angle=20.0)))
    path = tmp_path / "f.png"
    path.write_bytes(animate.png_rgb8(image.to_uint8()))
    inp = oiio.ImageInput.open(str(path))
    try:
        spec = inp.spec()
        assert (spec.width, spec.height, spec.nchannels) == (w, h, 3)
        assert spec.get_string_attribute("Software") == "shadelab"
        pixels = inp.read_image(oiio.UINT8)
    finally:
        inp.close()
    assert np.array_equal(pixels, image.to_uint8()[..., :3])
