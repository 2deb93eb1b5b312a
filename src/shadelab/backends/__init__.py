"""Backends turn a Frame into an image. Each exposes render(frame, float_target=False) -> Image."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BACKENDS = ("gl", "legacy")


@dataclass
class Image:
    rgba: np.ndarray   # (H, W, 4) float32 in [0, 1], top row first
    bits: int          # 8: exact 8-bit framebuffer values (rgba * 255 is integral); 32: float target

    def to_uint8(self) -> np.ndarray:
        return np.clip(np.rint(self.rgba * 255.0), 0, 255).astype(np.uint8)


_instances: dict = {}


def get_backend(name: str, platform: str = "egl"):
    """One backend instance per (name, platform) per process: contexts and buffers are reused."""
    key = (name, platform)
    if key not in _instances:
        if name == "gl":
            from shadelab.backends.gl import GLBackend
            _instances[key] = GLBackend(platform)
        elif name == "legacy":
            from shadelab.backends.legacy import LegacyBackend
            _instances[key] = LegacyBackend(platform)
        else:
            from shadelab.errors import UsageError
            raise UsageError(f"unknown backend {name!r} (available: {', '.join(BACKENDS)})")
    return _instances[key]
