"""shadelab bench / chart: speed against accuracy.

    shadelab bench [--quick] [--out DIR]    the sweep -> DIR/bench.csv, DIR/machine.json, charts,
                                            and the headline ratios (DIR/summary.json, stderr)
    shadelab chart [--in DIR]               the charts again from DIR/bench.csv

The sweep: scenes (the chapter's three, without axes and marker, which the analytic truth
cannot draw) x backends (gl, numpy, legacy, pyrender, analytic; one that is not available is
skipped and said so) x shadings (flat, gouraud, phong; pyrender has its PBR shading only, the
analytic truth its exact per-pixel one) x sphere tessellations (4 .. 256 slices x stacks, and
auto) x sizes (256 .. 1024, and 2048 outside --quick).

Each row is measured in this one warm process: the backend's context and buffers are reused,
the frame is built once, one untimed render gives the image, then at least MIN_FRAMES timed
renders give the median ms/frame. The image is compared with the analytic image of the same
scene and size: mean and max absolute error on 0..255 (RGB), NVIDIA FLIP's mean (OpenImageIO
FLIP_diff, through shadelab.compare), the share within 2/255, and the silhouette pixels that
differ (covered in one image and not the other: a pixel is covered when it is not the clear
colour, so the shadow's outline counts too).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import platform as _platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError
from shadelab.imageio import publish

SCENES = ("sphere", "shadow", "specular")
BACKENDS = ("gl", "numpy", "legacy", "pyrender", "analytic")
SHADINGS = ("flat", "gouraud", "phong")
TESSELLATIONS = (4, 8, 16, 32, 50, 64, 128, 256, "auto")
SIZES = (256, 512, 1024, 2048)
MIN_FRAMES = 5            # timed frames per row, at least
MIN_SECONDS = 0.25        # ... and at least this long, up to MAX_FRAMES
MAX_FRAMES = 40

COLUMNS = ("scene", "backend", "shading", "tessellation", "slices", "stacks", "triangles", "width", "height",
           "frames", "ms_median", "err_mean", "err_max", "flip_mean", "within2", "silhouette_px")


@dataclasses.dataclass(frozen=True)
class Row:
    scene: str
    backend: str
    shading: str
    tessellation: object    # int N (N x N) or "auto"
    size: int


def plan(quick: bool, scenes=SCENES, backends=BACKENDS, sizes=None) -> list[Row]:
    """The rows of the sweep. --quick keeps every axis but thins it: the full tessellation
    sweep at 512 only, five tessellations at 256, the chapter's 50 and auto at 1024, the NumPy
    rasterizer (the slow one) at three tessellations up to 512, no 2048."""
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
                for shading in shadings:
                    if backend == "legacy" and shading == "phong":
                        continue      # fixed-function GL lights per vertex only
                    for t in tess:
                        if backend == "pyrender" and t == "auto":
                            continue  # auto is chosen for a shading pyrender does not have
                        rows.append(Row(scene, backend, shading, t, size))
    return rows


# ------------------------------------------------------------------------- measuring

def scene_for_row(row: Row):
    from shadelab import tessellation
    from shadelab.scene import load_scene, with_overrides

    shading = row.shading if row.shading in SHADINGS else "phong"
    s = with_overrides(load_scene(row.scene), axes=False, marker=False, width=row.size, height=row.size,
                       shading=shading)
    if row.tessellation == "auto":
        slices, stacks = tessellation.choose(s)
    elif row.tessellation == "-":
        return s
    else:
        slices = stacks = int(row.tessellation)
    return with_overrides(s, slices=slices, stacks=stacks)


def time_frames(backend, frame) -> tuple[object, list]:
    """One untimed render (its image), then the timed ones (ms each)."""
    image = backend.render(frame)
    times = []
    start = time.perf_counter()
    while len(times) < MIN_FRAMES or (time.perf_counter() - start < MIN_SECONDS and len(times) < MAX_FRAMES):
        t0 = time.perf_counter()
        backend.render(frame)
        times.append((time.perf_counter() - t0) * 1000.0)
    return image, times


def errors(truth: np.ndarray, test: np.ndarray, clear) -> dict:
    """Error figures of a uint8 RGB image against the analytic one."""
    from shadelab.compare import buf_from_array, flip_map

    d = np.abs(truth.astype(np.int16) - test.astype(np.int16))
    F = flip_map(buf_from_array(truth), buf_from_array(test))
    flip_mean = float(F.spec().get_float_attribute("FLIP:meanerror"))
    clear = np.clip(np.rint(np.asarray(clear[:3]) * 255), 0, 255).astype(np.int16)
    covered_t = (truth != clear).any(-1)
    covered_b = (test != clear).any(-1)
    return {"err_mean": float(d.mean()), "err_max": int(d.max()), "flip_mean": flip_mean,
            "within2": float((d.max(-1) <= 2).mean()), "silhouette_px": int((covered_t != covered_b).sum())}


def triangles(frame) -> int:
    return int(sum(len(d.mesh.indices) for d in frame.draws if d.mesh.primitive == "triangles"))


def available_backends(names, out=None) -> list:
    """The backends that start here; each one that does not is named with its reason."""
    from shadelab.backends import get_backend

    out = out or sys.stderr
    ok = []
    for name in names:
        try:
            get_backend(name, "egl")
            ok.append(name)
        except Exception as e:   # a missing module or system library: skip it, say so
            print(f"bench: skipping backend {name}: {' '.join(str(e).split()) or type(e).__name__}", file=out)
    return ok


def machine() -> dict:
    """What the figures were measured on: CPU, cores, Mesa's renderer and version."""
    from shadelab.backends import get_backend

    cpu = _platform.processor() or _platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    info = {"cpu": cpu, "cores": os.cpu_count(), "python": _platform.python_version(),
            "numpy": np.__version__, "platform": _platform.platform()}
    try:
        ctx = get_backend("gl", "egl").ctx
        info["gl_renderer"] = ctx.info["GL_RENDERER"]
        info["gl_version"] = ctx.info["GL_VERSION"]
        info["mesa"] = ctx.info["GL_VERSION"].split("Mesa", 1)[-1].strip() if "Mesa" in ctx.info["GL_VERSION"] else ""
    except Exception as e:
        info["gl_renderer"] = f"unavailable: {e}"
    return info


def sweep(rows: list, out_dir: Path, progress=True) -> list[dict]:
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
        image, times = time_frames(get_backend(row.backend, "egl"), frame)
        result = {"scene": row.scene, "backend": row.backend, "shading": row.shading,
                  "tessellation": row.tessellation, "slices": s.slices if row.backend != "analytic" else "",
                  "stacks": s.stacks if row.backend != "analytic" else "",
                  "triangles": triangles(frame) if row.backend != "analytic" else 0,
                  "width": row.size, "height": row.size, "frames": len(times),
                  "ms_median": statistics.median(times)}
        result.update(errors(truths[key], image.to_uint8()[..., :3], s.clear_color))
        results.append(result)
    return results


# ------------------------------------------------------------------- the headline figures

HEADLINE = ("sphere", 512, "50")   # the chapter's first demo, its window, its gluSphere(q, 1, 50, 50)


def headline(results: list) -> dict:
    """The issue's figures, measured side by side in this run: the ratios of ms/frame on the
    sphere scene at 512x512 with 50x50 (Gouraud; pyrender's PBR), the cold wall time of one
    `shadelab render sphere` (a fresh process), and an angle sweep's ms/frame against the bare
    frame time of the same renders."""
    scene, size, tess = HEADLINE
    ms = {r["backend"]: r["ms_median"] for r in results
          if r["scene"] == scene and r["width"] == size and str(r["tessellation"]) == tess
          and r["shading"] in ("gouraud", "pbr")}
    out = {"ms_per_frame": ms, "lines": []}

    def ratio(a, b, goal=None):
        if a in ms and b in ms:
            v = ms[a] / ms[b]
            out[f"{a}/{b}"] = v
            g = "" if goal is None else f" (goal <= {goal:g}: {'met' if v <= goal else 'missed'})"
            out["lines"].append(f"{a}/{b} = {ms[a]:.2f} / {ms[b]:.2f} ms = {v:.3f}{g}  [{scene} {size}x{size} {tess}x{tess}]")

    ratio("gl", "pyrender", 0.25)
    ratio("gl", "legacy", 1.0)
    ratio("numpy", "gl")
    cold = cold_render_seconds()
    out["cold_render_s"] = cold
    out["lines"].append(f"cold `shadelab render sphere`: {', '.join(f'{t:.2f}' for t in cold)} s "
                        f"(median {statistics.median(cold):.2f}; goal <= 1.0: "
                        f"{'met' if statistics.median(cold) <= 1.0 else 'missed'})")
    sweep_ms, bare_ms = sweep_against_bare()
    out.update({"sweep_ms_per_frame": sweep_ms, "bare_ms_per_frame": bare_ms, "sweep/bare": sweep_ms / bare_ms})
    out["lines"].append(f"--sweep-angle 0:360:5 to PNG frames: {sweep_ms:.2f} ms/frame against {bare_ms:.2f} bare "
                        f"= {sweep_ms / bare_ms:.2f}x (goal <= 1.3: {'met' if sweep_ms / bare_ms <= 1.3 else 'missed'})")
    return out


def cold_render_seconds(runs: int = 3) -> list:
    """Wall time of `python -m shadelab render sphere` in fresh processes."""
    import subprocess
    times = []
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ)
        env.pop("PYOPENGL_PLATFORM", None)
        for _ in range(runs):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "shadelab", "render", "sphere", "-o", os.path.join(d, "s.png")],
                               capture_output=True, env=env)
            times.append(time.perf_counter() - t0)
            if r.returncode != 0:
                raise UsageError(f"bench: shadelab render sphere failed: {r.stderr.decode().strip()}")
    return times


def sweep_against_bare() -> tuple:
    """(ms/frame of a 72-frame angle sweep written as PNG frames, bare ms/frame of the same
    renders) for the sphere scene at 512x512 on the gl backend, in this process."""
    from dataclasses import replace

    from shadelab import animate
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene

    backend = get_backend("gl", "egl")
    base = load_scene("sphere")
    angles = animate.parse_sweep("0:360:5")
    frames = [build_frame(replace(base, angle=a)) for a in angles]
    backend.render(frames[0])
    bare = []
    for f in frames:                             # the renders alone, frame by frame
        t0 = time.perf_counter()
        backend.render(f)
        bare.append((time.perf_counter() - t0) * 1000.0)
    with tempfile.TemporaryDirectory() as d:
        output = animate.FrameFiles(os.path.join(d, "%03d.png"), len(angles))
        stats = animate.sweep(base, angles, backend, output, progress=False)
    return stats["ms_per_frame"], statistics.median(bare)


def write_csv(path: Path, results: list) -> None:
    fd, tmp = tempfile.mkstemp(prefix=".bench.", suffix=".csv", dir=path.parent)
    try:
        with os.fdopen(fd, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            for r in results:
                w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in COLUMNS})
        publish(tmp, path)                 # the usual file mode, then rename
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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


def _out_dir(path: str, create: bool) -> Path:
    d = Path(path)
    if create:
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise UsageError(f"cannot create {path}: {e.strerror or e}") from None
        if not os.access(d, os.W_OK):
            raise UsageError(f"cannot write into {path}")
    elif not d.is_dir():
        raise UsageError(f"{path}: no such directory")
    return d


# ------------------------------------------------------------------------ the commands

def add_parser(sub) -> None:
    b = sub.add_parser("bench", help="the speed/accuracy sweep: bench.csv and charts")
    b.add_argument("--quick", action="store_true", help="a thinner sweep that finishes in a few minutes")
    b.add_argument("--out", default="bench", metavar="DIR", help="where bench.csv and the charts go (default bench)")
    b.add_argument("--scenes", type=_names("--scenes", SCENES), default=SCENES, metavar="A,B",
                   help=f"only these scenes (default {','.join(SCENES)})")
    b.add_argument("--backends", type=_names("--backends", BACKENDS), default=BACKENDS, metavar="A,B",
                   help=f"only these backends (default {','.join(BACKENDS)})")
    b.add_argument("--sizes", type=_sizes, default=None, metavar="N,M",
                   help="only these square sizes (default 256,512,1024, and 2048 without --quick)")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.set_defaults(run=run_bench)
    c = sub.add_parser("chart", help="charts from DIR/bench.csv: error against time, scaling")
    c.add_argument("--in", dest="in_dir", default="bench", metavar="DIR", help="the bench output (default bench)")
    c.set_defaults(run=run_chart)


def _names(flag: str, known: tuple):
    def parse(text: str) -> tuple:
        names = tuple(dict.fromkeys(n for n in text.split(",") if n))
        unknown = [n for n in names if n not in known]
        if not names or unknown:
            raise UsageError(f"{flag}: unknown {', '.join(unknown) or 'empty list'} (known: {', '.join(known)})")
        return names
    return parse


def _sizes(text: str) -> tuple:
    try:
        sizes = tuple(int(n) for n in text.split(","))
    except ValueError:
        raise UsageError(f"--sizes takes whole numbers such as 256,512, got {text!r}") from None
    from shadelab.scene import MAX_SIZE
    if not sizes or not all(16 <= n <= MAX_SIZE for n in sizes):
        raise UsageError(f"--sizes: each size in [16, {MAX_SIZE}], got {text}")
    return sizes


def run_bench(args) -> int:
    out = _out_dir(args.out, create=True)
    rows = plan(args.quick, args.scenes, args.backends, args.sizes)
    t0 = time.perf_counter()
    info = machine()
    results = sweep(rows, out, progress=not args.no_progress)
    info.update({"quick": bool(args.quick), "rows": len(results), "wall_s": round(time.perf_counter() - t0, 1),
                 "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())})
    write_csv(out / "bench.csv", results)
    (out / "machine.json").write_text(json.dumps(info, indent=2) + "\n")
    print(f"bench: {len(results)} rows in {info['wall_s']:.0f} s -> {out / 'bench.csv'}", file=sys.stderr)
    summary = headline(results)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    for line in summary["lines"]:
        print(f"bench: {line}", file=sys.stderr)
    for p in charts(out):
        print(f"bench: chart {p}", file=sys.stderr)
    return 0


def run_chart(args) -> int:
    d = _out_dir(args.in_dir, create=False)
    for p in charts(d):
        print(f"chart: {p}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------------------- charts

COLORS = {"gl": "tab:blue", "numpy": "tab:green", "legacy": "tab:orange", "pyrender": "tab:purple",
          "analytic": "black"}
MARKERS = {"flat": "s", "gouraud": "o", "phong": "^", "pbr": "D", "exact": "*"}
ERROR_FLOOR = 1e-3        # a zero mean error is drawn here on the log axis


def pareto_front(points: list) -> list:
    """The (time, error) points no other point beats on both: each faster than all with
    less error. Sorted by time."""
    front, best = [], float("inf")
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def caption(info: dict) -> str:
    if not info:
        return "machine not recorded (no machine.json)"
    return (f"{info.get('cpu', '?')}, {info.get('cores', '?')} cores; {info.get('gl_renderer', '?')}, "
            f"{info.get('gl_version', '?')}; median ms/frame in one warm process; "
            f"error against the analytic ray-cast ({'--quick' if info.get('quick') else 'full sweep'}, {info.get('date', '')})")


def _save(fig, path: Path) -> Path:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        publish(tmp, path)                 # the usual file mode, then rename
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def charts(d: Path) -> list[Path]:
    """Error against time per scene (one panel per size, the Pareto front, auto marked),
    and the scaling charts: time against pixels and against triangles per backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    rows = read_csv(d / "bench.csv")
    try:
        info = json.loads((d / "machine.json").read_text())
    except (OSError, ValueError):
        info = {}
    note = caption(info)
    written = []

    # 1. error against time, log-log, one chart per scene
    for scene in dict.fromkeys(r["scene"] for r in rows):
        mine = [r for r in rows if r["scene"] == scene]
        sizes = sorted({r["width"] for r in mine})
        fig, axes = plt.subplots(1, len(sizes), figsize=(5.2 * len(sizes), 5.0), squeeze=False)
        for ax, size in zip(axes[0], sizes):
            here = [r for r in mine if r["width"] == size]
            for r in here:
                if r["backend"] == "analytic":
                    ax.axvline(r["ms_median"], color="black", ls=":", lw=1)
                    ax.annotate("analytic\n(the truth)", (r["ms_median"], 1), xycoords=("data", "axes fraction"),
                                xytext=(3, -24), textcoords="offset points", fontsize=7)
                    continue
                auto = r["tessellation"] == "auto"
                ax.scatter(r["ms_median"], max(r["err_mean"], ERROR_FLOOR), c=COLORS.get(r["backend"], "grey"),
                           marker=MARKERS.get(r["shading"], "x"), s=70 if auto else 26,
                           edgecolors="red" if auto else "none", linewidths=1.6 if auto else 0, alpha=0.85, zorder=3)
                if auto:
                    ax.annotate(f"{r.get('slices', '')}x{r.get('stacks', '')}",
                                (r["ms_median"], max(r["err_mean"], ERROR_FLOOR)), xytext=(4, 4),
                                textcoords="offset points", fontsize=6.5, color="red")
            front = pareto_front([(r["ms_median"], max(r["err_mean"], ERROR_FLOOR))
                                  for r in here if r["backend"] != "analytic"])
            if front:
                ft, fe = zip(*front)
                ax.step(ft, fe, where="post", color="black", lw=1.2, alpha=0.7, zorder=2)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(f"{scene}, {size}x{size}", fontsize=10)
            ax.set_xlabel("time per frame (ms, median)")
            ax.set_ylabel("mean |error| against the truth (0..255)")
            ax.grid(True, which="both", alpha=0.25)
        handles = [Line2D([], [], ls="", marker="o", color=c, label=b) for b, c in COLORS.items() if b != "analytic"]
        handles += [Line2D([], [], ls="", marker=m, color="grey", label=s) for s, m in MARKERS.items() if s != "exact"]
        handles += [Line2D([], [], ls="", marker="o", mfc="none", mec="red", label="--tessellation auto"),
                    Line2D([], [], color="black", label="Pareto front"),
                    Line2D([], [], color="black", ls=":", label="analytic time")]
        fig.suptitle(f"Speed against accuracy: {scene} (each point a backend / shading / tessellation; "
                     "red rings: --tessellation auto, labelled slices x stacks)", y=0.985, fontsize=11)
        fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.935), ncol=len(handles),
                   fontsize=7.5, frameon=False)
        fig.text(0.5, 0.01, note, ha="center", fontsize=7)
        fig.tight_layout(rect=(0, 0.03, 1, 0.88))
        written.append(_save(fig, d / f"error_vs_time_{scene}.png"))
        plt.close(fig)

    # 2. scaling: time against pixels (tessellation 50, the chapter's) and against triangles (512)
    def reference_shading(r):
        return r["shading"] in ("gouraud", "pbr", "exact")

    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    for what, xlabel, pick, xval in (
            ("pixels", "pixels per frame", lambda r: r["tessellation"] in ("50", "-"), lambda r: r["width"] * r["height"]),
            ("triangles", "triangles per frame (sphere, floor, shadow)",
             lambda r: r["width"] == 512 and r["tessellation"] not in ("auto", "-"), lambda r: r["triangles"])):
        fig, axes = plt.subplots(1, len(scenes), figsize=(5.2 * len(scenes), 4.6), squeeze=False)
        for ax, scene in zip(axes[0], scenes):
            for backend in COLORS:
                pts = sorted((xval(r), r["ms_median"]) for r in rows
                             if r["scene"] == scene and r["backend"] == backend and reference_shading(r) and pick(r))
                if pts and not (what == "triangles" and backend == "analytic"):
                    x, y = zip(*pts)
                    ax.plot(x, y, marker="o", ms=3.5, color=COLORS[backend], label=backend)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(xlabel)
            ax.set_ylabel("time per frame (ms, median)")
            ax.set_title(f"{scene}: " + ("Gouraud (pyrender PBR), 50x50 sphere" if what == "pixels"
                                         else "Gouraud (pyrender PBR), 512x512"), fontsize=9.5)
            ax.grid(True, which="both", alpha=0.25)
            ax.legend(fontsize=7.5)
        fig.suptitle(f"Scaling: time against {what}", fontsize=11)
        fig.text(0.5, 0.01, note, ha="center", fontsize=7)
        fig.tight_layout(rect=(0, 0.04, 1, 0.95))
        written.append(_save(fig, d / f"scaling_{what}.png"))
        plt.close(fig)
    return written
