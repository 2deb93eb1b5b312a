"""Backends turn a Frame into an image. Each module defines a class with
`render(frame, float_target=False) -> Image` and a constructor taking the platform name.

    gl        moderngl + glsl/, EGL by default, OSMesa on request
    legacy    PyOpenGL compatibility context running the chapter's own calls (the witness)
    numpy     the reference rasterizer, same draws, same equations
    analytic  per-pixel ray-cast of exact spheres and planes (the truth)
    pyrender  the peer, for coverage/depth cross-checks and speed
"""

from __future__ import annotations

import ctypes
import importlib
from typing import Any

import numpy as np

# name -> (module, class), imported when first asked for
REGISTRY = {
    "gl": ("shadelab.backends.gl", "GLBackend"),
    "legacy": ("shadelab.backends.legacy", "LegacyBackend"),
    "numpy": ("shadelab.backends.numpy_backend", "NumpyBackend"),
    "analytic": ("shadelab.backends.analytic", "AnalyticBackend"),
    "pyrender": ("shadelab.backends.pyrender_backend", "PyrenderBackend"),
}
BACKENDS = tuple(REGISTRY)


class Image:
    """A rendered frame. `rgba`: (H, W, 4) float32 in [0, 1], top row first. `bits`: 8 when it
    came from an 8-bit framebuffer (rgba * 255 is then integral), 32 from a float target.
    `depth`: (H, W) window-space depth where a backend gives it. A backend that read 8-bit
    bytes may hand them over as `u8`; the float view is then made only when asked for."""

    def __init__(self, rgba: np.ndarray | None = None, bits: int = 8, depth: np.ndarray | None = None,
                 u8: np.ndarray | None = None):
        if rgba is None and u8 is None:
            raise ValueError("an Image needs rgba or u8")
        self._rgba, self._u8, self.bits, self.depth = rgba, u8, bits, depth

    @property
    def rgba(self) -> np.ndarray:
        if self._rgba is None:
            self._rgba = self._u8.astype(np.float32) / np.float32(255.0)
        return self._rgba

    def to_uint8(self) -> np.ndarray:
        if self._u8 is not None:
            return self._u8
        return np.clip(np.rint(self.rgba * 255.0), 0, 255).astype(np.uint8)


def refuse_fragment_state(frame: Any, backend: str, clip: bool = True) -> None:
    """A backend with no stencil buffer and no blending (and, with `clip`, no clip plane) refuses
    the draws that use them (the shadow fixes), rather than draw the chapter's shadow instead."""
    from shadelab.errors import UsageError

    used = [flag for flag, on in (("--shadow-stencil", any(d.stencil is not None for d in frame.draws)),
                                  ("--shadow-blend", any(d.blend is not None for d in frame.draws)),
                                  ("--shadow-clip", clip and any(d.clip_plane is not None for d in frame.draws)))
            if on]
    if used:
        raise UsageError(f"the {backend} backend draws the chapter's opaque shadow only: no {' or '.join(used)} "
                         "(use gl, legacy or numpy)")


_instances: dict = {}


def keep_freed_memory() -> None:
    """Let glibc's malloc keep the memory a frame frees for the next frame: blocks up to 32 MiB
    from the heap rather than fresh mmap()s, and up to 256 MiB of free heap kept rather than
    given back. A frame allocates and frees arrays of a few MiB at every stage; with glibc's
    defaults each of them comes back as new pages the kernel faults in and zeroes, a large share
    of a numpy frame's time. Elsewhere (no glibc) nothing."""
    try:
        mallopt = ctypes.CDLL("libc.so.6").mallopt           # glibc, by its soname
    except (OSError, AttributeError):
        return
    M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3      # malloc.h
    mallopt(M_MMAP_THRESHOLD, 32 << 20)
    mallopt(M_TRIM_THRESHOLD, 256 << 20)
    mallopt(M_TOP_PAD, 16 << 20)


def get_backend(name: str, platform: str = "egl") -> Any:
    """One backend instance per (name, platform) per process: contexts and buffers are reused
    (and, from the first, freed memory: keep_freed_memory)."""
    from shadelab.errors import UsageError

    key = (name, platform)
    if not _instances:
        keep_freed_memory()
    if key not in _instances:
        if name not in REGISTRY:
            raise UsageError(f"unknown backend {name!r} (choose from {', '.join(BACKENDS)})")
        module, cls = REGISTRY[name]
        _instances[key] = getattr(importlib.import_module(module), cls)(platform)
    return _instances[key]
