"""The page `shadelab exercise check` writes for a student: DIR/NAME-report/report.html.

It speaks to the student: the verdict, what is wrong and on which input (in words and numbers),
the hint, and for each of the chapter's scenes the pictures yours | the chapter's | |difference|;
the image-test figures are folded into a details block. One self-contained page (the pictures
beside it in images/), laid out to fit a 1280 px window. The HTML is teach/student_report.html,
filled with str.format (no template engine).
"""

from __future__ import annotations

import html
from pathlib import Path

TEMPLATE = Path(__file__).resolve().parent / "student_report.html"


def _e(x: object) -> str:
    return html.escape(str(x), quote=True)


def _step_rows(steps: list, samples: dict | None) -> str:
    rows = []
    for s in steps:
        shown = s["lines"]
        if s["name"] == "samples" and samples and samples.get("count") and not s["passed"]:
            shown = [f"{samples['failed']} of {samples['count']} sampled inputs give the wrong value (below)"]
        lines = "".join(f"<li>{_e(x)}</li>" for x in shown if not x.startswith("hint:"))
        mark = "ok" if s["passed"] else "wrong"
        rows.append(f'<li class="{mark}"><b>{_e(s["name"])}</b>: {"ok" if s["passed"] else "not yet"}'
                    f"<ul>{lines}</ul></li>")
    return "".join(rows)


def _inputs_table(samples: dict | None) -> str:
    if not samples or samples["passed"] or not samples.get("failing"):
        return ""
    head = "<tr><th>input</th><th>the call</th><th>yours</th><th>expected</th></tr>"
    body = "".join(f"<tr><td>{_e(f['category'])}</td><td><code>{_e(f['call'])}</code></td>"
                   f"<td class=num>{_e(f['got'])}</td><td class=num>{_e(f['expected'])}</td></tr>"
                   for f in samples["failing"])
    more = samples["failed"] - len(samples["failing"])
    tail = f"<p class=small>and {more} more of the {samples['count']} inputs</p>" if more > 0 else ""
    return f"<table class=inputs>{head}{body}</table>{tail}"


def _hints(samples: dict | None, steps: list) -> str:
    hints = [x[len("hint: "):] for s in steps for x in s["lines"] if x.startswith("hint: ")]
    if not hints:
        return ""
    return "".join(f'<p class="hint"><b>Hint:</b> {_e(h)}</p>' for h in hints)


def _renders(rows: list) -> str:
    out = []
    for r in rows:
        verdict = "the same as the chapter's" if r["passed"] else "differs from the chapter's"
        figures = "".join(f"<tr><td>{_e(k)}</td><td class=num>{_e(v)}</td></tr>" for k, v in r["figures"].items())
        out.append(
            f'<section class="render {"ok" if r["passed"] else "wrong"}">'
            f"<h3>{_e(r['name'])}: {verdict}</h3><p>{_e(r['words'])}</p>"
            f'<div class="trio">'
            f'<figure><img src="{_e(r["yours"])}" alt="yours"><figcaption>yours</figcaption></figure>'
            f'<figure><img src="{_e(r["chapter"])}" alt="the chapter\'s"><figcaption>the chapter\'s</figcaption>'
            f"</figure>"
            + (f'<figure><img src="{_e(r["difference"])}" alt="|difference|"><figcaption>|difference| x16'
               f"</figcaption></figure>" if r["difference"] else
               '<figure><div class="nodiff">no pixel differs</div><figcaption>|difference|</figcaption></figure>')
            + "</div>"
            f"<details><summary>figures</summary><table class=figures>{figures}</table>"
            f"<p class=small>the render: <code>{_e(r['command'])}</code>; the chapter's picture: "
            f"{_e(r['made'])}</p></details></section>")
    return "".join(out)


def page(result: dict, rows: list) -> str:
    """The report's HTML from check()'s result and its render rows."""
    samples = result.get("samples")
    first = ""
    if samples and not samples["passed"]:
        first = ("<h2>What is wrong</h2>"
                 f"<p>{_e(samples['failed'])} of {_e(samples['count'])} sampled inputs give the wrong value. "
                 f"The first: <b>{_e(samples['first'])}</b></p>")
    return TEMPLATE.read_text().format(
        title=_e(f"{result['exercise']}: {'pass' if result['passed'] else 'not yet'}"),
        verdict_class="ok" if result["passed"] else "wrong",
        verdict=_e("Your function matches the chapter." if result["passed"] else "Not yet: something differs."),
        exercise=_e(result["exercise"]), section=_e(result["section"]), formula=_e(result["formula"]),
        file=_e(result["file"]), steps=_step_rows(result["steps"], samples), first=first,
        inputs=_inputs_table(samples), hints=_hints(samples, result["steps"]),
        renders=_renders(rows) or "<p>The scenes are rendered once your function compiles.</p>")


def write(result: dict, rows: list, folder: Path) -> Path:
    from shadelab.output import files
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "report.html"
    files.write_text(path, page(result, rows))
    return path
