"""The scene files hold the values the chapter's demos use."""

import pytest

from shadelab.errors import UsageError
from shadelab.frame import build_frame
from shadelab.scene import load_scene, with_overrides


def test_common_values():
    for name in ("sphere", "shadow", "specular"):
        s = load_scene(name)
        assert (s.width, s.height, s.fovy, s.near, s.far) == (512, 512, 45.0, 0.1, 100.0)
        assert s.center == (0, 0, 0) and s.up == (0, 1, 0) and s.clear_color == (0, 0, 0, 1)
        assert s.light_ambient == (0.3, 0.3, 0.3, 1) and s.light_diffuse == (0.7, 0.7, 0.7, 1)
        assert s.light_specular == (1, 1, 1, 1) and s.light_position == (5, 5, 5, 1)
        assert s.attenuation == (1, 0, 0) and s.model_ambient == (0.2, 0.2, 0.2, 1)
        assert s.viewer == "infinite" and s.shading == "gouraud" and s.angle == 0
        assert (s.slices, s.stacks, s.sphere_color) == (50, 50, (1, 0, 0))
        assert (s.marker_radius, s.marker_color, s.axes_color) == (0.1, (1, 1, 1), (0.4, 0.4, 0.4))


def test_per_scene_values():
    sphere, shadow, specular = (load_scene(n) for n in ("sphere", "shadow", "specular"))
    assert sphere.eye == (3, 2.5, 6) and sphere.sphere_radius == 1 and not sphere.floor
    assert sphere.effective_specular == ((0, 0, 0, 1), 0)
    assert shadow.eye == (2, 6, 12) and shadow.floor and shadow.shadow
    assert (shadow.floor_height, shadow.floor_size, shadow.floor_color) == (-1.5, 4, (0, 0, 1))
    assert shadow.shadow_lift == 0.01 and shadow.shadow_color == (0, 0, 0, 0.9)
    assert specular.eye == (4, 3, 9) and specular.sphere_radius == 2.5
    assert specular.effective_specular == ((1, 1, 1, 1), 64)
    assert with_overrides(specular, specular=False).effective_specular == ((0, 0, 0, 1), 0)


def test_draw_order_and_state():
    names = [d.name for d in build_frame(load_scene("shadow")).draws]
    assert names == ["sphere", "floor", "shadow", "axes", "arrowheads", "marker"]
    no_light = [d.name for d in build_frame(with_overrides(load_scene("shadow"), lighting=False)).draws]
    assert no_light == ["sphere", "floor", "axes", "arrowheads"]       # no shadow pass, no marker
    f = build_frame(with_overrides(load_scene("shadow"), lighting=False))
    axes = [d for d in f.draws if d.name == "axes"][0]
    assert axes.current_normal.tolist() == [0, 1, 0]                   # the floor's glNormal


def test_overrides_are_validated():
    with pytest.raises(UsageError):
        with_overrides(load_scene("sphere"), attenuation=(0.0, 0.0, 0.0))


def test_every_draw_carries_the_material_in_force():
    """glMaterialf(GL_SHININESS) stays in force for every later draw: the floor, the shadow pass,
    the axes and the marker get the scene's n and Ks too (a regression: the floor once took 1)."""
    from shadelab.frame import build_frame

    from conftest import scene as make
    f = build_frame(make("shadow", shininess=32.0, material_specular=(1.0, 1.0, 1.0, 1.0), floor_subdivisions=3))
    assert {d.name for d in f.draws} >= {"sphere", "floor", "shadow", "axes", "marker"}
    assert all(d.material.n == 32.0 and d.material.Ks[0] == 1.0 for d in f.draws), \
        [(d.name, d.material.n) for d in f.draws]


def test_a_fovy_of_180_is_refused_on_both_roads(tmp_path):
    """gluPerspective's cot(90 degrees) is 6e-17, no perspective: refused from a file and from
    an override (179.9 still renders)."""
    with pytest.raises(UsageError, match=r"fovy must be in \(0, 180\)"):
        with_overrides(load_scene("sphere"), fovy=180.0)
    p = tmp_path / "wide.toml"
    p.write_text(load_scene_text("sphere").replace("fovy = 45.0", "fovy = 180.0"))
    with pytest.raises(UsageError, match=r"fovy must be in \(0, 180\)"):
        load_scene(str(p))
    assert with_overrides(load_scene("sphere"), fovy=179.9).fovy == 179.9


def load_scene_text(name):
    from shadelab.scene import SCENES_DIR
    return (SCENES_DIR / f"{name}.toml").read_text()
