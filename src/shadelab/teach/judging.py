"""The one rule that judges a function's results on its sampled inputs, and names the mistake.

`shadelab exercise check` runs it on the harness's output (shadelab.teach.steps) and the
playground's lessons run it in JavaScript on the data of shadelab.teach.lessons, whose
lesson_data docstring states it for a port; lessons.judge_data runs this function on those lists.

    close(a, b) at i  <=>  for every component c: a[i][c] is finite and
                           |a[i][c] - b[i][c]| <= atol + rtol * |b[i][c]|
    ok[i] = close(got, expected) at i; the answer passes when ok[i] for every i; else the
    first failing input is the smallest i with not ok[i], and the answer gets each mistake m,
    in order, for which
      m's model is given and close(got, model) at every i, or
      m's model is not given and m explains every i with not ok[i]
    (the inputs where GLSL leaves a result undefined, pow(0, 0), are what such a mistake
    explains). An answer that is wrong in another way too gets no mistake: a wrong diagnosis
    misleads more than none.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

RTOL, ATOL = 2e-4, 2e-5     # float32 on the GPU against float64: far inside one 8-bit step


@dataclass
class Verdict:
    passed: bool
    count: int
    failed: int
    first_index: int | None = None    # the index of the first failing input
    mistakes: list = field(default_factory=list)   # the ids of the mistakes the results equal
    first: str = ""                   # the first failing input, in words (the command's)
    hints: list = field(default_factory=list)      # the mistakes' hints (the command's)


def close(got, expected, rtol: float = RTOL, atol: float = ATOL) -> np.ndarray:
    """(S,) per sample: every component finite and within tolerance of the expected value."""
    got = np.asarray(got, np.float64)
    expected = np.asarray(expected, np.float64)
    got, expected = got.reshape(len(got), -1), expected.reshape(len(expected), -1)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(got) & (np.abs(got - expected) <= atol + rtol * np.abs(expected))
    return ok.all(axis=1)


def judge(got, expected, mistakes: Iterable, rtol: float = RTOL, atol: float = ATOL) -> Verdict:
    """The rule on `got` and `expected`, (S, k) or S lists of k floats; mistakes: (id, model,
    explains) each, model (S, k) values or None, explains S bools (with model None)."""
    ok = close(got, expected, rtol, atol)
    verdict = Verdict(bool(ok.all()), len(ok), int((~ok).sum()))
    if verdict.passed:
        return verdict
    verdict.first_index = int(np.flatnonzero(~ok)[0])
    for mistake_id, model, explains in mistakes:
        if model is not None:
            hinted = bool(close(got, model, rtol, atol).all())
        else:
            hinted = bool(np.asarray(explains, bool)[~ok].all())
        if hinted:
            verdict.mistakes.append(mistake_id)
    return verdict
