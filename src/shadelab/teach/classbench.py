"""The class benchmark: a class generated, graded by `shadelab exercise grade`, every row checked.

    python -m shadelab.teach.classbench [--students 200] [-o OUT] [--jobs N] [--time-limit S] [--variants]
    (scripts/bench-class runs it)

Each student gets one answer per exercise, taken in turn from that exercise's catalogue
(shadelab.teach.answers): the chapter's chunk, its rewrites, each known mistake, a wrong answer
no mistake explains, a compile error and a GLSL ES error. Every LOOP_EVERY-th student (one, in a
smaller class) writes a loop that never ends for the first exercise of answers.LOOPS. Half the
students use `exercise start`'s layout (STUDENT/exercises/NAME.glsl), half a cloned
repository's (STUDENT/NAME.glsl with .git/).
The grade's every row is compared with what was generated (its status and mistake ids), the
function exercises judged on hidden inputs too (HIDDEN_SEED), and with --variants each student on
their own variant; it prints the checks, the wall time and the checks per second, and exits 1 on
any row that differs.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

from shadelab.teach import answers, grade
from shadelab.teach.catalogue import EXERCISES, exercise
from shadelab.teach.check import DEFAULT_TIME_LIMIT_S
from shadelab.teach.stubs import stub

LOOP_EVERY = 50              # one student in LOOP_EVERY writes a loop
HIDDEN_SEED = 29             # the hidden inputs' seed: the same class graded the same on every run


def catalogue(name: str) -> list[tuple[str, list, str]]:
    """(status, mistake ids, text) of every answer generated for exercise `name`, in turn; for
    phong_shading its stub too, the lighting left per vertex (its mistake per_vertex)."""
    edited = [("pass", [], [])]
    edited += [("pass", [], e) for n, e in answers.EQUIVALENT if n == name]
    edited += [("fail", [m], e) for n, m, e in answers.MISTAKES if n == name]
    edited += [("fail", [], e) for n, e in answers.UNEXPLAINED if n == name]
    edited += [("compile_error", [], answers.compile_error(name)), ("compile_error", [], answers.es_error(name))]
    out = [(status, mistakes, answers.answer(name, e)) for status, mistakes, e in edited]
    return out + ([("fail", ["per_vertex"], stub(exercise(name)))] if name == "phong_shading" else [])


def generate(root: Path, students: int, names: list[str]) -> dict:
    """Write the class under `root`; {(student id, exercise): (status, mistake ids)} as generated."""
    expected = {}
    lists = {n: catalogue(n) for n in names}
    loops = [n for n in names if n in answers.LOOPS]
    every = min(LOOP_EVERY, students)
    for i in range(students):
        sid = f"student{i:03d}"
        folder = root / sid / "exercises" if i % 2 == 0 else root / sid
        folder.mkdir(parents=True, exist_ok=True)
        if i % 2:
            (root / sid / ".git").mkdir()
        for j, name in enumerate(names):
            if loops and i % every == every // 2 and name == loops[0]:
                status, mistakes, text = "time", [], answers.answer(name, answers.loop(name))
            else:
                status, mistakes, text = lists[name][(i + 7 * j) % len(lists[name])]
            (folder / f"{name}.glsl").write_text(text, encoding="utf-8")
            expected[(sid, name)] = (status, mistakes)
    return expected


def differences(expected: dict, rows: list) -> list[str]:
    """Each row whose status or mistake ids differ from what was generated, and each missing row."""
    got = {(r.student, r.exercise): r for r in rows}
    out = []
    for key, (status, mistakes) in expected.items():
        r = got.get(key)
        if r is None:
            out.append(f"{key[0]} {key[1]}: no row")
        elif (r.status, r.mistakes) != (status, mistakes):
            out.append(f"{key[0]} {key[1]}: {r.status} {r.mistakes}, generated {status} {mistakes} ({r.detail})")
    return out


def bench(students: int, out: Path, names: list[str] | None = None, jobs: int | None = None,
          time_limit: float = DEFAULT_TIME_LIMIT_S, progress: bool = True, variants: bool = False) -> dict:
    """Generate, grade (on the hidden inputs too, and each student's variant with `variants`) and
    compare: {students, checks, seconds, per_second, time_limits, hidden (rows judged on hidden
    inputs), fitted (rows passing the shown inputs and failing hidden ones), differences}."""
    names = list(names or EXERCISES)
    expected = generate(out / "class", students, names)
    t0 = time.perf_counter()
    _, rows = grade.grade(out / "class", out / "graded", names, time_limit=time_limit, jobs=jobs, progress=progress,
                          hidden_seed=HIDDEN_SEED, variants=variants)
    seconds = time.perf_counter() - t0
    return {"students": students, "checks": len(rows), "seconds": seconds, "per_second": len(rows) / seconds,
            "time_limits": sum(r.status == "time" for r in rows),
            "hidden": sum(r.hidden is not None for r in rows),
            "fitted": sum(bool(r.hidden and r.hidden["failed"]) and r.steps.get("samples") == "pass" for r in rows),
            "differences": differences(expected, rows)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m shadelab.teach.classbench", description=__doc__.split("\n")[0])
    p.add_argument("--students", type=int, default=200)
    p.add_argument("-o", "--out", help="where the class and its grades go (default: a temporary folder)")
    p.add_argument("--exercises", nargs="+", choices=list(EXERCISES), metavar="NAME")
    p.add_argument("--jobs", type=int, default=None)
    p.add_argument("--time-limit", type=float, default=DEFAULT_TIME_LIMIT_S)
    p.add_argument("--variants", action="store_true", help="grade each student on their own variant")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="shadelab-class-") as tmp:
        out = Path(args.out or tmp)
        r = bench(args.students, out, args.exercises, args.jobs, args.time_limit, variants=args.variants)
    for line in r["differences"]:
        print(line, file=sys.stderr)
    print(f"{r['students']} students, {r['checks']} checks in {r['seconds']:.1f} s: {r['per_second']:.2f} checks/s; "
          f"{r['time_limits']} time limits; {r['hidden']} rows judged on hidden inputs too, {r['fitted']} passing "
          f"the shown ones and failing hidden ones; {len(r['differences'])} rows differ from what was generated"
          + (" (each student on their own variant)" if args.variants else ""))
    return 1 if r["differences"] else 0


if __name__ == "__main__":
    sys.exit(main())
