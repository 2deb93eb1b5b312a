"""What an image run says where a pull request is read: a Markdown job summary and one workflow
command per failing reference.

The rows are the report's (shadelab.qa.report.write_report: name, verdict, reason, command,
figures as Comparison.to_json()) plus `file`, the reference's path. The summary goes to the file
GitHub Actions names in GITHUB_STEP_SUMMARY (appended, as every step's writers do), or to the
file a run names itself; the annotations are `::error file=...,title=...::reason` lines on stdout
when GITHUB_ACTIONS is set ("Workflow commands for GitHub Actions": setting an error message, and
its escaping of data and of properties).
"""

from __future__ import annotations

import os
from pathlib import Path

from shadelab.output import files
from shadelab.qa import report

STEP_SUMMARY_ENV = "GITHUB_STEP_SUMMARY"
ACTIONS_ENV = "GITHUB_ACTIONS"
TABLE_ROWS = 8          # failing references in the table at most, so that the summary fits one screen
GROUP_LINES = 6         # ... and groups of them by what they share


def failing(rows: list) -> list:
    """The failing rows, largest difference first (then by name)."""
    bad = [r for r in rows if r.get("verdict") == "fail"]
    return sorted(bad, key=lambda r: (-((r.get("figures") or {}).get("maxerror") or 0.0), r["name"]))


def _cell(text: object) -> str:
    """Text for one cell of a Markdown table: one line, | escaped, no HTML."""
    s = " ".join(str(text).split())
    return s.replace("\\", "\\\\").replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;")


def figures(f: dict) -> dict:
    """The table's figures of one comparison (Comparison.to_json()): '-' where it has none."""
    if f.get("maxerror") is None:
        return {"over": "-", "largest": "-", "flip": "-", "rule": None}
    n = f.get("npixels") or 1
    w = f.get("worst_pixel") or {}
    th = f.get("thresholds") or {}
    rule = (None if th.get("fail") is None else
            f"a pixel more than {th['fail'] * 255:.3g}/255 off fails, {th.get('failpercent') or 0:g}% may")
    return {"over": f"{f['nfail']} ({100.0 * f['nfail'] / n:.2f}%)",
            "largest": f"{f['maxerror'] * 255:.1f}/255 at ({w.get('x')}, {w.get('y')})",
            "flip": "-" if f.get("flip_mean") is None else f"{f['flip_mean']:.4f}", "rule": rule}


def markdown(rows: list, title: str, mode: str | None = None, why: str | None = None) -> str:
    """The job summary: the mode and why, how many passed, what the failing ones share
    (report.failure_groups), a table of the failing ones, the largest TABLE_ROWS of them."""
    bad = failing(rows)
    shown = [(r, figures(r.get("figures") or {})) for r in bad[:TABLE_ROWS]]
    rules = {g["rule"] for _, g in shown}
    said_once = len(rules) == 1 and None not in rules         # one rule for every row: said above it
    head = [f"**{_cell(mode)} mode**: {_cell(why or '')}."] if mode else []
    head.append(f"{len(rows) - len(bad)} of {len(rows)} references passed"
                + (f", {len(bad)} failed (largest difference first)." if bad else "."))
    if said_once:
        head.append(f"The rule: {shown[0][1]['rule']}.")
    lines = [f"## {_cell(title)}: {'FAIL' if bad else 'PASS'}", "", " ".join(head), ""]
    groups = report.failure_groups(rows)
    if groups:
        names = [f"{_cell(g['key'])} = {_cell(g['value'])} ({len(g['names'])})" for g in groups[:GROUP_LINES]]
        more = f", and {len(groups) - GROUP_LINES} more groups" if len(groups) > GROUP_LINES else ""
        lines += ["Shared by the failing ones: " + "; ".join(names) + more + ".", ""]
    if bad:
        lines += ["| reference | pixels over | largest, where | FLIP mean | reproduce |", "|---|---|---|---|---|"]
        for r, g in shown:
            if g["largest"] == "-":
                over = _cell(r.get("reason", "-"))             # no figures: why
            elif said_once or g["rule"] is None:
                over = g["over"]
            else:
                over = f"{g['over']}: {g['rule']}"
            lines.append(f"| {_cell(r['name'])} | {over} | {g['largest']} | {g['flip']} "
                         f"| `{_cell(r.get('command', '')).replace('`', '')}` |")
        if len(bad) > TABLE_ROWS:
            lines.append(f"\n{len(bad) - TABLE_ROWS} more failing, smaller differences: every one in the "
                         f"report ({report.REPORT_PAGE}) and in the ::error annotations.")
        lines.append("")
    return "\n".join(lines) + "\n"


def _data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _property(text: str) -> str:
    return _data(text).replace(":", "%3A").replace(",", "%2C")


def annotations(rows: list) -> list[str]:
    """One `::error file=...,title=...::reason` line per failing row."""
    out = []
    for r in failing(rows):
        title = f"image {r['name']} differs from its reference"
        reason = " ".join(str(r.get("reason", "")).split())
        g = figures(r.get("figures") or {})
        if g["largest"] != "-":
            reason += f"; largest difference {g['largest']}, FLIP mean {g['flip']}"
        where = f"file={_property(str(r['file']))}," if r.get("file") else ""
        out.append(f"::error {where}title={_property(title)}::{_data(reason)}")
    return out


def summary_file(given: str | os.PathLike | None) -> tuple[Path | None, bool]:
    """(where the summary goes, whether to append): the file given, else GITHUB_STEP_SUMMARY's."""
    if given:
        return Path(given), False
    env = os.environ.get(STEP_SUMMARY_ENV)
    return (Path(env), True) if env else (None, False)


def write(rows: list, given: str | os.PathLike | None, title: str, mode: str | None = None,
          why: str | None = None) -> Path | None:
    """The summary written where summary_file says (None: nowhere asked)."""
    path, append = summary_file(given)
    if path is None:
        return None
    text = markdown(rows, title, mode, why)
    if append:
        with open(path, "a", encoding="utf-8") as f:
            f.write(text)
    else:
        files.write_text(path, text)
    return path


def in_actions() -> bool:
    return bool(os.environ.get(ACTIONS_ENV))
