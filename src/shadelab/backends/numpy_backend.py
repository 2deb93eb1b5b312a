"""The NumPy backend: the reference rasterizer (shadelab.rasterizer) behind the backend API.

No GL at all: the same Frame the GL backend draws goes through rasterizer.render, stage by
stage, and comes back as an Image like every other backend's.
"""

from __future__ import annotations

from shadelab import rasterizer
from shadelab.backends import Image
from shadelab.frame import Frame


class NumpyBackend:
    name = "numpy"

    def __init__(self, platform: str = "egl"):
        self.platform = platform          # no context to create: the platform does not matter

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        pixels = rasterizer.render(frame, float_target=float_target, interpolation=frame.interpolation)
        # rasterizer.render is top row first: RGBA32F as float32, RGBA8 as its bytes
        return Image(pixels, 32) if float_target else Image(u8=pixels, bits=8)
