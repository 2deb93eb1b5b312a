"""The page `shadelab exercise check` writes for a student: DIR/NAME-report/report.html.

It speaks to the student: the verdict, what is wrong and on which input (in words and numbers),
the hint, and for each of the chapter's scenes the pictures yours | the chapter's | |difference|;
the image-test figures are folded into a details block. One self-contained page (the pictures
beside it in images/), laid out to fit a 1280 px window: the template student-report.html
(shadelab.templates).
"""

from __future__ import annotations

from pathlib import Path

from shadelab import templates
from shadelab.output import files


def _steps(steps: list, samples: dict | None) -> list[dict]:
    """Each step with the lines it shows: the hints go apart, and a failed samples step says how
    many inputs fail (the table below names them)."""
    out = []
    for s in steps:
        shown = s["lines"]
        if s["name"] == "samples" and samples and samples.get("count") and not s["passed"]:
            shown = [f"{samples['failed']} of {samples['count']} sampled inputs give the wrong value (below)"]
        out.append({"name": s["name"], "passed": s["passed"], "lines": [x for x in shown if not x.startswith("hint:")]})
    return out


def page(result: dict, rows: list) -> str:
    """The report's HTML from check()'s result and its render rows."""
    samples = result.get("samples")
    wrong = samples if samples and not samples["passed"] else None
    failing = samples["failing"] if wrong and samples.get("failing") else []
    return templates.render(
        "student-report.html", exercise=result["exercise"], passed=result["passed"], section=result["section"],
        formula=result["formula"], file=result["file"], steps=_steps(result["steps"], samples), wrong=wrong,
        hints=[x[len("hint: "):] for s in result["steps"] for x in s["lines"] if x.startswith("hint: ")],
        failing=failing, more=samples["failed"] - len(failing) if failing else 0,
        count=samples["count"] if samples else 0, renders=rows)


def write(result: dict, rows: list, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "report.html"
    files.write_text(path, page(result, rows))
    return path
