"""The numpy backend against the gl backend (real llvmpipe): the issue's agreement targets on
the chapter's three scenes, a generated suite of scenes (hypothesis), and the command line."""

import dataclasses
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from shadelab.backends import get_backend
from shadelab.errors import UsageError
from shadelab.frame import build_frame
from shadelab.qa import check
from shadelab.scene import with_overrides

from helpers import run_cli, scene


@pytest.mark.parametrize("shading", ["gouraud", "phong", "flat"])
@pytest.mark.parametrize("size", [256, 512])
@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_agreement_with_gl_on_the_chapter_scenes(name, size, shading):
    """Done when: at least 99.9% of pixels within 1/255, coverage identical."""
    r = check.check(scene(name, width=size, height=size, shading=shading), ("numpy", "gl"))
    assert r["within1"] >= 0.999, r
    assert r["coverage_diff"] == 0, r
    assert r["max_diff"] <= 1, r


@pytest.mark.slow
def test_every_toggle_agrees():
    """Lighting off, specular off, local viewer, Phong's R.V, attenuation, a rotation."""
    cases = [dict(lighting=False), dict(specular=False), dict(viewer="local"),
             dict(specular_model="phong"), dict(attenuation=(1.0, 0.2, 0.05)), dict(angle=37.0),
             dict(light_position=(-2.0, 3.0, 1.0, 0.0))]
    for name in ("specular", "shadow"):
        for case in cases:
            for shading in ("gouraud", "phong", "flat"):
                r = check.check(scene(name, width=128, height=128, shading=shading, **case), ("numpy", "gl"))
                assert r["within1"] >= 0.999 and r["coverage_diff"] == 0, (name, case, shading, r)


def test_light_along_an_axis_with_shininess_zero():
    """Found by the generated suite: light (1, 0, 0, 0) is exactly perpendicular to a ring of
    gluSphere normals, N.L ~ 1e-15, and with n = 0 the highlight jumps from 0 to Ks Is there.
    Only lighting where Mesa lights (object space, L and H normalised on the CPU, frame.py)
    lands on llvmpipe's side of the jump (it was 495 of 576 pixels off in eye space)."""
    for eye in ((0.6, 0.0, 0.8), (0.8320502943378437, 0.0, 0.5547001962252291)):
        s = scene("specular", width=24, height=24, eye=eye, near=0.01, slices=3, stacks=2,
                  light_position=(1.0, 0.0, 0.0, 0.0), shininess=0.0)
        r = check.check(s, ("numpy", "gl"))
        assert r["max_diff"] <= 1 and r["coverage_diff"] == 0, r


def test_line_end_exactly_on_its_pixels_diamond():
    """Found by the generated suite: the z axis starts at x_w - floor(x_w) - 1/2 = -0.050488,
    y: -0.449511, on the very edge of the diamond |dx| + |dy| < 1/2 that decides whether
    llvmpipe draws the first pixel; only the fused multiply-add of the draw module's viewport
    transform puts it inside, as llvmpipe has it."""
    s = scene("sphere", width=38, height=27, eye=(0.0, 0.0, 3.0), near=0.01, slices=3, stacks=2,
              angle=14.0, light_position=(0.0, 0.0, 1.0, 1.0))
    r = check.check(s, ("numpy", "gl"))
    assert r["max_diff"] <= 1 and r["coverage_diff"] == 0, r


# ------------------------------------------------------------------ generated scenes

direction = st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: 0.05 < sum(x * x for x in v))


@st.composite
def generated_scenes(draw):
    name = draw(st.sampled_from(["sphere", "specular", "shadow"]))
    base = scene(name)
    r = base.sphere_radius
    d = np.array(draw(direction))
    d /= np.linalg.norm(d)
    # cameras far, close to and inside the sphere (inside needs near-plane clipping)
    dist = draw(st.one_of(st.floats(0.05 * r, 0.95 * r), st.floats(1.0 * r, 1.6 * r), st.floats(1.6 * r, 12.0)))
    eye = tuple(float(x) for x in d * dist)
    center = tuple(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
    forward = np.subtract(center, eye)
    assume(np.linalg.norm(forward) > 1e-3)
    up = (0.0, 1.0, 0.0) if abs(forward[1]) < 0.95 * np.linalg.norm(forward) else (1.0, 0.0, 0.0)
    light = draw(st.tuples(*[st.floats(-8, 8)] * 3))
    w = draw(st.sampled_from([0.0, 1.0]))
    assume(sum(x * x for x in light) > 0.01)
    slices = draw(st.integers(3, 40))
    stacks = draw(st.integers(2, 40))
    try:
        s = with_overrides(
            base, eye=eye, center=center, up=up, near=draw(st.sampled_from([0.01, 0.1, 0.5])),
            width=draw(st.integers(24, 96)), height=draw(st.integers(24, 96)),
            light_position=(*light, w), angle=draw(st.floats(0, 360)),
            shininess=draw(st.floats(0, 128)), specular=draw(st.booleans()),
            shading=draw(st.sampled_from(["gouraud", "phong", "flat"])),
            specular_model=draw(st.sampled_from(["blinn", "phong"])),
            viewer=draw(st.sampled_from(["infinite", "local"])),
            attenuation=draw(st.sampled_from([(1.0, 0.0, 0.0), (1.0, 0.1, 0.02), (0.5, 0.3, 0.0)])),
            slices=slices, stacks=stacks, lighting=draw(st.booleans() | st.just(True)))
    except UsageError:
        assume(False)
    return s


@pytest.mark.slow
@settings(max_examples=int(os.environ.get("SHADELAB_EXAMPLES", 120)),
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(generated_scenes())
def test_generated_scenes_agree_with_gl_and_never_give_nan(s):
    frame = build_frame(s)
    numpy_float = get_backend("numpy").render(frame, float_target=True).rgba
    assert np.isfinite(numpy_float).all()
    # A positional light exactly on a vertex (hypothesis finds (0, 0, 1) on a 3 x 2 sphere)
    # leaves L = VP / |VP| undefined: real GL computes NaN there, we give the vertex ambient
    # only (no NaN, checked above); the two are not compared.
    assume(not light_on_a_vertex(frame))
    r = check.check(s, ("numpy", "gl"))
    assert r["within1"] >= 0.999, r
    assert r["coverage_diff"] == 0, r


def light_on_a_vertex(frame) -> bool:
    from shadelab.rasterizer import programs
    p = frame.light.position
    if p[3] == 0:
        return False
    for d in frame.draws:
        if d.lit:
            P = programs.transform_vertices(d.modelview, d.mesh.positions)[:, :3]
            if (np.linalg.norm(P - p[:3] / p[3], axis=1) < 1e-4).any():
                return True
    return False


# ------------------------------------------------------------------ the backend's contract

def test_float_target_gives_the_unrounded_colours():
    s = scene("sphere", width=64, height=64)
    f = get_backend("numpy").render(build_frame(s), float_target=True)
    u = get_backend("numpy").render(build_frame(s))
    assert f.bits == 32 and u.bits == 8
    assert np.abs(f.rgba * 255 - u.rgba * 255).max() <= 0.5 + 1e-3
    assert not np.allclose(f.rgba * 255, np.rint(f.rgba * 255))


def test_scanline_option_reaches_the_backend():
    s = scene("shadow", width=128, height=128, shadow=False, axes=False, marker=False)
    a = get_backend("numpy").render(build_frame(s)).to_uint8()
    b = get_backend("numpy").render(build_frame(dataclasses.replace(s, interpolation="scanline"))).to_uint8()
    assert (a != b).any()


@pytest.mark.process
def test_cli_render_numpy_with_time(tmp_path):
    out = tmp_path / "s.png"
    r = run_cli("render", "sphere", "--backend", "numpy", "--size", "64x48", "--time", "2", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "ms/frame" in r.stdout and r.stderr == "" and out.exists()
    r = run_cli("render", "shadow", "--backend", "numpy", "--interpolation", "scanline", "--size", "64x64",
                "-o", tmp_path / "t.png")
    assert r.returncode == 0, r.stderr


@pytest.mark.process
def test_cli_refuses_an_unknown_interpolation(tmp_path):
    r = run_cli("render", "sphere", "--backend", "numpy", "--interpolation", "linear", "-o", tmp_path / "x.png")
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "x.png").exists()


def test_scene_file_interpolation_key(tmp_path):
    from shadelab.scene import load_scene
    p = tmp_path / "s.toml"
    p.write_text('name = "s"\n[toggles]\ninterpolation = "scanline"\n')
    assert load_scene(str(p)).interpolation == "scanline"
    p.write_text('name = "s"\n[toggles]\ninterpolation = "cubic"\n')
    with pytest.raises(UsageError):
        load_scene(str(p))
