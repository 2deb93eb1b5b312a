"""The literal run: the chapter's three programs transcribed from the book's listings in C
(tests/chapter/chapter.c), compiled against the system GL, GLU and OSMesa, against the gl
backend (GLSL) and the legacy backend (fixed-function GL through PyOpenGL). The C program shares
nothing with shadelab's Python, so a wrong vertex, order or call on either side shows here."""

import dataclasses

import numpy as np
import pytest

from chapter import literal
from helpers import agreement, render, scene

pytestmark = pytest.mark.process

ANGLES = (20.0, 45.0, 60.0, 75.0, 120.0, 150.0, 200.0)
SWEEP = ([{}] + [dict(angle=a) for a in ANGLES]
         + [dict(light=(-3.0, 4.0, 5.0)), dict(light=(2.0, 6.0, 1.0), angle=30.0)]
         + [dict(width=320, height=200), dict(width=300, height=260, angle=45.0)]
         + [dict(slices=10, stacks=10), dict(slices=10, stacks=10, angle=60.0)])
NAMES = ("sphere", "shadow", "specular")


@pytest.fixture(scope="module")
def binary(tmp_path_factory):
    return literal.build(tmp_path_factory.mktemp("chapter"))


def overrides(kw: dict) -> dict:
    """The same request as shadelab scene overrides."""
    ov = {k: kw[k] for k in ("width", "height", "angle", "slices", "stacks", "lighting", "axes", "marker",
                             "specular") if k in kw}
    if "light" in kw:
        ov["light_position"] = (*kw["light"], 1.0)
    if "brillo" in kw:
        ov["shininess"] = float(kw["brillo"])
    return ov


def c_args(kw: dict) -> dict:
    args = {k: v for k, v in kw.items() if k in ("width", "height", "angle", "light", "brillo", "lighting",
                                                 "axes", "marker", "slices", "stacks")}
    if "specular" in kw:
        args["especular"] = kw["specular"]
    return args


def _id(kw):
    return ",".join(f"{k}={v}" for k, v in kw.items()) or "defaults"


@pytest.mark.parametrize("backend", ["gl", "legacy"])
@pytest.mark.parametrize("kw", SWEEP, ids=_id)
@pytest.mark.parametrize("name", NAMES)
def test_backends_equal_the_literal_run_with_axes_and_marker(binary, name, kw, backend):
    """Axes and marker on: at least 99.99% of pixels within 1/255, none beyond 3/255 (measured:
    legacy gives the C program's bytes exactly, gl is within 1/255 everywhere)."""
    ours = render(name, backend=backend, **overrides(kw))
    a = agreement(ours, literal.run(binary, name, **c_args(kw)))
    assert a["within1"] >= 0.9999 and a["max"] <= 3, a
    if backend == "legacy":
        assert a["max"] == 0, a       # the same calls into the same GL: the same bytes


TOGGLES = [("specular", dict(brillo=5, light=(-3.0, 4.0, 6.0))), ("specular", dict(specular=False)),
           ("specular", dict(brillo=128, width=300, height=200)), ("shadow", dict(lighting=False)),
           ("sphere", dict(lighting=False)), ("specular", dict(lighting=False)),
           ("sphere", dict(axes=False, marker=False, light=(1.5, 1.0, 2.0)))]


@pytest.mark.parametrize("target", ["fbo", "window"])
@pytest.mark.parametrize("name,kw", TOGGLES, ids=[f"{n}-{_id(k)}" for n, k in TOGGLES])
def test_the_chapters_toggles_equal_the_literal_run(binary, name, kw, target):
    """The GUI's flags: Especular, Brillo, `l`. Into a framebuffer object, as shadelab draws, the
    legacy backend gives identical bytes. Into the OSMesa window buffer (GLUT's window here) a few
    pixels whose interpolated value sits at a rounding boundary (the ambient plateau is exactly
    0.5, 127.5/255) round the other way: at most 1/255."""
    c = literal.run(binary, name, fbo=target == "fbo", **c_args(kw))
    for backend in ("legacy", "gl"):
        a = agreement(render(name, backend=backend, **overrides(kw)), c)
        assert a["within1"] >= 0.9999, (backend, a)
        assert a["max"] <= (0 if target == "fbo" and backend == "legacy" else 1), (backend, a)


def _draw_with(frame, name, mesh):
    draws = tuple(dataclasses.replace(d, mesh=mesh) if d.name == name else d for d in frame.draws)
    return dataclasses.replace(frame, draws=draws)


def test_the_literal_run_catches_the_old_floor_order_and_arrowheads(binary):
    """The guesses the listing replaced, put back into a Frame, fail against the literal run: the
    floor quad in the other vertex order (GL_QUADS splits along the other diagonal) and the
    arrowheads 0.25 long with the third at +z."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.maths.geometry import Mesh

    gl = get_backend("gl")
    frame = build_frame(scene("shadow", width=256, height=256, angle=20.0))
    c = literal.run(binary, "shadow", width=256, height=256, angle=20.0)
    assert agreement(gl.render(frame).to_uint8(), c)["max"] <= 1
    floor = next(d.mesh for d in frame.draws if d.name == "floor")
    old_order = Mesh(floor.positions[[3, 2, 1, 0]], floor.normals, floor.indices, "triangles",
                     last_normal=floor.last_normal, name="floor")
    a = agreement(gl.render(_draw_with(frame, "floor", old_order)).to_uint8(), c)
    assert a["within1"] < 0.9, a                 # the other order is visibly not the C program's
    old_arrows = np.array([[5, 0, 0], [4.75, 0.1, 0], [4.75, -0.1, 0], [0, 5, 0], [-0.1, 4.75, 0],
                           [0.1, 4.75, 0], [0, 0, 5], [0, 0.1, 4.75], [0, -0.1, 4.75]], np.float32)
    arrows = next(d.mesh for d in frame.draws if d.name == "arrowheads")
    wrong = Mesh(old_arrows, None, arrows.indices, "triangles", name="arrowheads")
    frame = build_frame(scene("sphere", width=256, height=256))
    c = literal.run(binary, "sphere", width=256, height=256)
    a = agreement(gl.render(_draw_with(frame, "arrowheads", wrong)).to_uint8(), c)
    assert a["n_over1"] > 0 and a["max"] > 3, a
