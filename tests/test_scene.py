"""The Scene: its draws, its state, its checks (the values themselves: test_chapter_literal.py)."""

import pytest

from shadelab.errors import UsageError
from shadelab.frame import build_frame
from shadelab.scene import load_scene, with_overrides


def test_the_specular_toggle_turns_the_material_off():
    """The scene files' values are the chapter's: tests/test_chapter_literal.py renders its C
    listing beside them. Here, what the toggle does with them."""
    specular = load_scene("specular")
    Ks, n = specular.effective_specular
    assert n == specular.shininess > 0 and Ks == specular.material_specular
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

    from helpers import scene as make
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
