"""One name per idea: the chapter's symbols mean one thing each, in GLSL, NumPy, JS and the docs.

The chapter divides the light's terms by the distance factor d (5.1.3: I = Ia Ka + [...] / d);
OpenGL multiplies by its reciprocal, its attenuation 1 / d (OpenGL 2.1 section 2.14.1). The
two are not one name: d is the divisor everywhere, and the multiplier, where code needs it as a
value, is `attenuation` (GL's word). The user-facing names stay in the scene file and on the
command line (`shininess`, `attenuation` = k = (kc, kl, kq), the "Brillo" slider) and become
the chapter's symbols once, where the Frame is built (frame.lit_state).
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "shadelab"

# the chapter's symbols, each with its one meaning, and the GLSL types that meaning can have
SYMBOLS = {
    "N": ("the unit surface normal at the point", {"vec3"}),
    "L": ("the unit vector from the point towards the light", {"vec3"}),
    "V": ("the unit vector from the point towards the viewer", {"vec3"}),
    "H": ("Blinn's half vector normalize(L + V) (5.2)", {"vec3"}),
    "R": ("Phong's reflection of L about N (5.2)", {"vec3"}),
    "Ia": ("an ambient intensity: the light model's or light0's own (5.1.2)", {"vec3"}),
    "Ka": ("the ambient reflection coefficient (5.1.2)", {"vec3", "vec4"}),
    "Kd": ("the diffuse reflection coefficient (5.1.1)", {"vec3", "vec4"}),
    "Ks": ("the specular reflection coefficient (5.2)", {"vec3"}),
    "n": ("the shininess: the highlight's exponent (5.2)", {"float"}),
    "d": ("the distance factor kc + kl dist + kq dist^2, the light's terms divided by it (5.1.3)", {"float"}),
    "k": ("the distance factor's coefficients (kc, kl, kq)", {"vec3"}),
    "Ii": ("the light's incident intensity of Lambert's law (5.1.1)", {"vec3"}),
    "Is": ("the light's specular intensity (5.2)", {"vec3"}),
    "Ke": ("the emission", {"vec3"}),
}

GLSL = sorted(p for p in (ROOT / "glsl").rglob("*") if p.suffix in (".glsl", ".vert", ".frag"))
PYTHON = sorted([*SRC.rglob("*.py"), *(ROOT / "tests").rglob("*.py")])
# the playground's JS (shadelab.teach.playground): the teaching side's files
JS = sorted((SRC / "teach" / "playground").rglob("*.js"))
PROSE = sorted([*(ROOT / "docs").rglob("*.md"), ROOT / "README.md"])
# the code below the Frame, which speaks the chapter's symbols only
BELOW_FRAME = sorted([*(SRC / "maths").rglob("*.py"), *(SRC / "rasterizer").rglob("*.py"),
                      *(SRC / "backends").rglob("*.py"), SRC / "shaders.py"])
# the NumPy side of the lighting, read against glsl/chunks/ line by line
LIGHTING = [SRC / "maths" / "lighting.py", SRC / "rasterizer" / "programs.py", SRC / "frame.py",
            SRC / "request" / "tessellation.py"]

# Files whose owners are still renaming (the playground's JS, the atlas's distance-factor mode,
# the tests that import the report module as R): each goes when it is done, and
# test_the_pending_files_are_still_pending fails on one that is.
PENDING: set = set()
QUOTES = {"tests/test_names.py"}     # this file quotes the second meanings it looks for

# d given the reciprocal, in code or prose: `d = 1 / (...)`, `d = 1.0 / ...`, `d = F(1 / ...)`,
# `d = np.divide(1.0, ...)` (not `1/d = 1/(...)`, which names the multiplier)
RECIPROCAL = re.compile(r"(?<![\w./])(?<!/ )d\s*=\s*(?:F\(\s*)?(?:1(?:\.0*)?\s*/|np\.divide\(\s*1)")
GLSL_DECLARATION = re.compile(r"\b(float|int|bool|[biu]?vec[234]|mat[234])\s+([A-Za-z_]\w*)\b")


def rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def glsl_code(text: str) -> str:
    """GLSL without its comments (line and block), line numbers kept."""
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group().count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def reciprocal_d(text: str) -> list[int]:
    """The lines of `text` that give d the reciprocal."""
    return [i for i, line in enumerate(text.splitlines(), 1) if RECIPROCAL.search(line)]


def reciprocal_returned(tree: ast.AST) -> list[int]:
    """The lines where a Python function named distance_factor returns 1 / (...)."""
    def is_reciprocal(v):
        if isinstance(v, ast.BinOp) and isinstance(v.op, ast.Div) and isinstance(v.left, ast.Constant):
            return v.left.value == 1
        return (isinstance(v, ast.Call) and getattr(v.func, "attr", getattr(v.func, "id", "")) == "divide"
                and bool(v.args) and isinstance(v.args[0], ast.Constant) and v.args[0].value == 1)
    return [r.lineno for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == "distance_factor"
            for r in ast.walk(f) if isinstance(r, ast.Return) and r.value is not None and is_reciprocal(r.value)]


def modules_bound_to_symbols(tree: ast.AST) -> list[tuple[str, int]]:
    """(module, line) of each module imported under a symbol's name (import numbers as N)."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            for a in node.names:
                bound = a.asname or (a.name if isinstance(node, ast.ImportFrom) else a.name.split(".")[0])
                if bound in SYMBOLS and (isinstance(node, ast.Import) or module_named(node, a.name)):
                    out.append((a.name, node.lineno))
    return out


def module_named(node: ast.ImportFrom, name: str) -> bool:
    """Is `from node.module import name` a module (a file or a folder of the package, or any
    name of a package outside it, which this test cannot see into)?"""
    module = node.module or ""
    if not module.startswith("shadelab"):
        return True
    here = SRC.joinpath(*module.split(".")[1:])
    return (here / name).is_dir() or (here / f"{name}.py").exists()


def identifiers(tree: ast.AST):
    """(identifier, line) for every name the code binds or reads: variables, arguments,
    attributes, functions, keyword arguments."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Name):
            yield node.id, node.lineno
        elif isinstance(node, ast.arg):
            yield node.arg, node.lineno
        elif isinstance(node, ast.Attribute):
            yield node.attr, node.lineno
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            yield node.name, node.lineno
        elif isinstance(node, ast.keyword) and node.arg:
            yield node.arg, node.value.lineno


def loop_symbols(tree: ast.AST) -> list[tuple[str, int]]:
    """Symbols used as the variable of a for loop or a comprehension (a count or a Draw under
    the chapter's letter)."""
    targets = [n.target for n in ast.walk(tree) if isinstance(n, (ast.For, ast.comprehension))]
    return [(t.id, t.lineno) for target in targets for t in ast.walk(target)
            if isinstance(t, ast.Name) and t.id in SYMBOLS]


def problems(path: Path) -> list[str]:
    """Every way `path` gives a symbol a second meaning, as `file:line: what`."""
    text = path.read_text()
    found = [f"{rel(path)}:{i}: d is the reciprocal (the chapter divides by d; GL's 1 / d is its attenuation)"
             for i in reciprocal_d(text)]
    if path.suffix == ".py":
        tree = ast.parse(text)
        found += [f"{rel(path)}:{i}: distance_factor returns the reciprocal" for i in reciprocal_returned(tree)]
        found += [f"{rel(path)}:{i}: the module {m} is imported under a symbol's name"
                  for m, i in modules_bound_to_symbols(tree)]
    elif path.suffix == ".js":
        line = lambda m: text[:m.start()].count("\n") + 1
        found += [f"{rel(path)}:{line(m)}: a module imported as {m.group(1)}"
                  for m in re.finditer(r"import\s+\*\s+as\s+(\w+)", text) if m.group(1) in SYMBOLS]
        for m in re.finditer(r"distance_?[Ff]actor\s*(?:=\s*)?\([^)]*\)\s*(?:=>\s*)?\{([^}]*)\}", text):
            if re.search(r"return\s+(?:F\(\s*)?1(?:\.0*)?\s*/", m.group(1)):
                found.append(f"{rel(path)}:{line(m)}: distanceFactor returns the reciprocal")
    return found


def test_the_table_gives_each_symbol_one_meaning():
    meanings = [meaning for meaning, _ in SYMBOLS.values()]
    assert len(set(meanings)) == len(meanings)
    assert set(SYMBOLS) == {"N", "L", "V", "H", "R", "Ia", "Ka", "Kd", "Ks", "n", "d", "k", "Ii", "Is", "Ke"}


@pytest.mark.parametrize("path", GLSL, ids=rel)
def test_glsl_declares_each_symbol_with_its_meanings_type(path):
    """A symbol declared in GLSL (a uniform, a struct field, a parameter, a local) has the type
    of its one meaning: n and d are floats, N, L, V, H, R, k vectors."""
    wrong = [(m.group(2), m.group(1)) for m in GLSL_DECLARATION.finditer(glsl_code(path.read_text()))
             if m.group(2) in SYMBOLS and m.group(1) not in SYMBOLS[m.group(2)][1]]
    assert not wrong, wrong


@pytest.mark.parametrize("path", GLSL, ids=rel)
def test_glsl_gives_d_the_distance_factor_only(path):
    """d is 1.0 (a directional light) or what a distance_factor function returns, and that
    function returns the divisor kc + kl dist + kq dist^2."""
    code = glsl_code(path.read_text())
    for m in re.finditer(r"(?<![\w.])d\s*=\s*([^;]+);", code):
        assert m.group(1).strip() == "1.0" or re.fullmatch(r"\w*distance_factor\(.*\)", m.group(1).strip()), m.group()
    for m in re.finditer(r"float\s+\w*distance_factor\s*\([^)]*\)\s*\{(.*?)\}", code, flags=re.S):
        assert not re.search(r"return\s+1(\.0*)?\s*/", m.group(1)), m.group()


@pytest.mark.parametrize("path", [p for p in GLSL + PYTHON + JS + PROSE if rel(p) not in PENDING | QUOTES], ids=rel)
def test_no_symbol_means_two_things(path):
    """d is never given the reciprocal (code or prose), no distance_factor returns it, and no
    module is imported under a symbol's name (the numbers module is `numbers`, never N)."""
    assert not problems(path)


def test_the_pending_files_are_still_pending():
    """A pending file that no longer gives a symbol a second meaning leaves PENDING."""
    done = sorted(p for p in PENDING if (ROOT / p).exists() and not problems(ROOT / p))
    assert not done, f"no longer pending, take them out of PENDING: {done}"


@pytest.mark.parametrize("path", GLSL, ids=rel)
def test_the_shaders_use_the_chapters_symbols(path):
    """No GLSL identifier is shininess, brillo or attenuation: the shaders say n and light0.k,
    and multiply by 1 / d."""
    words = re.findall(r"\b(shininess|brillo|attenuation)\b", glsl_code(path.read_text()), flags=re.I)
    assert not words, words


@pytest.mark.parametrize("path", BELOW_FRAME, ids=rel)
def test_below_the_frame_the_code_uses_the_chapters_symbols(path):
    """Below the Frame no identifier is shininess or brillo (it is n), and attenuation names
    GL's multiplier 1 / d only (maths/lighting.py's function), never the coefficients k."""
    found = [(name, line) for name, line in identifiers(ast.parse(path.read_text()))
             if name.lower() in ("shininess", "brillo")
             or (name == "attenuation" and path != SRC / "maths" / "lighting.py")]
    assert not found, found


def test_the_user_facing_names_become_the_symbols_in_one_place():
    """The Scene's `attenuation` and its shininess (effective_specular) are read once below the
    request layer: by frame.lit_state, which makes light0's k and the material's n of them."""
    reads = {}
    for path in [*BELOW_FRAME, SRC / "frame.py"]:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr in ("attenuation", "effective_specular", "shininess"):
                reads.setdefault(node.attr, []).append(rel(path))
    assert reads == {"attenuation": ["src/shadelab/frame.py"], "effective_specular": ["src/shadelab/frame.py"]}


@pytest.mark.parametrize("path", LIGHTING, ids=rel)
def test_the_lighting_code_keeps_the_symbols_for_their_meaning(path):
    """In the NumPy side of the lighting no symbol is a loop's variable (a count, a draw)."""
    assert not loop_symbols(ast.parse(path.read_text()))


@pytest.mark.parametrize("source,expected", [
    ("float d = 1.0 / (k.x + k.y * dist);", 1),        # the old chunk's reciprocal
    ("    d = F(1 / F(F(k[0] + F(k[1] * dist)) + F(F(k[2] * dist) * dist)));", 1),   # the old JS
    ("the distance factor d = 1 / (kc + kl dist + kq dist^2)", 1),     # the old exercise's words
    ("d = np.divide(1.0, denominator)", 1),
    ("OpenGL multiplies by $1/d = 1/(k_c + k_l dist)$", 0),            # the multiplier, named 1/d
    ("1 / d = 1 / (kc + kl dist + kq dist^2) (OpenGL's attenuation)", 0),
    ("float d = 1.0;  d = distance_factor(light0.k, length(VP));", 0),
])
def test_the_reciprocal_check(source, expected):
    """The check itself, on the sentences and lines the old tree had and on the new ones."""
    assert len(reciprocal_d(source)) == expected


def test_the_checks_see_a_module_under_a_symbols_name_and_a_loop_over_one():
    tree = ast.parse("from shadelab import numbers as N\nimport numpy as n\nfrom shadelab.frame import Light as L\n"
                     "for d in range(3):\n    pass\nxs = [k for k in range(2)]\n")
    assert modules_bound_to_symbols(tree) == [("numbers", 1), ("numpy", 2)]
    assert loop_symbols(tree) == [("d", 4), ("k", 6)]
    tree = ast.parse("def distance_factor(k, dist):\n    return 1.0 / (k[0] + k[1] * dist)\n")
    assert reciprocal_returned(tree) == [2]
