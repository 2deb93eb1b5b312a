"""The bench's headline figures as a person reads them (shadelab.bench.headline): a ratio is the
first backend's ms/frame over the second's, the headline ratio is the median of the rounds'
ratios (their spread beside it), and a goal is met when the ratio is at most the goal. Judged on
generated timings: the backends are stand-ins whose every render takes a given time on a clock
the test advances, so each figure has one right value."""

from __future__ import annotations

import types

import pytest

from shadelab.bench import headline as HL

# per round, the ms of every frame of backend a and of backend b: round ratios 2, 4, 9
ROUNDS = {"a": [2.0, 4.0, 9.0], "b": [1.0, 1.0, 1.0]}
FRAMES = 5


@pytest.fixture
def timed(monkeypatch):
    """side_by_side with stand-in backends "a" and "b" on a clock that each render advances."""
    clock = {"now": 0.0, "renders": {"a": 0, "b": 0}}

    class Backend:
        def __init__(self, name):
            self.name = name

        def render(self, frame):
            n = clock["renders"][self.name]
            clock["renders"][self.name] += 1
            if n:                                       # the first render is untimed
                rnd = (n - 1) // FRAMES
                clock["now"] += ROUNDS[self.name][rnd] / 1000.0

    import shadelab.backends as B
    monkeypatch.setattr(B, "get_backend", lambda name, platform: Backend(name))
    monkeypatch.setattr(HL, "time", types.SimpleNamespace(perf_counter=lambda: clock["now"]))
    return clock


def test_side_by_side_ratio_is_the_median_of_the_rounds_a_over_b(timed):
    r = HL.side_by_side("a", "b", "sphere", "gouraud", size=32, frames=FRAMES, rounds=3)
    assert r["rounds"] == pytest.approx([2.0, 4.0, 9.0])
    assert r["ratio"] == pytest.approx(4.0)                  # the median, not the mean (5) nor the last (9)
    assert r["spread"] == pytest.approx([2.0, 9.0])
    assert r["a_ms"] == pytest.approx(4.0) and r["b_ms"] == pytest.approx(1.0)
    line = HL.ratio_line("a/b", "sphere gouraud", r)
    assert "= 4.00 / 1.00 ms = 4.00 (rounds 2.00..9.00)" in line


@pytest.mark.parametrize("over, verdict", [(-0.5, "met"), (0.0, "met"), (0.5, "missed")])
def test_a_goal_is_met_at_or_under_it(monkeypatch, over, verdict):
    """Each figure at, under and over its goal (gl/pyrender 0.25, sweep/bare 1.3, the cold start
    0.3 s), the measurements stood in for: the line says met at or under the goal, missed over it."""
    assert (HL.GOALS["gl/pyrender"], HL.GOALS["sweep/bare"], HL.GOALS["cold_render_s"]) == (0.25, 1.3, 0.3)
    monkeypatch.setattr(HL, "sweep_against_bare", lambda: (13.0 + over, 10.0, 1.0))
    monkeypatch.setattr(HL, "sweep_parts", lambda: {"render": 8.0, "png": 2.0})
    monkeypatch.setattr(HL, "cold_render_seconds", lambda runs: [0.3 + over / 10] * runs)
    scene, size, tess = HL.HEADLINE
    rows = [{"backend": b, "ms_median": ms, "scene": scene, "width": size, "tessellation": tess, "shading": "gouraud"}
            for b, ms in (("gl", 1.0 + over / 10), ("pyrender", 4.0))]
    out = HL.headline(rows, backends=())
    assert out["gl/pyrender"] == pytest.approx((1.0 + over / 10) / 4.0)
    assert out["sweep/bare"] == pytest.approx((13.0 + over) / 10.0)
    lines = {line.split()[0]: line for line in out["lines"]}
    for first, key in (("gl/pyrender", "gl/pyrender"), ("--sweep-angle", "sweep/bare"), ("cold", "cold_render_s")):
        assert f"(goal <= {HL.GOALS[key]:g}: {verdict})" in lines[first], lines[first]
