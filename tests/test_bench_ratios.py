"""The bench headline's figures beside its side-by-side ratios (shadelab.bench.headline): the cold
start's figure is the median of its runs, and --tessellation auto is set against the chapter's
50x50 of the same scene, size and shading only, "equal or better" when its share within 2/255
is not lower. Judged on rows and timings made by hand, so each figure has one right value."""

from __future__ import annotations

import pytest

from shadelab.bench import headline as HL

from helpers import stand_in_backends


def row(size, tess, within2, ms, triangles, slices=50, shading="gouraud"):
    return {"backend": "gl", "scene": "sphere", "width": size, "height": size, "shading": shading,
            "tessellation": tess, "within2": within2, "ms_median": ms, "triangles": triangles, "slices": slices,
            "stacks": slices, "err_mean": 0.1}


def test_auto_is_set_against_the_50x50_of_its_own_size_and_shading():
    rows = [row(512, "auto", 0.95, 2.0, 9000, slices=70), row(512, "50", 0.95, 1.0, 5000),
            row(256, "auto", 0.90, 1.5, 4000, slices=40), row(1024, "50", 0.99, 3.0, 5000),
            row(512, "auto", 0.80, 2.5, 9000, slices=70, shading="phong"), row(512, "50", 0.81, 1.2, 5000,
                                                                                shading="phong")]
    pairs = {(a["size"], a["shading"]): a for a in HL.auto_against_chapter(rows)}
    assert set(pairs) == {(512, "gouraud"), (512, "phong")}              # 256 has no 50x50 of its own
    g = pairs[(512, "gouraud")]
    assert (g["auto"], g["triangles_auto"], g["triangles_50"], g["ms_auto"], g["ms_50"]) == ("70x70", 9000, 5000,
                                                                                           2.0, 1.0)


@pytest.fixture
def stood_in(monkeypatch):
    """headline() without its measurements: a sweep of 13 ms/frame over 10 bare, cold starts
    whose median (0.30 s) is not their mean (1.23 s)."""
    monkeypatch.setattr(HL, "sweep_against_bare", lambda rounds: {
        "sweep_ms": 13.0, "bare_ms": 10.0, "sweep_cpu_ms": 12.0, "bare_cpu_ms": 9.0, "ratio": 1.3,
        "rounds": [1.2, 1.3, 1.4]})
    monkeypatch.setattr(HL, "sweep_parts", lambda: {"render": 8.0, "build_frame": 2.0, "png": 2.0})
    monkeypatch.setattr(HL, "cold_render_seconds", lambda runs: [0.3, 0.2, 5.0, 0.25, 0.4][:runs])


def test_the_cold_start_is_the_median_of_its_runs(stood_in):
    out = HL.headline([], backends=())
    assert out["cold_render_s_median"] == pytest.approx(0.3)
    assert "(median 0.30)" in next(line for line in out["lines"] if line.startswith("cold"))


def test_auto_equal_to_the_50x50_reads_equal_or_better_and_lower_reads_worse(stood_in):
    rows = [row(512, "auto", 0.95, 2.0, 9000, slices=70), row(512, "50", 0.95, 1.0, 5000),
            row(512, "auto", 0.80, 2.5, 9000, slices=70, shading="phong"),
            row(512, "50", 0.81, 1.2, 5000, shading="phong")]
    lines = [line for line in HL.headline(rows, backends=())["lines"] if line.startswith("auto")]
    assert len(lines) == 2
    assert "within 2/255 95.00% against 95.00% (equal or better)" in lines[0]
    assert "within 2/255 80.00% against 81.00% (worse)" in lines[1]


def test_a_side_by_side_ratio_divides_when_the_second_backend_is_not_1_ms(monkeypatch):
    """Stand-in backends on a clock their renders advance: per round a takes 6, 8, 18 ms a frame
    and b 3, 2, 2 ms, so the rounds' ratios are 2, 4, 9 (not the products 18, 16, 36)."""
    frames = 3
    stand_in_backends(monkeypatch, HL, {"a": [6.0, 8.0, 18.0], "b": [3.0, 2.0, 2.0]}, frames)
    r = HL.side_by_side("a", "b", "sphere", "gouraud", size=32, frames=frames, rounds=3)
    assert r["rounds"] == pytest.approx([2.0, 4.0, 9.0]) and r["ratio"] == pytest.approx(4.0)
    assert (r["a_ms"], r["b_ms"]) == (pytest.approx(8.0), pytest.approx(2.0))
