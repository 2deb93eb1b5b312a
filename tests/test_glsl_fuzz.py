"""A GLSL fuzz of `shadelab exercise check`: random edits of each exercise's real chunk (deleted and
duplicated tokens, swapped operators, huge constants, inserted loops), with fixed seeds, checked
through the sandbox's reusable workers (shadelab.teach.sandbox, two of them, as the class grader
runs one per core). Every case ends within its time limit in a PASS, a FAIL (a limit's among them)
or one error line: never a traceback, a hang, or a worker's own failure."""

from __future__ import annotations

import random
import re
import threading
import time
from collections import Counter
from pathlib import Path

import pytest

from shadelab import shaders
from shadelab.errors import UsageError
from shadelab.teach import catalogue, check, sandbox

pytestmark = [pytest.mark.process, pytest.mark.slow]     # it starts worker processes (sandbox.Worker)

CHUNKS = Path(shaders.glsl_dir()) / "chunks"
CASES_PER_EXERCISE = 50
SEED = 20261222
TIME_LIMIT_S = 2.5
MARGIN_S = 3.0              # the kill, the report of a stopped check, on a loaded machine
WORKERS = 2
TOKEN = re.compile(r"//[^\n]*|/\*.*?\*/|\d+\.\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|\d+(?:[eE][-+]?\d+)?u?|"
                   r"\w+|<<=|>>=|\+\+|--|[-+*/%<>=!&|^]=|&&|\|\||\^\^|<<|>>|\S", re.S)
OPERATORS = ["+", "-", "*", "/", "<", ">", "<=", ">=", "==", "!=", "&&", "||", "=", "+=", "*=", "?", ":", "%", ",", "."]
HUGE = ["1e38", "3.4e38", "1e39", "-1e38", "1e-45", "0.0", "-0.0", "2147483647", "2147483648", "4294967295u",
        "99999999999999999999", "1.0e+300"]
LOOP_COUNTS = [1, 7, 64, 500] * 4 + [2000000000]     # the last runs away in a render: llvmpipe ends a
# loop at 65535 iterations (gallivm/lp_bld_limits.h LP_MAX_TGSI_LOOP_ITERATIONS), a frame's fragments do not
RETURNS = {"float": "0.0", "vec3": "vec3(0.0)", "vec4": "vec4(0.0)"}     # never taken: |sin| <= 1


def tokens(text: str) -> list[tuple[int, int]]:
    """(start, end) of each token outside comments."""
    return [m.span() for m in TOKEN.finditer(text) if not m.group().startswith(("//", "/*"))]


def mutate(text: str, rng: random.Random) -> tuple[str, list[str]]:
    """One to three edits of the text's tokens; the edits in words."""
    done, wanted = [], rng.choice([1, 1, 2, 3])
    while len(done) < wanted:
        spans = tokens(text)
        a, b = spans[rng.randrange(len(spans))]
        word = text[a:b]
        kind = rng.choice(["delete", "duplicate", "operator", "constant", "loop"])
        if kind == "delete":
            text = text[:a] + text[b:]
        elif kind == "duplicate":
            text = text[:b] + " " + word + text[b:]
        elif kind == "operator":
            ops = [(x, y) for x, y in spans if text[x:y] in OPERATORS]
            if not ops:
                continue
            a, b = rng.choice(ops)
            word = text[a:b]
            text = text[:a] + rng.choice([o for o in OPERATORS if o != word]) + text[b:]
        elif kind == "constant":
            numbers = [(x, y) for x, y in spans if text[x].isdigit() or text[x] == "."]
            a, b = rng.choice(numbers) if numbers else (a, b)
            word = text[a:b]
            text = text[:a] + rng.choice(HUGE) + text[b:]
        else:   # a loop at the start of a function body whose result the function then depends on
            bodies = [(m.end(), m.group(1)) for m in re.finditer(r"^(\w+)\s+\w+\s*\([^)]*\)\s*\{\n", text, re.M)]
            if not bodies:
                continue
            (at, returns), n = rng.choice(bodies), rng.choice(LOOP_COUNTS)
            word = f"for {n}"
            loop = (f"    float fz = 0.5;\n    for (int iz = 0; iz < {n}; iz++) fz = sin(fz * 1.0001 + 0.1);\n"
                    f"    if (fz > 2.0) return {RETURNS.get(returns, '')};\n")
            text = text[:at] + loop + text[at:]
        done.append(f"{kind} {word!r}")
    return text, done


def real_chunk(name: str) -> str:
    return (CHUNKS / f"{name}.glsl").read_text()


def cases() -> list[tuple[str, int, str, list]]:
    out = []
    for name in catalogue.EXERCISES:
        rng = random.Random(f"{SEED}:{name}")
        real = real_chunk(name)
        for i in range(CASES_PER_EXERCISE):
            text, edits = mutate(real, rng)
            out.append((name, i, text, edits))
    return out


def run_cases(share: list, folder: Path, results: list) -> None:
    """One worker's share of the cases, in this thread (the worker is made and closed here)."""
    folder.mkdir(parents=True, exist_ok=True)
    with sandbox.Worker(setup=check.OPEN_CONTEXT, env={"LP_NUM_THREADS": "1"}) as w:
        for name, i, text, edits in share:
            (folder / f"{name}.glsl").write_text(text)
            if not w.alive:        # the start of a worker (after a limit) is not the check's time
                w.start()
            t0 = time.monotonic()
            try:
                r = check.check_result(name, folder, time_limit=TIME_LIMIT_S, worker=w)
                kind = "PASS" if r["passed"] else f"FAIL {r['limit']['kind']}" if r["limit"] else \
                    f"FAIL {next(s['name'] for s in r['steps'] if not s['passed'])}"
                detail = r
            except UsageError as e:
                kind, detail = "error", str(e)
            except Exception as e:                     # a worker's own failure: the test fails on it
                kind, detail = "broken", f"{type(e).__name__}: {e}"
            results.append((name, i, edits, kind, time.monotonic() - t0, detail))


def test_every_fuzzed_chunk_ends_in_a_verdict_or_one_error_line_within_its_limit(tmp_path):
    todo = cases()
    assert len(todo) == CASES_PER_EXERCISE * len(catalogue.EXERCISES) >= 300
    results: list = []
    t0 = time.monotonic()
    threads = [threading.Thread(target=run_cases, args=(todo[k::WORKERS], tmp_path / f"w{k}", results))
               for k in range(WORKERS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    seconds = time.monotonic() - t0
    assert len(results) == len(todo)
    broken = [r for r in results if r[3] == "broken"]
    assert broken == [], broken[:3]
    slow = [r[:5] for r in results if r[4] > TIME_LIMIT_S + MARGIN_S]
    assert slow == [], slow
    for name, i, edits, kind, _, detail in results:
        if kind == "error":
            assert "\n" not in detail and detail, (name, i, edits, detail)      # one line
        else:
            assert isinstance(detail["passed"], bool) and detail["steps"], (name, i, edits)
            assert all("\n" not in line for s in detail["steps"] for line in s["lines"]), (name, i, edits)
    seen = Counter(r[3] for r in results)
    # the fuzz reaches every road through the check: a pass, a compile error, wrong samples, wrong pictures
    assert {"PASS", "FAIL compile", "FAIL samples"} <= set(seen), seen
    print(f"\n{len(results)} fuzzed chunks in {seconds:.1f} s on {WORKERS} workers: {dict(seen)}")
