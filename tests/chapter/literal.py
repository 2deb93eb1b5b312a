"""Build and run the chapter's programs transcribed in C (chapter.c): the literal run.

    build(directory) -> path of the compiled program (gcc, -lOSMesa -lGLU -lGL)
    run(binary, scene, ...) -> (H, W, 4) uint8, top row first

Used by tests/test_chapter_literal.py and scripts/chapter-literal.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

SOURCE = Path(__file__).with_name("chapter.c")
SCENES = {"sphere": 0, "shadow": 1, "specular": 2}


def build(directory) -> Path:
    if not shutil.which("gcc"):
        raise RuntimeError("gcc is needed to build the chapter's C program (scripts/setup installs it)")
    out = Path(directory) / "chapter"
    r = subprocess.run(["gcc", "-O2", "-Wall", "-o", str(out), str(SOURCE), "-lOSMesa", "-lGLU", "-lGL"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"gcc failed:\n{r.stderr}")
    return out


def run(binary, scene: str, width=512, height=512, angle=0.0, light=(5.0, 5.0, 5.0), brillo=64,
        especular=True, lighting=True, axes=True, marker=True, slices=50, stacks=50,
        fbo=True, mesh=None) -> np.ndarray:
    """The literal run's picture. `brillo` is the slider's integer (glMateriali). `mesh`: (T, 3, 6)
    corners (nx, ny, nz, x, y, z) drawn in the red sphere's place (sphere and shadow scenes)."""
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.rgba"
        args = [binary, SCENES[scene], width, height, angle, *light, int(brillo), int(especular),
                int(lighting), int(axes), int(marker), slices, stacks, out] + (["fbo"] if fbo else [])
        if mesh is not None:
            corners = np.asarray(mesh, np.float32).reshape(-1, 6)
            path = Path(d) / "mesh.txt"
            path.write_text(f"{len(corners) // 3}\n" + "\n".join(" ".join(format(float(c), ".9g") for c in row)
                                                               for row in corners) + "\n")
            args.append(f"mesh={path}")
        r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"chapter failed ({r.returncode}): {r.stderr}")
        return np.fromfile(out, np.uint8).reshape(height, width, 4)[::-1]
