"""The atlas's modes: what a mode's run gets (Context) and gives (Result), the registry `@mode`
fills, and the lesson order (the chapter's sections, then the shadow demo, then precision)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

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
