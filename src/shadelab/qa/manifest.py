"""Where the reference set lives and how it is read: the directory, manifest.json (read and
written), the environment a reference was made in (renderer, Mesa, CPU), the thresholds of an
entry for a mode, and which mode this run uses (shadelab.qa.references holds the requests and
the drift measurement)."""

from __future__ import annotations

import datetime
import json
import os
import platform as _platform
import re
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.output import files
from shadelab.qa import compare as C

# The repository root when shadelab runs from a checkout (src/shadelab, editable or not). An installed
# wheel ships the package and glsl/ only: the reference set stays in the repository.
ROOT = Path(__file__).resolve().parents[3]
IN_CHECKOUT = Path(__file__).resolve().parents[2].name == "src" and (ROOT / "pyproject.toml").is_file()
MANIFEST = "manifest.json"
EXACT, PORTABLE = "exact", "portable"
MODES = (EXACT, PORTABLE)
MODE_ENV = "SHADELAB_IMAGE_MODE"


def has_reference_set() -> bool:
    """Whether reference_dir() names a directory: SHADELAB_REFERENCE_DIR, or a checkout's reference_images/."""
    return bool(os.environ.get("SHADELAB_REFERENCE_DIR")) or IN_CHECKOUT


def reference_dir(what: str = "this") -> Path:
    """SHADELAB_REFERENCE_DIR when set (tests point it at a copy), else the checkout's reference_images/.
    An installed shadelab has neither: a command that needs the set is refused with one line."""
    if os.environ.get("SHADELAB_REFERENCE_DIR"):
        return Path(os.environ["SHADELAB_REFERENCE_DIR"])
    if IN_CHECKOUT:
        return ROOT / "reference_images"
    raise UsageError(f"{what} needs the reference images (reference_images/ of a shadelab checkout), which an "
                     "installed shadelab does not ship: run it from a checkout, or set SHADELAB_REFERENCE_DIR=DIR")


def gl_samples(platform: str = "egl") -> int:
    """Samples per pixel of the framebuffer the gl backend renders references into."""
    from shadelab.backends import get_backend

    gl = get_backend("gl", platform)
    with gl.ctx:
        fbo = gl.target(16, 16, False)
        return int(fbo.samples)          # GL_SAMPLES of the bound framebuffer


def environment(platform: str = "egl") -> dict:
    """Where a reference was made: renderer string, Mesa version, CPU vendor and model."""
    from shadelab.backends import get_backend

    ctx = get_backend("gl", platform).ctx
    with ctx:                  # current: after a render another context may be
        info = ctx.info
    version = info.get("GL_VERSION", "")
    m = re.search(r"Mesa (\d+\.\d+\.\d+\S*)", version)
    cpu = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            k, _, v = line.partition(":")
            k = k.strip()
            if k in ("vendor_id", "model name") and k not in cpu:
                cpu[k] = v.strip()
    except OSError:
        pass
    return {"renderer": info.get("GL_RENDERER", ""), "gl_version": version,
            "mesa_version": m.group(1) if m else "", "cpu_vendor": cpu.get("vendor_id") or _platform.processor(),
            "cpu_model": cpu.get("model name", ""), "machine": _platform.machine()}


def load_manifest(directory: str | Path | None = None) -> dict:
    path = Path(directory or reference_dir()) / MANIFEST
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return {"images": {}}
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot read {path}: {e}") from None


def save_manifest(manifest: dict, directory: str | Path | None = None) -> None:
    files.write_json(Path(directory or reference_dir()) / MANIFEST, manifest)


def today() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def thresholds_of(entry: dict, mode: str = EXACT) -> dict:
    """A manifest entry's thresholds for `mode` (a manifest from before the two modes held one
    flat set: the exact one)."""
    th = entry["thresholds"]
    if "fail" in th:                       # the earlier, single-mode layout
        th = {EXACT: th}
    if mode not in th:
        raise UsageError(f"the manifest has no {mode} thresholds for {entry.get('file')}: "
                         "run scripts/update-references --measure")
    return th[mode]


def image_mode(manifest: dict | None = None) -> tuple[str, str]:
    """(mode, why): `exact` when this run's renderer and Mesa version are the manifest's,
    `portable` otherwise; SHADELAB_IMAGE_MODE=exact|portable forces one."""
    forced = os.environ.get(MODE_ENV)
    if forced:
        if forced not in MODES:
            raise UsageError(f"{MODE_ENV} must be one of {', '.join(MODES)}, got {forced!r}")
        return forced, f"forced by {MODE_ENV}={forced}"
    manifest = manifest if manifest is not None else load_manifest()
    made = manifest.get("drift", {}).get("environment") or next(iter(manifest.get("images", {}).values()), {})
    here = environment()
    ours = f"{here['renderer']}, Mesa {here['mesa_version']}"
    theirs = f"{made.get('renderer')}, Mesa {made.get('mesa_version')}"
    if (made.get("renderer"), made.get("mesa_version")) == (here["renderer"], here["mesa_version"]):
        return EXACT, f"this run's renderer is the references' ({ours})"
    return PORTABLE, f"this run renders with {ours}; the references were made with {theirs}"


def compare_with_reference_entry(entry: dict, new: np.ndarray, directory: str | Path | None = None,
                                 flip: bool = True, name: str | None = None, mode: str = EXACT) -> tuple:
    directory = Path(directory or reference_dir())
    plain_name(entry["file"], "reference_images/manifest.json: file")     # a file in the references' folder
    name = name or Path(entry["file"]).stem
    ref = C.open_image(directory / entry["file"])
    buf = C.buf_from_array(new)
    c = C.compare_bufs(ref, buf, C.Thresholds.from_dict(thresholds_of(entry, mode)), f"reference {name}",
                       "new render", flip=flip)
    return c, ref, buf
