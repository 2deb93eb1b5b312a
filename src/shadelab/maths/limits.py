"""The float32 bounds every number a render takes is checked against (the Scene's numbers in
shadelab.scene, a mesh file's vertices in shadelab.meshes)."""

from __future__ import annotations

import numpy as np

FLOAT32_TINY = float(np.finfo(np.float32).tiny)     # 1.18e-38: smaller magnitudes are flushed to 0 on the GPU
FLOAT32_MAX = float(np.finfo(np.float32).max)

# Positions, sizes and directions: at most MAX_COORDINATE in magnitude, so that a difference of
# two of them squared and summed over x, y, z (a distance, a normalisation) stays finite in float32
# (3 x (2e18)^2 = 1.2e37 < 3.4e38)
MAX_COORDINATE = 1e18
