"""One description per number (shadelab.numbers): every road that makes a Scene (a scene file,
the flags, with_overrides) refuses the same values with the same words."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shadelab import numbers
from shadelab.errors import UsageError
from shadelab.scene import NUMBERS, PATHS, load_scene, scene_from_dict, with_overrides


def test_range_text_and_open_ends():
    assert numbers.FOVY.range == "(0, 180)" and not numbers.FOVY.holds(0) and not numbers.FOVY.holds(180)
    assert numbers.FOVY.holds(90)
    assert numbers.SHININESS.range == "[0, 128]" and numbers.SHININESS.holds(0) and numbers.SHININESS.holds(128)
    assert numbers.POSITIVE.range == "(0, inf]" and numbers.POSITIVE.positive and not numbers.NON_NEGATIVE.positive
    assert numbers.SLICES.range == "[3, 1024]" and numbers.POLYGON_OFFSET.range == "[-10000, 10000]"
    assert numbers.FOVY.problem(math.nan) == "must be finite" and numbers.FOVY.problem(180) == "must be in (0, 180)"


def test_float32_constants_are_numpys():
    assert numbers.FLOAT32_MAX == float(np.finfo(np.float32).max)
    assert numbers.FLOAT32_TINY == float(np.finfo(np.float32).tiny)
    for x in (1.0, 0.1, 1e-39, 3.4e38, -2.5e-45, 7.0e30):
        assert numbers.float32(x) == float(np.float32(x))
    assert numbers.float32_problem(1e39) == "does not fit in float32"
    assert numbers.float32_problem(1e-40) == "is a subnormal number in float32"
    assert numbers.float32_problem(1e-50) is None and numbers.float32_problem(0.5) is None      # 1e-50 is 0 in float32


def test_the_flag_road_reads_the_same_description():
    assert numbers.SHININESS.parse("128", "--shininess") == 128.0
    with pytest.raises(UsageError, match=r"^--shininess: must be in \[0, 128\], got 129$"):
        numbers.SHININESS.parse("129", "--shininess")
    with pytest.raises(UsageError, match=r"^--x: malformed number 'a'$"):
        numbers.REAL.parse("a", "--x")
    with pytest.raises(UsageError, match=r"^--edges: a whole number of pixels, got '1.5'$"):
        numbers.EDGE_PIXELS.parse("1.5", "--edges")


def _outside(number: numbers.Number) -> float:
    """A value outside the description's range, a whole float32 number (not 0: float32 has its own words)."""
    return number.hi + 1 if math.isfinite(number.hi) else number.lo - 1


@pytest.mark.parametrize("field", [f for f, x in NUMBERS.items() if math.isfinite(x.lo) or math.isfinite(x.hi)])
def test_a_scene_file_and_an_override_refuse_the_same_value_alike(field):
    """A range fixed once reaches both roads: with_overrides says what the scene file's reader
    says, without the file's name."""
    number = NUMBERS[field]
    bad = _outside(number)
    base = load_scene("shadow")
    current = getattr(base, field)
    value = (bad,) + current[1:] if isinstance(current, tuple) else bad
    with pytest.raises(UsageError) as override:
        with_overrides(base, **{field: value})
    shown = bad if number.whole else format(bad, "g")
    assert str(override.value) == f"{PATHS[field]} must be in {number.range}, got {shown}"
    if PATHS[field] == "output.size":
        return                                           # the file gives width and height as one pair
    table, key = PATHS[field].split(".")
    doc = {table: {key: list(value) if isinstance(value, tuple) else value}}
    with pytest.raises(UsageError) as read:
        scene_from_dict(doc, "x.toml")
    assert str(read.value) == f"x.toml: {override.value}"
