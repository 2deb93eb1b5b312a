"""Long runs keep their memory: --time and a long sweep grow the resident set by almost nothing,
and a request whose memory need exceeds what the process may use is refused up front with the
estimate. Peak resident sets are the kernel's own (wait4's ru_maxrss) of real `shadelab`
processes; the runs here are shorter than the goals and their growth is extrapolated."""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys

import pytest

MB = 1e6


def peak_rss(args: list, limit_as: int | None = None) -> tuple[float, int, str]:
    """(peak resident bytes, exit status, stderr) of `shadelab ARGS` in a process of its own."""
    e = dict(os.environ)
    e.pop("PYOPENGL_PLATFORM", None)

    def limit():
        if limit_as is not None:
            resource.setrlimit(resource.RLIMIT_AS, (limit_as, limit_as))

    p = subprocess.Popen([sys.executable, "-m", "shadelab", *map(str, args)], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True, env=e, preexec_fn=limit)
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return usage.ru_maxrss * 1024.0, p.returncode, err


@pytest.mark.process
def test_time_10000_at_64x64_grows_by_at_most_10_mb(tmp_path):
    """--time 200 against --time 3000 at 64x64: the difference in peak RSS, scaled to 10000
    frames, is at most 10 MB: a frame leaves nothing behind (the README gives a full run's figure)."""
    out = tmp_path / "t.png"
    short, rc1, err1 = peak_rss(["render", "sphere", "--size", "64x64", "--time", "200", "-o", out])
    long, rc2, err2 = peak_rss(["render", "sphere", "--size", "64x64", "--time", "3000", "-o", out])
    assert rc1 == rc2 == 0, err1 + err2
    growth = max(0.0, long - short) * 10000 / 2800
    assert growth <= 10 * MB, f"{growth / MB:.1f} MB over 10000 frames"


@pytest.mark.process
@pytest.mark.parametrize("output", ["spin.mp4", "frames/%04d.png"])
def test_a_long_sweep_keeps_its_memory_flat(tmp_path, output):
    """120 frames against 1200: the growth, scaled to a 3600-frame sweep, at most 10 MB
    (measured over a whole 3600-frame sweep at 64x64: MP4 +1.0 MiB, PNG frames +0.5 MiB)."""
    (tmp_path / "frames").mkdir()
    args = ["render", "sphere", "--size", "64x64", "-o", tmp_path / output]
    short, rc1, err1 = peak_rss(args + ["--sweep-angle", "0:360:3"])
    long, rc2, err2 = peak_rss(args + ["--sweep-angle", "0:360:0.3"])
    assert rc1 == rc2 == 0, err1 + err2
    growth = max(0.0, long - short) * 3600 / 1080
    assert growth <= 10 * MB, f"{growth / MB:.1f} MB over 3600 frames"


@pytest.mark.process
def test_a_gif_that_would_not_fit_in_memory_is_refused_up_front(tmp_path):
    """imageio's Pillow writer holds every GIF frame until close (7 bytes a pixel a frame at
    most): 3600 frames of 512x512 are 6.2 GiB, refused in a process limited to 3 GiB."""
    out = tmp_path / "spin.gif"
    _, rc, err = peak_rss(["render", "sphere", "--size", "512x512", "--sweep-angle", "0:360:0.1", "-o", out],
                          limit_as=3 << 30)
    assert rc == 2 and err.count("\n") == 1 and "GiB" in err and "RLIMIT_AS" in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.process
def test_numpy_at_8192_with_a_1024_sphere_is_refused_with_its_estimate(tmp_path):
    """The estimate (2.2 GiB) against what a process limited to 2 GiB of address space has left
    (with 3 GiB it renders: 1.2 GB resident)."""
    out = tmp_path / "big.png"
    rss, rc, err = peak_rss(["render", "sphere", "--backend", "numpy", "--size", "8192x8192",
                             "--tessellation", "1024", "-o", out], limit_as=2 << 30)
    lines = [line for line in err.splitlines() if not line.startswith("shadelab: warning: ")]
    assert rc == 2 and len(lines) == 1, err
    assert "needs about 2.2 GiB for 8192x8192 with 2100010 triangles" in lines[0], lines
    assert rss < 1 << 30 and list(tmp_path.iterdir()) == []          # refused before it rendered


PROBE = """
import json, sys, tracemalloc
from shadelab.backends.numpy_backend import NumpyBackend, memory_estimate
from shadelab.frame import build_frame
from shadelab.scene import load_scene, with_overrides
w, t, scene, shading = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
frame = build_frame(with_overrides(load_scene(scene), width=w, height=w, slices=t, stacks=t, shading=shading))
tracemalloc.start()
NumpyBackend().render(frame).to_uint8()
print(json.dumps({"peak": tracemalloc.get_traced_memory()[1], "estimate": memory_estimate(frame)}))
"""


ESTIMATED = [(1024, 50, "sphere", "gouraud"), (128, 256, "sphere", "phong"), (256, 128, "shadow", "gouraud"),
             (64, 1024, "sphere", "phong"), (2048, 1024, "specular", "phong"), (4096, 50, "shadow", "gouraud")]


@pytest.mark.process
@pytest.mark.parametrize("size,slices,scene,shading", ESTIMATED)
def test_the_numpy_estimate_bounds_the_measured_peak(size, slices, scene, shading):
    """The estimate is an upper bound of the traced peak, and not a loose one (within 3x), on
    this rasterizer: if it changes its memory, re-measure the figures in numpy_backend.py."""
    r = subprocess.run([sys.executable, "-c", PROBE, str(size), str(slices), scene, shading], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    assert m["peak"] <= m["estimate"] <= 3 * m["peak"] + (64 << 20), m


def test_a_request_within_the_machine_runs():
    """The refusal is a comparison, not a cap: a modest request passes the check."""
    from shadelab.backends.numpy_backend import check_memory, memory_available
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides

    frame = build_frame(with_overrides(load_scene("sphere"), width=256, height=256))
    have, what = memory_available()
    assert 0 < check_memory(frame) < have, what
