"""Image files through OpenImageIO, written atomically (temporary file, then rename).

.png and .tif hold the 8-bit framebuffer (RGB, as the chapter's window shows it); .exr holds
a float render target (RGB, 32-bit float). The output is opened before rendering starts, so
an unwritable path fails fast, and a failure never leaves a partial or stray file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError

FORMATS = {".png": "uint8", ".tif": "uint8", ".tiff": "uint8", ".exr": "float"}


def output_format(path: str) -> str:
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise UsageError(f"unknown output extension {ext or '(none)'!r} for {path} (use {', '.join(FORMATS)})")
    return FORMATS[ext]


class AtomicOutput:
    """Reserve a temporary file beside `path` now; `commit(pixels)` writes it and renames it."""

    def __init__(self, path: str):
        self.path = Path(path)
        self.kind = output_format(path)
        if self.path.is_dir():
            raise UsageError(f"cannot write {path}: it is a directory")
        parent = self.path.parent
        if not parent.is_dir():
            raise UsageError(f"cannot write {path}: directory {str(parent) or '.'} does not exist")
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{self.path.name}.", suffix=self.path.suffix, dir=parent)
        except OSError as e:
            raise UsageError(f"cannot write {path}: {e.strerror}") from None
        os.close(fd)
        self.tmp = Path(tmp)

    def commit(self, pixels: np.ndarray, attributes: dict | None = None) -> None:
        try:
            write_image(str(self.tmp), pixels, self.kind, attributes)
            publish(self.tmp, self.path)
        except OSError as e:
            self.abort()
            raise UsageError(f"cannot write {self.path}: {e.strerror or e}") from None
        except Exception:
            self.abort()
            raise

    def abort(self) -> None:
        try:
            self.tmp.unlink()
        except FileNotFoundError:
            pass


def publish(tmp, path) -> None:
    """Give a finished temporary file the mode a plain open() would have (mkstemp makes it
    0600) and rename it over `path` in one step."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


def write_image(path: str, pixels: np.ndarray, kind: str, attributes: dict | None = None) -> None:
    """RGB of `pixels` to `path`: uint8 pixels are written as they are (an 8-bit framebuffer's
    own bytes), float ones in [0, 1] are rounded for an 8-bit file; `attributes` go into the
    file's spec (format options such as png:compressionLevel)."""
    import OpenImageIO as oiio

    rgb = pixels[..., :3]
    if kind == "uint8":
        if rgb.dtype != np.uint8:
            rgb = np.clip(np.rint(rgb * 255.0), 0, 255).astype(np.uint8)
        fmt = oiio.UINT8
    else:
        rgb, fmt = rgb.astype(np.float32), oiio.FLOAT
    h, w = rgb.shape[:2]
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise OSError(0, oiio.geterror() or "OpenImageIO cannot create this file type")
    spec = oiio.ImageSpec(w, h, 3, fmt)
    spec.attribute("Software", "shadelab")
    for name, value in (attributes or {}).items():
        spec.attribute(name, value)
    try:
        if not out.open(path, spec) or not out.write_image(np.ascontiguousarray(rgb)):
            raise OSError(0, " ".join(out.geterror().split()) or "OpenImageIO write failed")
    finally:
        out.close()


def read_image(path: str) -> np.ndarray:
    """(H, W, C) float32 in [0, 1] for 8-bit files, as stored for float files."""
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise UsageError(f"cannot read image {path}: {' '.join(oiio.geterror().split())}")
    try:
        pixels = inp.read_image(oiio.FLOAT)
    finally:
        inp.close()
    if pixels is None:
        raise UsageError(f"cannot read image {path}: malformed")
    return np.asarray(pixels, np.float32)
