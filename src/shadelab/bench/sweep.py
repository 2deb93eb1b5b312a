"""The speed/accuracy sweep: scenes x backends x shadings x tessellations x sizes.

The sweep: scenes (the chapter's three, without axes and marker, which the analytic truth
cannot draw) x backends (gl, numpy, legacy, pyrender, analytic; one that cannot start here is
skipped and said so) x shadings (flat, gouraud, phong; pyrender has its PBR shading only, the
analytic truth its exact per-pixel one) x sphere tessellations (4 .. 256 slices x stacks, and
auto) x sizes (256 .. 1024, and 2048 outside --quick).

Each row is measured in this one warm process: the backend's context and buffers are reused,
the frame is built once, one untimed render gives the image, then at least MIN_FRAMES timed
renders give the median ms/frame (--quick: QUICK_FRAMES, and FLIP for QUICK_FLIP rows only).
The image is compared with the analytic image of the same scene and size: mean and max
absolute error on 0..255 (RGB), NVIDIA FLIP's mean (OpenImageIO FLIP_diff, through
shadelab.qa.compare), the share within 2/255, and the silhouette pixels that differ (covered
in one image and not the other: a pixel is covered when it is not the clear colour, so the
shadow's outline counts too).
"""

from __future__ import annotations

import csv
import dataclasses
import os
import platform as _platform
import statistics
import sys
import time
from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import numpy as np

from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.output import files
from shadelab.qa import pixeldiff

if TYPE_CHECKING:
    from shadelab.frame import Frame
    from shadelab.scene import Scene

SCENES = ("sphere", "shadow", "specular")
BACKENDS = ("gl", "numpy", "legacy", "pyrender", "analytic")
SHADINGS = ("flat", "gouraud", "phong")
TESSELLATIONS = (4, 8, 16, 32, 50, 64, 128, 256, "auto")
SIZES = (256, 512, 1024, 2048)
MIN_FRAMES = 5            # timed frames per row, at least
MIN_SECONDS = 0.25        # ... and at least this long, up to MAX_FRAMES
MAX_FRAMES = 40
QUICK_FRAMES = (3, 0.1)   # --quick: at least 3 timed frames and 0.1 s a row
# --quick: FLIP's mean (the costly figure) only for these tessellations: the chapter's 50x50,
# auto and the analytic truth; the other rows' flip_mean is NaN
QUICK_FLIP = (50, "auto", "-")

COLUMNS = ("scene", "backend", "shading", "tessellation", "slices", "stacks", "triangles", "width", "height",
           "frames", "ms_median", "err_mean", "err_max", "flip_mean", "within2", "silhouette_px")


@dataclasses.dataclass(frozen=True)
class Row:
    scene: str
    backend: str
    shading: str
    tessellation: object    # int N (N x N) or "auto"
    size: int


def plan(quick: bool, scenes: tuple[str, ...] = SCENES, backends: tuple[str, ...] = BACKENDS,
         sizes: tuple[int, ...] | None = None) -> list[Row]:
    """The rows of the sweep. --quick keeps every axis but thins it: the full tessellation
    sweep at 512 only, five tessellations at 256, at 1024 the chapter's 50 and auto under
    Gouraud (pyrender's PBR, the truth) only, the NumPy rasterizer (the slow one) at three
    tessellations up to 512, no 2048."""
    rows = []
    if sizes is None:
        sizes = SIZES[:3] if quick else SIZES
    for scene in scenes:
        for size in sizes:
            for backend in backends:
                if backend == "analytic":
                    rows.append(Row(scene, backend, "exact", "-", size))
                    continue
                if quick and backend == "numpy" and size > 512:
                    continue
                if quick and backend == "numpy":
                    tess = (16, 50, "auto")
                elif quick and size > 512:
                    tess = (50, "auto")
                elif quick and size != 512:
                    tess = (8, 32, 50, 128, "auto")
                else:
                    tess = TESSELLATIONS
                shadings = ("pbr",) if backend == "pyrender" else SHADINGS
                if quick and size > 512 and backend != "pyrender":
                    shadings = ("gouraud",)
                for shading in shadings:
                    if backend == "legacy" and shading == "phong":
                        continue      # fixed-function GL lights per vertex only
                    for t in tess:
                        if backend == "pyrender" and t == "auto":
                            continue  # auto is chosen for a shading pyrender does not have
                        rows.append(Row(scene, backend, shading, t, size))
    return rows


# ------------------------------------------------------------------------- measuring

def scene_for_row(row: Row) -> Scene:
    from shadelab.request import tessellation
    from shadelab.scene import load_scene, with_overrides

    shading = row.shading if row.shading in SHADINGS else "phong"
    s = with_overrides(load_scene(row.scene), axes=False, marker=False, width=row.size, height=row.size,
                       shading=shading)
    if row.tessellation == "auto":
        return with_overrides(s, **tessellation.choose(s))
    elif row.tessellation == "-":
        return s
    else:
        slices = stacks = int(row.tessellation)
    return with_overrides(s, slices=slices, stacks=stacks)


def time_frames(backend: Any, frame: Frame, min_frames: int = MIN_FRAMES,
                min_seconds: float = MIN_SECONDS) -> tuple[object, list]:
    """One untimed render (its image), then the timed ones (ms each): at least `min_frames`
    and at least `min_seconds` long, up to MAX_FRAMES."""
    image = backend.render(frame)
    times = []
    start = time.perf_counter()
    while len(times) < min_frames or (time.perf_counter() - start < min_seconds and len(times) < MAX_FRAMES):
        t0 = time.perf_counter()
        backend.render(frame)
        times.append((time.perf_counter() - t0) * 1000.0)
    return image, times


def errors(truth: np.ndarray, test: np.ndarray, clear: tuple, flip: bool = True) -> dict:
    """Error figures of a uint8 RGB image against the analytic one; without `flip`, FLIP's
    mean is NaN."""
    from shadelab.qa.compare import buf_from_array, flip_map

    d = pixeldiff.channel_steps(truth, test)
    flip_mean = float("nan")
    if flip:
        F = flip_map(buf_from_array(truth), buf_from_array(test))
        flip_mean = float(F.spec().get_float_attribute("FLIP:meanerror"))
    silhouette = pixeldiff.coverage_difference(pixeldiff.covered(truth, clear), pixeldiff.covered(test, clear))
    return {"err_mean": float(d.mean()), "err_max": int(d.max()), "flip_mean": flip_mean,
            "within2": pixeldiff.share_within(pixeldiff.largest_channel(d), 2), "silhouette_px": silhouette}


def triangles(frame: Frame) -> int:
    return int(sum(len(d.mesh.indices) for d in frame.draws if d.mesh.primitive == "triangles"))


def available_backends(names: Iterable[str], out: TextIO | None = None) -> list:
    """The backends that start here; each one that does not is named with its reason."""
    from shadelab.backends import get_backend

    out = out or sys.stderr
    ok = []
    for name in names:
        try:
            get_backend(name, "egl")
            ok.append(name)
        except UsageError as e:   # a missing library or device: skip it, say so
            print(f"bench: skipping backend {name}: {' '.join(str(e).split()) or type(e).__name__}", file=out)
    return ok


def machine() -> dict:
    """What the figures were measured on: CPU, cores, Mesa's renderer and version."""
    from shadelab.backends import get_backend

    cpu = ""                   # /proc/cpuinfo's model name; platform.processor() runs uname -p
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"cpu": cpu or _platform.processor() or _platform.machine(), "cores": os.cpu_count(),
            "python": _platform.python_version(), "numpy": np.__version__, "platform": _platform.platform()}
    try:
        ctx = get_backend("gl", "egl").ctx
        info["gl_renderer"] = ctx.info["GL_RENDERER"]
        info["gl_version"] = ctx.info["GL_VERSION"]
        info["mesa"] = ctx.info["GL_VERSION"].split("Mesa", 1)[-1].strip() if "Mesa" in ctx.info["GL_VERSION"] else ""
    except UsageError as e:
        info["gl_renderer"] = f"unavailable: {e}"
    return info


def sweep(rows: list, progress: bool = True, quick: bool = False) -> list[dict]:
    """Each row measured (module docstring); `quick`: QUICK_FRAMES timed frames a row, FLIP for
    QUICK_FLIP rows only."""
    from tqdm import tqdm

    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    names = available_backends(dict.fromkeys(r.backend for r in rows))
    rows = [r for r in rows if r.backend in names]
    truths: dict = {}
    results = []
    truth_backend = get_backend("analytic", "egl")
    bar = tqdm(rows, desc="bench", unit="row", file=sys.stderr, disable=not progress, dynamic_ncols=True)
    for row in bar:
        bar.set_postfix_str(f"{row.scene} {row.backend} {row.shading} {row.tessellation} {row.size}")
        s = scene_for_row(row)
        key = (row.scene, row.size)
        if key not in truths:
            base = scene_for_row(Row(row.scene, "analytic", "exact", "-", row.size))
            truths[key] = truth_backend.render(build_frame(base)).to_uint8()[..., :3]
        frame = build_frame(s)
        image, times = time_frames(get_backend(row.backend, "egl"), frame, *(QUICK_FRAMES if quick else ()))
        result = {"scene": row.scene, "backend": row.backend, "shading": row.shading,
                  "tessellation": row.tessellation, "slices": s.slices if row.backend != "analytic" else "",
                  "stacks": s.stacks if row.backend != "analytic" else "",
                  "triangles": triangles(frame) if row.backend != "analytic" else 0,
                  "width": row.size, "height": row.size, "frames": len(times),
                  "ms_median": statistics.median(times)}
        result.update(errors(truths[key], image.to_uint8()[..., :3], s.clear_color,
                             flip=not quick or row.tessellation in QUICK_FLIP))
        results.append(result)
    return results


def write_csv(path: Path, results: list) -> None:
    files.write_csv(path, results, COLUMNS)


def read_csv(path: Path) -> list[dict]:
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    need = {"scene", "backend", "shading", "tessellation", "width", "height", "ms_median", "err_mean"}
    if not rows or not need <= set(rows[0]):
        raise UsageError(f"{path} is not a bench.csv (needs the columns {', '.join(sorted(need))})")
    out = []
    for i, r in enumerate(rows, 2):
        plain_name(r["scene"], f"{path}: line {i}: scene")      # a chart's file name: error_vs_time_SCENE.png
        try:
            for k in ("ms_median", "err_mean", "err_max", "flip_mean", "within2"):
                if k in r:
                    r[k] = float(r[k])
            for k in ("width", "height", "triangles"):
                if k in r:
                    r[k] = int(r[k])
        except (TypeError, ValueError):
            raise UsageError(f"{path}: line {i}: malformed number") from None
        out.append(r)
    return out

