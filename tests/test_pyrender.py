"""pyrender, the peer: its coverage and depth against ours, one environment for all of it."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from helpers import read_png, run_cli, scene

PLAIN = dict(axes=False, marker=False)


def gl_coverage_and_depth(frame):
    """Our GL backend's image, and the depth buffer it left (read from its own FBO)."""
    from shadelab.backends import get_backend
    gl = get_backend("gl")
    image = gl.render(frame)
    with gl.ctx:
        fbo = gl.target(frame.width, frame.height, False)
        raw = fbo.read(attachment=-1, components=1, dtype="f4")
    depth = np.frombuffer(raw, np.float32).reshape(frame.height, frame.width)[::-1]
    return image, depth


@pytest.mark.parametrize("name,overrides", [
    ("sphere", {}), ("shadow", {}), ("specular", {}),
    ("shadow", dict(angle=30.0)),
    ("specular", dict(width=300, height=200, slices=12, stacks=8)),
])
def test_coverage_and_depth_agree_with_ours(name, overrides):
    # Same triangles, same camera, same rasteriser (llvmpipe, one sample): every pixel is
    # covered by both or by neither, and window depth agrees to a few 24-bit steps
    # (pyrender returns linear depth, turned back into window depth here).
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    frame = build_frame(scene(name, **PLAIN, **overrides))
    ours, z_ours = gl_coverage_and_depth(frame)
    theirs = get_backend("pyrender").render(frame)
    covered_ours, covered_theirs = z_ours < 1.0, theirs.depth < 1.0
    assert covered_ours.sum() > 1000
    assert np.array_equal(covered_ours, covered_theirs), (covered_ours != covered_theirs).sum()
    assert np.abs(z_ours - theirs.depth)[covered_ours].max() <= 2e-6


@pytest.mark.slow
def test_coverage_agrees_with_the_truth_on_a_dense_sphere():
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    for name in ("sphere", "specular"):
        frame = build_frame(scene(name, **PLAIN, slices=256, stacks=256))
        theirs = get_backend("pyrender").render(frame).depth < 1.0
        truth = get_backend("analytic").render(frame).depth < 1.0
        assert (theirs != truth).sum() <= 0.0001 * truth.size


def test_its_pbr_colours_differ_but_the_sphere_is_red():
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    img = get_backend("pyrender").render(build_frame(scene("sphere", **PLAIN))).to_uint8()
    covered = img[..., :3].max(-1) > 0
    r, g, b = (img[..., c][covered].astype(float).mean() for c in range(3))
    assert r > 100 and r > 3 * max(g, b)


@pytest.mark.process
def test_cli_renders_with_pyrender(tmp_path):
    out = tmp_path / "p.png"
    r = run_cli("render", "shadow", "--backend", "pyrender", "--no-axes", "--no-marker", "-o", out)
    assert r.returncode == 0, r.stderr
    assert read_png(out).shape == (512, 512, 3)


@pytest.mark.process
def test_one_environment_holds_pyrender_and_the_witness():
    # pip check is clean, and the PyOpenGL that pyrender runs on is the one with the EGL
    # extension modules the legacy backend needs (>= 3.1.7; pyrender 0.1.45 pinned 3.1.0).
    r = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    import OpenGL
    version = tuple(int(x) for x in OpenGL.__version__.split(".")[:3])
    assert version >= (3, 1, 7)
    import pyrender  # noqa: F401
    from OpenGL.raw.EGL.EXT import platform_device  # noqa: F401  the witness's EGL device path
