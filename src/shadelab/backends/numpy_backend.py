"""The NumPy backend: the reference rasterizer (shadelab.rasterizer) behind the backend API.

No GL at all: the same Frame the GL backend draws goes through rasterizer.render, stage by
stage, and comes back as an Image like every other backend's.
"""

from __future__ import annotations

import numpy as np

from shadelab import rasterizer
from shadelab.backends import Image
from shadelab.frame import Frame


class NumpyBackend:
    name = "numpy"

    def __init__(self, platform: str = "egl"):
        self.platform = platform          # no context to create: the platform does not matter

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        # IEEE arithmetic on vertices the clipper then drops (1/w at w = 0 behind the eye, a near
        # plane of 1e-30) is no news for the user: NumPy's RuntimeWarnings stay off stderr
        # (shadelab.frame.check_range keeps NaN and inf out of the frame itself)
        with np.errstate(all="ignore"):
            rgba = rasterizer.render(frame, float_target=float_target, interpolation=frame.interpolation)
        return Image(rgba, 32 if float_target else 8)   # rasterizer.render is top row first
