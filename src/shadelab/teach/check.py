"""One check of a student's file: read here, run in a sandbox's child, the verdict as data.

check_result reads and refuses the file in this process (shadelab.teach.student_file), then runs
check_job in a child process (shadelab.teach.sandbox) under a time and a memory limit: the three
steps of shadelab.teach.steps on the child's one GL context (open_context), the student's report
(shadelab.teach.student_report) written at the end. A check a limit stopped, or that crashed the
driver, is a FAIL that says which (stopped_result), with its report.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from pathlib import Path

from shadelab.errors import UsageError
from shadelab.output import files
from shadelab.teach import sandbox, variants
from shadelab.teach.catalogue import DEFAULT_DIR, Exercise, exercise
from shadelab.teach.samples import FUNCTIONS, seeded
from shadelab.teach.steps import compile_step, release, render_step, samples_step, twin_backend, with_chapter
from shadelab.teach.stubs import untouched
from shadelab.teach.student_file import read_student

DEFAULT_TIME_LIMIT_S = 10.0  # the default --time-limit (docs/student-guide.md, Limits)

CHECK_JOB = "shadelab.teach.check:check_job"
OPEN_CONTEXT = "shadelab.teach.check:open_context"


def check_result(name: str, folder: str | Path = DEFAULT_DIR, platform: str = "egl",
                 time_limit: float = DEFAULT_TIME_LIMIT_S, memory_limit: int | None = None, worker=None,
                 variant: str | None = None) -> dict:
    """Check the student's DIR/NAME.glsl in a child process under a time and a memory limit
    (shadelab.teach.sandbox; `worker`, a sandbox.Worker, is used and kept when given, with its own
    memory limit); the file is read and refused here, before anything runs. `variant`: a student
    id, whose variant (shadelab.teach.variants) is checked. The verdict as data:

        {exercise, section, formula, file, passed, report,
         steps: [{name: compile|samples|renders, passed, lines: [text]}],
         samples: {passed, count, failed, first, first_index, mistakes: [ids], hints: [text],
                   failing: [{index, category, call, got, expected}]} or null (no compile),
         renders: [{name, passed, within1, max_diff, command}],
         limit: null, or {kind: time|memory|crash, seconds, megabytes, signal, step, line}: the
                check was stopped (its one step: the step it was in, its line the limit's),
         variant: null, or {student, seed, line},
         hidden: null, or {count, failed}: the instructor's hidden inputs (check_job's hidden_seed)}
    """
    ex = exercise(name)
    if variant is not None:
        try:
            variants.check_id(variant)
        except ValueError as e:
            raise UsageError(f"--variant {variant!r}: not a student id ({e})") from None
    folder = Path(folder)
    path, text = read_student(ex, folder)
    refuse_linked_report(folder / f"{ex.name}-report")
    job = {"name": ex.name, "folder": str(folder), "platform": platform, "path": str(path), "text": text,
           "variant": variant}
    if worker is None:
        limit = sandbox.DEFAULT_MEMORY_MB if memory_limit is None else memory_limit
        with sandbox.Worker(limit, OPEN_CONTEXT, {"platform": platform}) as w:
            outcome = w.run(CHECK_JOB, job, time_limit)
    else:
        outcome = worker.run(CHECK_JOB, job, time_limit)
    if outcome.status == "ok":
        if outcome.stderr:          # what Mesa's loader said (glprobe replays it), as a check in process would
            sys.stderr.write(outcome.stderr)
        return outcome.value
    if outcome.status == "error":
        raise UsageError(outcome.error)
    return stopped_result(ex, path, folder, outcome, variant)


def stopped_result(ex: Exercise, path: Path, folder: Path, outcome, variant: str | None = None) -> dict:
    """The FAIL of a check a limit stopped (a sandbox.Outcome), with its report page."""
    from shadelab.teach import student_report

    report_dir = folder / f"{ex.name}-report"
    _remove_dead_temporaries(report_dir, report_dir / "images")
    done = outcome.done or {}
    steps = done.get("steps", []) + [{"name": outcome.step or "compile", "passed": False, "lines": [outcome.line]}]
    result = {"exercise": ex.name, "section": ex.equation, "formula": ex.formula, "file": str(path),
              "passed": False, "steps": steps, "samples": done.get("samples"), "renders": [], "limit": outcome.limit,
              "hidden": None, "variant": None if variant is None else _variant(variant)}
    result["report"] = str(student_report.write(result, [], report_dir))
    return result


def refuse_linked_report(report_dir: Path) -> None:
    """The report folder and its images/ are folders of their own: a symbolic link there (in a
    folder handed in) would have the report's pictures written wherever it points."""
    for p in (report_dir, report_dir / "images"):
        if p.is_symlink():
            raise UsageError(f"{p} is a symbolic link: the report is written only into a folder of its own "
                             f"(remove the link)")
        if p.exists() and not p.is_dir():
            raise UsageError(f"{p} is not a folder: the report is written into a folder of its own (remove it)")


def _remove_dead_temporaries(*folders: Path) -> None:
    """The temporaries the killed child was writing: files.remove_stale removes them once they are
    STALE_AFTER_S old (younger, one could be a live writer's between its creation and its flock),
    so a young one is waited for."""
    young = []
    for d in folders:
        with contextlib.suppress(OSError):
            young += [e.stat().st_mtime for e in os.scandir(d) if files.is_temporary_name(e.name)]
    if young:
        time.sleep(max(0.0, max(young) + files.STALE_AFTER_S - time.time()))
    for d in folders:
        files.remove_stale(d)


# ------------------------------------------------------------------ in the sandbox's child

_contexts: dict = {}      # platform -> a plain GLBackend: this process's one GL context


def open_context(platform: str = "egl"):
    """The process's GL context for `platform` (made once; a worker's setup makes it)."""
    from shadelab.backends.gl import GLBackend

    if platform not in _contexts:
        _contexts[platform] = GLBackend(platform, profile="plain")
    return _contexts[platform]


def check_job(name: str, folder: str, platform: str, path: str, text: str, variant: str | None = None,
              hidden_seed: int | None = None) -> dict:
    """Compile, sample and render the student's text on this process's context; write the report;
    the verdict as check_result gives it. `variant`: the student id whose inputs and scene are
    used (shadelab.teach.variants); `hidden_seed`: the instructor's run judges a function
    exercise on inputs drawn with it too, counted in the verdict's `hidden` and never shown in
    the report."""
    from shadelab.teach import student_report

    ex = exercise(name)
    folder = Path(folder)
    overrides = {f"chunks/{ex.name}.glsl": (path, text)}
    gl = twin_backend(open_context(platform), "plain", with_chapter(overrides))
    report_dir = folder / f"{ex.name}-report"
    seed = None if variant is None else variants.seed_of(variant)
    drawn = contextlib.nullcontext() if seed is None else seeded(seed)
    steps, rows, detail, hidden = [], [], None, None
    try:
        sandbox.progress("compile")
        steps.append(compile_step(ex, overrides, gl))
        if seed is not None:             # the compile step's lines are shown as they are (a failed samples step's not)
            steps[0].lines.append(f"your {variants.describe(variant, seed)}")
        if steps[0].passed:
            detail = {}
            sandbox.progress("samples", steps=_step_data(steps))
            with drawn:
                steps.append(samples_step(ex, overrides, gl, detail))
            if hidden_seed is not None and ex.name in FUNCTIONS:
                sandbox.progress("samples", steps=_step_data(steps), samples=detail)
                found = {}
                with seeded(hidden_seed):
                    samples_step(ex, overrides, gl, found)
                hidden = {"count": found["count"], "failed": found["failed"]}
            sandbox.progress("renders", steps=_step_data(steps), samples=detail)
            render, rows = render_step(ex, gl, report_dir, None if seed is None else variants.scene_changes(seed))
            steps.append(render)
    finally:
        release(gl)
    passed = all(s.passed for s in steps)
    stubbed = untouched(ex, text)
    if stubbed and not passed:
        steps[-1].lines.append(f"note: {', '.join(stubbed)} in {Path(path).name} is still the stub: fill in its TODO")
    result = {"exercise": ex.name, "section": ex.equation, "formula": ex.formula, "file": path,
              "passed": passed, "steps": _step_data(steps), "samples": detail,
              "renders": [{k: r[k] for k in ("name", "passed", "within1", "max_diff", "command")} for r in rows],
              "limit": None, "hidden": hidden, "variant": None if seed is None else _variant(variant)}
    sandbox.progress("report", steps=result["steps"], samples=detail)
    result["report"] = str(student_report.write(result, rows, report_dir))
    return result


def _variant(student: str) -> dict:
    seed = variants.seed_of(student)
    return {"student": student, "seed": seed, "line": variants.describe(student, seed)}


def _step_data(steps: list) -> list:
    return [{"name": s.name, "passed": s.passed, "lines": _bounded(s.lines)} for s in steps]


def _bounded(lines: list, count: int = 12, width: int = 600) -> list:
    """At most `count` lines of at most `width` characters: a compiler's log of a hostile file is long."""
    out = [x if len(x) <= width else x[:width] + " ..." for x in lines[:count]]
    return out + ([f"... and {len(lines) - count} more lines"] if len(lines) > count else [])
