"""shadelab exercise list | start NAME [DIR] | check NAME [DIR] [--json]: write the chapter's lighting yourself.

`start` writes DIR/NAME.glsl (DIR defaults to exercises/): the chunk glsl/chunks/NAME.glsl with
its function bodies replaced by a stub and a TODO giving the chapter's formula (shadelab.teach.
catalogue, shadelab.teach.stubs). `check` splices the student's file in place of that chunk, then
(shadelab.teach.steps)

1. compiles it on Mesa (GLSL 3.30) in the programs the check renders with, and as GLSL ES 3.00
   (WebGL2, glslangValidator) in every program that includes it: code either refuses fails, with
   the error in the student's own file and line;
2. runs the function for real on sampled inputs (glsl/harness/, transform feedback) against
   lighting.py and names the first failing input and, where the results equal one, the classic
   mistake (shadelab.teach.samples, judged by shadelab.teach.judging, whose rule
   shadelab.teach.lessons gives the playground with the same samples); phong_shading, a whole
   stage move, is sampled per pixel on a coarse sphere against the NumPy rasterizer's
   per-fragment lighting;
3. renders the chapter's scenes with it against the references (reference_images/, or the gl
   backend's exact profile on the same context where the set has no such request) and writes
   DIR/NAME-report/report.html for the student (shadelab.teach.student_report): yours | the
   chapter's | |difference|, the failing inputs, the hint.

The student's file is read here and refused before anything runs (shadelab.teach.student_file:
not a regular file, over 1 MiB, not UTF-8, a #version, #extension or #line line); the three steps
run in a child process (shadelab.teach.check, shadelab.teach.sandbox) under a time limit
(--time-limit) and a memory limit (--memory-limit): a check that passes one, or crashes the
driver, is a FAIL that says which.

`grade SUBMISSIONS -o OUT` runs the same check on every student's every exercise, a sandbox worker
per core, and writes the gradebook and the class page (shadelab.teach.grade, docs/instructors.md).

`--json` prints the verdict as data (check.check_result's docstring gives its keys). Exit 0 when
everything passes, 1 when something fails, 2 for bad input (an unknown exercise, a missing or
refused file).
A render passes at the project's bar for equal images: 99.9% of pixels within 1/255 and none
beyond 3/255 (the exact and plain profiles agree to that on these requests).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from shadelab.errors import UsageError
from shadelab.output import files
from shadelab.teach import grade, variants
from shadelab.teach.catalogue import DEFAULT_DIR, EXERCISES, exercise
from shadelab.teach.check import DEFAULT_TIME_LIMIT_S, check_result
from shadelab.teach.stubs import stub


def check(name: str, folder: str | Path = DEFAULT_DIR, platform: str = "egl", out=None,
          as_json: bool = False, time_limit: float = DEFAULT_TIME_LIMIT_S, memory_limit: int | None = None,
          variant: str | None = None) -> int:
    out = out or sys.stdout
    result = check_result(name, folder, platform, time_limit, memory_limit, variant=variant)
    if as_json:
        print(json.dumps(result, indent=1), file=out)
        return 0 if result["passed"] else 1
    ex = exercise(name)
    print(f"exercise {ex.name} ({ex.equation}, {ex.summary}): {result['file']}", file=out)
    for s in result["steps"]:
        print(f"{s['name']}: {'ok' if s['passed'] else 'FAIL'}", file=out)
        for line in s["lines"]:
            print(f"  {line}", file=out)
    print(f"report: {result['report']}", file=out)
    print("PASS" if result["passed"] else "FAIL", file=out)
    return 0 if result["passed"] else 1


# ------------------------------------------------------------------------ the command

def add_parser(sub: argparse._SubParsersAction) -> None:
    e = sub.add_parser("exercise", help="write the chapter's lighting yourself: list, start NAME, check NAME")
    verbs = e.add_subparsers(dest="verb", required=True, parser_class=type(e))
    verbs.add_parser("list", help="the exercises")
    for verb, what in (("start", "write DIR/NAME.glsl: the chunk with a stub and a TODO"),
                       ("check", "compile, sample, render and report DIR/NAME.glsl")):
        v = verbs.add_parser(verb, help=what)
        v.add_argument("name", metavar="NAME", help=", ".join(EXERCISES))
        v.add_argument("dir", nargs="?", default=DEFAULT_DIR, metavar="DIR", help=f"default {DEFAULT_DIR}/")
        v.add_argument("--variant", metavar="ID", help="your own variant of the inputs and the scene, from your "
                                                        "student id (the one your instructor grades with --variants)")
        if verb == "start":
            v.add_argument("--force", action="store_true", help="overwrite DIR/NAME.glsl")
        else:
            v.add_argument("--platform", choices=["egl", "osmesa"], default="egl", help="the headless Mesa context")
            v.add_argument("--json", action="store_true", help="print the verdict as JSON (for the playground)")
            v.add_argument("--time-limit", type=_seconds, default=DEFAULT_TIME_LIMIT_S, metavar="S",
                           help=f"stop the check after S seconds: a FAIL (default {DEFAULT_TIME_LIMIT_S:g})")
            v.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                           help="stop the check past MB megabytes of address space: a FAIL (default 4096; "
                                "llvmpipe reserves about 1100 of them)")
    g = verbs.add_parser("grade", help="check every student's every exercise: grades.csv, results.json, the class page")
    g.add_argument("submissions", metavar="SUBMISSIONS", help="one folder per student (docs/instructors.md)")
    g.add_argument("-o", "--out", required=True, metavar="OUT", help="where grades.csv, students/ and class.html go")
    g.add_argument("--exercises", nargs="+", choices=list(EXERCISES), metavar="NAME",
                   help="the exercises to grade (default: every one)")
    g.add_argument("--weights", metavar="FILE", help="a TOML file of each step's points: compile, samples, renders")
    g.add_argument("--time-limit", type=_seconds, default=DEFAULT_TIME_LIMIT_S, metavar="S",
                   help=f"stop a check after S seconds: its row says time (default {DEFAULT_TIME_LIMIT_S:g})")
    g.add_argument("--memory-limit", type=_megabytes, default=None, metavar="MB",
                   help="stop a check past MB megabytes of address space (default 4096)")
    g.add_argument("--jobs", type=_jobs, default=None, metavar="N", help="checks at once (default: one per core)")
    g.add_argument("--platform", choices=["egl", "osmesa"], default="egl", help="the headless Mesa context")
    g.add_argument("--variants", action="store_true",
                   help="check each student on their own variant (inputs and scene from their id: exercise start "
                        "NAME --variant ID)")
    g.add_argument("--hidden-seed", type=_seed, default=None, metavar="N",
                   help="the seed of the hidden inputs every function exercise is also judged on (default: the one "
                        "in OUT/hidden-seed, made at random on the first run)")
    e.set_defaults(run=run)


def _seed(text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) < 1 << 32:
        raise argparse.ArgumentTypeError(f"--hidden-seed wants a whole number from 0 to {(1 << 32) - 1}, not {text!r}")
    return int(text)


def _seconds(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and 0 < x <= 3600):
        raise argparse.ArgumentTypeError(f"--time-limit wants seconds, more than 0 and at most 3600, not {text!r}")
    return x


def _jobs(text: str) -> int:
    if not text.isdigit() or not 1 <= int(text) <= 256:
        raise argparse.ArgumentTypeError(f"--jobs wants a whole number from 1 to 256, not {text!r}")
    return int(text)


def _megabytes(text: str) -> int:
    if not text.isdigit() or not 256 <= int(text) <= 1 << 20:
        raise argparse.ArgumentTypeError(f"--memory-limit wants whole megabytes from 256 to {1 << 20}, not {text!r}")
    return int(text)


def run(args: argparse.Namespace) -> int:
    if args.verb == "list":
        for ex in EXERCISES.values():
            print(f"{ex.name:16s} {ex.equation:6s} {ex.summary}")
        return 0
    if args.verb == "grade":
        return grade.run(args)
    if args.verb == "start":
        ex = exercise(args.name)
        path = Path(args.dir) / f"{ex.name}.glsl"
        if path.exists() and not args.force:
            raise UsageError(f"{path} exists: it may hold your work (--force overwrites it)")
        variant = _variant(args.variant)
        path.parent.mkdir(parents=True, exist_ok=True)
        text = stub(ex)
        if variant:
            seed = variants.seed_of(variant)
            text = f"// your {variants.describe(variant, seed)}\n" + text
        files.write_text(path, text)
        print(f"{path}: fill in the TODO, then: shadelab exercise check {ex.name}"
              + ("" if args.dir == DEFAULT_DIR else f" {args.dir}") + (f" --variant {variant}" if variant else ""))
        return 0
    return check(args.name, args.dir, args.platform, as_json=args.json, time_limit=args.time_limit,
                 memory_limit=args.memory_limit, variant=_variant(args.variant))


def _variant(student: str | None) -> str | None:
    if student is None:
        return None
    try:
        return variants.check_id(student)
    except ValueError as e:
        raise UsageError(f"--variant {student!r}: not a student id ({e})") from None
