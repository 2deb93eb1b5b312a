"""The data path runs one way: scene file -> Scene -> Frame -> backend -> image -> files, and the
package's folders are its layers (docs/architecture.md). No module imports one of a higher layer
(function-level imports included), no backend reads the Scene, and the command line is the top."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "shadelab"

# The layers, lowest first: a module may import its own layer or one below. A layer is a folder of
# src/shadelab (or one of the few modules at its top); every module must sit in one.
LAYERS = [
    # the package, its exceptions, signals, plain names, the numbers' schema, the scene files
    ("shadelab", "errors", "interrupts", "names", "numbers", "scenes"),
    ("maths",),                            # glmath, geometry, lighting, the outline's tessellation
    ("meshes",),                           # reading, the chapter's normals, the samples
    ("scene",),                            # scene file -> Scene
    ("frame",),                            # Scene -> Frame
    ("shaders",),                          # the GLSL loader (glsl/ beside src/)
    ("rasterizer",),                       # the NumPy rasterizer, a backend's engine
    ("backends",),                         # Frame -> image; Mesa's libraries, the contexts, their probe, the fallback
    ("request",),                          # the render flags -> Scene, its warnings, --tessellation auto
    ("output",),                           # image -> files; animations
    ("templates",),                        # every HTML page's templates, through one Jinja2 environment
    ("qa",),                               # image diffs, the reference images, the report pages
    ("atlas", "bench", "teach"),           # commands built on all of the above
    ("cli",),                              # parsing, dispatch, doctor
    ("__main__",),
]
LAYER = {key: i for i, keys in enumerate(LAYERS) for key in keys}
# the data path through the layers, in the order data flows
DATA_PATH = ("scene", "frame", "backends", "output")


def layer_of(module: str) -> int:
    parts = module.split(".")
    key = parts[1] if parts[0] == "shadelab" and len(parts) > 1 else parts[0]
    assert key in LAYER, f"{module} is in no layer: give src/shadelab/{key} a row in LAYERS (docs/architecture.md)"
    return LAYER[key]


def modules(root: Path = SRC, package: str = "shadelab"):
    """(dotted name, path) of every module of the package at `root`."""
    for p in sorted(root.rglob("*.py")):
        rel = p.relative_to(root).with_suffix("")
        name = ".".join((package, *rel.parts)).removesuffix(".__init__")
        yield name, p


def type_only(tree: ast.Module) -> set:
    """The import nodes under `if TYPE_CHECKING:`: names for annotations, no data flow."""
    nodes = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            nodes.update(id(n) for b in node.body for n in ast.walk(b))
    return nodes


def in_functions(tree: ast.Module) -> list:
    """The import nodes inside a function (or a lambda): they run when it is called."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            found += [n for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))]
    return found


def imported(node: ast.Import | ast.ImportFrom, name: str, root: Path = SRC, package: str = "shadelab"):
    """The modules one import node names, as absolute dotted names (relative imports resolved
    against the module `name`; `from pkg import module` names pkg.module, and pkg only where a
    name it takes is pkg's own)."""
    if isinstance(node, ast.Import):
        yield from (a.name for a in node.names)
        return
    module = node.module or ""
    if node.level:
        here = name.split(".") if (root / Path(*name.split(".")[1:]) / "__init__.py").exists() else name.split(".")[:-1]
        module = ".".join([*here[:len(here) - node.level + 1], *([module] if module else [])])
    if not (module == package or module.startswith(package + ".")):
        yield module
        return
    folder = root.joinpath(*module.split(".")[1:])
    submodules = [a.name for a in node.names if (folder / a.name).is_dir() or (folder / f"{a.name}.py").exists()]
    if len(submodules) < len(node.names):
        yield module
    yield from (f"{module}.{s}" for s in submodules)


def imports_in(source: str, name: str = "shadelab", root: Path = SRC, package: str = "shadelab",
               types: bool = False):
    """(module, line) for every import of the package in `source`, the module file `name`, at
    module level and inside functions alike; those under `if TYPE_CHECKING:` only with `types`."""
    tree = ast.parse(source)
    skip = set() if types else type_only(tree)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in skip:
            for m in imported(node, name, root, package):
                if m == package or m.startswith(package + "."):
                    yield m, node.lineno


def imports(path: Path):
    return imports_in(path.read_text())


def back_edges(name: str, source: str) -> list:
    mine = layer_of(name)
    return [(m, line) for m, line in imports_in(source) if layer_of(m) > mine]


def import_graph(root: Path = SRC, package: str = "shadelab") -> dict:
    """module -> the package's modules it imports: at module level, inside functions, and for
    annotations only (a module that names another's types depends on it all the same)."""
    known = dict(modules(root, package))
    return {name: {m for m, _ in imports_in(path.read_text(), name, root, package, types=True)
                   if m in known and m != name}
            for name, path in known.items()}


def cycles(graph: dict) -> list:
    """The import cycles: each strongly connected set of two or more modules (Tarjan's algorithm),
    sorted, as a tuple of sorted names."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.add(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(tuple(sorted(component)))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


# Imports inside a function are for third-party packages that are slow to import or need native
# libraries, loaded only by the commands that use them; anything else is imported at the top.
# (A shadelab module may be imported lazily from its own layer or one below, never in a cycle.)
HEAVY = {"OpenGL", "glcontext", "moderngl", "pyrender", "OpenImageIO", "scipy", "trimesh", "matplotlib",
         "imageio", "imageio_ffmpeg", "isal", "tqdm", "markdown_it", "jinja2", "markupsafe"}
# Modules whose owners are still moving their other imports to the top, and the cycles still
# being taken apart: each entry goes when its module is done (test_the_pending_lists_name_real_modules
# fails on one that is done).
PENDING_LAZY: set = set()
PENDING_CYCLES: set = set()


def lazy_imports_not_allowed(name: str, source: str, package: str = "shadelab") -> list:
    """(module, line) of each import inside a function of `source` that is neither the package's
    own nor of a HEAVY package."""
    tree = ast.parse(source)
    return [(m, node.lineno) for node in in_functions(tree) for m in imported(node, name)
            if not (m == package or m.startswith(package + ".")) and m.split(".")[0] not in HEAVY]


def test_the_data_path_runs_up_the_layers():
    assert [LAYER[k] for k in DATA_PATH] == sorted(LAYER[k] for k in DATA_PATH)
    assert len({LAYER[k] for k in DATA_PATH}) == len(DATA_PATH)


def test_every_folder_and_top_level_module_has_a_layer():
    tops = {p.stem for p in SRC.glob("*.py")} | {p.name for p in SRC.iterdir() if (p / "__init__.py").exists()}
    assert tops - {"__init__"} <= set(LAYER), sorted(tops - {"__init__"} - set(LAYER))


@pytest.mark.parametrize("name,path", list(modules()), ids=lambda x: str(x).split("/")[-1])
def test_no_module_imports_one_above_it(name, path):
    upward = back_edges(name, path.read_text())
    assert not upward, f"{name} (layer {layer_of(name)}) imports {upward}"


def test_a_back_edge_fails():
    """The check itself: a lower module given an import of a higher one is caught, also inside a
    function, and a `from shadelab.pkg import module` names the module."""
    frame = (SRC / "frame.py").read_text()
    assert back_edges("shadelab.frame", frame) == []
    assert back_edges("shadelab.frame", frame + "\ndef f():\n    from shadelab.backends import get_backend\n")
    assert back_edges("shadelab.maths.glmath", "from shadelab import scene\n") == [("shadelab.scene", 1)]
    assert back_edges("shadelab.scene", "from shadelab.output import files\n")
    assert back_edges("shadelab.qa.compare", "from shadelab.cli import doctor\n")


def test_backends_read_the_frame_only():
    """A backend may name a constant of the scene module (SPECULAR_MODELS), never the Scene."""
    for path in (SRC / "backends").glob("*.py"):
        tree = ast.parse(path.read_text())
        assert "frame.scene" not in path.read_text(), path
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "shadelab.scene":
                assert all(a.name.isupper() for a in node.names), (path, [a.name for a in node.names])
        for m, _ in imports(path):
            assert not m.startswith(("shadelab.request", "shadelab.cli", "shadelab.maths.tessellation")), (path, m)


@pytest.mark.slow
def test_the_command_line_is_imported_by_nothing_but_main():
    users = [name for name, path in modules() if not name.startswith("shadelab.cli")
             and any(m.startswith("shadelab.cli") for m, _ in imports(path))]
    assert users == ["shadelab.__main__"]


@pytest.mark.slow
def test_no_import_cycle():
    """No two modules import each other, directly or through others, at module level, inside a
    function or for annotations (an import inside a function hides a cycle from Python until the
    call, not from this test)."""
    found = set(cycles(import_graph()))
    assert found <= PENDING_CYCLES, sorted(found - PENDING_CYCLES)


@pytest.mark.parametrize("name,path", list(modules()), ids=lambda x: str(x).split("/")[-1])
def test_lazy_imports_are_for_heavy_packages(name, path):
    if name in PENDING_LAZY:
        return
    lazy = lazy_imports_not_allowed(name, path.read_text())
    assert not lazy, f"{name} imports {lazy} inside a function: import them at the top (or name a heavy one in HEAVY)"


@pytest.mark.slow
def test_the_pending_lists_name_real_modules():
    """Each pending entry names a module that still has what it is pending for: one that is done
    leaves the list."""
    known = dict(modules())
    assert PENDING_LAZY <= set(known), sorted(PENDING_LAZY - set(known))
    done = [name for name in sorted(PENDING_LAZY) if not lazy_imports_not_allowed(name, known[name].read_text())]
    assert not done, f"no longer pending, take them out of PENDING_LAZY: {done}"
    assert PENDING_CYCLES <= set(cycles(import_graph())), sorted(PENDING_CYCLES - set(cycles(import_graph())))


def write_package(root: Path, files: dict) -> Path:
    pkg = root / "pkg"
    pkg.mkdir()
    for rel, text in {"__init__.py": "", **files}.items():
        (pkg / rel).write_text(text)
    return pkg


def test_the_cycle_check_sees_a_function_level_import(tmp_path):
    """The check itself, on a small package: a imports b at its top, b imports a inside a
    function (Python runs both without complaint until f is called); the cycle is reported, and
    goes when b's import goes."""
    a = "from pkg import b\n\n\ndef g():\n    return b.f()\n"
    b = "def f():\n    from pkg.a import g\n    return g\n"
    pkg = write_package(tmp_path, {"a.py": a, "b.py": b, "c.py": "import pkg.a\n"})
    graph = import_graph(pkg, "pkg")
    assert graph["pkg.b"] == {"pkg.a"} and graph["pkg.a"] == {"pkg.b"}
    assert cycles(graph) == [("pkg.a", "pkg.b")]
    (pkg / "b.py").write_text("def f():\n    return 1\n")
    assert cycles(import_graph(pkg, "pkg")) == []
    # and through a name taken for annotations only
    (pkg / "b.py").write_text("from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from pkg.a import g\n")
    assert cycles(import_graph(pkg, "pkg")) == [("pkg.a", "pkg.b")]


def test_the_lazy_import_check(tmp_path):
    """A function-level import of the standard library or of numpy is reported; one of a heavy
    package or of the package itself is not; a module-level one never is."""
    source = ("import json\n\n\ndef f():\n    import os\n    import numpy as np\n    from OpenGL import GL\n"
              "    from shadelab.maths import glmath\n    return os, np, GL, glmath, json\n")
    assert lazy_imports_not_allowed("shadelab.x", source) == [("os", 5), ("numpy", 6)]
