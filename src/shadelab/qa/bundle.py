"""Candidate bundles: the pictures a failing image run made, with where they were made, so that a
reference can be accepted from a CI run instead of re-rendered on a developer's machine.

A bundle is a folder: NAME.png for each failing reference, and bundle.json
    {"format", "made": {"commit", "mode", "mode_why", "date", "environment": renderer, gl_version,
     mesa_version, cpu_vendor, cpu_model, machine},
     "images": {NAME: {"file", "sha256", "size", "reference_sha256", "figures", "command"}},
     "digest": SHA-256 of the canonical JSON of everything above}
The digest and each picture's SHA-256 show a bundle edited after it was made (they detect an edit,
they do not authenticate who made it). A bundle is untrusted input: read_bundle checks every name
against shadelab.names.plain_name and every file before anything is applied
(shadelab.qa.update.apply_bundle).
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.output import files
from shadelab.qa import compare as C

FORMAT = "shadelab reference bundle 1"
BUNDLE = "bundle.json"
MAX_JSON = 1 << 20            # bytes of bundle.json read at most
MAX_PICTURE = 64 << 20        # bytes of one picture read at most
FIGURES = ("maxerror", "nfail", "npixels", "worst_pixel", "flip_mean", "flip_max", "reason")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def digest(body: dict) -> str:
    """SHA-256 of the canonical JSON (sorted keys, no spaces) of a bundle without its digest."""
    return sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode("utf-8"))


def commit_of(folder: Path) -> str:
    """The commit the run tested: GITHUB_SHA under GitHub Actions, else the checkout's HEAD ("" when
    it is not a git checkout)."""
    if os.environ.get("GITHUB_SHA"):
        return os.environ["GITHUB_SHA"]
    try:
        r = subprocess.run(["git", "-C", str(folder), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return ""
    return r.stdout.strip() if r.returncode == 0 else ""


def write_bundle(folder: Path | str, candidates: dict, made: dict) -> Path:
    """candidates: {name: (new pixels (H, W, 3) uint8, reference file path, Comparison.to_json(),
    command)}; made: commit, mode, mode_why, date, environment. Writes the pictures, then bundle.json."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    images = {}
    for name, (px, ref_path, figures, command) in sorted(candidates.items()):
        file = plain_name(f"{plain_name(name, 'reference name')}.png", "bundle picture")
        C.write_pixels(folder / file, px)
        data = (folder / file).read_bytes()
        ref = Path(ref_path)
        images[name] = {"file": file, "sha256": sha256(data), "size": [int(px.shape[1]), int(px.shape[0])],
                        "reference_sha256": sha256(ref.read_bytes()) if ref.is_file() else "",
                        "figures": {k: figures.get(k) for k in FIGURES}, "command": command}
    body = {"format": FORMAT, "made": made, "images": images}
    files.write_json(folder / BUNDLE, body | {"digest": digest(body)})
    return folder / BUNDLE


def _regular(path: Path, limit: int, what: str) -> bytes:
    if path.is_symlink() or not path.is_file():
        raise UsageError(f"{what} {path} is not a regular file")
    if path.stat().st_size > limit:
        raise UsageError(f"{what} {path} is larger than {limit} bytes")
    return path.read_bytes()


def read_bundle(folder: Path | str) -> tuple[dict, dict]:
    """(bundle.json's body, {name: picture pixels}) after every check: the format, the digest,
    plain names, each picture's SHA-256 and size; UsageError with one line saying why not."""
    folder = Path(folder)
    if not folder.is_dir():
        raise UsageError(f"{folder} is not a bundle folder")
    raw = _regular(folder / BUNDLE, MAX_JSON, "bundle manifest")
    try:
        body = json.loads(raw)
    except ValueError as e:
        raise UsageError(f"{folder / BUNDLE} is not JSON: {e}") from None
    if not isinstance(body, dict) or body.get("format") != FORMAT:
        raise UsageError(f"{folder / BUNDLE} is not a {FORMAT!r} manifest")
    given = body.pop("digest", None)
    if given != digest(body):
        raise UsageError(f"{folder / BUNDLE} was edited after the bundle was made: its digest does not match")
    made, images = body.get("made"), body.get("images")
    if not isinstance(made, dict) or not isinstance(made.get("environment"), dict) or not isinstance(images, dict):
        raise UsageError(f"{folder / BUNDLE} has no made.environment or images table")
    pixels = {}
    for name, entry in images.items():
        plain_name(name, "bundle image name")
        if not isinstance(entry, dict) or entry.get("file") != f"{name}.png":
            raise UsageError(f"bundle image {name}: its file must be {name}.png")
        path = folder / entry["file"]
        data = _regular(path, MAX_PICTURE, "bundle picture")
        if sha256(data) != entry.get("sha256"):
            raise UsageError(f"bundle picture {entry['file']} was edited after the bundle was made: "
                             "its SHA-256 is not the manifest's")
        px = read_rgb8(path)
        if list(px.shape[1::-1]) != entry.get("size"):
            raise UsageError(f"bundle picture {entry['file']} is {px.shape[1]}x{px.shape[0]}, "
                             f"the manifest says {entry.get('size')}")
        pixels[name] = px
    return body, pixels


def read_rgb8(path: Path) -> np.ndarray:
    import OpenImageIO as oiio

    buf = C.open_image(path)
    if buf.spec().nchannels < 3:
        raise UsageError(f"{path} is not an RGB picture")
    return np.asarray(buf.get_pixels(oiio.UINT8))[..., :3]
