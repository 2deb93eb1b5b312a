"""`shadelab explain [5.2]`: each of the chapter's equations with the lines that compute it on
every side, GLSL, NumPy and the fixed-function GL call (shadelab.teach.equations finds them by
their tags); and `shadelab docs [-o DIR]`, the documentation site (shadelab.teach.site), whose
student guide shows each equation with its lines.
"""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from shadelab.errors import UsageError
from shadelab.teach import site
from shadelab.teach.equations import EQUATIONS, SIDES, Equation, scan

if TYPE_CHECKING:
    import argparse


def select(prefix: str | None) -> list[Equation]:
    if not prefix:
        return list(EQUATIONS)
    chosen = [e for e in EQUATIONS if e.id == prefix or e.id.startswith(prefix + ".")]
    if not chosen:
        raise UsageError(f"no equation {prefix!r} (the chapter's are {', '.join(e.id for e in EQUATIONS)})")
    return chosen


# ------------------------------------------------------------------ shadelab explain

def explain_text(prefix: str | None = None) -> str:
    tags = scan()
    out = []
    for e in select(prefix):
        out.append(f"{e.id}  {e.title}\n    {e.text}")
        for side in SIDES:
            lines = tags.get(e.id, {}).get(side, [])
            if not lines and side == "GL" and e.gl_none:
                out.append(f"  {side}: none: {e.gl_none}")
                continue
            out.append(f"  {side}:" + ("" if lines else " (no line)"))
            for x in sorted(lines, key=lambda x: not x.student):
                code = x.code.replace("\n", "\n" + " " * 8)
                note = f"  ({x.kind})" if x.kind else ""
                out.append(f"    {x.file}:{x.line}{note}\n        {code}")
        out.append("")
    return "\n".join(out)


# ------------------------------------------------------------------------ the commands

DOCS_PAGE = f"{site.EQUATIONS_PAGE}.html"      # the site's page of every equation with its lines


def add_parser(sub: argparse._SubParsersAction) -> None:
    e = sub.add_parser("explain", help="print the chapter's equations with their GLSL, NumPy and GL lines")
    e.add_argument("equation", nargs="?", help="an equation or section: 5.1.1, 5.2, 5.2.H, ... (default: all)")
    e.set_defaults(run=run_explain)
    d = sub.add_parser("docs", help="build the documentation site from README.md and docs/*.md (static, no network)")
    d.add_argument("-o", "--output", default="site", metavar="DIR",
                   help="folder for the site: index.html, one page per docs/*.md, playground.html (default site/)")
    d.add_argument("--atlas", metavar="DIR", help="an atlas run (shadelab atlas --out DIR) to include as atlas/")
    d.set_defaults(run=site.run)


def run_explain(args: argparse.Namespace) -> int:
    sys.stdout.write(explain_text(args.equation))
    return 0

