"""The headline figures of the bench, measured side by side in one run: ratios of ms/frame
between backends, the cold start of the command line, an angle sweep against its bare frames."""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time

from shadelab.errors import UsageError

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
            out["lines"].append(f"{a}/{b} = {ms[a]:.2f} / {ms[b]:.2f} ms = {v:.3f}{g}  "
                                f"[{scene} {size}x{size} {tess}x{tess}]")

    ratio("gl", "pyrender", 0.25)
    ratio("gl", "legacy", 1.0)
    ratio("numpy", "gl")
    out["auto_vs_50"] = auto_against_chapter(results)
    for a in out["auto_vs_50"]:
        out["lines"].append(
            f"auto {a['auto']} against 50x50 [{a['scene']} {a['size']}x{a['size']} gl {a['shading']}]: "
            f"{a['triangles_auto']} triangles against {a['triangles_50']}, {a['ms_auto']:.2f} against "
            f"{a['ms_50']:.2f} ms, within 2/255 {a['within2_auto']:.2%} against {a['within2_50']:.2%} "
            f"({'equal or better' if a['within2_auto'] >= a['within2_50'] - 1e-4 else 'worse'})")
    cold = cold_render_seconds()
    out["cold_render_s"] = cold
    out["lines"].append(f"cold `shadelab render sphere`: {', '.join(f'{t:.2f}' for t in cold)} s "
                        f"(median {statistics.median(cold):.2f}; goal <= 1.0: "
                        f"{'met' if statistics.median(cold) <= 1.0 else 'missed'})")
    sweep_ms, bare_ms = sweep_against_bare()
    out.update({"sweep_ms_per_frame": sweep_ms, "bare_ms_per_frame": bare_ms, "sweep/bare": sweep_ms / bare_ms})
    out["lines"].append(f"--sweep-angle 0:360:5 to PNG frames: {sweep_ms:.2f} ms/frame against {bare_ms:.2f} bare "
                        f"= {sweep_ms / bare_ms:.2f}x "
                        f"(goal <= 1.3: {'met' if sweep_ms / bare_ms <= 1.3 else 'missed'})")
    return out


def auto_against_chapter(results: list) -> list:
    """--tessellation auto against the chapter's 50x50 in the same run: triangles, ms/frame and
    error against the truth, per scene, size and shading of the gl backend."""
    rows = {}
    for r in results:
        if r["backend"] == "gl" and str(r["tessellation"]) in ("auto", "50"):
            rows[(r["scene"], r["width"], r["shading"], str(r["tessellation"]))] = r
    out = []
    for (scene, size, shading, tess), a in sorted(rows.items()):
        b = rows.get((scene, size, shading, "50"))
        if tess != "auto" or b is None:
            continue
        out.append({"scene": scene, "size": size, "shading": shading, "auto": f"{a['slices']}x{a['stacks']}",
                    "triangles_auto": a["triangles"], "triangles_50": b["triangles"],
                    "ms_auto": a["ms_median"], "ms_50": b["ms_median"],
                    "within2_auto": a["within2"], "within2_50": b["within2"],
                    "err_mean_auto": a["err_mean"], "err_mean_50": b["err_mean"]})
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
    from shadelab.request import parse_sweep
    from shadelab.scene import load_scene

    backend = get_backend("gl", "egl")
    base = load_scene("sphere")
    angles = parse_sweep("0:360:5")
    frames = [build_frame(replace(base, angle=a)) for a in angles]
    backend.render(frames[0])
    bare = []
    for f in frames:                             # the renders alone, frame by frame
        t0 = time.perf_counter()
        backend.render(f)
        bare.append((time.perf_counter() - t0) * 1000.0)
    with tempfile.TemporaryDirectory() as d:
        output = animate.FrameFiles(os.path.join(d, "%03d.png"))
        stats = animate.sweep(base, angles, backend, output, progress=False)
    return stats["ms_per_frame"], statistics.median(bare)

