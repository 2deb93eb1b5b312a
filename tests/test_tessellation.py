"""--tessellation auto: as many sphere vertices as the picture can show, and no more."""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shadelab.maths import tessellation as outline
from shadelab.request import tessellation

from helpers import agreement, read_png, render, run_cli, scene

PLAIN = dict(axes=False, marker=False)
CHAPTER_QUADS = 50 * 50   # the chapter's gluSphere(q, r, 50, 50)


@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_auto_phong_at_256_reaches_99_percent_with_fewer_quads_than_50x50(name):
    # Issue 6, done when: >= 99% of pixels within 2/255 of the truth at 256x256 with fewer
    # than 50x50 (read here as fewer slices x stacks quads than the chapter's 50 x 50).
    s = scene(name, **PLAIN, width=256, height=256, shading="phong")
    t = tessellation.choose(s)
    slices, stacks = t["slices"], t["stacks"]
    assert slices * stacks < CHAPTER_QUADS, (slices, stacks)
    truth = render(name, backend="analytic", **PLAIN, width=256, height=256)
    gl = render(name, backend="gl", **PLAIN, width=256, height=256, shading="phong", slices=slices, stacks=stacks)
    assert agreement(truth, gl)["within2"] >= 0.99, (slices, stacks, agreement(truth, gl))


@pytest.mark.parametrize("name", ["sphere", "specular"])
def test_auto_gouraud_reaches_99_percent_on_the_sphere_scenes(name):
    # The shadow scene is left out on purpose: its floor is one quad lit at four corners, which
    # no sphere tessellation changes (test_analytic.test_gouraud_on_the_floor_is_what_the_truth_exposes).
    s = scene(name, **PLAIN, width=256, height=256, shading="gouraud")
    t = tessellation.choose(s)
    slices, stacks = t["slices"], t["stacks"]
    truth = render(name, backend="analytic", **PLAIN, width=256, height=256)
    gl = render(name, backend="gl", **PLAIN, width=256, height=256, slices=slices, stacks=stacks)
    assert agreement(truth, gl)["within2"] >= 0.99, (slices, stacks)


@pytest.mark.parametrize("name,shading,slices", [
    ("sphere", "phong", 32), ("sphere", "gouraud", 48), ("specular", "phong", 40), ("specular", "gouraud", 64)])
def test_the_estimate_matches_the_rendered_error(name, shading, slices):
    # The estimated share of the sphere's pixels off by more than 2/255 against the share
    # really off in a render.
    stacks = slices // 2
    size = dict(width=256, height=256)
    truth = render(name, backend="analytic", **PLAIN, **size)
    on_sphere = render(name, backend="analytic", **PLAIN, **size, lighting=False)[..., 0] == 255
    gl = render(name, backend="gl", **PLAIN, **size, shading=shading, slices=slices, stacks=stacks)
    off = np.abs(truth[..., :3].astype(int) - gl[..., :3].astype(int)).max(-1) > 2
    measured = (off & on_sphere).sum() / on_sphere.sum()
    estimated = tessellation.shading_error_fraction(scene(name, **PLAIN, **size, shading=shading), slices, stacks)
    assert measured > 0.01                       # a grid coarse enough to have an error to estimate
    assert abs(estimated - measured) <= 0.05, (estimated, measured)


@pytest.mark.slow
def test_a_smaller_highlight_needs_more_vertices_under_gouraud():
    n = [tessellation.choose(scene("specular", **PLAIN, shininess=v))["slices"] for v in (0.0, 8.0, 64.0, 128.0)]
    assert n == sorted(n) and n[-1] > n[0], n


def test_phong_needs_fewer_vertices_than_gouraud_for_a_highlight():
    phong = tessellation.choose(scene("specular", **PLAIN, shading="phong"))
    gouraud = tessellation.choose(scene("specular", **PLAIN, shading="gouraud"))
    assert phong["slices"] < gouraud["slices"]


def test_the_light_direction_counts_under_gouraud():
    # A light straight behind the sphere leaves its visible side lit by ambient only: nothing
    # to interpolate but the outline, so far fewer vertices than the chapter's front light.
    front = tessellation.choose(scene("specular", **PLAIN))
    behind = tessellation.choose(scene("specular", **PLAIN, light_position=(-4.0, -3.0, -9.0, 0.0)))
    assert behind["slices"] < front["slices"], (behind, front)


def test_a_larger_picture_never_asks_for_fewer_vertices():
    sizes = [tessellation.choose(scene("sphere", **PLAIN, width=w, height=w, shading="phong"))["slices"]
             for w in (64, 256, 1024, 4096)]
    assert sizes == sorted(sizes), sizes


@given(R=st.floats(1.0, 5000.0))
def test_silhouette_rule_keeps_the_diagonal_chord_within_half_a_pixel(R):
    """The outline runs along quad diagonals: their chord's sagitta is what must stay <= 1/2 px."""
    slices = outline.silhouette_slices(R)
    sag = lambda k: outline.outline_sagitta_px(R, k, math.ceil(k / 2))
    assert sag(slices) <= 0.5 + 1e-9 or slices == outline.MAX_SLICES
    assert slices <= outline.MIN_SLICES or sag(slices - 2) > 0.5 - 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("size", [512, 1024, 2048])
def test_auto_keeps_the_mean_outline_error_within_a_third_of_a_pixel(size):
    """Against the analytic outline, at three view angles, on the specular demo's large sphere
    (where the edges-only rule left 0.43 px at 1024)."""
    from shadelab.atlas.geometry import outline_error_px
    s = scene("specular", **PLAIN, width=size, height=size)
    auto = tessellation.apply(s, quiet=True)
    mean, worst = outline_error_px(auto, angles=(0.0, 25.0, 70.0))
    assert worst <= 1 / 3, (size, auto.slices, auto.stacks, mean, worst)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["sphere", "shadow"])
@pytest.mark.parametrize("size", [1024, 2048])
def test_auto_keeps_the_outline_within_a_third_of_a_pixel_on_the_other_scenes(name, size):
    """The chapter's other two spheres, tessellated for their own scene (the shadow demo's with
    its floor), outline measured without the floor (whose blue would hide the sphere's edge)."""
    from shadelab.atlas.geometry import outline_error_px
    auto = tessellation.apply(scene(name, **PLAIN, width=size, height=size), quiet=True)
    mean, worst = outline_error_px(dataclasses.replace(auto, floor=False, shadow=False), angles=(0.0, 25.0, 70.0))
    assert worst <= 1 / 3, (name, size, auto.slices, auto.stacks, mean, worst)


def test_auto_subdivides_a_gouraud_floor_to_the_budget():
    """The chapter's one floor quad leaves a quarter of the floor over 2/255 under Gouraud;
    auto's n x n floor meets the budget, and the witness draws the same subdivided floor."""
    size = dict(width=256, height=256)
    s = scene("shadow", **PLAIN, **size)
    t = tessellation.choose(s)
    assert t["floor_subdivisions"] > 1
    truth = render("shadow", backend="analytic", **PLAIN, **size)
    kind = truth[..., 2] > truth[..., 0]                     # the floor's pixels (blue over red)
    for n, most in ((1, 1.0), (t["floor_subdivisions"], 0.02)):
        gl = render("shadow", **PLAIN, **size, floor_subdivisions=n)
        off = (np.abs(truth.astype(int) - gl.astype(int)).max(-1) > 2) & kind
        share = off.sum() / kind.sum()
        if n == 1:
            assert share > 0.15, share
        else:
            assert share <= most, (n, share)
            assert agreement(gl, render("shadow", backend="legacy", **PLAIN, **size, floor_subdivisions=n))["max"] <= 1


def test_auto_gives_the_marker_its_own_few_vertices():
    """Off-screen the marker takes the fewest; in view, as many as its few pixels need."""
    off = tessellation.choose(scene("sphere"))
    near = tessellation.choose(scene("sphere", light_position=(1.5, 1.5, 1.5, 1.0)))
    assert off["marker_slices"] == outline.MIN_SLICES
    assert outline.MIN_SLICES <= near["marker_slices"] < 50


@pytest.mark.process
def test_cli_announces_the_choice_and_renders_with_it(tmp_path):
    auto, fixed = tmp_path / "auto.png", tmp_path / "fixed.png"
    r = run_cli("render", "specular", "--size", "256x256", "--tessellation", "auto", "-o", auto)
    assert r.returncode == 0, r.stderr
    m = re.fullmatch(r"tessellation (\d+)x(\d+) \(marker (\d+)x(\d+)\)\n", r.stdout)
    assert m and r.stderr == "", (r.stdout, r.stderr)
    r2 = run_cli("render", "specular", "--size", "256x256", "--tessellation", f"{m[1]}x{m[2]}", "--no-marker",
                 "-o", fixed)
    assert r2.returncode == 0, r2.stderr
    assert np.array_equal(read_png(auto), read_png(fixed))     # the marker is off-screen here


@pytest.mark.process
def test_cli_refuses_a_misspelt_auto(tmp_path):
    r = run_cli("render", "sphere", "--tessellation", "Auto", "-o", tmp_path / "x.png")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "auto" in r.stderr


@pytest.mark.parametrize("name,overrides", [
    ("sphere", {}), ("shadow", {"shading": "gouraud", "angle": 30.0}), ("specular", {"viewer": "local"}),
    ("specular", {"specular": False, "light_position": (1.0, 2.0, 3.0, 0.0)}),
    ("shadow", {"light_position": (-3.0, 4.0, 5.0, 1.0), "eye": (0.0, 1.0, 1.5)}),
    ("sphere", {"light_position": (0.5, 1.5, 1.0, 1.0)}),                    # the marker on screen
    ("specular", {"specular_model": "phong", "shading": "gouraud"}),
])
def test_the_estimates_light_with_what_the_frame_holds(name, overrides):
    """The estimates light with the frame builder's own state (frame.lit_state, frame.material):
    build_frame's draws are made of it, bit for bit, and the estimate's marker rejection is the
    backends' whole-draw rejection of the marker build_frame records."""
    from shadelab.frame import beyond_one_clip_plane, build_frame, material

    s = scene(name, **overrides)
    frame = build_frame(s)
    lit = tessellation.lit_state(s)
    for field in ("position", "Ia", "Ii", "Is", "k", "L", "H"):
        assert np.array_equal(getattr(lit.light, field), getattr(frame.light, field)), field
    assert np.array_equal(lit.Ia_model, frame.Ia_model)
    assert lit.specular_model == frame.specular_model and lit.local_viewer == frame.local_viewer
    sphere = frame.draws[0]
    assert np.array_equal(lit.model, sphere.modelview)
    assert np.array_equal(lit.projection, frame.projection)
    for draw, color in ((sphere, s.sphere_color), *((d, s.floor_color) for d in frame.draws if d.name == "floor")):
        estimated = material(lit, color)
        for field in ("Ka", "Kd", "Ks", "Ke"):
            assert np.array_equal(getattr(estimated, field), getattr(draw.material, field)), (draw.name, field)
        assert estimated.n == draw.material.n
    if s.floor:
        assert np.array_equal(lit.model, next(d for d in frame.draws if d.name == "floor").modelview)
    if s.marker and s.lighting:
        marker = frame.draws[-1]
        assert marker.name == "marker"
        modelview = tessellation.marker_modelview(s, lit)
        assert np.array_equal(modelview, marker.modelview)
        small = scene(name, **overrides, marker_slices=8, marker_stacks=4)
        assert tessellation.marker_off_screen(s, lit, modelview) == beyond_one_clip_plane(
            build_frame(small).draws[-1])
