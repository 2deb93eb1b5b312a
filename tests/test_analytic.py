"""The analytic backend: the exact scene ray-cast per pixel, the truth the others approach.

Its agreement with GL Phong shading on a dense sphere is the issue's first "done when";
the exact geometry is checked against closed forms; content it cannot represent is refused.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from helpers import agreement, read_png, render, run_cli, scene

PLAIN = dict(axes=False, marker=False)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_phong_on_a_256x256_sphere_agrees_with_the_truth(name):
    # Issue 6, done when: >= 99.5% of pixels within 2/255.
    truth = render(name, backend="analytic", **PLAIN)
    gl = render(name, backend="gl", shading="phong", slices=256, stacks=256, **PLAIN)
    a = agreement(truth, gl)
    assert a["within2"] >= 0.995, a


@pytest.mark.slow
@pytest.mark.parametrize("name,overrides", [
    ("shadow", dict(angle=30.0)),                                   # the chapter's rotated shadow
    ("specular", dict(angle=45.0, specular_model="phong")),         # (R.V)^n
    ("specular", dict(viewer="local", light_position=(-3.0, 4.0, 2.0, 0.0))),  # directional light
    ("shadow", dict(attenuation=(1.0, 0.1, 0.01), light_position=(-2.0, 7.0, 3.0, 1.0))),  # 5.1.3
    ("sphere", dict(lighting=False)),                               # unlit: the plain colour
    ("sphere", dict(width=300, height=200)),                        # non-square aspect
])
def test_the_truth_follows_every_scene_setting(name, overrides):
    truth = render(name, backend="analytic", **PLAIN, **overrides)
    gl = render(name, backend="gl", shading="phong", slices=256, stacks=256, **PLAIN, **overrides)
    a = agreement(truth, gl)
    assert a["within2"] >= 0.999, a


@pytest.mark.slow
def test_gouraud_on_the_floor_is_what_the_truth_exposes():
    # The floor is one quad lit at four corners under Gouraud: the truth must disagree there
    # (that error is what the bench charts), and agree again under Phong.
    truth = render("shadow", backend="analytic", **PLAIN)
    gouraud = render("shadow", backend="gl", shading="gouraud", slices=256, stacks=256, **PLAIN)
    assert agreement(truth, gouraud)["within2"] < 0.9


def test_silhouette_and_depth_are_the_exact_sphere():
    # Sphere scene, camera at distance D = |eye|: the sphere's projected disc has angular
    # radius asin(r / D); a pixel centre is covered exactly when its ray is inside that cone,
    # and the depth at the centre pixel is the window depth of the nearest point, D - r.
    s = scene("sphere", **PLAIN, width=257, height=257)
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    img = get_backend("analytic").render(build_frame(s))
    D = math.dist(s.eye, s.center)
    f = 1.0 / math.tan(math.radians(s.fovy) / 2)
    x = (np.arange(257) + 0.5) * 2 / 257 - 1
    X, Y = np.meshgrid(x, x)
    angle = np.arctan(np.hypot(X, Y) / f)           # angle of each pixel ray off the view axis
    expected = angle < math.asin(s.sphere_radius / D)
    covered = img.depth < 1.0
    assert (covered == expected).mean() >= 0.9995
    z_eye = -(D - s.sphere_radius)
    n, fa = s.near, s.far
    z_ndc = ((fa + n) / (fa - n) * -z_eye - 2 * fa * n / (fa - n)) / -z_eye
    assert img.depth[128, 128] == pytest.approx(0.5 * z_ndc + 0.5, abs=1e-6)


@pytest.mark.slow
def test_shadow_is_where_the_chapters_shadow_pass_puts_it():
    # The witness (real fixed-function GL running myShadowMatrix) and the ray test must black
    # out the same pixels: the shadow opaque (no blending), on the plane lifted 0.01.
    for angle in (0.0, 25.0):
        truth = render("shadow", backend="analytic", **PLAIN, angle=angle)
        witness = render("shadow", backend="legacy", **PLAIN, angle=angle)
        black_t = (truth[..., :3] == 0).all(-1)
        black_w = (witness[..., :3] == 0).all(-1)
        floor = render("shadow", backend="analytic", **PLAIN, angle=angle, shadow=False)[..., 2] > 0
        assert (black_t & floor).sum() > 2000               # a real shadow on the floor (4900+ here)
        assert (black_t != black_w).mean() <= 0.0005, (black_t != black_w).sum()


@pytest.mark.process
@pytest.mark.parametrize("flags", [[], ["--no-marker"]])
def test_the_axes_are_refused_in_one_line(tmp_path, flags):
    out = tmp_path / "a.png"
    r = run_cli("render", "sphere", "--backend", "analytic", *flags, "-o", out)
    assert r.returncode == 2
    errors = [x for x in r.stderr.splitlines() if not x.startswith("shadelab: warning: ")]   # --no-marker warns
    assert len(errors) == 1 and "--no-axes" in errors[0], r.stderr
    assert "Traceback" not in r.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_the_marker_is_cast_as_the_exact_sphere_it_is():
    """puntos()'s marker is a sphere: the truth casts it where GL draws it (a light in view)."""
    kw = dict(axes=False, width=256, height=256, light_position=(1.5, 1.5, 1.5, 1.0))
    truth = render("sphere", backend="analytic", **kw)
    gl = render("sphere", backend="gl", shading="phong", marker_slices=256, marker_stacks=256, **kw)
    without = render("sphere", backend="analytic", **{**kw, "marker": False})
    marker = np.any(truth != without, axis=-1)
    assert marker.sum() > 50
    assert agreement(truth[marker][None], gl[marker][None])["within2"] >= 0.97


@pytest.mark.process
def test_cli_renders_the_truth(tmp_path):
    out = tmp_path / "truth.png"
    r = run_cli("render", "shadow", "--backend", "analytic", "--no-axes", "--no-marker", "-o", out)
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_png(out), render("shadow", backend="analytic", **PLAIN)[..., :3])


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(x=st.floats(-8, 8, width=32, allow_subnormal=False), y=st.floats(0.5, 8),
       z=st.floats(-8, 8, width=32, allow_subnormal=False),
       angle=st.floats(-180, 180), name=st.sampled_from(["sphere", "shadow", "specular"]))
def test_truth_matches_dense_phong_for_any_light_and_angle(x, y, z, angle, name):
    # Any light above the floor (no anti-shadow: the chapter's failure modes are not truths)
    # and any angulo: the truth and GL Phong on a 256x256 sphere agree, at 128x128.
    kw = dict(PLAIN, width=128, height=128, light_position=(x, y, z, 1.0), angle=angle)
    truth = render(name, backend="analytic", **kw)
    gl = render(name, backend="gl", shading="phong", slices=256, stacks=256, **kw)
    a = agreement(truth, gl)
    assert a["within2"] >= 0.99, (a, kw)
