"""The headline figures of the bench, measured side by side in one run: ratios of ms/frame
between backends rendering the same request in alternation, frame by frame (the machine is
shared: what slows one slows the other), in rounds whose spread is reported; the numpy
rasterizer's peak memory in a fresh process; an angle sweep against its bare frames; the cold
start of the command line."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

from shadelab.errors import UsageError

HEADLINE = ("sphere", 512, "50")   # the chapter's first demo, its window, its gluSphere(q, 1, 50, 50)
RATIO_SCENES = ("sphere", "shadow", "specular")
# numpy's memory: 2048x2048, the specular sphere (2.5 units, about 1240 px across) as a
# 1024 x 1024 gluSphere: two million triangles in flight
MEMORY_REQUEST = ("specular", 2048, 1024)


def headline(results: list, scenes: tuple = RATIO_SCENES, backends: tuple = ("gl", "numpy", "legacy"),
             quick: bool = True) -> dict:
    """The bench's headline figures, measured side by side in this run: numpy/gl per scene and shading
    and gl/legacy per scene at 512x512 (the chapter's scenes as they are: axes and marker on),
    numpy's peak memory at 2048x2048 with a 1024x1024 sphere, an angle sweep's ms/frame against
    the bare frames, the cold wall time of `shadelab render sphere`; and from the sweep's rows
    gl against pyrender and --tessellation auto against the chapter's 50x50. A pair whose
    backends are not both in `backends` is left out."""
    scene, size, tess = HEADLINE
    ms = {r["backend"]: r["ms_median"] for r in results
          if r["scene"] == scene and r["width"] == size and str(r["tessellation"]) == tess
          and r["shading"] in ("gouraud", "pbr")}
    out = {"ms_per_frame": ms, "lines": []}
    if "gl" in ms and "pyrender" in ms:
        v = ms["gl"] / ms["pyrender"]
        out["gl/pyrender"] = v
        out["lines"].append(f"gl/pyrender {scene} {size}x{size} {tess}x{tess}, no axes: gl {ms['gl']:.2f} ms / "
                            f"pyrender {ms['pyrender']:.2f} ms per frame = {v:.3f}")
    frames, rounds = (11, 3) if quick else (21, 5)
    scenes = tuple(s for s in RATIO_SCENES if s in scenes)
    if {"numpy", "gl"} <= set(backends):
        out["numpy/gl"] = {}
        for name in scenes:
            for shading in ("gouraud", "phong"):
                r = side_by_side("numpy", "gl", name, shading, frames=frames, rounds=rounds)
                out["numpy/gl"][f"{name} {shading}"] = r
                out["lines"].append(ratio_line("numpy/gl", f"{name} {shading}", r))
    if {"gl", "legacy"} <= set(backends):
        out["gl/legacy"] = {}
        for name in scenes:
            r = side_by_side("gl", "legacy", name, None, frames=3 * frames, rounds=rounds)
            out["gl/legacy"][name] = r
            out["lines"].append(ratio_line("gl/legacy", name, r))
    if "numpy" in backends:
        name, msize, mtess = MEMORY_REQUEST
        m = numpy_peak_memory(name, msize, mtess)
        out["numpy_peak_memory"] = m
        out["lines"].append(f"numpy peak memory {name} {msize}x{msize}, {mtess}x{mtess} sphere: traced "
                            f"{m['traced_peak_mib']:.0f} MiB, peak RSS during the render {m['max_rss_mib']:.0f} MiB "
                            f"(before it {m['max_rss_before_mib']:.0f}), {m['render_s']:.1f} s")
    out["auto_vs_50"] = auto_against_chapter(results)
    for a in out["auto_vs_50"]:
        out["lines"].append(
            f"auto {a['auto']} against 50x50 [{a['scene']} {a['size']}x{a['size']} gl {a['shading']}]: "
            f"{a['triangles_auto']} triangles against {a['triangles_50']}, {a['ms_auto']:.2f} against "
            f"{a['ms_50']:.2f} ms, within 2/255 {a['within2_auto']:.2%} against {a['within2_50']:.2%} "
            f"({'equal or better' if a['within2_auto'] >= a['within2_50'] - 1e-4 else 'worse'})")
    sw = sweep_against_bare(rounds=5 if quick else 9)
    parts = sweep_parts()
    out.update({"sweep_ms_per_frame": sw["sweep_ms"], "bare_ms_per_frame": sw["bare_ms"], "sweep/bare": sw["ratio"],
                "sweep/bare_rounds": sw["rounds"], "sweep_cpu_ms_per_frame": sw["sweep_cpu_ms"],
                "bare_cpu_ms_per_frame": sw["bare_cpu_ms"], "sweep_parts_ms": parts})
    out["lines"].append(f"sweep/bare --sweep-angle 0:360:5 to PNG frames, sphere 512x512 gl: the sweep "
                        f"{sw['sweep_ms']:.2f} ms, the same frames built and rendered with nothing written "
                        f"{sw['bare_ms']:.2f} ms per frame; the sweep's over the bare's = {sw['ratio']:.2f} "
                        f"(the median of {len(sw['rounds'])} rounds' ratios, {min(sw['rounds']):.2f}.."
                        f"{max(sw['rounds']):.2f}); CPU time per frame {sw['sweep_cpu_ms']:.2f} against "
                        f"{sw['bare_cpu_ms']:.2f} ms")
    out["lines"].append(f"  a frame's parts, one at a time: {', '.join(f'{k} {v:.2f}' for k, v in parts.items())} ms "
                        f"(sum / (render + build_frame) = "
                        f"{sum(parts.values()) / (parts['render'] + parts['build_frame']):.2f}: the ratio with no "
                        f"overlap and no free core)")
    cold = cold_render_seconds(5)
    out["cold_render_s"] = cold
    out["cold_render_s_median"] = statistics.median(cold)
    out["lines"].append(f"cold `shadelab render sphere`: {', '.join(f'{t:.2f}' for t in cold)} s "
                        f"(median {statistics.median(cold):.2f})")
    return out


def ratio_line(key: str, what: str, r: dict) -> str:
    a, b = key.split("/")
    return (f"{key} {what} 512x512: {a} {r[a + '_ms']:.2f} ms, {b} {r[b + '_ms']:.2f} ms per frame; "
            f"{a}'s over {b}'s = {r['ratio']:.2f} (the median of {len(r['rounds'])} rounds' ratios, "
            f"{r['spread'][0]:.2f}..{r['spread'][1]:.2f})")


def side_by_side(a: str, b: str, scene: str, shading: str | None, size: int = 512, frames: int = 11,
                 rounds: int = 3) -> dict:
    """Backends a and b on one request (the chapter's scene at size x size, axes and marker on;
    `shading` or the scene's own), frame for frame in alternation after one untimed render each:
    per round the median ms/frame of each and their ratio. Returns the medians over all frames,
    the median of the rounds' ratios and their spread (min, max)."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides

    frame = build_frame(with_overrides(load_scene(scene), width=size, height=size, shading=shading))
    backends = {a: get_backend(a, "egl"), b: get_backend(b, "egl")}
    for backend in backends.values():
        backend.render(frame)                   # programs, buffers, caches
    times = {a: [], b: []}
    ratios = []
    for _ in range(rounds):
        these = {a: [], b: []}
        for _ in range(frames):
            for name, backend in backends.items():
                t0 = time.perf_counter()
                backend.render(frame)
                these[name].append((time.perf_counter() - t0) * 1000.0)
        ratios.append(statistics.median(these[a]) / statistics.median(these[b]))
        for name in times:
            times[name] += these[name]
    return {f"{a}_ms": statistics.median(times[a]), f"{b}_ms": statistics.median(times[b]),
            "ratio": statistics.median(ratios), "spread": [min(ratios), max(ratios)], "rounds": ratios,
            "frames_per_round": frames}


MEMORY_PROBE = r"""
import json, resource, sys, time, tracemalloc
from shadelab.scene import load_scene, with_overrides
from shadelab.frame import build_frame
from shadelab.backends import get_backend


def vm(key):
    # the kernel's figure for this process image, in bytes (VmHWM: peak resident set)
    for line in open("/proc/self/status"):
        if line.startswith(key + ":"):
            return int(line.split()[1]) * 1024


name, size, tess, shading = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
frame = build_frame(with_overrides(load_scene(name), width=size, height=size, slices=tess, stacks=tess,
                                   shading=shading))
backend = get_backend("numpy")
before = vm("VmHWM")                      # the interpreter, NumPy, the scene and its meshes
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")                          # VmHWM from here: the render's own peak
tracemalloc.start()
t0 = time.perf_counter()
backend.render(frame)
seconds = time.perf_counter() - t0
current, peak = tracemalloc.get_traced_memory()
print(json.dumps({"traced_peak": peak, "hwm_before": before, "render_s": seconds, "hwm": vm("VmHWM"),
                  "maxrss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}))
"""


def numpy_peak_memory(scene: str, size: int, tessellation: int, shading: str = "gouraud") -> dict:
    """The numpy backend's peak memory for one render, in a fresh process: tracemalloc's peak of
    the traced allocations during the render (NumPy's arrays included), and the kernel's peak
    resident set (VmHWM) of the render, reset just before it, and of everything before it (the
    interpreter, NumPy, the scene and its meshes). getrusage's ru_maxrss is not used: Linux
    keeps it across exec, so a child reports at least the RSS its parent had."""
    r = subprocess.run([sys.executable, "-c", MEMORY_PROBE, scene, str(size), str(tessellation), shading],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise UsageError(f"bench: the numpy memory probe failed: {r.stderr.strip().splitlines()[-1:]}")
    m = json.loads(r.stdout)
    mib = 2.0 ** 20
    return {"scene": scene, "size": size, "tessellation": tessellation, "shading": shading,
            "traced_peak_mib": m["traced_peak"] / mib, "max_rss_mib": m["hwm"] / mib,
            "max_rss_before_mib": m["hwm_before"] / mib, "ru_maxrss_mib": m["maxrss"] / mib,
            "render_s": m["render_s"]}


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
    """Wall time of `python -m shadelab render sphere` in fresh processes, with the interpreter's
    bytecode cache kept as an installation keeps it (the first run may still compile)."""
    times = []
    with tempfile.TemporaryDirectory() as d:
        env = dict(os.environ)
        env.pop("PYOPENGL_PLATFORM", None)
        env.pop("PYTHONDONTWRITEBYTECODE", None)      # as installed: compiled modules are kept
        for _ in range(runs):
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "shadelab", "render", "sphere", "-o", os.path.join(d, "s.png")],
                               capture_output=True, env=env)
            times.append(time.perf_counter() - t0)
            if r.returncode != 0:
                raise UsageError(f"bench: shadelab render sphere failed: {r.stderr.decode().strip()}")
    return times


def sweep_against_bare(rounds: int = 3) -> dict:
    """A 72-frame angle sweep (the sphere scene at 512x512 on the gl backend, in this process)
    written as PNG frames by shadelab.output.animate.sweep, against the same frames built and
    rendered with nothing written, in alternation round by round, each first in every other
    round (the machine is shared: what slows one slows the other). Per round each one's wall
    time and CPU time (every thread of this process) per frame; returns their medians, the
    median of the rounds' ratios and the ratios themselves."""

    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.output import animate
    from shadelab.request.flags import parse_sweep
    from shadelab.scene import load_scene

    backend = get_backend("gl", "egl")
    base = load_scene("sphere")
    angles = parse_sweep("0:360:5")
    backend.render(build_frame(base))            # the program and buffers

    def timed(run, *args):
        c0, t0 = os.times(), time.perf_counter()
        run(*args)
        wall, c1 = time.perf_counter() - t0, os.times()
        cpu = c1.user + c1.system - c0.user - c0.system
        return 1000.0 * wall / len(angles), 1000.0 * cpu / len(angles)

    def bare():
        for a in angles:
            backend.render(build_frame(replace(base, angle=a)))

    def to_frames(folder):
        output = animate.FrameFiles(os.path.join(folder, "%03d.png"))
        animate.sweep(base, angles, backend, output, progress=False)

    sweeps, bares, ratios = [], [], []
    for k in range(rounds):
        with tempfile.TemporaryDirectory() as d:
            if k % 2:                            # which goes first alternates too
                s, b = timed(to_frames, d), timed(bare)
            else:
                b, s = timed(bare), timed(to_frames, d)
        bares.append(b)
        sweeps.append(s)
        ratios.append(s[0] / b[0])
    return {"sweep_ms": statistics.median(s[0] for s in sweeps), "bare_ms": statistics.median(b[0] for b in bares),
            "sweep_cpu_ms": statistics.median(s[1] for s in sweeps),
            "bare_cpu_ms": statistics.median(b[1] for b in bares),
            "ratio": statistics.median(ratios), "rounds": ratios}


def sweep_parts() -> dict:
    """What one frame of the sweep costs, part by part, one at a time in this thread (median
    ms): the render, build_frame for the next angle, the PNG file's bytes, its atomic write.
    Their sum against the render and build_frame is the sweep/bare with no overlap."""

    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.output import animate, files
    from shadelab.scene import load_scene

    backend = get_backend("gl", "egl")
    base = load_scene("sphere")
    frame = build_frame(base)
    image = backend.render(frame)
    data = animate.png_rgb8(image.to_uint8())
    parts = {}
    with tempfile.TemporaryDirectory() as d:
        def write(k):
            with files.atomic(os.path.join(d, f"{k:03d}.png")) as tmp:
                tmp.write_bytes(data)
        for name, fn in (("render", lambda k: backend.render(frame)),
                         ("build_frame", lambda k: build_frame(replace(base, angle=5.0 * k))),
                         ("png_bytes", lambda k: animate.png_rgb8(image.to_uint8())),
                         ("atomic_write", write)):
            ts = []
            for k in range(40):
                t0 = time.perf_counter()
                fn(k)
                ts.append((time.perf_counter() - t0) * 1000.0)
            parts[name] = statistics.median(ts)
    return parts
