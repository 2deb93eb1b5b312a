"""shadelab docs -o DIR: the documentation site, one static page per Markdown file (README.md as
index.html, every docs/*.md as NAME.html), the playground beside them, and an atlas run when one
is given (--atlas). No network: MathML for the formulas ($...$ and $$...$$ in the Markdown, the
TeX subset of shadelab.teach.mathml), images by relative path, the styles inline.

Two comments in the Markdown are filled in at build time, so that no code is copied by hand:

    <!-- shadelab:equation 5.1.1 -->   the equation rendered, with its tagged lines read from the
                                        files now (shadelab.teach.explain.scan): GLSL (the plain
                                        profile; the exact profile's behind a toggle), NumPy, GL call
    <!-- shadelab:glsl chunks/lambert.glsl -->   a chunk's text, read from glsl/

On GitHub the comments show nothing and the text around them reads on its own. The pages and
the blocks are the templates site.html and site-blocks.html (shadelab.templates).
"""

from __future__ import annotations

import html
import math
import re
import shutil
from pathlib import Path

from markupsafe import Markup

from shadelab import shaders, templates
from shadelab.errors import UsageError
from shadelab.output import files
from shadelab.teach import equations, playground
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
          "Student guide", "atlas": "The atlas", "architecture": "Architecture", "ci": "CI", "install": "Install",
          "mutation": "Mutation"}
ORDER = ("index", "install", "user-guide", "image-tests", "student-guide", "instructors", "atlas", "architecture", "ci")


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

SIDE_LABELS = {"GLSL": "GLSL (glsl/)", "NumPy": "NumPy (src/shadelab/)", "GL": "fixed-function GL call"}


def equation_html(eq_id: str, tags: dict | None = None, formula: bool = True) -> Markup:
    """One equation: its formula (unless the page shows it already), then its GLSL, NumPy and GL
    lines as the files hold them now."""
    tags = equations.scan() if tags is None else tags
    e = next((x for x in equations.EQUATIONS if x.id == eq_id), None)
    if e is None:
        raise UsageError(f"docs: no equation {eq_id!r} (the chapter's are "
                         f"{', '.join(x.id for x in equations.EQUATIONS)})")
    sides = []
    for side in equations.SIDES:
        lines = tags.get(e.id, {}).get(side, [])
        sides.append({"label": SIDE_LABELS[side], "lang": "glsl" if side == "GLSL" else "python",
                      "none": e.gl_none if not lines and side == "GL" else "",
                      "plain": [x for x in lines if x.student], "other": [x for x in lines if not x.student]})
    return templates.macro("site-blocks.html", "equation")(e, sides, formula)


def glsl_html(path: str) -> Markup:
    """A file of glsl/ as a block, read now."""
    glsl = shaders.glsl_dir()
    p = glsl / path
    if not p.resolve().is_relative_to(glsl.resolve()):
        raise UsageError(f"docs: the GLSL file {path} is outside glsl/")
    if not p.is_file():
        raise UsageError(f"docs: no GLSL file {path} in glsl/")
    return templates.macro("site-blocks.html", "glsl")(path, p.read_text())


# ------------------------------------------------------------------ Markdown to a page

def _protect(text: str) -> tuple[str, dict[str, str]]:
    """Math to MathML, kept out of Markdown's way under placeholders (fences and code spans
    keep their dollars)."""
    held: dict[str, str] = {}

    def hold(value: str) -> str:
        key = f"MATHHOLD{len(held)}X"
        held[key] = value
        return key

    out = []
    for chunk, prose in _split(text, FENCE):
        if not prose:
            out.append(chunk)
            continue
        for s, is_text in _split(chunk, CODE_SPAN):
            if is_text:
                s = DISPLAY_MATH.sub(lambda m: "\n\n" + hold(mathml(m.group(1).strip())) + "\n\n", s)
                s = INLINE_MATH.sub(lambda m: hold(mathml(m.group(1), display=False)), s)
            out.append(s)
    return "".join(out), held


def _split(text: str, pattern: re.Pattern) -> list[tuple[str, bool]]:
    """`text` as (piece, outside) pairs: the runs between `pattern`'s matches (True) and the
    matches themselves (False), in order."""
    pieces, last = [], 0
    for m in pattern.finditer(text):
        pieces += [(text[last:m.start()], True), (m.group(0), False)]
        last = m.end()
    return pieces + [(text[last:], True)]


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


def _rewrite_links(tokens: list, rewrite) -> None:
    """Every link's href and every image's src among Markdown's tokens, through rewrite."""
    for tok in tokens:
        if tok.children:
            _rewrite_links(tok.children, rewrite)
        for attr in ("href", "src"):
            url = tok.attrGet(attr)
            if url is not None:
                tok.attrSet(attr, rewrite(url))


def render_markdown(source: Path, root: Path, names: dict[Path, str], tags: dict) -> tuple[str, str, set[str]]:
    """(title, body HTML, the repository's files it links to: files/PATH) of one Markdown file."""
    text, held = _protect(source.read_text())
    md, env = _md(), {}
    tokens = md.parse(text, env)
    linked = set()

    def rewrite(url: str) -> str:
        target = _target(url, source, root, names)
        if target.startswith("files/"):
            linked.add(target.removeprefix("files/"))
        return target

    _rewrite_links(tokens, rewrite)
    body = md.renderer.render(tokens, md.options, env)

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
    body = re.sub(r"<h([1-4])>(.*?)</h\1>", lambda m: f'<h{m.group(1)} id="{slug(m.group(2))}">{m.group(2)}'
                                                      f"</h{m.group(1)}>", body)
    title = re.search(r"<h1[^>]*>(.*?)</h1>", body)
    # the title as text (the page's <title> and the nav escape it again)
    return (html.unescape(re.sub(r"<[^>]+>", "", title.group(1))) if title else source.stem), body, linked


def slug(heading_html: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = html.unescape(re.sub(r"<[^>]+>", "", heading_html)).strip().lower()
    return re.sub(r"\s", "-", re.sub(r"[^\w\s-]", "", text))


def build(out: Path, atlas: Path | None = None, root: Path = REPO) -> list[Path]:
    """Write the site into `out`; returns the pages written (HTML)."""
    pages = sources(root)
    if atlas is not None and not (atlas / "index.html").is_file():
        raise UsageError(f"--atlas {atlas}: no index.html there (shadelab atlas --out {atlas} makes one)")
    names = {p.resolve(): f"{name}.html" for name, p in pages.items()}
    tags = equations.scan()            # every page made before anything is written: a bad directive writes nothing
    rendered = {name: render_markdown(p, root, names, tags) for name, p in pages.items()}
    titles = [(name, TITLES.get(name, title)) for name, (title, _, _) in rendered.items()]
    rendered[EQUATIONS_PAGE] = ("The chapter's equations and their lines", equations_body(tags), set())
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
    for name, (title, body, linked) in rendered.items():
        full = title if title == "shadelab" else f"{title} - shadelab"
        files.write_text(out / f"{name}.html", templates.render("site.html", title=full, pages=titles, here=name,
                                                                extras=extras, body=Markup(body)))
        for rel in sorted(linked):
            (out / "files" / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(root / rel, out / "files" / rel)
    return [out / f"{name}.html" for name in rendered]


EQUATIONS_PAGE = "equations"


def equations_body(tags: dict) -> Markup:
    """One page with every equation's block, in the chapter's order: the student guide's
    equations without its prose, for looking a line up."""
    return templates.macro("site-blocks.html", "equations")(
        [(e, equation_html(e.id, tags)) for e in equations.EQUATIONS])


# ------------------------------------------------------------------ the figure of N, L, V, R, H

def vectors_svg() -> str:
    """The five unit vectors at a point P of a surface, drawn to scale: N up, L from the light,
    V to the eye, R = 2 (N.L) N - L (L mirrored about N), H = (L + V) / |L + V|."""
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
