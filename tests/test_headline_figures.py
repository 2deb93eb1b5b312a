"""The bench's headline figures as a person reads them (shadelab.bench.headline): a ratio is the
first backend's ms/frame over the second's, the headline ratio is the median of the rounds'
ratios (their spread beside it), each line names both sides of its ratio and no goal. Judged on
generated timings: the backends are stand-ins whose every render takes a given time on a clock
the test advances, so each figure has one right value."""

from __future__ import annotations

import types

import pytest

from shadelab.bench import headline as HL

from helpers import stand_in_backends

# per round, the ms of every frame of backend a and of backend b: round ratios 2, 4, 9
ROUNDS = {"a": [2.0, 4.0, 9.0], "b": [1.0, 1.0, 1.0]}
FRAMES = 5


@pytest.fixture
def timed(monkeypatch):
    """side_by_side with stand-in backends "a" and "b" on a clock that each render advances."""
    return stand_in_backends(monkeypatch, HL, ROUNDS, FRAMES)


def test_side_by_side_ratio_is_the_median_of_the_rounds_a_over_b(timed):
    r = HL.side_by_side("a", "b", "sphere", "gouraud", size=32, frames=FRAMES, rounds=3)
    assert r["rounds"] == pytest.approx([2.0, 4.0, 9.0])
    assert r["ratio"] == pytest.approx(4.0)                  # the median, not the mean (5) nor the last (9)
    assert r["spread"] == pytest.approx([2.0, 9.0])
    assert r["a_ms"] == pytest.approx(4.0) and r["b_ms"] == pytest.approx(1.0)
    line = HL.ratio_line("a/b", "sphere gouraud", r)
    assert "a 4.00 ms, b 1.00 ms per frame; a's over b's = 4.00 (the median of 3 rounds' ratios, 2.00..9.00)" in line


def test_the_lines_give_each_figure_and_what_it_is_a_ratio_of_and_no_goal(monkeypatch):
    """The headline with the measurements stood in for (gl 1.0 and pyrender 4.0 ms, a sweep of
    13 ms/frame over 10 bare, cold starts of 0.3 s): each line names both sides of its ratio with
    their figures and the ratio itself, and none judges it against a goal of the project's."""
    monkeypatch.setattr(HL, "sweep_against_bare", lambda rounds: {
        "sweep_ms": 13.0, "bare_ms": 10.0, "sweep_cpu_ms": 12.0, "bare_cpu_ms": 9.0, "ratio": 1.3,
        "rounds": [1.2, 1.3, 1.4]})
    monkeypatch.setattr(HL, "sweep_parts", lambda: {"render": 8.0, "build_frame": 2.0, "png": 2.0})
    monkeypatch.setattr(HL, "cold_render_seconds", lambda runs: [0.3, 0.9, 0.3, 0.2, 0.4][:runs])
    scene, size, tess = HL.HEADLINE
    rows = [{"backend": b, "ms_median": ms, "scene": scene, "width": size, "tessellation": tess, "shading": "gouraud"}
            for b, ms in (("gl", 1.0), ("pyrender", 4.0))]
    # auto against 50x50 with the same share within 2/255: equal, so "equal or better"
    rows += [{"backend": "gl", "ms_median": ms, "scene": "shadow", "width": 256, "tessellation": t, "shading": "phong",
              "slices": n, "stacks": n, "triangles": 2 * n * n, "within2": 0.99, "err_mean": 0.5}
             for t, n, ms in (("auto", 40, 0.8), ("50", 50, 1.0))]
    out = HL.headline(rows, backends=())
    assert out["cold_render_s_median"] == pytest.approx(0.3)          # the median of the five, not their mean
    auto = [line for line in out["lines"] if line.startswith("auto ")]
    assert auto == ["auto 40x40 against 50x50 [shadow 256x256 gl phong]: 3200 triangles against 5000, 0.80 against "
                    "1.00 ms, within 2/255 99.00% against 99.00% (equal or better)"]
    assert out["gl/pyrender"] == pytest.approx(0.25) and out["sweep/bare"] == pytest.approx(1.3)
    lines = {line.split()[0]: line for line in out["lines"]}
    assert "gl 1.00 ms / pyrender 4.00 ms per frame = 0.250" in lines["gl/pyrender"]
    assert ("the sweep 13.00 ms, the same frames built and rendered with nothing written 10.00 ms per frame; "
            "the sweep's over the bare's = 1.30 (the median of 3 rounds' ratios, 1.20..1.40); CPU time per frame "
            "12.00 against 9.00 ms") in lines["sweep/bare"]
    assert "(sum / (render + build_frame) = 1.20: " in out["lines"][out["lines"].index(lines["sweep/bare"]) + 1]
    assert "0.30, 0.90, 0.30, 0.20, 0.40 s (median 0.30)" in lines["cold"]
    for line in out["lines"]:
        assert not {"goal", "met", "missed"} & set(line.replace("(", " ").replace(":", " ").split()), line


def test_a_ratio_line_names_its_numerator_and_denominator():
    r = {"numpy_ms": 12.0, "gl_ms": 2.0, "ratio": 6.5, "spread": [5.0, 7.0], "rounds": [5.0, 6.5, 7.0]}
    assert HL.ratio_line("numpy/gl", "sphere phong", r) == (
        "numpy/gl sphere phong 512x512: numpy 12.00 ms, gl 2.00 ms per frame; numpy's over gl's = 6.50 "
        "(the median of 3 rounds' ratios, 5.00..7.00)")


def test_sweep_against_bare_is_the_sweeps_time_over_the_bare_frames_round_by_round(monkeypatch):
    """A stand-in backend whose render takes 2 ms and a stand-in frame writer taking 1 ms more
    per frame in round r (r = 1, 2, 3) on a clock they advance: the rounds' ratios are 1.5, 2
    and 2.5, the figure their median, the sweep's over the bare's."""
    import threading

    from shadelab.output import animate

    clock = {"now": 0.0, "round": 0}
    lock = threading.Lock()

    def advance(ms):
        with lock:
            clock["now"] += ms / 1000.0

    class Backend:
        def render(self, frame, float_target=False):
            advance(2.0)

    class Frames:
        float = False
        writers = 2

        def __init__(self, pattern):
            clock["round"] += 1

        def write(self, index, image):
            advance(1.0 * clock["round"])

    import shadelab.backends as B
    monkeypatch.setattr(B, "get_backend", lambda name, platform: Backend())
    monkeypatch.setattr(animate, "FrameFiles", Frames)
    monkeypatch.setattr(HL, "time", types.SimpleNamespace(perf_counter=lambda: clock["now"]))
    r = HL.sweep_against_bare(rounds=3)
    assert r["rounds"] == pytest.approx([1.5, 2.0, 2.5])
    assert r["ratio"] == pytest.approx(2.0) and r["bare_ms"] == pytest.approx(2.0)
    assert r["sweep_ms"] == pytest.approx(4.0)
