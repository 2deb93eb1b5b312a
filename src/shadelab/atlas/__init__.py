"""shadelab atlas: where the chapter's methods fail, by how much, and what fixes them.

    shadelab atlas [MODE ...] [--list] [--quick] [--out DIR]

Each mode sweeps one parameter over the chapter's scenes and measures one figure against the
analytic truth or an invariant, beside the closed-form prediction where one exists. The modes
live in family modules (shading.py, geometry.py, shadows.py, precision.py, meshes.py), each
registered with `@mode`; `run_atlas` runs them and writes

    DIR/atlas.json   {"machine": {...}, "modes": [one entry per mode, see Entry.to_json]}
    DIR/atlas.csv    one row per mode and parameter value
    DIR/MODE/        the pictures (truth | method | where they differ, at the worst value, and the
                     fixed version where there is a fix), chart.png, and worst.toml (the scene of
                     the method's picture)
    DIR/index.html   one card per mode, in the chapter's order (shadelab.atlas.page)
    DIR/playground.html   the playground, which the cards link to at their setups

Every mode has a test in tests/test_atlas.py that checks the measured figure against its
prediction or stated bound, so the atlas checks itself.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from shadelab.atlas.modes import MODES, ORDER, QUICK_SIZE, Context, Mode, chapter_of
from shadelab.errors import UsageError
from shadelab.output import files


def _load_modes() -> None:
    from shadelab.atlas import geometry, meshes, precision, shading, shadows  # noqa: F401  (registers)
    known = {m: MODES[m] for m in ORDER if m in MODES}
    rest = {k: v for k, v in MODES.items() if k not in known}
    MODES.clear()
    MODES.update(known)
    MODES.update(rest)                  # a mode missing from ORDER goes last (tests/test_atlas.py fails it)


# ------------------------------------------------------------------------------ running

def _finite(v):
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    return v


def run_mode(m: Mode, quick: bool, out: Path) -> dict:
    """Run one mode, write its pictures and chart under out/ID/, return its atlas.json entry."""
    from shadelab.atlas import page

    d = out / m.id
    d.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    r = m.run(Context(quick, d))
    seconds = time.perf_counter() - t0
    pictures, captions = [], {}
    for label, px in r.pictures.items():
        files.AtomicOutput(d / f"{label}.png").commit(np.ascontiguousarray(px[..., :3]))
        pictures.append(f"{m.id}/{label}.png")
        captions[f"{m.id}/{label}.png"] = getattr(r.pictures, "captions", {}).get(label, label)
    chart = page.chart(m, r, d / "chart.png")
    reproduce = page.reproduce(r, m.id, d)
    return _finite({
        "id": m.id, "title": m.title, "equation": m.equation, "parameter": m.parameter,
        "values": r.values, "metric": m.metric, "unit": m.unit, "measured": r.measured,
        "predicted": r.predicted, "threshold": m.threshold, "worst": r.worst, "pictures": pictures,
        "chart": str(chart.relative_to(out)), "test": m.test, "fix": m.fix, "fix_measured": r.fix_measured,
        "series": r.series, "ms_per_frame": r.ms, "notes": r.notes, "seconds": round(seconds, 2),
        "captions": captions, "lesson": m.lesson, "formula": m.formula, "said": r.said, "units": r.units,
        "chapter": chapter_of(m.id)[0] if m.id in ORDER else "", **reproduce,
    })


def run_atlas(ids: list[str], quick: bool, out: Path, progress: bool) -> dict:
    from tqdm import tqdm

    from shadelab.atlas import page
    from shadelab.qa.references import environment

    out.mkdir(parents=True, exist_ok=True)
    entries = []
    bar = tqdm(ids, desc="atlas", unit="mode", file=sys.stderr, disable=not progress, dynamic_ncols=True)
    t0 = time.perf_counter()
    for mid in bar:
        bar.set_postfix_str(mid)
        entries.append(run_mode(MODES[mid], quick, out))
    machine = {**environment(), "cores": os.cpu_count(), "quick": quick,
               "wall_s": round(time.perf_counter() - t0, 1),
               "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())}
    atlas = {"machine": machine, "modes": entries}
    files.write_json(out / "atlas.json", atlas)
    rows = []
    for e in entries:
        for k, v in enumerate(e["values"]):
            rows.append({"id": e["id"], "parameter": e["parameter"], "value": v,
                         "measured": e["measured"][k], "unit": e["unit"],
                         "predicted": e["predicted"][k] if e["predicted"] else "",
                         "fix_measured": e["fix_measured"][k] if e["fix_measured"] else "",
                         "threshold": e["threshold"] if e["threshold"] is not None else ""})
    files.write_csv(out / "atlas.csv", rows, ("id", "parameter", "value", "measured", "predicted",
                                               "fix_measured", "threshold", "unit"))
    from shadelab.teach import playground
    playground.write(out / "playground.html")          # the cards' links open it at their setups
    page.write_index(atlas, out / "index.html")
    return atlas


# ------------------------------------------------------------------------------ the command

def add_parser(sub: argparse._SubParsersAction) -> None:
    a = sub.add_parser("atlas", help="the failure-mode atlas: where the chapter's methods break, and the fixes")
    a.add_argument("modes", nargs="*", metavar="MODE", help="only these modes (default: all; --list names them)")
    a.add_argument("--list", action="store_true", help="print the modes' ids and titles, one a line")
    a.add_argument("--quick", action="store_true", help=f"{QUICK_SIZE}x{QUICK_SIZE} and fewer values (minutes)")
    a.add_argument("--out", default="atlas", metavar="DIR", help="where atlas.json, atlas.csv, the pictures, "
                                                                 "the charts and index.html go (default atlas)")
    a.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    _load_modes()
    if args.list:
        for m in MODES.values():
            print(f"{m.id:30s} {m.title}")
        return 0
    unknown = [m for m in args.modes if m not in MODES]
    if unknown:
        raise UsageError(f"unknown atlas mode {', '.join(unknown)} (shadelab atlas --list names them)")
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UsageError(f"cannot create {args.out}: {e.strerror or e}") from None
    atlas = run_atlas(args.modes or list(MODES), args.quick, out, progress=sys.stderr.isatty())
    print(f"atlas: {len(atlas['modes'])} modes in {atlas['machine']['wall_s']:.0f} s -> {out / 'index.html'}",
          file=sys.stderr)
    return 0
