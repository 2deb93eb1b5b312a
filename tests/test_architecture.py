"""The data path runs one way: scene -> Scene -> Frame -> backend -> Image -> files. No module
imports one above it (function-level imports included), and no backend reads the Scene."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "shadelab"

# lower number = lower in the data path; a module may import its own layer or below
LAYERS = {
    "errors": 0, "numbers": 0, "shadelab": 0, "scenes": 0,
    "scene": 1, "glmath": 1, "geometry": 1, "meshes": 1, "lighting": 1, "shaders": 1, "files": 1,
    "frame": 2, "contexts": 2, "glprobe": 2,
    "backends": 3, "rasterizer": 3, "tessellation": 3, "stability": 4,
    "request": 4,                  # the flags that make a Scene (and name the backends)
    "fallback": 4,                 # the backend a render opens: the one named, or the default's roads
    "qa": 5,                       # pixeldiff: the per-pixel figures of two pictures
    "compare": 5, "references": 6, "report": 7,
    "check": 8, "animate": 8, "bench": 8, "atlas": 8, "doctor": 8,
    "teach": 8,                    # shaders, exercise, explain/docs, playground: commands
    "cli": 9, "__main__": 10,
}


def layer_of(module: str) -> int:
    parts = module.split(".")
    key = parts[1] if parts[0] == "shadelab" and len(parts) > 1 else parts[0]
    return LAYERS[key]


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


def imports(path: Path):
    tree = ast.parse(path.read_text())
    skip = type_only(tree)
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("shadelab"):
            yield node.module, node.lineno
            if node.module == "shadelab":
                for a in node.names:
                    if (SRC / a.name).is_dir() or (SRC / f"{a.name}.py").exists():
                        yield f"shadelab.{a.name}", node.lineno
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("shadelab"):
                    yield a.name, node.lineno


@pytest.mark.parametrize("name,path", list(modules()), ids=lambda x: str(x).split("/")[-1])
def test_no_module_imports_one_above_it(name, path):
    mine = layer_of(name)
    upward = [(m, line) for m, line in imports(path) if layer_of(m) > mine]
    assert not upward, f"{name} (layer {mine}) imports {upward}"


def test_backends_read_the_frame_only():
    """A backend may name a constant of the scene module (SPECULAR_MODELS), never the Scene."""
    for path in (SRC / "backends").glob("*.py"):
        tree = ast.parse(path.read_text())
        assert "frame.scene" not in path.read_text(), path
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "shadelab.scene":
                assert all(a.name.isupper() for a in node.names), (path, [a.name for a in node.names])
        for m, line in imports(path):
            assert not m.startswith(("shadelab.request", "shadelab.cli", "shadelab.tessellation")), (path, m, line)


def test_the_command_line_is_imported_by_nothing_but_main():
    users = [name for name, path in modules() if any(m == "shadelab.cli" for m, _ in imports(path))]
    assert users == ["shadelab.__main__"]
