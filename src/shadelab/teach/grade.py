"""shadelab exercise grade SUBMISSIONS -o OUT: every student's every exercise checked, the gradebook.

SUBMISSIONS holds one folder per student (docs/instructors.md, Layouts): the student's id is the
folder's name, and the exercise NAME is read from STUDENT/exercises/NAME.glsl (what `exercise
start` writes in the student's folder or cloned repository) or else STUDENT/NAME.glsl. Hidden
entries (.git) and plain files beside the folders are not students.

Each check is the one `shadelab exercise check` runs (shadelab.teach.check's check_job, the
file read and refused first by shadelab.teach.student_file), run on a sandbox Worker
(shadelab.teach.sandbox) under the same time and memory limits: one Worker per core, each in
its own thread and keeping its GL context across submissions. No submission stops the batch: a
refused file, a limit, a crash or an error of the check is that row's status.

OUT receives (each file written atomically, shadelab.output.files):
    grades.csv                       a row per student and exercise, and a summary row per student
    students/ID/results.json         Gradescope's results format, one test per exercise
    students/ID/NAME-report/         the student report `exercise check` writes
    class.html                       the class page (shadelab.teach.classpage)
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import queue
import secrets
import sys
import threading
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from shadelab.errors import UsageError
from shadelab.names import name_problem
from shadelab.output import files
from shadelab.teach import classpage, sandbox
from shadelab.teach.catalogue import EXERCISES, exercise
from shadelab.teach.check import CHECK_JOB, DEFAULT_TIME_LIMIT_S, OPEN_CONTEXT, stopped_result
from shadelab.teach.samples import SEED as SHOWN_SEED
from shadelab.teach.student_file import read_student
from shadelab.teach.variants import seed_of as variant_seed

STEPS = ("compile", "samples", "renders")
# Each step's points when it passes (docs/instructors.md, Partial credit); --weights changes them.
DEFAULT_WEIGHTS = {"compile": 1.0, "samples": 2.0, "renders": 1.0}
MAX_WEIGHT = 1000.0
SUMMARY = "(total)"          # the exercise column of a student's summary row
COLUMNS = ("student", "exercise", "status", "score", "max_score", *STEPS, "mistakes", "hint", "hidden_failed",
           "seconds", "variant_seed", "detail")
HIDDEN_SEED_FILE = "hidden-seed"     # OUT/hidden-seed: the hidden inputs' seed, kept so that re-runs agree
# a row's status: what the class page groups the submissions by
STATUSES = ("pass", "fail", "compile_error", "time", "memory", "crash", "missing", "refused", "error")


@dataclass
class Student:
    name: str                     # the folder's name as it is (untrusted)
    id: str | None                # the name when it is a plain name (shadelab.names), else None
    folder: Path | None           # where its NAME.glsl files are
    problem: str = ""             # why the whole student is refused ("" when not)


@dataclass
class Row:
    student: str
    exercise: str
    status: str
    score: float = 0.0
    max_score: float = 0.0
    steps: dict = field(default_factory=dict)      # step -> "pass" | "fail" | "" (not run)
    mistakes: list = field(default_factory=list)
    hints: list = field(default_factory=list)
    seconds: float = 0.0
    detail: str = ""              # the first line that says what went wrong
    report: str = ""              # the student report, relative to OUT
    result: dict | None = None    # the check's verdict as data (check_result's keys)
    text: str = ""                # the submission's text (the class page's examples)
    hidden: dict | None = None    # {count, failed} of the hidden inputs (None: not judged on them)
    variant_seed: int | None = None


# ------------------------------------------------------------------ the submissions

def read_weights(path: str | Path | None) -> dict:
    """The steps' weights: DEFAULT_WEIGHTS, changed by a TOML file of `compile`, `samples` and
    `renders` keys, each a number from 0 to MAX_WEIGHT, not all 0."""
    weights = dict(DEFAULT_WEIGHTS)
    if path is None:
        return weights
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise UsageError(f"--weights {path}: cannot read it ({getattr(e, 'strerror', None) or e})") from None
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"--weights {path}: not TOML ({e})") from None
    for key, value in data.items():
        if key not in weights:
            raise UsageError(f"--weights {path}: no step {key!r} (the steps: {', '.join(STEPS)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and 0 <= value <= MAX_WEIGHT):
            raise UsageError(f"--weights {path}: {key} must be a number from 0 to {MAX_WEIGHT:g}, not {value!r}")
        weights[key] = float(value)
    if not sum(weights.values()) > 0:
        raise UsageError(f"--weights {path}: every weight is 0: nothing could be scored")
    return weights


def _inside(path: str, root: str) -> bool:
    return os.path.commonpath([path, root]) == root


def find_students(root: Path) -> list[Student]:
    """One Student per folder of `root` (sorted by name), hidden entries and files left out. A
    folder whose name is no plain name, or that is (or whose exercises/ is) a symbolic link out
    of its place, is refused: it is listed with its problem and nothing of it is read."""
    real_root = os.path.realpath(root)
    out = []
    try:
        entries = sorted(os.scandir(root), key=lambda e: e.name)
    except OSError as e:
        raise UsageError(f"{root}: cannot list it ({e.strerror})") from None
    for entry in entries:
        if entry.name.startswith(".") or not entry.is_dir():
            continue
        problem = name_problem(entry.name)
        if problem:
            out.append(Student(entry.name, None, None, f"the folder's name is not a plain name: {problem}"))
            continue
        real = os.path.realpath(entry.path)
        if not _inside(real, real_root) or real == real_root:
            out.append(Student(entry.name, entry.name, None, "the folder is a symbolic link out of SUBMISSIONS"))
            continue
        nested = Path(entry.path) / "exercises"
        folder = nested if nested.is_dir() else Path(entry.path)
        if not _inside(os.path.realpath(folder), real):
            out.append(Student(entry.name, entry.name, None, "exercises/ is a symbolic link out of the folder"))
            continue
        out.append(Student(entry.name, entry.name, folder))
    return out


# ------------------------------------------------------------------ one check

def _score(steps: dict, weights: dict, hidden: dict | None = None) -> float:
    """Each passing step's weight; the samples step's only when the hidden inputs pass too."""
    fitted = bool(hidden and hidden["failed"])
    return sum(weights[s] for s in STEPS if steps.get(s) == "pass" and not (s == "samples" and fitted))


def hidden_line(hidden: dict) -> str:
    return (f"{hidden['failed']} of {hidden['count']} hidden inputs differ from lighting.py (the shown inputs pass: "
            f"an answer fitted to them?)")


def row_of(student: Student, name: str, result: dict, weights: dict, seconds: float, text: str,
           out: Path) -> Row:
    """The gradebook's row of one check's verdict (check_result's keys). A check that passes on
    the shown inputs and fails hidden ones is a fail without the samples step's points."""
    steps = {s: "" for s in STEPS}
    for s in result["steps"]:
        steps[s["name"]] = "pass" if s["passed"] else "fail"
    samples = result.get("samples") or {}
    limit = result.get("limit")
    hidden = result.get("hidden")
    if limit:
        status, detail = limit["kind"], limit["line"]
    elif hidden and hidden["failed"] and steps["samples"] == "pass":
        status, detail = "fail", hidden_line(hidden)
    elif result["passed"]:
        status, detail = "pass", ""
    elif steps["compile"] == "fail":
        status = "compile_error"
        detail = next((x for s in result["steps"] if s["name"] == "compile" for x in s["lines"]), "")
    else:
        status = "fail"
        detail = next((x for s in result["steps"] if not s["passed"] for x in s["lines"]), "")
    report = Path(result["report"])
    return Row(student.id, name, status, _score(steps, weights, hidden), sum(weights.values()), steps,
               list(samples.get("mistakes") or []), list(samples.get("hints") or []), round(seconds, 3), detail,
               report.relative_to(out).as_posix() if _inside(str(report), str(out)) else str(report), result, text,
               hidden, (result.get("variant") or {}).get("seed"))


def check_one(worker: sandbox.Worker, student: Student, name: str, out: Path, weights: dict,
              platform: str, time_limit: float, hidden_seed: int | None = None, variant: bool = False) -> Row:
    """Check one student's NAME.glsl on `worker` (on the hidden inputs too, and on the student's
    variant with `variant`); whatever happens, a Row."""
    ex = exercise(name)
    path = student.folder / f"{name}.glsl"
    max_score = sum(weights.values())
    if not os.path.lexists(path):
        return Row(student.id, name, "missing", 0.0, max_score, detail=f"no {name}.glsl")
    if not _inside(os.path.realpath(path), os.path.realpath(student.folder)):
        return Row(student.id, name, "refused", 0.0, max_score, detail=f"{name}.glsl is a symbolic link out of "
                                                                       "the student's folder")
    try:
        path, text = read_student(ex, student.folder)
    except UsageError as e:
        return Row(student.id, name, "refused", 0.0, max_score, detail=str(e))
    report_folder = out / "students" / student.id
    job = {"name": name, "folder": str(report_folder), "platform": platform, "path": str(path), "text": text,
           "variant": student.id if variant else None, "hidden_seed": hidden_seed}
    try:
        outcome = worker.run(CHECK_JOB, job, time_limit)
    except (RuntimeError, UsageError, OSError) as e:      # the check's own failure in its worker
        worker.close()
        return Row(student.id, name, "error", 0.0, max_score, detail=str(e).strip().splitlines()[-1][:300])
    if outcome.status == "error":
        return Row(student.id, name, "error", 0.0, max_score, seconds=round(outcome.seconds, 3),
                   detail=outcome.error)
    result = (outcome.value if outcome.status == "ok" else
              stopped_result(ex, path, report_folder, outcome, job["variant"]))
    return row_of(student, name, result, weights, outcome.seconds, text, out)


# ------------------------------------------------------------------ the batch

def hidden_seed_of(out: Path, given: int | None) -> int:
    """The hidden inputs' seed: `given` (--hidden-seed), else the one OUT/hidden-seed holds from an
    earlier run, else a new random one; written to OUT/hidden-seed, which students never see, so
    that a re-run judges on the same inputs."""
    path = out / HIDDEN_SEED_FILE
    if given == SHOWN_SEED:
        raise UsageError(f"--hidden-seed {given} is the seed of the inputs students are shown: choose another")
    seed = given
    if seed is None and path.is_file():
        text = path.read_text(encoding="utf-8", errors="replace").strip()
        if not (text.isdigit() and int(text) < 1 << 32):
            raise UsageError(f"{path} holds {text[:40]!r}, not a seed (a whole number below 2**32): remove it, or "
                             f"give --hidden-seed")
        seed = int(text)
    while seed is None or seed == SHOWN_SEED:
        seed = secrets.randbits(32)
    if not path.is_file() or path.read_text(encoding="utf-8", errors="replace").strip() != str(seed):
        files.write_text(path, f"{seed}\n")
    return seed


def grade(submissions: str | Path, out: str | Path, names: list[str] | None = None, weights: dict | None = None,
          time_limit: float = DEFAULT_TIME_LIMIT_S, jobs: int | None = None, memory_limit: int | None = None,
          platform: str = "egl", progress: bool = True, hidden_seed: int | None = None,
          variants: bool = False) -> tuple[list[Student], list[Row]]:
    """Grade every student of `submissions` on `names` (default: every exercise) and write OUT's
    files; (students, rows), rows in the order of the students and the exercises. Every function
    exercise is judged on hidden inputs too (hidden_seed_of); with `variants`, each student on
    their own variant (shadelab.teach.variants)."""
    from tqdm import tqdm

    submissions, out = Path(submissions), Path(out)
    if not submissions.is_dir():
        raise UsageError(f"{submissions} is not a folder (SUBMISSIONS holds one folder per student)")
    if _inside(os.path.realpath(out), os.path.realpath(submissions)):
        raise UsageError(f"-o {out} is inside {submissions}: its folders would be read as students")
    names = list(names or EXERCISES)
    for n in names:
        exercise(n)
    if hidden_seed == SHOWN_SEED:
        hidden_seed_of(out, hidden_seed)              # refused before OUT is made
    weights = weights or dict(DEFAULT_WEIGHTS)
    students = find_students(submissions)
    todo = [(s, n) for s in students if not s.problem for n in names]
    cores = len(os.sched_getaffinity(0))
    jobs = max(1, min(jobs or cores, len(todo) or 1))
    # llvmpipe's rasterizer threads per worker (LP_NUM_THREADS, Mesa's lp_screen.c): the workers
    # share the cores between them rather than each starting a thread per core
    env = {} if "LP_NUM_THREADS" in os.environ else {"LP_NUM_THREADS": str(max(1, cores // jobs))}
    memory = sandbox.DEFAULT_MEMORY_MB if memory_limit is None else memory_limit
    out.mkdir(parents=True, exist_ok=True)
    hidden = hidden_seed_of(out, hidden_seed)

    work: queue.Queue = queue.Queue()
    for i, item in enumerate(todo):
        work.put((i, item))
    done: queue.Queue = queue.Queue()

    def serve() -> None:
        # one Worker per thread, made and closed by it (sandbox: a child outlives no parent thread)
        with sandbox.Worker(memory, OPEN_CONTEXT, {"platform": platform}, env) as w:
            while True:
                try:
                    i, (student, name) = work.get_nowait()
                except queue.Empty:
                    return
                try:
                    row = check_one(w, student, name, out, weights, platform, time_limit, hidden, variants)
                except UsageError as e:              # the worker could not start: this row says so
                    row = Row(student.id, name, "error", 0.0, sum(weights.values()), detail=str(e))
                done.put((i, row))

    threads = [threading.Thread(target=serve, daemon=True) for _ in range(jobs)]
    for t in threads:
        t.start()
    rows: list = [None] * len(todo)
    with tqdm(total=len(todo), desc="grade", unit="check", file=sys.stderr, disable=not progress,
              dynamic_ncols=True) as bar:
        for _ in todo:
            i, row = done.get()
            rows[i] = row
            bar.update()
    for t in threads:
        t.join()
    for row in rows if variants else ():
        row.variant_seed = variant_seed(row.student)
    write_outputs(out, students, rows, names, weights, time_limit, hidden, variants)
    return students, rows


# ------------------------------------------------------------------ the files

def summary(student: Student, rows: list[Row]) -> dict:
    """The student's summary row of grades.csv."""
    if student.problem:
        return {"student": ascii(student.name) if student.id is None else student.id, "exercise": SUMMARY,
                "status": "refused", "score": 0, "max_score": 0, "detail": student.problem}
    mine = [r for r in rows if r.student == student.id]
    passed = sum(r.status == "pass" for r in mine)
    return {"student": student.id, "exercise": SUMMARY, "status": f"{passed} of {len(mine)} passed",
            "score": _number(sum(r.score for r in mine)), "max_score": _number(sum(r.max_score for r in mine)),
            "seconds": round(sum(r.seconds for r in mine), 3)}


def _number(x: float) -> float | int:
    return int(x) if float(x).is_integer() else round(x, 4)


def csv_text(students: list[Student], rows: list[Row]) -> str:
    """grades.csv: for each student its rows (COLUMNS), then its summary row."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, COLUMNS, extrasaction="raise", lineterminator="\n")
    w.writeheader()
    for s in students:
        for r in rows:
            if s.id is not None and r.student == s.id and not s.problem:
                w.writerow({"student": r.student, "exercise": r.exercise, "status": r.status,
                            "score": _number(r.score), "max_score": _number(r.max_score), **r.steps,
                            "mistakes": " ".join(r.mistakes), "hint": " ".join(r.hints),
                            "hidden_failed": "" if r.hidden is None else r.hidden["failed"], "seconds": r.seconds,
                            "variant_seed": "" if r.variant_seed is None else r.variant_seed, "detail": r.detail})
        w.writerow(summary(s, rows))
    return buf.getvalue()


def results_json(rows: list[Row]) -> dict:
    """One student's Gradescope results.json: the score, and a test per exercise with its name,
    score, max_score, status, output (what failed, the hint) and visibility (Gradescope's
    documented autograder output format, docs/instructors.md)."""
    tests = []
    for r in rows:
        lines = [f"{s}: {r.steps[s] or 'not run'}" for s in STEPS] if r.steps else []
        lines += [r.detail] if r.detail else []
        lines += [f"hint: {h}" for h in r.hints]
        tests.append({"name": r.exercise, "score": _number(r.score), "max_score": _number(r.max_score),
                      "status": "passed" if r.status == "pass" else "failed", "output": "\n".join(lines),
                      "visibility": "visible"})
        if r.hidden is not None:         # its points are the samples step's, in the test above
            tests.append({"name": f"{r.exercise}: hidden inputs", "score": 0, "max_score": 0,
                          "status": "failed" if r.hidden["failed"] else "passed",
                          "output": hidden_line(r.hidden) if r.hidden["failed"] else
                          f"the {r.hidden['count']} hidden inputs match lighting.py", "visibility": "hidden"})
    return {"score": _number(sum(r.score for r in rows)), "visibility": "visible", "stdout_visibility": "hidden",
            "tests": tests}


def write_outputs(out: Path, students: list[Student], rows: list[Row], names: list[str], weights: dict,
                  time_limit: float, hidden_seed: int | None = None, variants: bool = False) -> None:
    files.write_text(out / "grades.csv", csv_text(students, rows))
    for s in students:
        if s.problem:
            continue
        folder = out / "students" / s.id
        folder.mkdir(parents=True, exist_ok=True)
        files.write_text(folder / "results.json",
                         json.dumps(results_json([r for r in rows if r.student == s.id]), indent=1) + "\n")
    files.write_text(out / "class.html", classpage.page(students, rows, names, weights, time_limit, hidden_seed,
                                                        variants))


def run(args) -> int:
    """The command: grade, print where the files are; 0 when every check passed, else 1."""
    _, rows = grade(args.submissions, args.out, args.exercises, read_weights(args.weights), args.time_limit,
                    args.jobs, args.memory_limit, args.platform, hidden_seed=args.hidden_seed, variants=args.variants)
    out = Path(args.out)
    counts = {s: sum(r.status == s for r in rows) for s in STATUSES}
    print(", ".join(f"{n} {s}" for s, n in counts.items() if n) or "no submissions")
    print(f"grades: {out / 'grades.csv'}\nclass page: {out / 'class.html'}")
    return 0 if rows and all(r.status == "pass" for r in rows) else 1
