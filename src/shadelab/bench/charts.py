"""The bench's charts from bench.csv: error against time (one panel per size, the Pareto
front, --tessellation auto marked) and the scaling charts (time against pixels and triangles)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

from shadelab.bench.sweep import read_csv
from shadelab.output import files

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
            f"error against the analytic ray-cast ({'--quick' if info.get('quick') else 'full sweep'}, "
            f"{info.get('date', '')})")


def wrapped(text: str, fig, fontsize: float) -> str:
    """`text` in lines that fit the figure's width at `fontsize` (a character about 0.55 em wide)."""
    return textwrap.fill(text, max(20, int(fig.get_figwidth() * 72 / (0.55 * fontsize))), break_on_hyphens=False)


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
        fig, axes = plt.subplots(1, len(sizes), figsize=(max(6.4, 5.2 * len(sizes)), 5.6), squeeze=False,
                                 layout="constrained")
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
        # the legend names only what this run drew
        ran = {r["backend"] for r in mine}
        drawn = {r["shading"] for r in mine if r["backend"] != "analytic"}
        handles = [Line2D([], [], ls="", marker="o", color=c, label=b) for b, c in COLORS.items()
                   if b != "analytic" and b in ran]
        handles += [Line2D([], [], ls="", marker=m, color="grey", label=s) for s, m in MARKERS.items() if s in drawn]
        if any(r["tessellation"] == "auto" for r in mine):
            handles.append(Line2D([], [], ls="", marker="o", mfc="none", mec="red", label="--tessellation auto"))
        handles.append(Line2D([], [], color="black", label="Pareto front"))
        if "analytic" in ran:
            handles.append(Line2D([], [], color="black", ls=":", label="analytic time"))
        fig.suptitle(f"Speed against accuracy: {scene}", fontsize=11)
        fig.legend(handles=handles, loc="outside right upper", fontsize=7.5, frameon=False)
        fig.supxlabel(wrapped("Each point a backend / shading / tessellation; red rings: --tessellation auto, "
                              f"labelled slices x stacks. {note}", fig, 7), fontsize=7)
        written.append(files.save_figure(fig, d / f"error_vs_time_{scene}.png"))
        plt.close(fig)

    # 2. scaling: time against pixels (tessellation 50, the chapter's) and against triangles (512)
    def reference_shading(r):
        return r["shading"] in ("gouraud", "pbr", "exact")

    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    for what, xlabel, pick, xval in (
            ("pixels", "pixels per frame", lambda r: r["tessellation"] in ("50", "-"),
             lambda r: r["width"] * r["height"]),
            ("triangles", "triangles per frame (sphere, floor, shadow)",
             lambda r: r["width"] == 512 and r["tessellation"] not in ("auto", "-"), lambda r: r["triangles"])):
        fig, axes = plt.subplots(1, len(scenes), figsize=(max(6.4, 5.2 * len(scenes)), 4.8), squeeze=False,
                                 layout="constrained")
        for ax, scene in zip(axes[0], scenes):
            for backend in COLORS:
                pts = sorted((xval(r), r["ms_median"]) for r in rows
                             if r["scene"] == scene and r["backend"] == backend and reference_shading(r) and pick(r))
                if pts and not (what == "triangles" and backend == "analytic"):
                    x, y = zip(*pts)
                    ax.plot(x, y, marker="o", ms=3.5, color=COLORS[backend], label=backend)
            ax.set_xlabel(xlabel)
            ax.set_ylabel("time per frame (ms, median)")
            ax.set_title(f"{scene}, " + ("50x50 sphere" if what == "pixels" else "512x512") +
                         ": Gouraud (pyrender: its PBR)", fontsize=9.5)
            ax.grid(True, which="both", alpha=0.25)
            if ax.lines:
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.legend(fontsize=7.5)
            else:                        # a cut-down run: say what is missing rather than draw empty axes
                ax.text(0.5, 0.5, "no rows for this panel in this run\n(" +
                        ("the chapter's 50x50 sphere" if what == "pixels" else "512x512, fixed tessellations") +
                        " not swept)", ha="center", va="center", transform=ax.transAxes, fontsize=9)
                ax.set_xticks([])
                ax.set_yticks([])
        fig.suptitle(f"Scaling: time against {what}", fontsize=11)
        fig.supxlabel(wrapped(note, fig, 7), fontsize=7)
        written.append(files.save_figure(fig, d / f"scaling_{what}.png"))
        plt.close(fig)
    return written



SERIES_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")


def sensitivity_chart(rows: list[dict], path: Path, note: str = "") -> Path:
    """One panel per kind of change: per reference, the smallest change each series (mode and
    stack) still catches, on a log axis; a dashed line at what the portable mode must catch,
    a hatched bar where the largest change on the ladder still passes, nothing where the change
    cannot show."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from shadelab.bench.sensitivity import LADDERS, MUTATIONS, REQUIRED, UNITS, series

    names = list(dict.fromkeys(series(r) for r in rows))
    refs = list(dict.fromkeys(r["reference"] for r in rows))
    cells = {(r["reference"], r["mutation"], series(r)): r for r in rows}
    fig, axes = plt.subplots(len(MUTATIONS), 1, figsize=(max(9.0, 0.62 * len(refs) + 2), 3.1 * len(MUTATIONS)),
                             squeeze=False)
    w = 0.8 / max(1, len(names))
    for ax, m in zip(axes[:, 0], MUTATIONS):
        top = LADDERS[m][-1] * 2
        for i, s in enumerate(names):
            xs, hs, hatch = [], [], []
            for j, ref in enumerate(refs):
                r = cells.get((ref, m, s))
                if r is None or r.get("note") == "not applicable":
                    continue
                xs.append(j + (i - (len(names) - 1) / 2) * w)
                missed = r["smallest"] is None or r.get("note") == "fails unchanged"
                hs.append(top if missed else r["smallest"])
                hatch.append(missed)
            bars = ax.bar(xs, hs, width=w, color=SERIES_COLORS[i % len(SERIES_COLORS)], label=s)
            for b, h in zip(bars, hatch):
                if h:
                    b.set_hatch("//")
                    b.set_alpha(0.5)
        if m in REQUIRED:
            ax.axhline(REQUIRED[m], color="black", ls="--", lw=1)
            ax.annotate(f"portable must catch {REQUIRED[m]:g}", (0, REQUIRED[m]), xytext=(2, 3),
                        textcoords="offset points", fontsize=7)
        ax.set_yscale("log")
        ax.set_ylim(LADDERS[m][0] / 1.5, top * 1.2)
        ax.set_xticks(range(len(refs)))
        ax.set_xticklabels(refs, rotation=35, ha="right", fontsize=7)
        ax.set_ylabel(f"smallest caught\n({UNITS[m]})", fontsize=8)
        ax.set_title({"light": "light moved by d (along x, y and z)", "shininess": "shininess n lowered by dn",
                      "colour": "sphere colour moved by dc/255", "block": "inverted k x k block at the sphere's "
                      "centre"}[m], fontsize=9.5)
        ax.grid(True, axis="y", which="both", alpha=0.25)
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("Sensitivity: the smallest change each reference test still catches (lower is more sensitive; "
                 "hatched: not caught on the ladder; no bar: the change cannot show there)", fontsize=10.5)
    if note:
        fig.text(0.5, 0.005, note, ha="center", fontsize=7)
    fig.tight_layout(rect=(0, 0.02, 1, 0.97))
    out = files.save_figure(fig, path)
    plt.close(fig)
    return out
