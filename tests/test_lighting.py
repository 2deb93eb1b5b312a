"""The lighting equation at chosen pixels, computed by hand from the chapter's formula:

  I = Ka Ia_model + d (Ka Ia + Kd Ii max(N.L, 0) + f Ks Is max(cos, 0)^n),  per RGB channel

on a lit floor (N = (0, 1, 0) exactly everywhere, so nothing depends on tessellation).
Each pixel centre is cast back onto the floor with an independent float64 camera."""

import math

import numpy as np
import pytest

from helpers import render

EYE = np.array([0.5, 5.0, 6.0])
FLOOR_Y = -1.5
W = H = 256


def scene_file(tmp_path, *, light, attenuation=(1, 0, 0), specular=(1, 1, 1, 1), shininess=32.0,
               viewer="infinite", model="blinn", shading="phong"):
    text = f"""
name = "floor-test"
[output]
size = [{W}, {H}]
[camera]
eye = {EYE.tolist()}
[light0]
ambient = [0.3, 0.2, 0.1, 1.0]
diffuse = [0.7, 0.6, 0.5, 1.0]
specular = [0.9, 0.8, 1.0, 1.0]
position = {list(light)}
attenuation = {list(attenuation)}
[light_model]
ambient = [0.2, 0.25, 0.3, 1.0]
viewer = "{viewer}"
[material]
specular = {list(specular)}
shininess = {shininess}
[sphere]
radius = 0.05
[floor]
height = {FLOOR_Y}
size = 4.0
color = [0.6, 0.5, 0.9]
[toggles]
axes = false
marker = false
shading = "{shading}"
specular_model = "{model}"
"""
    p = tmp_path / "floor.toml"
    p.write_text(text)
    return str(p)


def floor_point(px, py):
    """World point on the floor seen through pixel (px, py) (image row py from the top)."""
    f = -EYE / np.linalg.norm(EYE)
    s = np.cross(f, [0, 1, 0]); s /= np.linalg.norm(s)
    u = np.cross(s, f)
    t = math.tan(math.radians(45) / 2)
    x_ndc = 2 * (px + 0.5) / W - 1
    y_ndc = 2 * ((H - 1 - py) + 0.5) / H - 1
    ray = f + s * x_ndc * t * (W / H) + u * y_ndc * t
    along = (FLOOR_Y - EYE[1]) / ray[1]
    return EYE + along * ray


def by_hand(P, *, light, attenuation=(1, 0, 0), specular=(1, 1, 1, 1), shininess=32.0,
            viewer="infinite", model="blinn"):
    K = np.array([0.6, 0.5, 0.9])
    Ia_model, Ia = np.array([0.2, 0.25, 0.3]), np.array([0.3, 0.2, 0.1])
    Ii, Is = np.array([0.7, 0.6, 0.5]), np.array([0.9, 0.8, 1.0])
    Ks = np.array(specular[:3])
    N = np.array([0.0, 1.0, 0.0])
    light = np.array(light, float)
    if light[3] != 0:
        VP = light[:3] / light[3] - P
        dist = np.linalg.norm(VP)
        L = VP / dist
        d = attenuation[0] + attenuation[1] * dist + attenuation[2] * dist ** 2      # 5.1.3
    else:
        L, d = light[:3] / np.linalg.norm(light[:3]), 1.0
    V = (EYE - P) / np.linalg.norm(EYE - P) if viewer == "local" else EYE / np.linalg.norm(EYE)
    NL = N @ L
    if model == "blinn":
        H_ = (L + V) / np.linalg.norm(L + V)
        cos = N @ H_
    else:
        R = 2 * NL * N - L
        cos = R @ V
    f = 1.0 if NL > 0 else 0.0
    highlight = f * (1.0 if shininess == 0 else max(cos, 0.0) ** shininess)
    I = K * Ia_model + (K * Ia + K * Ii * max(NL, 0.0) + Ks * Is * highlight) / d      # 5.2, divided by d
    return np.clip(I, 0, 1)


PIXELS = [(128, 200), (40, 230), (215, 180), (128, 150), (90, 245), (170, 215)]

CASES = {
    "positional-blinn-infinite": dict(light=(1.0, 2.0, 1.5, 1.0)),
    "positional-blinn-local-attenuated": dict(light=(0.5, 0.5, 2.0, 1.0), viewer="local",
                                              attenuation=(1.0, 0.1, 0.02), shininess=8.0),
    "positional-phong-RV-local": dict(light=(-1.0, 1.5, 3.0, 1.0), model="phong", viewer="local",
                                      shininess=5.0),
    "directional-phong-RV": dict(light=(0.2, 1.0, 0.6, 0.0), model="phong", shininess=64.0),
    "homogeneous-w2": dict(light=(2.0, 4.0, 3.0, 2.0), shininess=16.0),
    "light-below-floor-no-highlight": dict(light=(0.0, -3.0, 2.0, 1.0), shininess=1.0),
    "shininess-zero": dict(light=(0.0, 1.0, 1.0, 1.0), shininess=0.0, specular=(0.2, 0.1, 0.05, 1.0)),
    "no-specular-material": dict(light=(1.0, 0.5, 1.0, 1.0), specular=(0, 0, 0, 1)),
}


@pytest.mark.parametrize("case", CASES)
def test_phong_shading_pixels_equal_the_formula(tmp_path, case):
    kw = CASES[case]
    img = render(scene_file(tmp_path, **kw))
    for px, py in PIXELS:
        P = floor_point(px, py)
        assert abs(P[0]) < 3.9 and abs(P[2]) < 3.9, "test pixel must see the floor"
        want = by_hand(P, **kw) * 255
        got = img[py, px, :3].astype(float)
        assert np.all(np.abs(got - want) <= 1.0), (case, (px, py), got, want)


def test_gouraud_floor_under_a_directional_light_is_one_colour(tmp_path):
    """With a directional light and the infinite viewer every term is constant on the plane:
    the four vertex colours are equal, and so is every interpolated floor pixel."""
    kw = dict(light=(0.3, 1.0, 0.4, 0.0), shininess=4.0)
    img = render(scene_file(tmp_path, shading="gouraud", **kw))
    want = np.rint(by_hand(floor_point(128, 200), **kw) * 255)
    for px, py in PIXELS:
        assert img[py, px, :3].tolist() == want.tolist()


def test_specular_term_is_visible_and_grows_with_Ks(tmp_path):
    kw = dict(light=(0.0, 2.0, 2.5, 1.0), shininess=4.0)
    shiny = render(scene_file(tmp_path, **kw)).astype(int)
    dull = render(scene_file(tmp_path, **{**kw, "specular": (0, 0, 0, 1)})).astype(int)
    assert (shiny[150:, :, :3] - dull[150:, :, :3]).min() >= 0
    assert (shiny[150:, :, :3] - dull[150:, :, :3]).max() > 40
