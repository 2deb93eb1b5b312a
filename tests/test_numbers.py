"""One description per number (shadelab.numbers): every road that makes a Scene (a scene file,
the flags, with_overrides) refuses the same values with the same words."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shadelab import numbers as N
from shadelab.errors import UsageError
from shadelab.scene import NUMBERS, PATHS, load_scene, scene_from_dict, with_overrides


def test_range_text_and_open_ends():
    assert N.FOVY.range == "(0, 180)" and not N.FOVY.holds(0) and not N.FOVY.holds(180) and N.FOVY.holds(90)
    assert N.SHININESS.range == "[0, 128]" and N.SHININESS.holds(0) and N.SHININESS.holds(128)
    assert N.POSITIVE.range == "(0, inf]" and N.POSITIVE.positive and not N.NON_NEGATIVE.positive
    assert N.SLICES.range == "[3, 1024]" and N.POLYGON_OFFSET.range == "[-10000, 10000]"
    assert N.FOVY.problem(math.nan) == "must be finite" and N.FOVY.problem(180) == "must be in (0, 180)"


def test_float32_constants_are_numpys():
    assert N.FLOAT32_MAX == float(np.finfo(np.float32).max)
    assert N.FLOAT32_TINY == float(np.finfo(np.float32).tiny)
    for x in (1.0, 0.1, 1e-39, 3.4e38, -2.5e-45, 7.0e30):
        assert N.float32(x) == float(np.float32(x))
    assert N.float32_problem(1e39) == "does not fit in float32"
    assert N.float32_problem(1e-40) == "is a subnormal number in float32"
    assert N.float32_problem(1e-50) is None and N.float32_problem(0.5) is None      # 1e-50 is 0 in float32


def test_the_flag_road_reads_the_same_description():
    assert N.SHININESS.parse("128", "--shininess") == 128.0
    with pytest.raises(UsageError, match=r"^--shininess: must be in \[0, 128\], got 129$"):
        N.SHININESS.parse("129", "--shininess")
    with pytest.raises(UsageError, match=r"^--x: malformed number 'a'$"):
        N.REAL.parse("a", "--x")
    with pytest.raises(UsageError, match=r"^--edges: a whole number of pixels, got '1.5'$"):
        N.EDGE_PIXELS.parse("1.5", "--edges")


def _outside(n: N.Number) -> float:
    """A value outside the description's range, a whole float32 number (not 0: float32 has its own words)."""
    return n.hi + 1 if math.isfinite(n.hi) else n.lo - 1


@pytest.mark.parametrize("field", [f for f, n in NUMBERS.items() if math.isfinite(n.lo) or math.isfinite(n.hi)])
def test_a_scene_file_and_an_override_refuse_the_same_value_alike(field):
    """A range fixed once reaches both roads: with_overrides says what the scene file's reader
    says, without the file's name."""
    n = NUMBERS[field]
    bad = _outside(n)
    base = load_scene("shadow")
    current = getattr(base, field)
    value = (bad,) + current[1:] if isinstance(current, tuple) else bad
    with pytest.raises(UsageError) as override:
        with_overrides(base, **{field: value})
    assert str(override.value) == f"{PATHS[field]} must be in {n.range}, got {bad if n.whole else format(bad, 'g')}"
    if PATHS[field] == "output.size":
        return                                           # the file gives width and height as one pair
    table, key = PATHS[field].split(".")
    doc = {table: {key: list(value) if isinstance(value, tuple) else value}}
    with pytest.raises(UsageError) as read:
        scene_from_dict(doc, "x.toml")
    assert str(read.value) == f"x.toml: {override.value}"
