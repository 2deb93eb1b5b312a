"""shadelab docs -o DIR: the documentation site, one static page per Markdown file (README.md as
index.html, every docs/*.md as NAME.html), the playground beside them, and an atlas run when one
is given (--atlas). No network: MathML for the formulas ($...$ and $$...$$ in the Markdown, the
TeX subset of shadelab.teach.mathml), images by relative path, the styles inline.

Two comments in the Markdown are filled in at build time, so that no code is copied by hand:

    <!-- shadelab:equation 5.1.1 -->   the equation rendered, with its tagged lines read from the
                                        files now (shadelab.teach.explain.scan): GLSL (the plain
                                        profile; the exact profile's behind a toggle), NumPy, GL call
    <!-- shadelab:glsl chunks/lambert.glsl -->   a chunk's text, read from glsl/

On GitHub the comments show nothing and the text around them reads on its own.
"""

from __future__ import annotations

import html
import re
import shutil
from pathlib import Path

from shadelab.errors import UsageError
from shadelab.teach.mathml import mathml


def _sources_root() -> Path:
    """The checkout this module runs from, or, installed, the copy of README.md, docs/, LICENSE
    and CHANGELOG.md the wheel ships beside the package (pyproject's force-include)."""
    checkout = Path(__file__).resolve().parents[3]
    if (checkout / "README.md").is_file() and (checkout / "docs").is_dir():
        return checkout
    return Path(__file__).resolve().parents[1] / "docs_sources"


REPO = _sources_root()
DIRECTIVE = re.compile(r"<!--\s*shadelab:(\w+)\s+(\S+)\s*-->")
DISPLAY_MATH = re.compile(r"\$\$(.+?)\$\$", re.S)
INLINE_MATH = re.compile(r"(?<![\\$\w])\$(?!\s)([^$\n]+?)(?<!\s)\$(?![\w$])")
CODE_SPAN = re.compile(r"(`+)(.+?)\1", re.S)
FENCE = re.compile(r"^(```|~~~).*?^\1", re.S | re.M)
TITLES = {"index": "shadelab", "user-guide": "User guide", "image-tests": "Image tests", "student-guide":
          "Student guide", "atlas": "The atlas", "architecture": "Architecture", "ci": "CI", "install": "Install"}
ORDER = ("index", "install", "user-guide", "image-tests", "student-guide", "atlas", "architecture", "ci")


def sources(root: Path = REPO) -> dict[str, Path]:
    """{page name: Markdown file}: README.md as index, then docs/*.md (every one)."""
    docs = root / "docs"
    if not (root / "README.md").is_file() or not docs.is_dir():
        raise UsageError(f"the documentation's sources (README.md, docs/) are not in {root}")
    pages = {"index": root / "README.md"}
    for p in sorted(docs.glob("*.md")):
        pages[p.stem] = p
    return dict(sorted(pages.items(), key=lambda kv: (ORDER.index(kv[0]) if kv[0] in ORDER else len(ORDER), kv[0])))


def _md():
    from markdown_it import MarkdownIt
    return MarkdownIt("commonmark", {"html": True, "linkify": False, "typographer": False}).enable("table")


# ------------------------------------------------------------------ the equation blocks

def _code(lines, lang: str) -> str:
    """The lines in one block, each under its file:line."""
    if not lines:
        return ""
    return (f'<pre><code class="{lang}">'
            + "\n".join(f'<span class="where">{html.escape(x.file)}:{x.line}</span>\n{html.escape(x.code.strip())}'
                        for x in lines) + "</code></pre>")


def equation_html(eq_id: str, tags: dict | None = None, formula: bool = True) -> str:
    """One equation: its formula (unless the page shows it already), then its GLSL, NumPy and GL
    lines as the files hold them now."""
    from shadelab.teach import explain

    tags = explain.scan() if tags is None else tags
    e = next((x for x in explain.EQUATIONS if x.id == eq_id), None)
    if e is None:
        raise UsageError(f"docs: no equation {eq_id!r} (the chapter's are "
                         f"{', '.join(x.id for x in explain.EQUATIONS)})")
    sides = tags.get(e.id, {})
    parts = [f'<div class="equation" id="eq-{e.id}">'
             + (f'<div class="formula">{e.mathml}</div>' if formula else "")]
    names = {"GLSL": "GLSL (glsl/)", "NumPy": "NumPy (src/shadelab/)", "GL": "fixed-function GL call"}
    for side in explain.SIDES:
        lines = sides.get(side, [])
        plain = [x for x in lines if x.student]
        other = [x for x in lines if not x.student]
        parts.append(f'<div class="side"><div class="label">{names[side]}</div>')
        if not lines and side == "GL" and e.gl_none:
            parts.append(f'<p class="none">none: {html.escape(e.gl_none)}</p>')
        parts.append(_code(plain, "glsl" if side == "GLSL" else "python"))
        if other:
            what = "the exact profile's lines (Mesa's order)" if side == "GLSL" else "the rasterizer's interpolation"
            parts.append(f'<details><summary>{what}</summary>{_code(other, "glsl" if side == "GLSL" else "python")}'
                         "</details>")
        parts.append("</div>")
    parts.append("</div>")
    return "".join(parts)


def glsl_html(path: str) -> str:
    from shadelab import shaders

    p = shaders.glsl_dir() / path
    if not p.is_file():
        raise UsageError(f"docs: no GLSL file {path} in glsl/")
    return f'<div class="where">glsl/{html.escape(path)}</div><pre><code class="glsl">' \
           f"{html.escape(p.read_text())}</code></pre>"


# ------------------------------------------------------------------ Markdown to a page

def _protect(text: str) -> tuple[str, dict[str, str]]:
    """Math to MathML, kept out of Markdown's way under placeholders (fences and code spans
    keep their dollars)."""
    held: dict[str, str] = {}

    def hold(value: str) -> str:
        key = f"MATHHOLD{len(held)}X"
        held[key] = value
        return key

    pieces, last = [], 0
    for m in FENCE.finditer(text):
        pieces.append((text[last:m.start()], True))
        pieces.append((m.group(0), False))
        last = m.end()
    pieces.append((text[last:], True))
    out = []
    for chunk, prose in pieces:
        if not prose:
            out.append(chunk)
            continue
        spans, k = [], 0
        for m in CODE_SPAN.finditer(chunk):
            spans.append((chunk[k:m.start()], True))
            spans.append((m.group(0), False))
            k = m.end()
        spans.append((chunk[k:], True))
        for s, is_text in spans:
            if is_text:
                s = DISPLAY_MATH.sub(lambda m: "\n\n" + hold(mathml(m.group(1).strip())) + "\n\n", s)
                s = INLINE_MATH.sub(lambda m: hold(mathml(m.group(1), display=False)), s)
            out.append(s)
    return "".join(out), held


def _target(url: str, source: Path, root: Path, names: dict[Path, str]) -> str:
    """A link or image in `source` as the site has it: Markdown files by their page, docs/images by
    images/; anything else as written."""
    if re.match(r"^[a-z]+:|^#|^/", url):
        return url
    path, _, anchor = url.partition("#")
    if not path:
        return url
    resolved = (source.parent / path).resolve()
    if resolved in names:
        return names[resolved] + (f"#{anchor}" if anchor else "")
    images = (root / "docs" / "images").resolve()
    if resolved.is_relative_to(images):
        return "images/" + resolved.relative_to(images).as_posix() + (f"#{anchor}" if anchor else "")
    if resolved.is_file() and resolved.is_relative_to(root.resolve()):
        # another file of the repository (LICENSE, CHANGELOG.md): the site carries a copy
        return "files/" + resolved.relative_to(root.resolve()).as_posix()
    return url


def render_markdown(source: Path, root: Path, names: dict[Path, str], tags: dict) -> tuple[str, str]:
    """(title, body HTML) of one Markdown file."""
    text, held = _protect(source.read_text())
    body = _md().render(text)

    def directive(m: re.Match) -> str:
        kind, arg = m.group(1), m.group(2)
        if kind == "equation":         # the Markdown shows the formula just above (tests/test_docs.py)
            return equation_html(arg, tags, formula=False)
        if kind == "glsl":
            return glsl_html(arg)
        raise UsageError(f"{source}: unknown directive shadelab:{kind}")

    body = DIRECTIVE.sub(directive, body)
    for key, value in held.items():
        body = body.replace(f"<p>{key}</p>", value).replace(key, value)
    body = re.sub(r'(href|src)="([^"]*)"',
                  lambda m: f'{m.group(1)}="{html.escape(_target(html.unescape(m.group(2)), source, root, names))}"',
                  body)
    body = re.sub(r"<h([1-4])>(.*?)</h\1>", lambda m: f'<h{m.group(1)} id="{slug(m.group(2))}">{m.group(2)}'
                                                      f"</h{m.group(1)}>", body)
    title = re.search(r"<h1[^>]*>(.*?)</h1>", body)
    return (re.sub(r"<[^>]+>", "", title.group(1)) if title else source.stem), body


def slug(heading_html: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = html.unescape(re.sub(r"<[^>]+>", "", heading_html)).strip().lower()
    return re.sub(r"\s", "-", re.sub(r"[^\w\s-]", "", text))


STYLE = """
* { box-sizing: border-box; }
body { font: 16px/1.55 system-ui, sans-serif; margin: 0; background: #fafafa; color: #1d1d1d; }
nav { background: #243447; padding: .55em 1.5em; font-size: 14px; }
nav a { color: #dfe8f2; margin-right: 1.1em; text-decoration: none; white-space: nowrap; }
nav a.here { color: #fff; font-weight: 600; border-bottom: 2px solid #8fc1ff; }
main { max-width: 58em; margin: 0 auto; padding: 1em 1.5em 3em; }
h1 { font-size: 1.8em; margin: .4em 0 .3em; }
h2 { font-size: 1.35em; margin-top: 1.6em; border-bottom: 1px solid #ddd; }
h3 { font-size: 1.1em; margin-top: 1.3em; }
code { font: 13.5px/1.4 ui-monospace, "DejaVu Sans Mono", monospace; background: #eef0f3; padding: 0 .2em;
       border-radius: 3px; overflow-wrap: anywhere; }
pre { background: #f0f2f5; border: 1px solid #dde1e6; border-radius: 4px; padding: .6em .8em; overflow-x: auto;
      margin: .3em 0 .8em; }
pre code { background: none; padding: 0; overflow-wrap: normal; }
table { border-collapse: collapse; margin: .6em 0; display: block; overflow-x: auto; }
th, td { border: 1px solid #d4d8dd; padding: 4px 9px; vertical-align: top; text-align: left; }
th { background: #eceff2; }
img { max-width: 100%; }
math { font-size: 1.1em; }
math[display="block"] { margin: .5em 0; overflow-x: auto; }
.equation { background: #fff; border: 1px solid #d4d8dd; border-radius: 6px; padding: .5em 1em; margin: .6em 0 1.2em; }
.equation .formula { font-size: 1.15em; }
.equation .label { font-weight: 600; font-size: 13px; color: #3c4a5a; margin-top: .5em; }
.where { font-size: 11.5px; color: #778; }
.none { color: #666; font-style: italic; margin: .2em 0; }
details { margin: .2em 0 .6em; } summary { cursor: pointer; color: #2a5b8f; font-size: 14px; }
figure { margin: 1em 0; } figcaption { font-size: 13px; color: #555; }
"""

ONLOAD = """
<script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  var maths = Array.prototype.slice.call(document.querySelectorAll("math"));
  var laid = maths.filter(function (m) { var r = m.getBoundingClientRect(); return r.width > 0 && r.height > 0; });
  var fracs = Array.prototype.slice.call(document.querySelectorAll("mfrac"));
  var stacked = fracs.filter(function (f) {
    var a = f.children[0].getBoundingClientRect(), b = f.children[1].getBoundingClientRect();
    return a.bottom <= b.top + 1; });
  var b = document.body;
  b.setAttribute("data-images", String(imgs.length));
  b.setAttribute("data-images-ok", String(imgs.length - broken.length));
  b.setAttribute("data-images-broken", broken.map(function (i) { return i.getAttribute("src"); }).join(" "));
  b.setAttribute("data-math", String(maths.length));
  b.setAttribute("data-math-laid-out", String(laid.length));
  b.setAttribute("data-fractions", String(fracs.length));
  b.setAttribute("data-fractions-stacked", String(stacked.length));
  b.setAttribute("data-equations", String(document.querySelectorAll("div.equation").length));
  b.setAttribute("data-loaded", "yes");
});
</script>
"""


HERE = ' class="here"'


def _nav(pages: dict[str, str], here: str, extras: list[tuple[str, str]]) -> str:
    links = [f'<a href="{name}.html"{HERE if name == here else ""}>{html.escape(title)}</a>'
             for name, title in pages.items()]
    links += [f'<a href="{href}">{html.escape(title)}</a>' for title, href in extras]
    return "<nav>" + "".join(links) + "</nav>"


def build(out: Path, atlas: Path | None = None, root: Path = REPO) -> list[Path]:
    """Write the site into `out`; returns the pages written (HTML)."""
    from shadelab.output import files
    from shadelab.teach import explain, playground

    pages = sources(root)
    if atlas is not None and not (atlas / "index.html").is_file():
        raise UsageError(f"--atlas {atlas}: no index.html there (shadelab atlas --out {atlas} makes one)")
    names = {p.resolve(): f"{name}.html" for name, p in pages.items()}
    out.mkdir(parents=True, exist_ok=True)
    images = root / "docs" / "images"
    if images.is_dir():
        shutil.copytree(images, out / "images", dirs_exist_ok=True)
    playground.write(out / "playground.html")
    extras = [("Equations", f"{EQUATIONS_PAGE}.html"), ("Playground", "playground.html")]
    if atlas is not None:
        if (out / "atlas").resolve() != atlas.resolve():
            shutil.copytree(atlas, out / "atlas", dirs_exist_ok=True)
    if (out / "atlas" / "index.html").is_file():
        extras.append(("Atlas (run)", "atlas/index.html"))
    tags = explain.scan()
    rendered = {name: render_markdown(p, root, names, tags) for name, p in pages.items()}
    titles = {name: TITLES.get(name, title) for name, (title, _) in rendered.items()}
    rendered[EQUATIONS_PAGE] = ("The chapter's equations and their lines", equations_body(tags))
    for name, (title, body) in rendered.items():
        files.write_text(out / f"{name}.html", _page(title, body, _nav(titles, name, extras)))
        for rel in re.findall(r'href="files/([^"#]+)"', body):
            (out / "files" / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / html.unescape(rel), out / "files" / html.unescape(rel))
    return [out / f"{name}.html" for name in rendered]


EQUATIONS_PAGE = "equations"


def equations_body(tags: dict) -> str:
    """One page with every equation's block, in the chapter's order: the student guide's
    equations without its prose, for looking a line up."""
    from shadelab.teach import explain

    return ("<h1>The chapter's equations and the lines that compute them</h1>"
            '<p>Each block: the formula as the code computes it, then the GLSL line (the plain profile, '
            "<code>glsl/chunks/</code>), the NumPy line and the fixed-function GL call. Every line carries a tag "
            '<code>@eq ID</code>; <code>shadelab explain ID</code> prints the same. The words around them: '
            '<a href="student-guide.html">the student guide</a>.</p>'
            + "".join(f'<h2 id="{e.id}">{e.id} {html.escape(e.title)}</h2>{equation_html(e.id, tags)}'
                      for e in explain.EQUATIONS))


def _page(title: str, body: str, nav: str) -> str:
    full = title if title == "shadelab" else f"{title} - shadelab"
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{html.escape(full)}</title><style>{STYLE}</style></head>\n<body>"
            f"{nav}<main>\n{body}</main>{ONLOAD}</body></html>\n")


# ------------------------------------------------------------------ the figure of N, L, V, R, H

def vectors_svg() -> str:
    """The five unit vectors at a point P of a surface, drawn to scale: N up, L from the light,
    V to the eye, R = 2 (N.L) N - L (L mirrored about N), H = (L + V) / |L + V|."""
    import math

    def unit(deg: float) -> tuple[float, float]:
        return math.cos(math.radians(deg)), math.sin(math.radians(deg))

    N, L, V = (0.0, 1.0), unit(90 + 40), unit(90 - 62)
    nl = N[0] * L[0] + N[1] * L[1]
    R = (2 * nl * N[0] - L[0], 2 * nl * N[1] - L[1])
    h = (L[0] + V[0], L[1] + V[1])
    H = (h[0] / math.hypot(*h), h[1] / math.hypot(*h))
    ox, oy, k = 280.0, 250.0, 165.0
    colours = {"N": "#222", "L": "#d08700", "V": "#1f6fd1", "R": "#b03060", "H": "#2e8b57"}
    words = {"N": "N: the surface normal", "L": "L: towards the light", "V": "V: towards the eye",
             "R": "R: L mirrored about N", "H": "H: halfway between L and V"}
    parts = ['<svg xmlns="http://www.w3.org/2000/svg" width="560" height="300" viewBox="0 0 560 300" '
             'font-family="sans-serif" font-size="15">',
             '<title>N, L, V, R and H at a point P of a surface</title>',
             '<defs>' + "".join(f'<marker id="a{n}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="7" '
                                f'markerHeight="7" orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" '
                                f'fill="{c}"/></marker>' for n, c in colours.items()) + "</defs>",
             '<rect x="0" y="0" width="560" height="300" fill="#fff"/>',
             f'<path d="M20,{oy} L540,{oy}" stroke="#888" stroke-width="2"/>',
             f'<path d="M20,{oy} L540,{oy} L540,{oy + 40} L20,{oy + 40} z" fill="#e8ecf1"/>',
             f'<text x="30" y="{oy + 28}" fill="#556">surface</text>',
             f'<circle cx="{ox}" cy="{oy}" r="4" fill="#222"/><text x="{ox + 8}" y="{oy + 20}">P</text>']
    for name, (x, y) in (("N", N), ("L", L), ("V", V), ("R", R), ("H", H)):
        ex, ey = ox + k * x, oy - k * y
        dash = ' stroke-dasharray="6 4"' if name in ("R", "H") else ""
        parts.append(f'<path d="M{ox},{oy} L{ex:.1f},{ey:.1f}" stroke="{colours[name]}" stroke-width="3"{dash} '
                     f'marker-end="url(#a{name})"/>')
        tx, ty = ox + (k + 18) * x, oy - (k + 18) * y
        parts.append(f'<text x="{tx:.1f}" y="{ty + 5:.1f}" fill="{colours[name]}" font-weight="bold" '
                     f'text-anchor="middle">{name}</text>')
    for i, name in enumerate(("N", "L", "V", "R", "H")):
        parts.append(f'<text x="{20 if i < 3 else 350}" y="{20 + 20 * (i if i < 3 else i - 3)}" '
                     f'fill="{colours[name]}">{words[name]}</text>')
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------------ the command

def run(args) -> int:
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out} exists and is not a folder")
    atlas = Path(args.atlas) if getattr(args, "atlas", None) else None
    pages = build(out, atlas)
    print(out / "index.html")
    return 0 if pages else 1
