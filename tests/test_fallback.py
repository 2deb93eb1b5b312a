"""A render left to the default backend gives way when gl on EGL cannot start, and says so in
one line; a backend or platform named on the command line never does. The faults are real, each
in its own process: a driver path that does not exist, a GL version override below 3.3, a libEGL
that cannot load (LD_LIBRARY_PATH), a GLSL version override below 330."""

import os

import numpy as np
import pytest

from shadelab.backends import get_backend
from shadelab.frame import build_frame
from shadelab.scene import load_scene, with_overrides

from helpers import read_png, run_cli

NO_DRIVERS = {"LIBGL_DRIVERS_PATH": "/nonexistent"}
GL_30 = {"MESA_GL_VERSION_OVERRIDE": "3.0"}


def broken_libegl(tmp_path) -> dict:
    """A directory whose libEGL.so.1 is no library, first on LD_LIBRARY_PATH."""
    d = tmp_path / "lib"
    d.mkdir()
    (d / "libEGL.so.1").write_text("not an ELF file\n")
    return {"LD_LIBRARY_PATH": os.pathsep.join(filter(None, [str(d), os.environ.get("LD_LIBRARY_PATH")]))}


def picture(backend: str, platform: str, scene: str = "sphere", **overrides) -> np.ndarray:
    frame = build_frame(with_overrides(load_scene(scene), **overrides))
    return get_backend(backend, platform).render(frame).to_uint8()[..., :3]


def lines(stderr: str) -> list[str]:
    return [x for x in stderr.splitlines() if x.strip()]


@pytest.mark.process
def test_missing_driver_path_renders_through_osmesa_with_one_warning(tmp_path):
    out = tmp_path / "o.png"
    r = run_cli("render", "sphere", "-o", out, env=NO_DRIVERS)
    assert r.returncode == 0, r.stderr
    [line] = lines(r.stderr)           # Mesa's own loader warnings are folded into it
    assert line.startswith("shadelab: warning: the gl backend on EGL cannot start (LIBGL_DRIVERS_PATH=/nonexistent: "
                           "/nonexistent does not exist"), line
    assert "rendered with the gl backend on OSMesa instead" in line and "unset LIBGL_DRIVERS_PATH" in line
    assert np.array_equal(read_png(out), picture("gl", "egl")), "OSMesa's picture differs from EGL's"


@pytest.mark.process
def test_gl_too_old_for_both_contexts_renders_with_numpy(tmp_path):
    out = tmp_path / "o.png"
    r = run_cli("render", "shadow", "-o", out, env=GL_30)
    assert r.returncode == 0, r.stderr
    [line] = lines(r.stderr)
    assert 'GL_VERSION "3.0 Mesa' in line and "below 3.3" in line and "MESA_GL_VERSION_OVERRIDE=3.0 caps it" in line
    assert "the gl backend on OSMesa failed too (the same cause)" in line
    assert "rendered with the numpy backend (no GL) instead; to fix EGL: unset MESA_GL_VERSION_OVERRIDE" in line
    assert np.array_equal(read_png(out), picture("numpy", "egl", "shadow"))


@pytest.mark.process
def test_unloadable_libegl_falls_back_and_strict_says_so(tmp_path):
    out = tmp_path / "o.png"
    env = broken_libegl(tmp_path)
    r = run_cli("render", "sphere", "--angle", "30", "--strict", "-o", out, env=env)
    assert r.returncode == 3, r.stderr      # --strict: a warning line, the image still written
    [line] = lines(r.stderr)
    lib = tmp_path / "lib" / "libEGL.so.1"
    assert f"libEGL.so.1 cannot be loaded (dlopen: {lib}: " in line, line
    assert f"{lib} comes from LD_LIBRARY_PATH" in line and "OSMesa instead" in line
    assert np.array_equal(read_png(out), picture("gl", "egl", "sphere", angle=30.0))


@pytest.mark.process
def test_glsl_override_below_330_falls_back_rather_than_crash(tmp_path):
    """OSMesa would crash creating a core context under a GLSL 1.30 override: it is not tried."""
    out = tmp_path / "o.png"
    r = run_cli("render", "sphere", "-o", out, env={"MESA_GLSL_VERSION_OVERRIDE": "130"})
    assert r.returncode == 0, r.stderr
    [line] = lines(r.stderr)
    assert "MESA_GLSL_VERSION_OVERRIDE=130: GLSL 130, below 330" in line and "numpy backend" in line
    assert out.exists()


@pytest.mark.process
@pytest.mark.parametrize("flags,env,cause", [
    (["--platform", "egl"], NO_DRIVERS, "LIBGL_DRIVERS_PATH=/nonexistent: /nonexistent does not exist"),
    (["--backend", "gl"], GL_30, 'GL_VERSION "3.0 Mesa'),
    (["--platform", "egl"], "broken libEGL", "libEGL.so.1 cannot be loaded (dlopen: "),
    (["--backend", "legacy"], NO_DRIVERS, "LIBGL_DRIVERS_PATH=/nonexistent: /nonexistent does not exist"),
])
def test_a_named_backend_or_platform_never_falls_back(tmp_path, flags, env, cause):
    out = tmp_path / "o.png"
    r = run_cli("render", "sphere", *flags, "-o", out, env=broken_libegl(tmp_path) if env == "broken libEGL" else env)
    assert r.returncode == 2
    [line] = lines(r.stderr)
    assert line.startswith("shadelab: error: cannot create an EGL context: ") and cause in line, line
    assert not out.exists()


def test_the_default_road_opens_no_other_context():
    """When gl on EGL starts, nothing else is created: the next roads are tried only after it failed."""
    import argparse

    from shadelab import backends
    from shadelab.backends.fallback import open_backend

    before = set(backends._instances)
    backend, fell_back = open_backend(argparse.Namespace(backend="gl", platform="egl", named=False))
    assert not fell_back and backend is get_backend("gl", "egl")
    assert set(backends._instances) - before <= {("gl", "egl")}
