"""`shadelab render SCENE --sweep-angle START:STOP:STEP -o OUT`: the chapter's rotating angulo.

The chapter's idle callback turns the model by glRotatef(angulo, 1, 1, 0) a step at a time;
here the angles START, START + STEP, ... up to STOP (not included, as Python's range) are
rendered in order in one warm process, and each frame is written while the next one renders:
a writer thread takes finished frames from a short queue, so rendering never waits on the
PNG encoder or ffmpeg unless the writer falls two frames behind.

OUT is either a numbered pattern, one image per frame (frames/%03d.png: any printf integer
field; .png, .tif, .exr as for a single render, each file written atomically), or one
animation file: .gif (imageio's pillow writer) or .mp4 (imageio-ffmpeg's ffmpeg, H.264), written
to a temporary file beside OUT and renamed when the last frame is in. A failure leaves no
partial animation file and no partial frame file.
"""

from __future__ import annotations

import contextlib
import queue
import re
import struct
import sys
import threading
import time
import zlib
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from shadelab.errors import UsageError
from shadelab.output import files

if TYPE_CHECKING:
    import argparse

    from shadelab.backends import Image
    from shadelab.scene import Scene

FPS = 25
ANIMATIONS = (".gif", ".mp4")
# imageio's Pillow plugin keeps every GIF frame until close() and quantises them all there, so a
# GIF holds all its frames in memory at once (MP4, through ffmpeg's pipe, and frame files hold
# one): GIF_BYTES_PER_PIXEL is that peak per pixel per frame, with headroom.
GIF_BYTES_PER_PIXEL = 7
_PATTERN = re.compile(r"%0?\d*d")


# ------------------------------------------------------------------------- writers

class FrameFiles:
    """One image per frame through the pattern (frames/%03d.png)."""

    writers = 2   # separate files: two writer threads may encode at once

    def __init__(self, pattern: str):
        if len(_PATTERN.findall(pattern)) != 1 or "%" in _PATTERN.sub("", pattern):
            raise UsageError(f"-o {pattern}: a frame pattern needs one integer field such as %03d")
        self.pattern = pattern
        files.check_writable(pattern % 0)
        self.kind = files.output_format(pattern % 0)
        self.float = self.kind == "float"     # .exr frames come from a float render target

    def write(self, index: int, image: Image) -> None:
        path = self.pattern % index
        if self.float:
            files.AtomicOutput(path).commit(image.rgba)
        elif path.lower().endswith(".png"):
            with files.atomic(path) as tmp:
                tmp.write_bytes(png_rgb8(image.to_uint8()))
        else:
            write_rgb8(path, rgb8(image))

    def close(self) -> None:
        pass

    def abort(self) -> None:
        pass


def rgb8(image: Image) -> np.ndarray:
    """The frame's 8-bit RGB: the framebuffer's own bytes where the backend kept them."""
    return np.ascontiguousarray(image.to_uint8()[..., :3])


# An 8-bit frame written through OpenImageIO (.tif; .png outside a sweep's frames): libpng's SUB
# filter and zlib level 3 instead of the adaptive filter and level 6.
FAST_PNG = {"png:compressionLevel": 3, "png:filter": 16}     # 16: PNG_FILTER_SUB


def write_rgb8(path: str, rgb: np.ndarray) -> None:
    """An 8-bit frame through shadelab.output.files' atomic writer."""
    files.AtomicOutput(path).commit(rgb, FAST_PNG if path.lower().endswith(".png") else None)


# PNG frames of a sweep: the framebuffer's RGB, rows unfiltered, deflated by ISA-L (the isal
# package) at its level 1: a faster deflate than zlib's level 1 or OpenImageIO's libpng with
# FAST_PNG (which also holds the interpreter while it opens and closes the file), for files of
# about the same size, so that the writer takes a small part of the frame time.
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_chunk(kind: bytes, data: bytes) -> bytes:
    """length, type, data, CRC-32 of type and data (PNG spec, 5.3)."""
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_rgb8(rgba: np.ndarray) -> bytes:
    """The PNG file of an RGBA8 frame's RGB (H, W, 4) uint8, top row first: IHDR (8-bit RGB),
    the Software text OpenImageIO writes, one IDAT of the rows each after filter byte 0 (None)."""
    from isal import isal_zlib

    h, w = rgba.shape[:2]
    rows = np.empty((h, 1 + 3 * w), np.uint8)
    rows[:, 0] = 0                                              # filter type 0 before each row
    rgb = rows[:, 1:].reshape(h, w, 3)
    for c in range(3):                                          # a channel at a time: NumPy's strided
        rgb[..., c] = rgba[..., c]                              # copy of one byte beats 3 of every 4
    return (PNG_SIGNATURE + png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + png_chunk(b"tEXt", b"Software\0shadelab")
            + png_chunk(b"IDAT", isal_zlib.compress(rows, 1))         # the array's own buffer, no copy
            + png_chunk(b"IEND", b""))


class Animation:
    """One .gif or .mp4 file, streamed into a temporary file beside OUT and renamed at close().
    The temporary is made when the first frame is ready (a run killed before leaves nothing)."""

    float = False
    writers = 1   # one stream: frames go in order

    def __init__(self, path: str, width: int, height: int, frames: int = 1):
        self.path = files.check_writable(path)
        self.ext = self.path.suffix.lower()
        if self.ext == ".mp4" and (width % 2 or height % 2):
            raise UsageError(f"cannot write {path}: H.264 needs an even width and height, got {width}x{height}")
        if self.ext == ".gif":
            from shadelab.backends.numpy_backend import memory_available
            need, (have, what) = GIF_BYTES_PER_PIXEL * width * height * frames, memory_available()
            if need > have:
                raise UsageError(f"cannot write {path}: a GIF holds all its {frames} frames of {width}x{height} in "
                                 f"memory until the last, about {need / 2**30:.1f} GiB, and {max(have, 0) / 2**30:.1f} "
                                 f"GiB is available ({what}): write .mp4 or frames/%04d.png")
        try:                         # the writer's libraries, checked before any rendering
            import imageio.v2  # noqa: F401
            if self.ext == ".mp4":
                import imageio_ffmpeg
                imageio_ffmpeg.get_ffmpeg_exe()
        except (ImportError, RuntimeError) as e:
            raise UsageError(f"cannot write {path}: {' '.join(str(e).split())}") from None
        self._file = self.writer = None

    def _open(self) -> None:
        import imageio.v2 as iio
        self._file = files.atomic(self.path)
        tmp = self._file.__enter__()
        try:
            if self.ext == ".gif":
                self.writer = iio.get_writer(tmp, format="GIF", mode="I", duration=1000 / FPS, loop=0)
            else:
                self.writer = iio.get_writer(tmp, format="FFMPEG", fps=FPS, codec="libx264",
                                             quality=8, macro_block_size=2, pixelformat="yuv420p",
                                             ffmpeg_log_level="quiet")   # stderr: ours only
        except (ImportError, OSError, RuntimeError, ValueError) as e:   # no ffmpeg, no pillow
            self._file.__exit__(type(e), e, None)
            self._file = None
            raise UsageError(f"cannot write {self.path}: {' '.join(str(e).split())}") from None

    def write(self, index: int, image: Image) -> None:
        if self._file is None:
            self._open()
        try:
            self.writer.append_data(rgb8(image))
        except (OSError, RuntimeError, ValueError) as e:   # ffmpeg gone (a full disk, a file-size limit)
            raise UsageError(f"cannot write {self.path}: {_first_line(e)}") from None

    def close(self) -> None:
        try:
            self.writer.close()
        except (OSError, RuntimeError, ValueError) as e:   # Pillow writes the whole GIF here
            _drop(self.writer, closed=True)
            self._file.__exit__(OSError, OSError(getattr(e, "errno", 0) or 0, _first_line(e)), None)
            raise                                          # (__exit__ raised UsageError already)
        except BaseException as e:
            _drop(self.writer, closed=True)
            self._file.__exit__(type(e), e, None)
            raise
        self._file.__exit__(None, None, None)             # verify and publish

    def abort(self) -> None:
        if self._file is None:
            return
        _drop(self.writer, closed=False)                   # no GIF encoded just to be removed
        try:
            self.writer.close()
        except (OSError, RuntimeError, ValueError):        # a stream that broke already
            pass
        self._file.__exit__(RuntimeError, RuntimeError("aborted"), None)   # remove the temporary


def _first_line(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        return e.strerror
    lines = [" ".join(line.split()) for line in str(e).splitlines() if line.strip()]
    return (lines[0] if lines else type(e).__name__)[:200]


def _drop(writer: Any, closed: bool) -> None:
    """Forget the frames imageio's Pillow writer still holds (a GIF is encoded at close), and
    with `closed` mark it closed, so that it does not try again when it is collected (and print
    that failure on stderr). ffmpeg's writer marks itself closed before it closes."""
    plugin = getattr(writer, "instance", None)
    frames = getattr(plugin, "images_to_write", None)
    if frames is not None:
        frames.clear()
    if closed and "closed" in vars(writer):
        writer.closed = True
        with contextlib.suppress(Exception):   # its file's close fails again on a full disk
            plugin.close()


def open_output(path: str, width: int, height: int, frames: int = 1) -> Animation | FrameFiles:
    files.refuse_directory(path, f"give a frame pattern such as {Path(path) / '%03d.png'}, or a .gif or .mp4 file "
                                 f"such as {Path(path) / 'sweep.mp4'}")
    if Path(path).suffix.lower() in ANIMATIONS:
        return Animation(path, width, height, frames)
    if "%" in path:
        return FrameFiles(path)
    raise UsageError(f"-o {path}: --sweep-angle writes a frame pattern (frames/%03d.png) or a .gif or .mp4 file")


# ------------------------------------------------------------------------ the sweep

def sweep(scene: Scene, angles: Sequence[float], backend: Any, output: FrameFiles | Animation,
          progress: bool = True) -> dict:
    """Render every angle in order; writer threads convert and write frame k while frame
    k + 1 renders (OpenImageIO, NumPy and ffmpeg's pipe release the GIL while they work)."""

    from tqdm import tqdm

    from shadelab.frame import build_frame

    n_writers = getattr(output, "writers", 1)
    frames: queue.Queue = queue.Queue(maxsize=2 * n_writers)
    failure: list = []
    bar = tqdm(total=len(angles), desc="sweep", unit="frame", file=sys.stderr, disable=not progress,
               dynamic_ncols=True)

    def writer():
        while True:
            item = frames.get()
            if item is None:
                return
            if failure:
                continue                 # drain after a failure, write nothing more
            try:
                output.write(*item)
                bar.update(1)
            except BaseException as e:   # reported by the render loop
                failure.append(e)

    threads = [threading.Thread(target=writer, name="shadelab-writer", daemon=True) for _ in range(n_writers)]
    t0 = time.perf_counter()
    render_s = 0.0
    for t in threads:
        t.start()
    try:
        for k, angle in enumerate(angles):
            if failure:
                break
            t = time.perf_counter()
            image = backend.render(build_frame(replace(scene, angle=angle)), float_target=output.float)
            render_s += time.perf_counter() - t
            frames.put((k, image))
    finally:
        for _ in threads:
            frames.put(None)
        for t in threads:
            t.join()
        bar.close()
    if failure:
        raise failure[0]
    wall = time.perf_counter() - t0
    return {"frames": len(angles), "wall_s": wall, "render_ms": 1000 * render_s / len(angles),
            "ms_per_frame": 1000 * wall / len(angles)}


def run_sweep(args: argparse.Namespace, scene: Scene) -> tuple[int, bool]:
    """The render command with --sweep-angle (scene: with the command line's flags applied):
    (exit status, whether the default backend gave way: shadelab.backends.fallback)."""
    from shadelab.backends.fallback import open_backend

    angles = args.sweep_angle
    if not args.output:
        raise UsageError("--sweep-angle needs -o: a frame pattern (frames/%03d.png) or a .gif or .mp4 file")
    output = open_output(args.output, scene.width, scene.height, len(angles))
    try:
        backend, fell_back = open_backend(args)
        stats = sweep(scene, angles, backend, output, progress=sys.stderr.isatty())
        output.close()
    except BaseException:
        output.abort()
        raise
    print(f"sweep {stats['frames']} frames: {stats['ms_per_frame']:.2f} ms/frame "
          f"(rendering alone {stats['render_ms']:.2f} ms/frame)")
    return 0, fell_back
