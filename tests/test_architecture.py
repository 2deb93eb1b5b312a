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
    ("shadelab", "errors", "interrupts", "names", "numbers", "scenes"),   # the package, its exceptions, signals, plain names, the numbers' schema, the scene files
    ("maths",),                            # glmath, geometry, lighting, tessellation
    ("meshes",),                           # reading, the chapter's normals, the samples
    ("scene",),                            # scene file -> Scene
    ("frame",),                            # Scene -> Frame
    ("shaders",),                          # the GLSL loader (glsl/ beside src/)
    ("rasterizer",),                       # the NumPy rasterizer, a backend's engine
    ("backends",),                         # Frame -> image; the GL contexts, their probe, the fallback
    ("request",),                          # the render flags -> Scene, and the warnings it falls into
    ("output",),                           # image -> files; animations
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


def modules():
    for p in sorted(SRC.rglob("*.py")):
        rel = p.relative_to(SRC).with_suffix("")
        name = ".".join(("shadelab", *rel.parts)).removesuffix(".__init__")
        yield name, p


def type_only(tree: ast.Module) -> set:
    """The import nodes under `if TYPE_CHECKING:`: names for annotations, no data flow."""
    nodes = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            nodes.update(id(n) for b in node.body for n in ast.walk(b))
    return nodes


def imports_in(source: str, name: str = "shadelab"):
    """(module, line) for every shadelab import in `source`, the module file `name` (relative
    imports resolved against it)."""
    tree = ast.parse(source)
    skip = type_only(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom):
            module = node.module or ""
            if node.level:
                package = name.split(".")[:-node.level] if not name.endswith("__init__") else name.split(".")
                module = ".".join([*package, *([module] if module else [])])
            if not module.startswith("shadelab"):
                continue
            yield module, node.lineno
            here = SRC.joinpath(*module.split(".")[1:])
            for a in node.names:                  # from shadelab.pkg import module
                if (here / a.name).is_dir() or (here / f"{a.name}.py").exists():
                    yield f"{module}.{a.name}", node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("shadelab"):
                    yield a.name, node.lineno


def imports(path: Path):
    return imports_in(path.read_text())


def back_edges(name: str, source: str) -> list:
    mine = layer_of(name)
    return [(m, line) for m, line in imports_in(source) if layer_of(m) > mine]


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


def test_the_command_line_is_imported_by_nothing_but_main():
    users = [name for name, path in modules() if not name.startswith("shadelab.cli")
             and any(m.startswith("shadelab.cli") for m, _ in imports(path))]
    assert users == ["shadelab.__main__"]
