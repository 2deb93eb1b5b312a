"""Every file shadelab writes, whole or not at all: images, text, JSON, CSV, charts, animations.

One road for all of them: `check_writable` refuses an impossible destination up front (nothing
is created), `atomic(path)` hands out a temporary file beside it, and only when the writer has
finished without error is the temporary given the usual file mode (a plain open() would give
0666 & ~umask; mkstemp makes 0600) and renamed over the destination in one step. A failure
removes the temporary and leaves any earlier file at the destination as it was.

Images go through OpenImageIO: .png and .tif hold the 8-bit framebuffer (RGB, as the chapter's
window shows it); .exr holds a float render target (RGB, 32-bit float).
"""

from __future__ import annotations

import contextlib
import csv
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import UsageError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FORMATS = {".png": "uint8", ".tif": "uint8", ".tiff": "uint8", ".exr": "float"}


def output_format(path: str | os.PathLike) -> str:
    """"uint8" or "float": what an image file of this extension holds."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise UsageError(f"unknown output extension {ext or '(none)'!r} for {path} (use {', '.join(FORMATS)})")
    return FORMATS[ext]


def check_writable(path: str | os.PathLike) -> Path:
    """The destination as a Path, or UsageError when it cannot be written: a directory, a missing
    or unwritable parent. Nothing is created."""
    p = Path(path)
    if p.is_dir():
        raise UsageError(f"cannot write {path}: it is a directory")
    parent = p.parent
    if not parent.is_dir():
        raise UsageError(f"cannot write {path}: directory {str(parent) or '.'} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"cannot write {path}: directory {str(parent) or '.'} is not writable")
    return p


def publish(tmp: str | os.PathLike, path: str | os.PathLike) -> None:
    """Give a finished temporary file the usual mode and rename it over `path` in one step."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)


@contextlib.contextmanager
def atomic(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path` (same suffix); publish it when the block ends without
    error, remove it otherwise. OSError becomes UsageError (exit 2)."""
    p = check_writable(path)
    try:
        fd, name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=p.suffix, dir=p.parent)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        if tmp.stat().st_size == 0:
            raise OSError(0, "nothing was written")
        publish(tmp, p)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    with atomic(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json(path: str | os.PathLike, data: object) -> None:
    write_text(path, json.dumps(data, indent=2) + "\n")


def write_csv(path: str | os.PathLike, rows: list[dict], columns: tuple) -> None:
    """rows as CSV with the header `columns`; floats to 6 significant digits."""
    with atomic(path) as tmp, open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in columns})


def save_figure(fig: Figure, path: str | os.PathLike, dpi: int = 110) -> Path:
    """A matplotlib figure as a PNG file."""
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)


class AtomicOutput:
    """An image file to be: the destination is checked now (an unwritable path fails before any
    rendering), the file is written by `commit(pixels)` through `atomic`."""

    def __init__(self, path: str | os.PathLike):
        self.kind = output_format(path)
        self.path = check_writable(path)

    def commit(self, pixels: np.ndarray, attributes: dict | None = None) -> None:
        with atomic(self.path) as tmp:
            write_image(str(tmp), pixels, self.kind, attributes)

    def abort(self) -> None:
        """Nothing to undo: no temporary exists outside commit()."""


def write_image(path: str, pixels: np.ndarray, kind: str, attributes: dict | None = None) -> None:
    """RGB of `pixels` to `path`: uint8 pixels are written as they are (an 8-bit framebuffer's
    own bytes), float ones in [0, 1] are rounded for an 8-bit file; `attributes` go into the
    file's spec (format options such as png:compressionLevel). OSError when OpenImageIO fails."""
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
    # OpenImageIO 3.2's TIFF writer fails its (empty) Exif directory on close, and says so in its
    # error state; the file has no Exif data to write
    spec.attribute("tiff:write_exif", 0)
    for name, value in (attributes or {}).items():
        spec.attribute(name, value)
    ok = out.open(path, spec) and out.write_image(np.ascontiguousarray(rgb))
    closed = out.close()
    if not ok or not closed or out.has_error:
        raise OSError(0, " ".join(out.geterror().split()) or "OpenImageIO write failed")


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
