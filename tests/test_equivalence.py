"""The GLSL path against real fixed-function GL running the chapter's calls (the legacy
backend), pixel by pixel, on the same Mesa llvmpipe."""

import dataclasses

import numpy as np
import pytest

from helpers import agreement, render, scene

SCENES = ["sphere", "shadow", "specular"]


@pytest.mark.parametrize("size", [(512, 512), (256, 256)])
@pytest.mark.parametrize("name", SCENES)
def test_chapter_scenes_match_fixed_function(name, size):
    w, h = size
    gl = render(name, width=w, height=h)
    ff = render(name, backend="legacy", width=w, height=h)
    a = agreement(gl, ff)
    print(name, size, a)
    assert a["within2"] >= 0.995            # issue 2's bar
    assert a["max"] <= 1, a                  # and every pixel within 1/255


TOGGLES = [
    dict(shading="flat"),
    dict(lighting=False),
    dict(angle=37.0),
    dict(angle=-120.0, light_position=(2.0, -3.0, 1.0, 1.0)),
    dict(light_position=(0.3, 0.4, 0.5, 1.0)),             # inside the sphere
    dict(light_position=(1.0, 1.0, 1.0, 0.0)),             # directional
    dict(light_position=(-4.0, 2.0, -6.0, 1.0)),           # behind
    dict(viewer="local"),
    dict(attenuation=(1.0, 0.2, 0.05)),
    dict(shininess=5.0), dict(shininess=128.0), dict(shininess=0.0), dict(specular=False),
    dict(width=320, height=200),
    dict(slices=7, stacks=5),
]


@pytest.mark.parametrize("name", SCENES)
@pytest.mark.parametrize("toggle", TOGGLES, ids=lambda t: ",".join(f"{k}={v}" for k, v in t.items()))
def test_toggles_match_fixed_function(name, toggle):
    a = agreement(render(name, **toggle), render(name, backend="legacy", **toggle))
    assert a["within1"] >= 0.999 and a["max"] <= 3, a


def _render_frame(frame):
    from shadelab.backends import get_backend
    return get_backend("gl", "egl").render(frame).to_uint8()


def _replace_sphere(frame, mesh):
    draws = tuple(dataclasses.replace(d, mesh=mesh) if d.name in ("sphere", "shadow") else d
                  for d in frame.draws)
    return dataclasses.replace(frame, draws=draws)


def _other_diagonal(mesh):
    """The same gluSphere with every strip quad split along its other diagonal."""
    from shadelab.maths.geometry import Mesh
    slices = mesh.meta["slices"]
    idx = mesh.indices.copy()
    strips = idx[2 * slices:].reshape(-1, 2, 3)           # (v2k+2, v2k, v2k+3), (v2k, v2k+1, v2k+3)
    v = strips[:, 1, 0]
    idx[2 * slices:] = np.stack([np.stack([v, v + 1, v + 2], 1), np.stack([v + 2, v + 1, v + 3], 1)],
                                1).reshape(-1, 3)
    return Mesh(mesh.positions, mesh.normals, idx, "triangles", mesh.last_normal, mesh.name, mesh.meta)


def test_quad_split_diagonal_is_mesas():
    """Gouraud interpolates across the diagonal the quad strip is split along: Mesa's draw
    module splits (v0, v1, v3), (v1, v2, v3) of the quad (v2k+2, v2k, v2k+1, v2k+3). The
    other diagonal measurably departs from real fixed-function GL on a coarse sphere."""
    from shadelab.frame import build_frame
    s = scene("specular", slices=12, stacks=8, axes=False, marker=False)
    frame = build_frame(s)
    ff = render("specular", backend="legacy", slices=12, stacks=8, axes=False, marker=False)
    ours = agreement(_render_frame(frame), ff)
    other = agreement(_render_frame(_replace_sphere(frame, _other_diagonal(frame.draws[0].mesh))), ff)
    print("mesa split", ours, "other diagonal", other)
    assert ours["max"] <= 1
    assert other["max"] > 8 and other["within1"] < 0.95


def test_axes_are_lit_with_the_spheres_last_normal():
    """GL_LINES and the arrowheads carry no glNormal: fixed-function GL lights them with the
    current normal, the last one gluSphere emitted. Any other normal shows on the axes."""
    from shadelab.frame import build_frame
    kw = dict(light_position=(-3.0, 4.0, 2.0, 1.0), axes_color=(0.9, 0.9, 0.9))
    frame = build_frame(scene("sphere", **kw))
    ff = render("sphere", backend="legacy", **kw)
    assert agreement(_render_frame(frame), ff)["max"] <= 1
    wrong = tuple(dataclasses.replace(d, current_normal=np.array([0, 0, 1], np.float32))
                  if d.current_normal is not None else d for d in frame.draws)
    a = agreement(_render_frame(dataclasses.replace(frame, draws=wrong)), ff)
    assert a["max"] > 20, a


def test_shadow_pass_sets_the_tracked_material():
    """glColor4f(0, 0, 0, 0.9) under colour material also sets Ka and Kd; the frame records it."""
    from shadelab.frame import build_frame
    shadow = [d for d in build_frame(scene("shadow")).draws if d.name == "shadow"][0]
    assert not shadow.lit and shadow.program == "shadow"
    assert shadow.material.Kd.tolist() == pytest.approx([0, 0, 0, 0.9])
    img = render("shadow")
    assert (img[..., :3].max(axis=-1) == 0).sum() > 5000        # opaque black: no blending


@pytest.mark.parametrize("kw", [dict(angle=37.0), dict(angle=-50.0, shading="flat"),
                                dict(width=48, height=49, light_position=(3.0, 2.5, 7.0, 1.0)),
                                dict(width=300, height=512, light_position=(3.0, 2.5, 7.0, 1.0))],
                         ids=["smooth-inside", "flat", "smooth-just-clipped", "smooth-clipped"])
def test_floor_quad_split_follows_the_draw_path(kw):
    """GL_QUADS is split (v0, v1, v2), (v0, v2, v3) when smooth and inside the view volume;
    (v0, v1, v3), (v1, v2, v3) under GL_FLAT or when a vertex is outside it (48x49: one floor
    corner sits at x_ndc = -1.01). The other split departs visibly from fixed-function GL. (Under
    GL_FLAT at angle 37 both candidate provoking vertices of the listing's quad clamp to the same
    blue, so the flat case turns the other way, to -50, where they differ.)"""
    from shadelab.frame import build_frame
    from shadelab.maths.geometry import floor_quad
    frame = build_frame(scene("shadow", **kw))
    ff = render("shadow", backend="legacy", **kw)
    assert agreement(_render_frame(frame), ff)["max"] <= 1
    ours = [d for d in frame.draws if d.name == "floor"][0].mesh
    other = floor_quad(-1.5, 4.0, "fan" if ours.indices.tolist() == [[0, 1, 3], [1, 2, 3]] else "pipeline")
    draws = tuple(dataclasses.replace(d, mesh=other) if d.name == "floor" else d for d in frame.draws)
    a = agreement(_render_frame(dataclasses.replace(frame, draws=draws)), ff)
    assert a["max"] > 5, a


def test_mesa_shininess0_quirk_is_reproduced_per_vertex_only():
    """Mesa's fixed-function GL with n = 0 and an attenuated positional light gives the
    highlight factor (N.L)^(N.L), not the 1 the GL spec and the chapter give: the gouraud
    program reproduces it (and so equals real GL), phong shading keeps the chapter's rule."""
    kw = dict(light_position=(3.0, 2.5, 7.0, 1.0), shininess=0.0, attenuation=(1.0, 0.0, 0.125),
              width=128, height=128, axes=False, marker=False)
    ff = render("specular", backend="legacy", **kw)
    assert agreement(render("specular", **kw), ff)["max"] <= 1
    # without the attenuation Mesa takes its n = 0 shortcut: factor 1, and we agree too
    plain = dict(kw, attenuation=(1.0, 0.0, 0.0))
    assert agreement(render("specular", **plain), render("specular", backend="legacy", **plain))["max"] <= 1
    # the quirk is visible: phong shading (the chapter's factor 1) is brighter than Mesa's
    phong = render("specular", shading="phong", **kw).astype(int)
    assert (phong[..., :3] - ff[..., :3].astype(int)).max() > 20


@pytest.mark.parametrize("light", [(-1.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)])
def test_directional_light_is_lit_in_object_space_as_mesa_does(light):
    """With a directional light and the infinite viewer Mesa lights in object space. On the
    meridian where N.L is ~1e-8 the rounding of eye-space lighting flips the highlight on or
    off at whole vertices; object space reproduces real GL exactly."""
    from shadelab.frame import build_frame
    kw = dict(light_position=light, shininess=0.0, axes=False, marker=False)
    frame = build_frame(scene("specular", **kw))
    assert {d.light_space for d in frame.draws if d.lit} == {"object"}
    ff = render("specular", backend="legacy", **kw)
    assert agreement(_render_frame(frame), ff)["max"] == 0
    eye = tuple(dataclasses.replace(d, light_space="eye", light0=frame.light) for d in frame.draws)
    a = agreement(_render_frame(dataclasses.replace(frame, draws=eye)), ff)
    assert a["max"] > 100, a


def test_positional_light_or_local_viewer_is_lit_in_eye_space():
    from shadelab.frame import build_frame
    for kw in (dict(), dict(light_position=(1.0, 1.0, 1.0, 0.0), viewer="local"),
               dict(light_position=(1.0, 1.0, 1.0, 0.0), shading="phong")):
        assert {d.light_space for d in build_frame(scene("sphere", **kw)).draws if d.lit} == {"eye"}
