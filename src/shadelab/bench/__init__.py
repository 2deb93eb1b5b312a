"""shadelab bench / chart: speed against accuracy.

    shadelab bench [--quick] [--out DIR]    the sweep (shadelab.bench.sweep) -> DIR/bench.csv,
                                            DIR/machine.json, the headline ratios
                                            (shadelab.bench.headline: DIR/summary.json, stderr)
                                            and the charts (shadelab.bench.charts)
    shadelab bench --meshes [--out DIR]     the mesh rows instead (shadelab.bench.meshes): the
                                            weightings against hard edges (DIR/mesh-creases.csv)
                                            and a 100k-triangle mesh's speed (DIR/mesh-speed.json)
    shadelab bench --sensitivity [--out DIR] [--references A,B] [--stacks here,softpipe]
                                            the smallest change each reference test catches, per
                                            mode (shadelab.bench.sensitivity): DIR/sensitivity.csv,
                                            .json and .png
    shadelab chart [--in DIR]               the charts again from DIR/bench.csv
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from shadelab.bench import charts, headline, sensitivity, sweep
from shadelab.bench.sweep import BACKENDS, SCENES
from shadelab.errors import UsageError
from shadelab.numbers import BENCH_SIZE
from shadelab.output import files

if TYPE_CHECKING:
    import argparse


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

def add_parser(sub: argparse._SubParsersAction) -> None:
    b = sub.add_parser("bench", help="the speed/accuracy sweep: bench.csv and charts")
    b.add_argument("--quick", action="store_true",
                   help="a thinner sweep, about a third of the full sweep's rows: every axis kept but thinned "
                        "(no 2048, fewer tessellations off 512x512, 1024x1024 at 50x50 and auto under Gouraud, "
                        "fewer numpy rows), at least 3 frames and 0.1 s a row, FLIP only for 50x50, auto and "
                        "the truth, fewer frames in the headline's ratios: 1 min 31 s on 2 quiet cores, 3 min 22 s "
                        "on 2 cores shared with other work (2026-12-22)")
    b.add_argument("--out", default="bench", metavar="DIR", help="where bench.csv and the charts go (default bench)")
    b.add_argument("--scenes", type=_names("--scenes", SCENES), default=SCENES, metavar="A,B",
                   help=f"only these scenes (default {','.join(SCENES)})")
    b.add_argument("--backends", type=_names("--backends", BACKENDS), default=BACKENDS, metavar="A,B",
                   help=f"only these backends (default {','.join(BACKENDS)})")
    b.add_argument("--sizes", type=_sizes, default=None, metavar="N,M",
                   help="only these square sizes (default 256,512,1024, and 2048 without --quick)")
    b.add_argument("--no-progress", action="store_true", help="no progress bar")
    b.add_argument("--meshes", action="store_true",
                   help="the mesh rows instead: vertex-normal weightings against hard edges, "
                        "a 100k-triangle mesh's speed")
    b.add_argument("--sensitivity", action="store_true",
                   help="instead of the sweep: the smallest change each reference test still catches, "
                        "exact and portable mode (sensitivity.csv, .json, .png)")
    b.add_argument("--references", type=_references, default=None, metavar="A,B",
                   help="with --sensitivity: only these references (default: all; --scenes filters too)")
    b.add_argument("--stacks", type=_names("--stacks", ("here", *sensitivity.STACKS)), default=("here", "softpipe"),
                   metavar="A,B", help="with --sensitivity: the render stacks (here: exact and portable; "
                                       "softpipe: portable, in a process of its own; default here,softpipe)")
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
    if not sizes or not all(BENCH_SIZE.holds(n) for n in sizes):
        raise UsageError(f"--sizes: each size in {BENCH_SIZE.range}, got {text}")
    return sizes


def _references(text: str) -> tuple:
    from shadelab.qa.references import reference_requests
    return _names("--references", tuple(r["name"] for r in reference_requests()))(text)


def run_sensitivity(args: argparse.Namespace, out: Path) -> int:
    from shadelab.qa import references
    names = [r["name"] for r in references.reference_requests()
             if r["scene"] in args.scenes and (args.references is None or r["name"] in args.references)]
    if not names:
        raise UsageError("--references and --scenes leave no reference to measure")
    t0 = time.perf_counter()
    rows = sensitivity.sensitivity(names, args.stacks, progress=not args.no_progress)
    wall = time.perf_counter() - t0
    files.write_csv(out / "sensitivity.csv", rows, sensitivity.COLUMNS)
    missed = sensitivity.shortfalls(rows)
    env = references.environment()
    files.write_json(out / "sensitivity.json", {
        "ladders": sensitivity.LADDERS, "units": sensitivity.UNITS, "required": sensitivity.REQUIRED,
        "environment": env, "wall_s": round(wall, 1), "rows": rows, "shortfalls": missed})
    chart = charts.sensitivity_chart(rows, out / "sensitivity.png",
                                     f"{env['renderer']}, Mesa {env['mesa_version']}; stacks {', '.join(args.stacks)}; "
                                     f"{time.strftime('%Y-%m-%d', time.gmtime())}")
    for line in sensitivity.table(rows):
        print(f"sensitivity: {line}", file=sys.stderr)
    print(f"sensitivity: {len(rows)} rows in {wall:.0f} s -> {out / 'sensitivity.csv'}, {chart}", file=sys.stderr)
    for r in missed:
        print(f"sensitivity: {r['reference']} {r['mode']} ({r['stack']}) misses {r['mutation']} "
              f"{r['required']:g}: smallest caught {r['smallest']}", file=sys.stderr)
    return 1 if missed else 0


def run_bench(args: argparse.Namespace) -> int:
    if args.sensitivity:
        from shadelab.qa import manifest
        # it measures against the manifest's thresholds: refused before any file where there is none
        manifest.reference_dir("bench --sensitivity")
    out = _out_dir(args.out, create=True)
    if args.meshes:
        return run_mesh_bench(out, args.quick)
    if args.sensitivity:
        return run_sensitivity(args, out)
    rows = sweep.plan(args.quick, args.scenes, args.backends, args.sizes)
    t0 = time.perf_counter()
    info = sweep.machine()
    results = sweep.sweep(rows, progress=not args.no_progress, quick=args.quick)
    info.update({"quick": bool(args.quick), "rows": len(results), "wall_s": round(time.perf_counter() - t0, 1),
                 "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())})
    sweep.write_csv(out / "bench.csv", results)
    files.write_json(out / "machine.json", info)
    print(f"bench: {len(results)} rows in {info['wall_s']:.0f} s -> {out / 'bench.csv'}", file=sys.stderr)
    summary = headline.headline(results, args.scenes, args.backends, args.quick)
    files.write_json(out / "summary.json", summary)
    for line in summary["lines"]:
        print(f"bench: {line}", file=sys.stderr)
    for p in charts.charts(out):
        print(f"bench: chart {p}", file=sys.stderr)
    return 0


def run_mesh_bench(out: Path, quick: bool) -> int:
    from shadelab.bench import meshes as mesh_bench

    rows = mesh_bench.crease_rows()
    files.write_csv(out / "mesh-creases.csv", rows, mesh_bench.CREASE_COLUMNS)
    print(f"bench: mesh-creases -> {out / 'mesh-creases.csv'}", file=sys.stderr)
    print(f"bench: {'mesh':10s} {'rule':18s} {'mean dNL':>9s} {'max dNL':>8s} {'>2/255':>7s} {'max angle':>9s}",
          file=sys.stderr)
    for r in rows:
        print(f"bench: {r['mesh']:10s} {r['label']:18s} {r['mean_dNL']:9.4f} {r['max_dNL']:8.4f} "
              f"{r['share_over_2_255']:7.1%} {r['max_normal_angle_deg']:8.2f}d", file=sys.stderr)
    speed = mesh_bench.speed_rows(frames=5 if quick else 15)
    files.write_json(out / "mesh-speed.json", speed)
    for line in mesh_bench.speed_lines(speed):
        print(f"bench: {line}", file=sys.stderr)
    return 0


def run_chart(args: argparse.Namespace) -> int:
    d = _out_dir(args.in_dir, create=False)
    for p in charts.charts(d):
        print(f"chart: {p}", file=sys.stderr)
    return 0

