"""A sweep's PNG frames are byte-stable: the same sweep twice, through the writer threads in
whatever order they finish, writes the same bytes, frame for frame, and each frame is the
framebuffer of its own angle."""

from __future__ import annotations

import numpy as np

from shadelab.request.flags import parse_sweep

from helpers import read_png, render, scene


def test_the_same_sweep_twice_writes_the_same_bytes_each_frame_its_angles_render(tmp_path):
    from shadelab.backends import get_backend
    from shadelab.output import animate

    angles = parse_sweep("0:60:10")
    base = scene("specular", width=96, height=64)
    runs = []
    for run in ("a", "b"):
        (tmp_path / run).mkdir()
        output = animate.FrameFiles(str(tmp_path / run / "%02d.png"))
        stats = animate.sweep(base, angles, get_backend("gl"), output, progress=False)
        assert stats["frames"] == len(angles)
        runs.append([(tmp_path / run / f"{k:02d}.png").read_bytes() for k in range(len(angles))])
    assert runs[0] == runs[1]
    assert len(set(runs[0])) == len(angles)                        # every angle its own picture
    for k, angle in enumerate(angles):
        want = render("specular", width=96, height=64, angle=angle)[..., :3]
        assert np.array_equal(read_png(tmp_path / "a" / f"{k:02d}.png"), want), angle
