"""An independent literal run of the chapter's code: the three demo programs in C
(tests/chapter/chapter.c), compiled against the system GL, GLU and OSMesa, against the legacy
backend (Python through PyOpenGL). Two accounts of the same calls must give the same picture."""

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import agreement, render

SOURCE = Path(__file__).parent / "chapter" / "chapter.c"
SCENES = {"sphere": 0, "shadow": 1, "specular": 2}


@pytest.fixture(scope="module")
def chapter_binary(tmp_path_factory):
    assert shutil.which("gcc"), "gcc is needed to build the chapter's C program"
    out = tmp_path_factory.mktemp("chapter") / "chapter"
    r = subprocess.run(["gcc", "-O2", "-Wall", "-o", str(out), str(SOURCE), "-lOSMesa", "-lGLU", "-lGL"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out


def run_chapter(binary, tmp_path, name, w=512, h=512, angle=0.0, light=(5.0, 5.0, 5.0), brillo=64,
                especular=True, lighting=True, axes=True, marker=True, fbo=False):
    out = tmp_path / f"{name}.rgba"
    args = [binary, SCENES[name], w, h, angle, *light, brillo, int(especular), int(lighting), int(axes),
            int(marker), out] + (["fbo"] if fbo else [])
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return np.fromfile(out, np.uint8).reshape(h, w, 4)[::-1]


CASES = [
    ("sphere", {}), ("shadow", {}), ("specular", {}),
    ("sphere", dict(angle=45.0)), ("shadow", dict(angle=-30.0, light=(2.0, 6.0, 1.0))),
    ("specular", dict(brillo=5, light=(-3.0, 4.0, 6.0))), ("specular", dict(especular=False)),
    ("specular", dict(brillo=128, w=300, h=200)), ("shadow", dict(lighting=False)),
    ("sphere", dict(axes=False, marker=False, light=(1.5, 1.0, 2.0))),
]


@pytest.mark.parametrize("name,kw", CASES, ids=[f"{n}-{i}" for i, (n, _) in enumerate(CASES)])
@pytest.mark.parametrize("target", ["fbo", "window"])
def test_legacy_backend_equals_the_chapters_c_program(chapter_binary, tmp_path, name, kw, target):
    """Into a framebuffer object, as shadelab draws, the two runs give identical bytes. Into the
    OSMesa window buffer (GLUT's window here) a few pixels whose interpolated value sits at a
    rounding boundary (the ambient plateau is exactly 0.5, 127.5/255) round the other way:
    at most 1/255, on about 60 of 262144 pixels in the sphere scene."""
    c = run_chapter(chapter_binary, tmp_path, name, fbo=target == "fbo", **kw)
    overrides = dict(width=kw.get("w", 512), height=kw.get("h", 512), angle=kw.get("angle", 0.0),
                     light_position=(*kw.get("light", (5.0, 5.0, 5.0)), 1.0),
                     specular=kw.get("especular", True), lighting=kw.get("lighting", True),
                     axes=kw.get("axes", True), marker=kw.get("marker", True))
    if name == "specular":
        overrides["shininess"] = float(kw.get("brillo", 64))
    ours = render(name, backend="legacy", **overrides)
    a = agreement(ours, c)
    assert a["within1"] >= 0.9999, a
    assert a["max"] <= (0 if target == "fbo" else 1), a
