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
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shadelab.errors import UsageError
from shadelab.numbers import STEP as STEP  # atlas.common reads it here
from shadelab.output import files

TOLERANCE = 2.0                # 1/255 steps: the chapter's pictures are 8-bit
QUICK_SIZE = 128
FULL_SIZE = 256


@dataclass
class Context:
    """What a mode's run gets: the size to render at, quick or full, where its files go."""
    quick: bool
    out: Path

    @property
    def size(self) -> int:
        return QUICK_SIZE if self.quick else FULL_SIZE

    def pick(self, full: list, quick: list) -> list:
        return quick if self.quick else full


@dataclass
class Result:
    """A mode's measurement. `measured` and `predicted` run along `values`; `pictures` maps a
    label (truth, method, diff, fixed) to an (H, W, 3) uint8 image at the worst value; `series`
    adds lines to the chart ({label: [figure per value]}); `ms` is ms/frame per value and
    method where a fix costs time."""
    values: list
    measured: list
    predicted: list | None = None
    worst: dict = field(default_factory=dict)
    pictures: dict = field(default_factory=dict)
    fix_measured: list | None = None
    series: dict = field(default_factory=dict)
    ms: dict = field(default_factory=dict)
    notes: str = ""
    said: str = ""                 # the worst case's figures in words, with their units
    scene: object = None           # the Scene of the method's picture (its command and worst.toml)
    backend: str = "gl"            # ... and the backend it was rendered with
    units: dict = field(default_factory=dict)   # {series label: unit} where a series is not in `unit`
    play: object = None            # where no render flag draws the picture: the Scene to open in the playground
    play_note: str = ""            # ... and what to do there to see it


@dataclass(frozen=True)
class Mode:
    id: str
    title: str
    equation: str                  # the chapter's section the failing equation comes from
    parameter: str
    metric: str
    unit: str
    threshold: float | None        # the bound the metric is judged by (2/255 steps, half a pixel, ...)
    test: str                      # the pytest that guards it
    fix: str | None
    run: Callable[[Context], Result]
    log_x: bool = False
    lesson: str = ""               # one sentence, in plain words, of what the pictures show
    formula: str = ""              # the prediction's formula (TeX subset of shadelab.teach.mathml)


MODES: dict[str, Mode] = {}


def mode(id: str, title: str, equation: str, parameter: str, metric: str, unit: str,
         threshold: float | None, fix: str | None = None, log_x: bool = False, lesson: str = "",
         formula: str = "") -> Callable:
    """Register a mode's run function under `id` (its test: tests/test_atlas.py::test_<id>)."""
    def register(fn: Callable[[Context], Result]) -> Callable[[Context], Result]:
        test = f"tests/test_atlas.py::test_{id.replace('-', '_')}"
        MODES[id] = Mode(id, title, equation, parameter, metric, unit, threshold, test, fix, fn, log_x,
                         lesson, formula)
        return fn
    return register


# The lesson order: the chapter's sections, then the shadow demo, then precision.
CHAPTERS = (
    ("5.1", "5.1 Diffuse and ambient light, the distance factor", ("distance-factor",)),
    ("5.2", "5.2 The highlight", ("phong-vs-blinn", "shininess-zero", "dark-side-highlight")),
    ("5.3", "5.3 Gouraud shading", ("gouraud-highlight", "mach-bands", "screen-linear-interpolation",
                                    "mesh-creases", "sphere-poles", "outline-tessellation")),
    ("5.4", "5.4 Phong shading", ("unnormalised-normals",)),
    ("shadow", "The shadow demo: the planar projected shadow", (
        "shadow-light-height", "shadow-off-floor", "shadow-z-fighting", "shadow-double-blend", "shadow-below-plane",
        "shadow-colour")),
    ("precision", "Precision: the numbers themselves", ("rounding-ties", "depth-precision")),
)
ORDER = tuple(m for _, _, ids in CHAPTERS for m in ids)


def chapter_of(mode_id: str) -> tuple[str, str]:
    """(key, heading) of the part of the lesson a mode belongs to."""
    return next((key, title) for key, title, ids in CHAPTERS if mode_id in ids)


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
    import os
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
