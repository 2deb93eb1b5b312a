"""The bench's charts from a cut-down run: no warning on stderr, a legend that names only what
ran, a panel with no rows that says so instead of empty axes."""

from __future__ import annotations

import warnings

import pytest

from shadelab.bench import charts
from shadelab.bench.sweep import COLUMNS
from shadelab.output import files

pytestmark = pytest.mark.slow


def row(backend, shading, tess, ms, err):
    return {"scene": "specular", "backend": backend, "shading": shading, "tessellation": tess, "slices": tess,
            "stacks": tess, "triangles": 100, "width": 256, "height": 256, "frames": 3, "ms_median": ms,
            "err_mean": err, "err_max": 9, "flip_mean": 0.1, "within2": 0.9, "silhouette_px": 3}


@pytest.fixture
def cut_down(tmp_path):
    """gl and pyrender only, at 256x256 only (no 512x512 row, no analytic, no auto)."""
    rows = [row("gl", "gouraud", "8", 1.0, 4.0), row("gl", "phong", "32", 3.0, 0.5),
            row("pyrender", "pbr", "50", 9.0, 5.0)]
    files.write_csv(tmp_path / "bench.csv", rows, COLUMNS)
    return tmp_path


def test_a_cut_down_run_charts_without_warnings_and_names_only_what_ran(cut_down, monkeypatch):
    import matplotlib.figure

    legends, texts = [], []
    real_legend, real_text = matplotlib.figure.Figure.legend, matplotlib.axes.Axes.text

    def legend(self, *a, **k):
        legends.append([h.get_label() for h in k.get("handles", [])])
        return real_legend(self, *a, **k)

    def text(self, *a, **k):
        texts.append(a[2] if len(a) > 2 else "")
        return real_text(self, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "legend", legend)
    monkeypatch.setattr(matplotlib.axes.Axes, "text", text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # a matplotlib UserWarning fails the test
        written = charts.charts(cut_down)
    assert [p.name for p in written] == ["error_vs_time_specular.png", "scaling_pixels.png", "scaling_triangles.png"]
    [names] = legends
    assert set(names) == {"gl", "pyrender", "gouraud", "phong", "pbr", "Pareto front"}, names
    assert any("no rows for this panel in this run" in t for t in texts)     # the 512x512 panel
