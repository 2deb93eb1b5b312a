"""The atlas's figures as a person reads them: a card's table and atlas.csv give each value its own
measured, predicted and fixed figure (4 significant digits, the unit beside the threshold), and the
predictions' closed forms hold against the geometry they come from, computed here another way
(the quad's half diagonal as an angle on the sphere, the outline's mean gap as a circular
segment's area over its chord, the largest distance factor over points of the sphere's surface).
Judged on a mode whose figures are given, so each has one right value, and on the real modes'
helpers; the shininess-zero mode is run for the prediction its card states."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from shadelab.atlas import Context, page
from shadelab.atlas import geometry as AG
from shadelab.atlas import shading as AS
from shadelab.atlas.common import scene
from shadelab.atlas.modes import MODES, Mode, Result

VALUES = [8, 16, 32]
MEASURED = [12.34567, 0.0123456, 3.0]
PREDICTED = [20.5, 1.25, 4.0]
FIXED = [0.5, 0.25, 0.125]


def entry() -> dict:
    return {"id": "made-up", "title": "t", "equation": "5.3", "parameter": "slices", "values": VALUES,
            "metric": "m", "unit": "1/255", "measured": MEASURED, "predicted": PREDICTED, "threshold": 2.0,
            "pictures": [], "chart": "made-up/chart.png", "test": "", "fix": "f", "fix_measured": FIXED,
            "series": {}, "notes": "", "said": ""}


def test_a_cards_table_gives_each_value_its_own_figures():
    v = page.card_view(entry())
    assert v.head == ["slices", "measured (1/255)", "predicted (1/255)", "fixed (1/255)"]
    assert v.rows == [["8", "12.35", "20.5", "0.5"], ["16", "0.01235", "1.25", "0.25"], ["32", "3", "4", "0.125"]]
    assert v.threshold == "2/255"
    html = page.card(entry())
    assert "12.35" in html and "0.01235" in html and "2/255" in html


def test_a_threshold_in_another_unit_names_it():
    assert page._amount(0.5, "px") == "0.5 px" and page._amount(1, "%") == "1 %"


@pytest.mark.slow
def test_atlas_csv_gives_each_value_its_own_figures(tmp_path, monkeypatch):
    """run_atlas on a mode whose figures are given: atlas.csv and the card hold them row by row."""
    from shadelab import atlas as A

    def run(ctx):
        return Result(VALUES, MEASURED, PREDICTED, fix_measured=FIXED)

    monkeypatch.setitem(MODES, "made-up", Mode("made-up", "t", "5.3", "slices", "m", "1/255", 2.0, "", "f", run))
    A.run_atlas(["made-up"], quick=True, out=tmp_path, progress=False)
    with open(tmp_path / "atlas.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["value"] for r in rows] == list(map(str, VALUES))
    for key, figures in (("measured", MEASURED), ("predicted", PREDICTED), ("fix_measured", FIXED)):
        assert [float(r[key]) for r in rows] == pytest.approx(figures, rel=1e-4), key
    html = (tmp_path / "index.html").read_text()
    assert all(f"<td>{x}</td>" in html for x in ("12.35", "0.01235", "20.5", "0.125"))


def quad_centre_to_corner(slices: int, stacks: int) -> float:
    """The angle from the centre of a gluSphere quad astride the equator to its corners."""
    dlon, dlat = 2 * math.pi / slices, math.pi / stacks
    return math.acos(math.cos(dlon / 2) * math.cos(dlat / 2))


@pytest.mark.parametrize("t", [16, 32, 64, 128, 256])
def test_the_half_diagonal_is_the_farthest_a_point_is_from_a_vertex(t):
    assert AS.half_diagonal(t, t) == pytest.approx(quad_centre_to_corner(t, t), rel=0.01)
    assert AS.half_diagonal(2 * t, t) == pytest.approx(quad_centre_to_corner(2 * t, t), rel=0.01)


@pytest.mark.parametrize("delta", [0.02, 0.05, 0.1, 0.2])
def test_the_outline_gap_bound_is_a_segments_mean_gap(delta):
    """The mean gap between an arc of angle delta and its chord, the circular segment's area
    R^2 (delta - sin delta) / 2 over the chord 2 R sin(delta / 2), is the parabola's 2/3 of the
    sagitta to second order in delta."""
    R = 200.0
    exact = R * (delta - math.sin(delta)) / (4 * math.sin(delta / 2))
    assert AG.mean_gap_bound_px(R, delta) == pytest.approx(exact, rel=1e-3)


@pytest.mark.parametrize("light, k", [((5.0, 5.0, 5.0, 1.0), (1.0, 0.1, 0.02)), ((0.0, 0.0, 4.0, 1.0), (0.5, 0.5, 0.5)),
                                      ((1.0, -3.0, 0.5, 1.0), (1.0, 0.0, 1.0))])
def test_the_largest_distance_factor_is_at_the_point_nearest_the_light(light, k):
    s = scene("specular", 32, light_position=light, attenuation=k)
    rng = np.random.default_rng(1)
    p = rng.normal(size=(200_000, 3))
    p *= s.sphere_radius / np.linalg.norm(p, axis=1, keepdims=True)
    d = np.linalg.norm(np.asarray(light[:3]) - p, axis=1)
    brute = float((1.0 / (k[0] + k[1] * d + k[2] * d * d)).max())
    assert AS.max_distance_factor(s) == pytest.approx(brute, rel=2e-3)
    assert AS.max_distance_factor(s) >= brute


@pytest.mark.slow
def test_shininess_zero_predicts_the_quirks_largest_loss(tmp_path):
    """The card's formula: loss <= 255 d_max (1 - e^(-1/e)) for n = 0 with attenuation, where
    (N.L)^(N.L) is smallest, e^(-1/e) at N.L = 1/e; 0 for every other case."""
    from shadelab import atlas as A

    A._load_modes()
    r = MODES["shininess-zero"].run(Context(True, tmp_path))
    for v, p in zip(r.values, r.predicted):
        if v == "n=0 att":
            s = scene("specular", 32, shininess=0.0, attenuation=(1.0, 0.0, 0.02))
            assert p == pytest.approx(255.0 * AS.max_distance_factor(s) * (1 - math.exp(-1 / math.e)))
            assert 1 - min(x ** x for x in np.linspace(1e-3, 1, 10_000)) == pytest.approx(1 - math.exp(-1 / math.e))
        else:
            assert p == 0.0, v
