"""Helpers the tests import by name (`from helpers import render`): render a scene through a
backend, run the CLI, read a PNG, measure agreement. Fixtures and hooks are in conftest.py."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def scene(name="sphere", **overrides):
    from shadelab.scene import load_scene, with_overrides
    return with_overrides(load_scene(name), **overrides)


def render(name="sphere", backend="gl", platform="egl", float_target=False, **overrides):
    """(H, W, 4) uint8 (or float32 for a float target), top row first."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    img = get_backend(backend, platform).render(build_frame(scene(name, **overrides)), float_target)
    return img.rgba if float_target else img.to_uint8()


def agreement(a: np.ndarray, b: np.ndarray) -> dict:
    """shadelab.qa.check.agreement on RGB, with the short names the tests use."""
    from shadelab.qa.check import agreement as figures
    r = figures(a[..., :3], b[..., :3])
    return {"within1": r["within1"], "within2": r["within2"], "max": r["max_diff"],
            "worst_pixel": tuple(r["max_at"]),
            "n_over1": r["pixels"] - r["histogram"].get("0", 0) - r["histogram"].get("1", 0)}


def run_cli(*args, cwd=None, env=None):
    e = dict(os.environ)
    e.pop("PYOPENGL_PLATFORM", None)
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "shadelab", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, env=e, timeout=300)


def first_line(stream) -> str:
    """The first line of a child's pipe, read a byte at a time from its descriptor: a buffered
    readline() reads ahead, and communicate() (which reads the descriptor) never sees what the
    buffer took, so a later line written in its own write(2) would be lost or cut."""
    line = b""
    while not line.endswith(b"\n"):
        byte = os.read(stream.fileno(), 1)
        if not byte:
            break
        line += byte
    return line.decode()


def read_png(path) -> np.ndarray:
    import OpenImageIO as oiio
    buf = oiio.ImageBuf(str(path))
    px = buf.get_pixels(oiio.UINT8)
    assert px is not None, oiio.geterror()
    return np.asarray(px)


def colours(px: np.ndarray) -> int:
    """How many distinct colours an (H, W, 3) 8-bit image holds (each packed into one integer, so
    that np.unique sorts a flat array of integers, not rows)."""
    px = np.asarray(px, np.uint32)
    return int(np.unique((px[..., 0] << 16) | (px[..., 1] << 8) | px[..., 2]).size)


def invert_block(path, size: int = 8) -> tuple:
    """Invert a size x size block in the middle of the PNG in place; returns (x0, y0)."""
    from shadelab.qa.compare import write_pixels
    px = read_png(path).copy()
    h, w = px.shape[:2]
    x0, y0 = w // 2 - size // 2, h // 2 - size // 2
    px[y0:y0 + size, x0:x0 + size] = 255 - px[y0:y0 + size, x0:x0 + size]
    write_pixels(path, px)
    return x0, y0


def request_of(manifest: dict, name: str) -> dict:
    """The render request of reference `name` in a reference manifest."""
    e = manifest["images"][name]["request"]
    return {"name": name, "scene": e["scene"], "overrides": e["overrides"], "backend": e["backend"],
            "platform": e["platform"]}


WHEEL_TIMEOUT = 600      # building the wheel and filling a venv


def clean_env(bin_dir: Path | None = None) -> dict:
    """The environment minus anything that could lead a process back to the checkout."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV", "PIP_CONSTRAINT") and not k.startswith("SHADELAB_")}
    env["PYTHONNOUSERSITE"] = "1"
    if bin_dir is not None:
        env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    return env


def fresh_clone(dest: Path) -> tuple[Path, dict]:
    """`git clone` of this checkout at dest, with the working tree's uncommitted changes carried
    over (modified and new files copied, deleted ones removed: the clone holds the code under
    test), set up as scripts/setup leaves it: .venv is this checkout's, and pyproject.toml and
    constraints.txt are older than its stamp, so setup installs nothing into it.
    Returns (dest, an environment in which `python -m shadelab` is the clone's: its src/ first on
    PYTHONPATH, no SHADELAB_ variable, so its reference_images/ are the ones read)."""
    git = ["git", "-C", str(ROOT)]
    subprocess.run(["git", "clone", "-q", str(ROOT), str(dest)], check=True, capture_output=True, timeout=300)
    listed = subprocess.run([*git, "ls-files", "-z", "--modified", "--others", "--exclude-standard"],
                            check=True, capture_output=True).stdout.decode().split("\0")
    deleted = subprocess.run([*git, "ls-files", "-z", "--deleted"], check=True, capture_output=True).stdout.decode()
    for name in filter(None, listed):
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    for name in filter(None, deleted.split("\0")):
        (dest / name).unlink(missing_ok=True)
    (dest / ".venv").symlink_to(ROOT / ".venv")
    before = (ROOT / ".venv" / ".shadelab-installed").stat().st_mtime - 60
    for name in ("pyproject.toml", "constraints.txt"):
        os.utime(dest / name, (before, before))
    env = {k: v for k, v in os.environ.items() if not k.startswith("SHADELAB_")}
    env["PYTHONPATH"] = str(dest / "src")
    return dest, env


def wheel_in_venv(base: Path, *extra: str) -> Path:
    """The checkout built as a wheel and installed, with `extra` packages, into a bare venv at
    base/venv (filled by this pip, through constraints.txt; .pyc files written as a user's first
    run imports them, not at install time): the venv's folder."""
    import venv

    dist = base / "dist"
    pin = {**clean_env(), "PIP_CONSTRAINT": str(ROOT / "constraints.txt")}
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "-q", "-w", str(dist)],
                       cwd=base, env=pin, capture_output=True, text=True, timeout=WHEEL_TIMEOUT)
    assert r.returncode == 0, r.stdout + r.stderr
    (wheel,) = dist.glob("shadelab-*.whl")
    prefix = base / "venv"
    venv.EnvBuilder(with_pip=False, clear=True).create(prefix)
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(prefix / "bin" / "python"), "install", "-q",
                        "--no-compile", str(wheel), *extra],
                       cwd=base, env=pin, capture_output=True, text=True, timeout=WHEEL_TIMEOUT)
    assert r.returncode == 0, r.stdout + r.stderr
    return prefix


def stand_in_backends(monkeypatch, module, ms: dict, frames: int) -> dict:
    """Backends named as `ms`'s keys whose renders take their given ms a frame, per round of
    `frames` frames (the first render untimed), on a clock their renders advance: get_backend and
    `module.time.perf_counter` replaced. Returns the clock ({"now", "renders"})."""
    import types

    import shadelab.backends as B

    clock = {"now": 0.0, "renders": dict.fromkeys(ms, 0)}

    class Backend:
        def __init__(self, name):
            self.name = name

        def render(self, frame):
            n = clock["renders"][self.name]
            clock["renders"][self.name] += 1
            if n:                                       # the first render is untimed
                clock["now"] += ms[self.name][(n - 1) // frames] / 1000.0

    monkeypatch.setattr(B, "get_backend", lambda name, platform: Backend(name))
    monkeypatch.setattr(module, "time", types.SimpleNamespace(perf_counter=lambda: clock["now"]))
    return clock
