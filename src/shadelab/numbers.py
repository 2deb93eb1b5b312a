"""Numbers and their ranges, each described once: whether it is whole or real, its range with
open or closed ends, and the float32 checks every number that reaches GL passes. The TOML
reader (shadelab.scene), the render flags (shadelab.request.flags), compare's, check's and bench's
options all read these descriptions, so a range is fixed in one place for every road.

Each road keeps its own way of saying where a number came from: a scene file's value is
`FILE: table.key must be ...`, a flag's `--flag: must be ...`.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass

from shadelab.errors import UsageError

FLOAT32_MAX = struct.unpack("<f", struct.pack("<I", 0x7F7FFFFF))[0]   # 3.4e38, the largest finite float32
FLOAT32_TINY = 2.0 ** -126      # the smallest normal float32: smaller magnitudes are flushed to 0 on the GPU
# Positions, sizes and directions: at most MAX_COORDINATE in magnitude, so that a difference of
# two of them squared and summed over x, y, z (a distance, a normalisation) stays finite in float32
# (3 x (2e18)^2 = 1.2e37 < 3.4e38)
MAX_COORDINATE = 1e18
MAX_SIZE = 8192          # largest width or height (llvmpipe's renderbuffer limit is 16384)
MAX_TESSELLATION = 1024  # slices or stacks
MAX_POLYGON_OFFSET = 1e4  # |factor| and |units| of glPolygonOffset
STEP = 1.0 / 255.0        # one step of an 8-bit channel: the unit of every image tolerance


def float32(x: float) -> float:
    """x as GL takes it, rounded to float32 (inf beyond FLOAT32_MAX)."""
    if abs(x) > FLOAT32_MAX:
        return math.copysign(math.inf, x)
    return struct.unpack("f", struct.pack("f", x))[0]


def float32_problem(x: float) -> str | None:
    """What float32 does to x when it is no longer x's number: "does not fit in float32", or "is a
    subnormal number in float32" (llvmpipe flushes those to 0 in its shaders, fixed-function GL
    keeps them); None otherwise."""
    x32 = abs(float32(x))
    if not math.isfinite(x32):
        return "does not fit in float32"
    if 0 < x32 < FLOAT32_TINY:
        return "is a subnormal number in float32"
    return None


@dataclass(frozen=True)
class Number:
    """One kind of number: whole or real, its range and which ends are open; `coordinate`: a
    position or size, at most MAX_COORDINATE in magnitude in float32; `unit`: what a whole
    number counts, for its flag's message."""
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False
    hi_open: bool = False
    whole: bool = False
    coordinate: bool = False
    unit: str = ""

    @property
    def range(self) -> str:
        """The range as written in messages: [lo, hi], ( or ) for an open end."""
        lo, hi = (str(self.lo), str(self.hi)) if self.whole else (f"{self.lo:g}", f"{self.hi:g}")
        return f"{'(' if self.lo_open else '['}{lo}, {hi}{')' if self.hi_open else ']'}"

    @property
    def positive(self) -> bool:
        """Greater than 0: a value float32 rounds to 0 is refused."""
        return self.lo == 0 and self.lo_open

    def holds(self, v: float) -> bool:
        return self.lo <= v <= self.hi and not (self.lo_open and v == self.lo) and not (self.hi_open and v == self.hi)

    def problem(self, v: float) -> str | None:
        """"must be finite", "must be in RANGE", or None for a number this description takes."""
        if not math.isfinite(v):
            return "must be finite"
        return None if self.holds(v) else f"must be in {self.range}"

    def read(self, v: object, what: str) -> float | int:
        """A value read from a scene file (tomllib's int, float or other), checked."""
        if isinstance(v, bool) or not isinstance(v, int if self.whole else (int, float)):
            raise UsageError(f"{what} must be {'an integer' if self.whole else 'a number'}, got {v!r}")
        v = v if self.whole else float(v)
        self.refuse(v, what)
        return v

    def refuse(self, v: float, what: str) -> None:
        """UsageError when v is outside this description (a value that is already a number)."""
        p = self.problem(v)
        if p:
            raise UsageError(f"{what} {p}, got {v if self.whole else format(v, 'g')}")

    def parse(self, text: str, flag: str) -> float | int:
        """A flag's text, checked."""
        try:
            v = int(text) if self.whole else float(text)
        except ValueError:
            kind = f"a whole number{' of ' + self.unit if self.unit else ''}, got" if self.whole else "malformed number"
            raise UsageError(f"{flag}: {kind} {text!r}") from None
        p = self.problem(v)
        if p:
            raise UsageError(f"{flag}: {p}, got {text}")
        return v

    def flag(self, flag: str) -> Callable[[str], float | int]:
        """The argparse type of a flag that takes this number."""
        return lambda text: self.parse(text, flag)


@dataclass(frozen=True)
class Vector:
    """A list of numbers of one description (a colour, a position), of one of `lengths`."""
    number: Number
    lengths: tuple = (3,)

    def read(self, v: object, what: str) -> tuple:
        """A list read from a scene file, checked."""
        if not isinstance(v, (list, tuple)) or len(v) not in self.lengths:
            raise UsageError(f"{what} must be a list of {' or '.join(map(str, self.lengths))} numbers, got {v!r}")
        return tuple(self.number.read(x, what) for x in v)

    def parse(self, text: str, flag: str) -> tuple:
        """A flag's comma-separated numbers, each finite (its range is the flag's to say: it names
        the parts)."""
        parts = text.split(",")
        if len(parts) not in self.lengths:
            raise UsageError(f"{flag} takes {' or '.join(map(str, self.lengths))} comma-separated numbers, "
                             f"got {text!r}")
        try:
            values = tuple(float(p) for p in parts)
        except ValueError:
            raise UsageError(f"{flag}: malformed number in {text!r}") from None
        if not all(math.isfinite(v) for v in values):
            raise UsageError(f"{flag}: numbers must be finite, got {text!r}")
        return values


# --------------------------------------------------------------- the numbers of a scene

REAL = Number()
COORDINATE = Number(coordinate=True)                     # a position or a direction
LENGTH = Number(0, lo_open=True, coordinate=True)        # a radius, a size in world units
POSITIVE = Number(0, lo_open=True)                       # near and far
NON_NEGATIVE = Number(0)
UNIT = Number(0, 1)                                      # a colour component, a share
FOVY = Number(0, 180, lo_open=True, hi_open=True)        # gluPerspective's cot(fovy / 2) is 0 at 180
SHININESS = Number(0, 128)                               # GL_SHININESS (OpenGL 2.1 section 2.14.1)
CREASE = Number(0, 180)                                  # degrees
SCALE = Number(0, lo_open=True, coordinate=True)
POLYGON_OFFSET = Number(-MAX_POLYGON_OFFSET, MAX_POLYGON_OFFSET)
SIZE = Number(1, MAX_SIZE, whole=True)                   # width or height in pixels
SLICES = Number(3, MAX_TESSELLATION, whole=True)
STACKS = Number(2, MAX_TESSELLATION, whole=True)
FLOOR_SUBDIVISIONS = Number(1, 256, whole=True)

# ------------------------------------------------------------- the numbers of the options

PERCENT = Number(0, 100)
STEPS = Number(0, 255)                                   # a difference in 1/255 steps
EDGE_PIXELS = Number(0, 16, whole=True, unit="pixels")   # compare --edges
FRAMES = Number(1, 100000, whole=True, unit="frames")    # render --time
SWEEP_FRAMES = Number(1, 10000, whole=True)              # render --sweep-angle
BENCH_SIZE = Number(16, MAX_SIZE, whole=True)            # bench --sizes
