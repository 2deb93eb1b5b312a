"""The NumPy backend: the reference rasterizer (shadelab.rasterizer) behind the backend API.

No GL at all: the same Frame the GL backend draws goes through rasterizer.render, stage by
stage, and comes back as an Image like every other backend's.

Before it renders, the request's memory need is estimated (`memory_estimate`) and compared with
what the process may still use (`memory_available`); a request beyond it is refused up front
with both figures, in one line, rather than thrash or die of the OOM killer half-way.
"""

from __future__ import annotations

import os
import resource

import numpy as np

from shadelab import rasterizer
from shadelab.backends import Image
from shadelab.errors import UsageError
from shadelab.frame import Frame

# Peak bytes of rasterizer.render + Image.to_uint8, each an upper bound of the peak tracemalloc
# traces in a fresh process (tests/test_long_runs.py holds the estimate between that peak and
# three times it over sizes and tessellations; scripts/bench-numpy prints the peak). The geometry
# runs in batches of primitives (rasterizer/batching.py), so a triangle costs only what stays per
# vertex and per primitive for the frame; a pixel costs the frame's buffers and the fragments'
# chunks, more with a float target; and the batches in flight a fixed part.
BYTES_PER_TRIANGLE = 32
BYTES_PER_PIXEL = 32
BYTES_PER_PIXEL_FLOAT = 48
BYTES_FIXED = 96 << 20


def memory_estimate(frame: Frame, float_target: bool = False) -> int:
    """Bytes the numpy backend needs for this frame at its peak (an upper bound, see above)."""
    triangles = sum(len(d.mesh.indices) for d in frame.draws)
    pixels = frame.width * frame.height
    return (BYTES_FIXED + BYTES_PER_TRIANGLE * triangles
            + (BYTES_PER_PIXEL_FLOAT if float_target else BYTES_PER_PIXEL) * pixels)


def memory_available() -> tuple[int, str]:
    """(bytes, what limits them): the least of the kernel's MemAvailable, the cgroup's
    memory.max less memory.current, and RLIMIT_AS / RLIMIT_DATA less what the process holds."""
    limits = []
    try:
        with open("/proc/meminfo") as f:
            info = {line.split(":")[0]: int(line.split()[1]) * 1024 for line in f if line.split()[1:]}
        limits.append((info["MemAvailable"], "MemAvailable"))
    except (OSError, KeyError, ValueError):
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            cap = f.read().strip()
        if cap != "max":
            with open("/sys/fs/cgroup/memory.current") as f:
                limits.append((int(cap) - int(f.read()), "the cgroup's memory.max"))
    except (OSError, ValueError):
        pass
    status = {}
    try:
        with open("/proc/self/status") as f:
            status = {line.split(":")[0]: int(line.split()[1]) * 1024 for line in f
                      if line.split()[1:2] and line.split()[1].isdigit()}
    except OSError:
        pass
    for res, name, held in ((resource.RLIMIT_AS, "RLIMIT_AS (ulimit -v)", "VmSize"),
                            (resource.RLIMIT_DATA, "RLIMIT_DATA (ulimit -d)", "VmData")):
        soft = resource.getrlimit(res)[0]
        if soft != resource.RLIM_INFINITY:
            limits.append((soft - status.get(held, 0), name))
    if not limits:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES"), "free pages"
    return min(limits)


def check_memory(frame: Frame, float_target: bool = False) -> int:
    """The estimate, or UsageError when it exceeds what is available."""
    need = memory_estimate(frame, float_target)
    have, what = memory_available()
    if need > have:
        triangles = sum(len(d.mesh.indices) for d in frame.draws)
        raise UsageError(f"the numpy backend needs about {need / 2**30:.1f} GiB for {frame.width}x{frame.height} "
                         f"with {triangles} triangles, and {max(have, 0) / 2**30:.1f} GiB is available ({what}): "
                         "use --backend gl, a smaller --size or a coarser --tessellation")
    return need


class NumpyBackend:
    name = "numpy"

    def __init__(self, platform: str = "egl"):
        self.platform = platform          # no context to create: the platform does not matter

    def render(self, frame: Frame, float_target: bool = False) -> Image:
        check_memory(frame, float_target)
        # IEEE arithmetic on vertices the clipper then drops (1/w at w = 0 behind the eye, a near
        # plane of 1e-30) is no news for the user: NumPy's RuntimeWarnings stay off stderr
        # (shadelab.frame.check_range keeps NaN and inf out of the frame itself)
        with np.errstate(all="ignore"):
            pixels = rasterizer.render(frame, float_target=float_target, interpolation=frame.interpolation)
        # rasterizer.render is top row first: RGBA32F as float32, RGBA8 as its bytes
        return Image(pixels, 32) if float_target else Image(u8=pixels, bits=8)
