"""Every file shadelab writes, whole or not at all: images, text, JSON, CSV, charts, animations.

One road for all of them: `check_writable` refuses an impossible destination up front (nothing
is created), `atomic(path)` hands out a temporary file beside it, and only when the writer has
finished without error and the file is checked whole (`verify`: its size after close, its
format's last record) is the temporary given the usual file mode (a plain open() would give
0666 & ~umask; mkstemp makes 0600) and renamed over the destination in one step. A failure
(a full disk, a file-size limit, an OpenImageIO error, a signal) removes the temporary and
leaves any earlier file at the destination as it was.

Temporaries are named `.NAME.XXXXXXXX.ext` (made as mkstemp makes them, mode 0600) and hold an exclusive
flock(2) for as long as their writer lives: the kernel drops it when the process ends, even by
SIGKILL. The first write of a process to a folder removes the stale ones there (`remove_stale`):
ours by name, owner and mode, unlocked, and older than STALE_AFTER_S (the lock is taken right
after the file is made; the age closes that gap). A concurrent writer's live temporary is locked and kept.

Images go through OpenImageIO: .png and .tif hold the 8-bit framebuffer (RGB, as the chapter's
window shows it); .exr holds a float render target (RGB, 32-bit float).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import fcntl
import io
import json
import os
import re
import secrets
import stat
import struct
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.errors import UsageError
from shadelab.interrupts import uninterrupted

if TYPE_CHECKING:
    from matplotlib.figure import Figure

FORMATS = {".png": "uint8", ".tif": "uint8", ".tiff": "uint8", ".exr": "float"}
STALE_AFTER_S = 2.0      # an unlocked temporary of ours this old is a dead run's
_NAME_CHARS = "abcdefghijklmnopqrstuvwxyz0123456789_"     # tempfile's, as mkstemp names them
# the temporaries' names: prefix + 8 of those characters + suffix
_TEMPORARY = re.compile(r"\.(?P<name>.+)\.[a-z0-9_]{8}(?P<suffix>\.[^.]*)?")
_live: set[str] = set()      # this process's temporaries not yet published or removed
_swept: set[str] = set()     # folders whose stale temporaries this process has removed


def output_format(path: str | os.PathLike) -> str:
    """"uint8" or "float": what an image file of this extension holds."""
    ext = Path(path).suffix.lower()
    if ext not in FORMATS:
        raise UsageError(f"unknown output extension {ext or '(none)'!r} for {path} (use {', '.join(FORMATS)})")
    return FORMATS[ext]


def refuse_directory(path: str | os.PathLike, hint: str) -> None:
    """UsageError when `path` is an existing directory, said before its extension is judged
    (`-o outdir` as `-o dir.png`), with `hint`: what to give instead."""
    if os.path.isdir(path):
        raise UsageError(f"cannot write {path}: it is a directory ({hint})")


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


# ----------------------------------------------------------------------------- temporaries

def is_temporary_name(name: str) -> bool:
    """Whether `name` is one atomic() makes: `.NAME.XXXXXXXX.ext` where NAME ends in .ext."""
    m = _TEMPORARY.fullmatch(name)
    return bool(m) and Path(m["name"]).suffix == (m["suffix"] or "")


def _create_temporary(p: Path) -> tuple[int, Path]:
    """A new file `.NAME.XXXXXXXX.ext` beside `p`, made as mkstemp makes one (O_EXCL, mode 0600)
    but named in `_live` before it exists, then locked. CPython runs a signal's handler between
    two bytecodes of the main thread, whichever thread the kernel gave the signal to, so a handler
    that raises finds the file either not yet made or in `_live` (masking the signal in this
    thread would not hold back one given to llvmpipe's or OpenImageIO's threads)."""
    folder = os.path.abspath(p.parent)
    for _ in range(100):
        tag = "".join(secrets.choice(_NAME_CHARS) for _ in range(8))
        name = os.path.join(folder, f".{p.name}.{tag}{p.suffix}")
        _live.add(name)
        try:
            fd = os.open(name, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
        except FileExistsError:
            _live.discard(name)
            continue
        except OSError:
            _live.discard(name)
            raise
        with contextlib.suppress(OSError):     # no flock on this filesystem: remove_stale keeps it
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return fd, Path(name)
    raise FileExistsError(errno.EEXIST, "no free temporary name", folder)


def _discard(tmp: Path) -> None:
    tmp.unlink(missing_ok=True)
    _live.discard(str(tmp))


def remove_live_temporaries() -> None:
    """Remove every temporary this process still has (on SIGINT and SIGTERM: shadelab.cli.main)."""
    for name in list(_live):
        with contextlib.suppress(OSError):
            _discard(Path(name))


def remove_stale(folder: str | os.PathLike) -> list[Path]:
    """Remove the temporaries that dead runs left in `folder`, once per process and folder: our
    name (`is_temporary_name`), our user, mode 0600 (mkstemp's; a published file has the usual
    mode), older than STALE_AFTER_S, and no flock on it (a live writer holds one)."""
    key = os.path.abspath(folder)
    if key in _swept:
        return []
    _swept.add(key)
    removed = []
    live = {os.path.basename(n) for n in _live}
    now, uid = time.time(), os.geteuid()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return []
    for e in entries:
        if not e.name.startswith(".") or e.name in live or not is_temporary_name(e.name):
            continue
        try:
            st = e.stat(follow_symlinks=False)
        except OSError:
            continue
        if (stat.S_ISREG(st.st_mode) and st.st_uid == uid and stat.S_IMODE(st.st_mode) == 0o600
                and now - st.st_mtime >= STALE_AFTER_S and _unlink_unlocked(e.path, st)):
            removed.append(Path(e.path))
    return removed


def _unlink_unlocked(path: str, st: os.stat_result) -> bool:
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError:
        return False
    try:
        same = os.fstat(fd)
        if (same.st_dev, same.st_ino) != (st.st_dev, st.st_ino):
            return False
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)   # BlockingIOError: its writer is alive
        if (os.lstat(path).st_ino, os.lstat(path).st_dev) != (st.st_ino, st.st_dev):
            return False
        os.unlink(path)
        return True
    except OSError:
        return False
    finally:
        os.close(fd)


# ----------------------------------------------------------------------------- checks

PNG_END = struct.pack(">I", 0) + b"IEND" + struct.pack(">I", 0xAE426082)   # the IEND chunk, CRC included


def verify(path: str | os.PathLike, size: int | None = None) -> None:
    """OSError unless the closed file at `path` is whole: not empty, `size` bytes where the
    writer knows how many it wrote, and its format's last record present (PNG: the IEND chunk;
    GIF: the trailer byte; MP4: top-level boxes that end exactly at the end of the file, with
    a moov box). TIFF and EXR are checked by OpenImageIO reading their header (write_image)."""
    p = Path(path)
    on_disk = p.stat().st_size
    if on_disk == 0:
        raise OSError(0, "nothing was written")
    if size is not None and on_disk != size:
        raise OSError(0, f"{on_disk} of {size} bytes reached the disk")
    ext = p.suffix.lower()
    with open(p, "rb") as f:
        if ext == ".png":
            f.seek(max(0, on_disk - len(PNG_END)))
            if f.read() != PNG_END:
                raise OSError(0, f"the PNG file is cut short ({on_disk} bytes, no IEND chunk)")
        elif ext == ".gif":
            f.seek(on_disk - 1)
            if f.read(1) != b";":
                raise OSError(0, f"the GIF file is cut short ({on_disk} bytes, no trailer)")
        elif ext == ".mp4":
            _verify_boxes(f, on_disk)


def _verify_boxes(f: io.BufferedReader, end: int) -> None:
    """ISO/IEC 14496-12 4.2: each box is a 32-bit size (1: a 64-bit one follows, 0: to the end)
    and a 4-character type."""
    pos, kinds = 0, []
    while pos < end:
        f.seek(pos)
        head = f.read(16)
        if len(head) < 8:
            break
        size, kind = struct.unpack(">I4s", head[:8])
        if size == 1 and len(head) == 16:
            size = struct.unpack(">Q", head[8:])[0]
        elif size == 0:
            size = end - pos
        if size < 8:
            break
        kinds.append(kind)
        pos += size
    if pos != end or b"moov" not in kinds:
        raise OSError(0, f"the MP4 file is cut short ({end} bytes; boxes {b' '.join(kinds).decode(errors='replace')})")


def _reason(e: OSError, folder: Path) -> str:
    why = e.strerror or str(e)
    if not e.errno:   # a library's own message: say so when the disk is what failed
        with contextlib.suppress(OSError):
            fs = os.statvfs(folder)
            if fs.f_bavail == 0:
                why = f"no space left on device ({why})"
    return why


# ----------------------------------------------------------------------------- writing

def publish(tmp: str | os.PathLike, path: str | os.PathLike) -> None:
    """Give a finished temporary file the usual mode and rename it over `path` in one step."""
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    os.replace(tmp, path)
    _live.discard(str(tmp))


@contextlib.contextmanager
def atomic(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside `path` (same suffix); when the block ends without error,
    check it whole (`verify`) and publish it, remove it otherwise. Stale temporaries in the
    folder go first (`remove_stale`). OSError becomes UsageError (exit 2)."""
    p = check_writable(path)
    remove_stale(p.parent)
    try:
        fd, tmp = _create_temporary(p)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    try:
        yield tmp
        verify(tmp)
        publish(tmp, p)
    except OSError as e:
        _discard(tmp)
        raise UsageError(f"cannot write {path}: {_reason(e, p.parent)}") from None
    except BaseException:
        _discard(tmp)
        raise
    finally:
        os.close(fd)    # drops the lock


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """`data` to `path`, checked byte for byte in size after close."""
    with atomic(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)
        verify(tmp, len(data))


def write_text(path: str | os.PathLike, text: str) -> None:
    write_bytes(path, text.encode("utf-8"))


def jsonable(v: object) -> object:
    """A NumPy scalar or array (or a plain number) as the JSON value it stands for."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    return np.asarray(v, np.float64).tolist()


def write_json(path: str | os.PathLike, data: object) -> None:
    write_text(path, json.dumps(data, indent=2) + "\n")


def write_csv(path: str | os.PathLike, rows: list[dict], columns: tuple) -> None:
    """rows as CSV with the header `columns`; floats to 6 significant digits."""
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=columns)
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in columns})
    write_text(path, buf.getvalue())


def save_figure(fig: Figure, path: str | os.PathLike, dpi: int = 110) -> Path:
    """A matplotlib figure as a PNG file."""
    with atomic(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)


class AtomicOutput:
    """An image file to be: the destination is checked now (an unwritable path fails before any
    rendering); `commit(pixels)` makes the temporary only then, when the image is ready, and
    writes it through `atomic`."""

    def __init__(self, path: str | os.PathLike):
        self.path = check_writable(path)          # a directory first, whatever its name ends in
        self.kind = output_format(path)

    def commit(self, pixels: np.ndarray, attributes: dict | None = None) -> None:
        with atomic(self.path) as tmp:
            write_image(str(tmp), pixels, self.kind, attributes)

    def abort(self) -> None:
        """Nothing to undo: no temporary exists outside commit()."""


def _oiio_error(text: str) -> str:
    """OpenImageIO's error text, first line only (a failing PNG write repeats one per block)."""
    lines = [" ".join(line.split()) for line in text.splitlines() if line.strip()]
    return lines[0][:200] if lines else ""


def write_image(path: str, pixels: np.ndarray, kind: str, attributes: dict | None = None) -> None:
    """RGB of `pixels` to `path`: uint8 pixels are written as they are (an 8-bit framebuffer's
    own bytes), float ones in [0, 1] are rounded for an 8-bit file; `attributes` go into the
    file's spec (format options such as png:compressionLevel). OSError when OpenImageIO reports
    an error on open, write or close, or when a TIFF or EXR file's header does not read back
    with the image's size."""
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
        raise OSError(0, _oiio_error(oiio.geterror()) or "OpenImageIO cannot create this file type")
    spec = oiio.ImageSpec(w, h, 3, fmt)
    spec.attribute("Software", "shadelab")
    # OpenImageIO 3.2's TIFF writer fails its (empty) Exif directory on close, and says so in its
    # error state; the file has no Exif data to write
    spec.attribute("tiff:write_exif", 0)
    for name, value in (attributes or {}).items():
        spec.attribute(name, value)
    with uninterrupted():            # an ImageOutput is closed before a signal unwinds
        ok = out.open(path, spec) and out.write_image(np.ascontiguousarray(rgb))
        closed = out.close()
    if not ok or not closed or out.has_error:
        raise OSError(0, _oiio_error(out.geterror()) or "OpenImageIO write failed")
    if not path.lower().endswith(".png"):      # PNG: verify() checks its IEND chunk
        with uninterrupted():
            inp = oiio.ImageInput.open(path)
            if inp is None:
                raise OSError(0, f"the file does not read back ({_oiio_error(oiio.geterror())})")
            got = (inp.spec().width, inp.spec().height)
            inp.close()
        if got != (w, h):
            raise OSError(0, f"the file reads back as {got[0]}x{got[1]}, not {w}x{h}")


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
