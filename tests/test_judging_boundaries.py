"""The checker's judging rule at its tolerance's boundary, in Python (shadelab.teach.judging) and in
the page's port of it (Lessons.judge, teach/playground/lessons.js), on the same generated cases:
a result exactly atol + rtol |expected| away is close (the rule's <=), one float64 step further is
not; an answer passes only when every sample is close; its first failing input is the smallest."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shadelab.teach import judging
from shadelab.teach import playground as PG

RTOL, ATOL = 2.0 ** -12, 2.0 ** -16      # dyadic, so the bound atol + rtol |b| is exact


def cases() -> list[tuple[list, list, bool, int | None]]:
    """(got, expected, passes, the first failing input): S samples of 2 components each."""
    expected = [[0.0, 0.5], [1.0, -2.0], [0.25, 4.0]]
    bound = [[ATOL + RTOL * abs(v) for v in row] for row in expected]
    at = [[v + b for v, b in zip(row, brow)] for row, brow in zip(expected, bound)]
    over = [row[:] for row in at]
    over[1][1] = float(np.nextafter(expected[1][1] - bound[1][1], -np.inf))   # one step further, below
    minus = [[v - b for v, b in zip(row, brow)] for row, brow in zip(expected, bound)]
    return [(at, expected, True, None), (minus, expected, True, None), (over, expected, False, 1),
            ([[0.0, 0.5], [1.0, -2.0], [0.25, float("nan")]], expected, False, 2),
            ([[0.0, 0.5], [float("inf"), -2.0], [0.25, 4.0]], expected, False, 1),
            ([[0.0, float("-inf")], [1.0, -2.0], [0.25, 4.0]], expected, False, 0)]


@pytest.mark.parametrize("got, expected, passes, first", cases())
def test_close_includes_its_bound(got, expected, passes, first):
    v = judging.judge(got, expected, [], RTOL, ATOL)
    assert (v.passed, v.failed, v.first_index) == (passes, 0 if passes else 1, first)


def test_what_the_checker_compares_with_is_finite():
    """Every expected value and mistake model the checker and the page judge an answer against
    (lesson_data, the samples' and the models' own arrays) is finite: so a NaN or infinite answer
    fails |got - expected| <= atol + rtol |expected| by itself, and close()'s finiteness test
    is redundant today (the read-outs' campaign calls its removal equivalent for this reason)."""
    from shadelab.teach.catalogue import EXERCISES
    from shadelab.teach.lessons import lesson_data

    judged = 0
    for name in EXERCISES:
        d = lesson_data(name)
        if d["samples"] is None:                         # a stage: judged per pixel, not by close()
            continue
        arrays = [d["samples"]["expected"]] + [m["model"] for m in d["mistakes"] if m["model"] is not None]
        assert all(np.isfinite(np.asarray(a, float)).all() for a in arrays), name
        judged += 1
    assert judged >= 6


def test_the_first_failing_input_is_the_smallest():
    expected = [[0.0]] * 5
    got = [[0.0], [1.0], [0.0], [1.0], [1.0]]
    v = judging.judge(got, expected, [], RTOL, ATOL)
    assert (v.passed, v.failed, v.first_index) == (False, 3, 1)


def test_the_default_tolerance_takes_float32_and_refuses_half_a_step():
    """The checker's own tolerance: a GPU's float32 rounding of the right value passes, half an
    8-bit step (0.5/255) off fails, at every size of value the exercises give."""
    expected = np.array([[0.001], [0.05], [0.5], [1.0], [3.0]])
    assert judging.judge(expected.astype(np.float32).astype(float), expected, []).passed
    for i in range(len(expected)):
        got = expected.copy()
        got[i] += 0.5 / 255
        v = judging.judge(got, expected, [])
        assert (v.passed, v.first_index) == (False, i)


@pytest.mark.browser
def test_the_pages_port_gives_the_same_verdicts(browser, page_url):
    page = browser.open(page_url + "?scene=sphere&axes=0", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    runs = [{"got": got, "expected": expected} for got, expected, _, _ in cases()]
    runs.append({"got": [[0.0], [1.0], [0.0], [1.0], [1.0]], "expected": [[0.0]] * 5})
    # json.dumps writes NaN as the JavaScript literal NaN
    out = page.evaluate(f"""({json.dumps(runs)}).map(r => Lessons.judge(
        {{tolerance: {{rtol: {RTOL!r}, atol: {ATOL!r}}}, samples: {{expected: r.expected}}, mistakes: []}}, r.got))""")
    page.close()
    for (_, _, passes, first), r in zip(cases(), out):
        assert (r["passed"], r["failed"], r["first"]) == (passes, 0 if passes else 1, first)
    assert (out[-1]["passed"], out[-1]["failed"], out[-1]["first"]) == (False, 3, 1)
