"""The class page `shadelab exercise grade` writes: OUT/class.html, for the instructor.

Read top to bottom it answers what to explain again: the mistakes ranked by how many students
made them, each with its hint and one anonymised example (the code lines the submission changed from
the chapter's chunk, its comments cut off); per exercise the pass rate and the distribution of
scores and the hidden inputs failed; the submissions that passed the shown inputs and failed hidden
ones; the submissions that did not compile, hit a limit, crashed or were refused; the slowest
checks. One self-contained HTML file from the template class-page.html (shadelab.templates).
"""

from __future__ import annotations

import difflib
from collections import Counter
from pathlib import Path

from shadelab import shaders, templates

EXAMPLE_LINES = 12            # an example's changed lines at most
SLOWEST = 10
PROBLEMS = ("compile_error", "time", "memory", "crash", "refused", "error")


def _code(lines: list[str]) -> list[str]:
    """Each line with its // comment cut off, comment-only and blank lines left out."""
    out = []
    for line in lines:
        code = line.split("//", 1)[0].rstrip()
        if code.strip() and not code.strip().startswith(("/*", "*")):
            out.append(code)
    return out


def changed_lines(name: str, text: str) -> list[str]:
    """The code lines of `text` that differ from glsl/chunks/NAME.glsl (difflib, '-' the chapter's
    and '+' the submission's), with every // comment cut off on both sides: the example of a
    mistake, without the student's own comments (which may name them)."""
    chapter = (Path(shaders.glsl_dir()) / "chunks" / f"{name}.glsl").read_text(encoding="utf-8").splitlines()
    out = [line[0] + " " + line[1:] for line in difflib.unified_diff(_code(chapter), _code(text.splitlines()),
                                                                     lineterm="", n=0)
           if not line.startswith(("---", "+++", "@@"))]
    return out[:EXAMPLE_LINES] + ([f"  ... {len(out) - EXAMPLE_LINES} more lines"] if len(out) > EXAMPLE_LINES else [])


def mistakes(rows: list) -> list[dict]:
    """Each (exercise, mistake id) some student made, most students first: its count, its hint,
    one example (the first student's, in the order of the rows)."""
    counts: Counter = Counter()
    first: dict = {}
    for r in rows:
        for i, m in enumerate(r.mistakes):
            key = (r.exercise, m)
            counts[key] += 1
            if key not in first:
                first[key] = {"hint": r.hints[i] if i < len(r.hints) else "",
                              "example": changed_lines(r.exercise, r.text),
                              "input": ((r.result or {}).get("samples") or {}).get("first") or ""}
    return [{"exercise": e, "id": m, "students": n, **first[(e, m)]}
            for (e, m), n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))]


def exercises(rows: list, names: list[str]) -> list[dict]:
    """Per exercise: submissions, passes, the pass rate, the wrong answers no mistake explains,
    and the scores' distribution as (score, count, share of the largest count)."""
    out = []
    for name in names:
        mine = [r for r in rows if r.exercise == name and r.status != "missing"]
        scores = Counter(r.score for r in mine)
        top = max(scores.values(), default=1)
        top_score = max((r.max_score for r in mine), default=0)
        out.append({"name": name, "submitted": len(mine), "passed": sum(r.status == "pass" for r in mine),
                    "missing": sum(r.exercise == name and r.status == "missing" for r in rows),
                    "rate": sum(r.status == "pass" for r in mine) / len(mine) if mine else 0.0,
                    "unexplained": sum(r.status == "fail" and not r.mistakes for r in mine),
                    "hidden": sum(bool(r.hidden) for r in mine),
                    "fitted": sum(_fitted(r) for r in mine),
                    "scores": [(f"{s:g}", n, n / top) for s, n in sorted(scores.items())], "max": f"{top_score:g}"})
    return out


def _fitted(r) -> bool:
    """Passed on the shown inputs, failed on hidden ones: an answer fitted to what it was shown."""
    return bool(r.hidden and r.hidden["failed"] and r.steps.get("samples") == "pass")


def page(students: list, rows: list, names: list[str], weights: dict, time_limit: float,
         hidden_seed: int | None = None, variants: bool = False) -> str:
    problems = [r for r in rows if r.status in PROBLEMS]
    refused = [s for s in students if s.problem]
    slowest = sorted((r for r in rows if r.seconds), key=lambda r: -r.seconds)[:SLOWEST]
    return templates.render(
        "class-page.html", students=len(students), checks=len(rows), names=names, weights=weights,
        time_limit=time_limit, mistakes=mistakes(rows), exercises=exercises(rows, names), problems=problems,
        fitted=[r for r in rows if _fitted(r)], hidden_seed=hidden_seed, variants=variants,
        refused=[{"name": s.id or ascii(s.name), "problem": s.problem} for s in refused], slowest=slowest)
