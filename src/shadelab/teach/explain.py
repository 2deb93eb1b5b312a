"""The chapter's equations mapped to the lines that compute them.

A line that implements an equation carries a tag, `// @eq 5.1.1` in GLSL, `# @eq 5.1.1` in Python,
on the GLSL side (glsl/), the NumPy side (lighting.py, the rasterizer) and the fixed-function GL
side (the legacy backend's GL calls). `shadelab explain [5.2]` prints each equation with its
lines; `shadelab docs [-o DIR]` writes one static page (MathML, no network) with equation |
GLSL | NumPy | GL call. tests/test_teach_explain.py fails when an equation lacks a line on a side
(fixed-function GL has no Phong model and no per-fragment lighting: those two equations say why
instead, and the test holds them to it).
"""

from __future__ import annotations

import html
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from shadelab import shaders
from shadelab.errors import UsageError

if TYPE_CHECKING:
    import argparse

SRC = Path(__file__).resolve().parent.parent
TAG = re.compile(r"(?://|#)\s*@eq\s+((?:\d+(?:\.\d+)*(?:\.[A-Z])?(?:\s+|$))+)")
SIDES = ("GLSL", "NumPy", "GL")


# ------------------------------------------------------------------ MathML, small helpers

def _mi(x: str) -> str:
    return f"<mi>{html.escape(x)}</mi>"


def _mo(x: str) -> str:
    return f"<mo>{html.escape(x)}</mo>"


def _mn(x: str) -> str:
    return f"<mn>{x}</mn>"


def _sub(base: str, s: str) -> str:
    return f"<msub>{_mi(base)}{_mi(s)}</msub>"


def _row(*xs: str) -> str:
    return "<mrow>" + "".join(xs) + "</mrow>"


def _frac(a: str, b: str) -> str:
    return f"<mfrac>{_row(a)}{_row(b)}</mfrac>"


def _sup(base: str, s: str) -> str:
    return f"<msup>{base}{s}</msup>"


def _paren(*xs: str) -> str:
    return _mo("(") + "".join(xs) + _mo(")")


def _math(*xs: str) -> str:
    return '<math display="block">' + "".join(xs) + "</math>"


def _mspace() -> str:
    return '<mspace width="1em"/>'


DOT = _mo("\u00b7")
LN = _paren(_mi("L"), DOT, _mi("N"))


@dataclass(frozen=True)
class Equation:
    id: str            # what a tag names: 5.1.1, 5.2.H, ...
    title: str
    text: str          # the chapter's formula in plain text
    mathml: str
    gl_none: str = ""  # why fixed-function GL has no call for it (empty: it has one)


EQUATIONS = (
    Equation("5.1.1", "Diffuse reflection (Lambert's law)", "Id = Ii Kd (L.N), L and N unit vectors",
             _math(_sub("I", "d"), _mo("="), _sub("I", "i"), _sub("K", "d"), LN)),
    Equation("5.1.2", "Ambient light", "I = Ia Ka + Ii Kd (L.N)",
             _math(_mi("I"), _mo("="), _sub("I", "a"), _sub("K", "a"), _mo("+"), _sub("I", "i"), _sub("K", "d"), LN)),
    Equation("5.1.3", "Distance factor", "I = Ia Ka + Id Kd (L.N) / d,  d = the distance factor "
             "(OpenGL: 1 / d = 1 / (kc + kl dist + kq dist^2))",
             _math(_mi("I"), _mo("="), _sub("I", "a"), _sub("K", "a"), _mo("+"),
                   _frac(_sub("I", "d") + _sub("K", "d") + LN, _mi("d")))),
    Equation("5.2.R", "Specular reflection, Phong's (R.V)^n", "I = Ra Ia + [kd Id (L.N)] + li Ks (R.V)^n / d,  "
             "R = (2 N.L) N - L",
             _math(_mi("I"), _mo("="), _sub("R", "a"), _sub("I", "a"), _mo("+"),
                   _mo("["), _sub("k", "d"), _sub("I", "d"), LN, _mo("]"), _mo("+"),
                   _frac(_sub("l", "i") + _sub("K", "s") + _sup(_paren(_mi("R"), DOT, _mi("V")), _mi("n")), _mi("d")),
                   _mo(","), _mspace(), _mi("R"), _mo("="), _paren(_mn("2"), _mi("N"), DOT, _mi("L")), _mi("N"),
                   _mo("\u2212"), _mi("L")),
             gl_none="fixed-function GL has only Blinn's half vector (OpenGL 2.1, section 2.14.1): the legacy "
                     "backend refuses --specular-model phong"),
    Equation("5.2.H", "Specular reflection, Blinn's half vector (N.H)^n", "I = Ia Ka + [Ii Kd (L.N) + Ks (N.H)^n] / d,"
             "  H = (L + V) / |L + V|",
             _math(_mi("I"), _mo("="), _sub("I", "a"), _sub("K", "a"), _mo("+"),
                   _frac(_mo("[") + _sub("I", "i") + _sub("K", "d") + LN + _mo("+") + _sub("K", "s")
                         + _sup(_paren(_mi("N"), DOT, _mi("H")), _mi("n")) + _mo("]"), _mi("d")),
                   _mo(","), _mspace(), _mi("H"), _mo("="),
                   _frac(_mi("L") + _mo("+") + _mi("V"), _mo("|") + _mi("L") + _mo("+") + _mi("V") + _mo("|")))),
    Equation("5.3", "Gouraud shading", "light each vertex (N_v = sum N_k / |sum N_k|), then interpolate: "
             "Ia = t I1 + (1 - t) I2 along the edges, Is between them along the scanline",
             _math(_sub("I", "a"), _mo("="), _mi("t"), _sub("I", "1"), _mo("+"),
                   _paren(_mn("1"), _mo("\u2212"), _mi("t")), _sub("I", "2"), _mo(","), _mspace(),
                   _sub("I", "s"), _mo("="), _frac(_mn("1"), _sub("x", "b") + _mo("\u2212") + _sub("x", "a")),
                   _mo("["), _sub("I", "a"), _paren(_sub("x", "b"), _mo("\u2212"), _sub("x", "s")), _mo("+"),
                   _sub("I", "b"), _paren(_sub("x", "s"), _mo("\u2212"), _sub("x", "a")), _mo("]"))),
    Equation("5.4", "Phong shading", "interpolate the vertex normals (Na, Nb along the edges, Ns along the "
             "scanline) and apply the lighting model at every point",
             _math(_sub("N", "s"), _mo("="), _frac(_mn("1"), _sub("x", "b") + _mo("\u2212") + _sub("x", "a")),
                   _mo("["), _sub("N", "a"), _paren(_sub("x", "b"), _mo("\u2212"), _sub("x", "s")), _mo("+"),
                   _sub("N", "b"), _paren(_sub("x", "s"), _mo("\u2212"), _sub("x", "a")), _mo("]")),
             gl_none="fixed-function GL lights vertices only; lighting each fragment needs a shader "
                     "(the legacy backend refuses --shading phong)"),
)


# ------------------------------------------------------------------ the tags

@dataclass(frozen=True)
class Line:
    side: str       # GLSL | NumPy | GL
    file: str       # relative to the repository (glsl/...) or to src/shadelab (lighting.py, ...)
    line: int
    code: str       # the statement, its tag and comment removed


def source_files() -> dict[str, list[tuple[str, Path]]]:
    """Where each side's tags are looked for."""
    glsl = shaders.glsl_dir()
    glsl_files = sorted(p for p in glsl.rglob("*") if p.suffix in (".glsl", ".vert", ".frag"))
    numpy_files = [SRC / "maths" / "lighting.py", *sorted((SRC / "rasterizer").glob("*.py"))]
    return {
        "GLSL": [(f"glsl/{p.relative_to(glsl).as_posix()}", p) for p in glsl_files],
        "NumPy": [(p.relative_to(SRC).as_posix(), p) for p in numpy_files],
        "GL": [("backends/legacy.py", SRC / "backends" / "legacy.py")],
    }


def _strip_comment(code: str, side: str) -> str:
    marker = "//" if side == "GLSL" else "#"
    return code.split(marker, 1)[0].rstrip() if marker in code else code.rstrip()


def _statement(lines: list[str], k: int, side: str) -> str:
    """The tagged line and its continuation lines (an open bracket, a GLSL line with no ';')."""
    out = [_strip_comment(lines[k], side)]
    j = k
    while j + 1 < len(lines) and len(out) < 4:
        text = "\n".join(out)
        if side == "GLSL":
            if text.rstrip().endswith((";", "{", "}")) or not text.strip():
                break
        elif sum(text.count(a) - text.count(b) for a, b in ("()", "[]", "{}")) <= 0:
            break
        j += 1
        out.append(_strip_comment(lines[j], side))
    return textwrap.dedent("\n".join(out))


def scan() -> dict[str, dict[str, list[Line]]]:
    """{equation id: {side: [Line, ...]}} over every tag found (unknown ids too)."""
    found: dict[str, dict[str, list[Line]]] = {}
    for side, files in source_files().items():
        for label, path in files:
            lines = path.read_text().splitlines()
            for k, text in enumerate(lines):
                m = TAG.search(text)
                if not m:
                    continue
                for eq in m.group(1).split():
                    found.setdefault(eq, {s: [] for s in SIDES})[side].append(
                        Line(side, label, k + 1, _statement(lines, k, side)))
    return found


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
            for x in lines:
                code = x.code.replace("\n", "\n" + " " * 8)
                out.append(f"    {x.file}:{x.line}\n        {code}")
        out.append("")
    return "\n".join(out)


# ------------------------------------------------------------------ shadelab docs

DOCS_PAGE = "equations.html"
DOCS_STYLE = """
body { font: 15px/1.45 system-ui, sans-serif; margin: 1.5em; background: #fafafa; color: #222; max-width: 84em; }
h1 { font-size: 1.4em; margin: 0 0 .2em; } p.lead { margin: 0 0 1em; color: #444; }
table { border-collapse: collapse; width: 100%; }
th, td { border: 1px solid #ccc; padding: 8px; vertical-align: top; background: #fff; text-align: left; }
th { background: #eee; }
td.eq { width: 22em; } td.eq .id { font-weight: bold; } td.eq .plain { font-size: 12px; color: #555; }
math { font-size: 1.15em; margin: .4em 0; }
pre { margin: 0 0 .6em; font-size: 12px; white-space: pre-wrap; }
.where { font-size: 11px; color: #666; display: block; }
td.none { color: #777; font-style: italic; }
"""
DOCS_ONLOAD = """
<script>
window.addEventListener("load", function () {
  var maths = Array.prototype.slice.call(document.querySelectorAll("math"));
  var laid = maths.filter(function (m) { var r = m.getBoundingClientRect(); return r.width > 0 && r.height > 0; });
  document.body.setAttribute("data-equations", String(document.querySelectorAll("tr.equation").length));
  document.body.setAttribute("data-math", String(maths.length));
  document.body.setAttribute("data-math-laid-out", String(laid.length));
  // laid out as MathML: each fraction's numerator sits above its denominator
  var fracs = Array.prototype.slice.call(document.querySelectorAll("mfrac"));
  var stacked = fracs.filter(function (f) {
    var a = f.children[0].getBoundingClientRect(), b = f.children[1].getBoundingClientRect();
    return a.bottom <= b.top + 1; });
  document.body.setAttribute("data-fractions", String(fracs.length));
  document.body.setAttribute("data-fractions-stacked", String(stacked.length));
  document.body.setAttribute("data-loaded", "yes");
});
</script>
"""


def docs_html() -> str:
    tags = scan()
    rows = []
    for e in EQUATIONS:
        cells = [f'<td class="eq"><span class="id">{e.id}</span> {html.escape(e.title)}{e.mathml}'
                 f'<span class="plain">{html.escape(e.text)}</span></td>']
        for side in SIDES:
            lines = tags.get(e.id, {}).get(side, [])
            if not lines and side == "GL" and e.gl_none:
                cells.append(f'<td class="none">{html.escape(e.gl_none)}</td>')
                continue
            cells.append("<td>" + "".join(f'<span class="where">{html.escape(x.file)}:{x.line}</span>'
                                          f"<pre>{html.escape(x.code.strip())}</pre>" for x in lines) + "</td>")
        rows.append(f'<tr class="equation" id="eq-{e.id}">' + "".join(cells) + "</tr>")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<title>shadelab: the chapter's equations and their lines</title>"
            f"<style>{DOCS_STYLE}</style></head><body>"
            "<h1>The basic lighting model: each equation and the lines that compute it</h1>"
            "<p class=\"lead\">Chapter 5, sections 5.1&ndash;5.4. GLSL: <code>glsl/</code> (the chunks a student "
            "reads, and <code>glsl/exact/</code>, what the gl backend renders); NumPy: "
            "<code>src/shadelab/lighting.py</code> and the rasterizer; GL call: the fixed-function witness, "
            "<code>src/shadelab/backends/legacy.py</code>. "
            "Each line carries a tag <code>@eq ID</code>.</p>"
            "<table><thead><tr><th>equation</th><th>GLSL</th><th>NumPy</th><th>GL call</th></tr></thead><tbody>"
            + "\n".join(rows) + f"</tbody></table>{DOCS_ONLOAD}</body></html>\n")


# ------------------------------------------------------------------------ the commands

def add_parser(sub: argparse._SubParsersAction) -> None:
    e = sub.add_parser("explain", help="print the chapter's equations with their GLSL, NumPy and GL lines")
    e.add_argument("equation", nargs="?", help="an equation or section: 5.1.1, 5.2, 5.2.H, ... (default: all)")
    e.set_defaults(run=run_explain)
    d = sub.add_parser("docs", help="write a static page: equation | GLSL | NumPy | GL call (MathML, no network)")
    d.add_argument("-o", "--output", default="docs", metavar="DIR",
                   help=f"folder for {DOCS_PAGE} (default docs/)")
    d.set_defaults(run=run_docs)


def run_explain(args: argparse.Namespace) -> int:
    sys.stdout.write(explain_text(args.equation))
    return 0


def run_docs(args: argparse.Namespace) -> int:
    from shadelab.output import files
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    files.write_text(out / DOCS_PAGE, docs_html())
    print(out / DOCS_PAGE)
    return 0
