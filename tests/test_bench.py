"""shadelab bench / chart: the sweep's rows, its CSV and side file, the charts, bad input."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from shadelab.bench import charts, sweep
from shadelab.errors import UsageError

from helpers import run_cli


def test_the_quick_plan_covers_every_axis_and_the_full_one_adds_2048():
    quick, full = sweep.plan(True), sweep.plan(False)
    for rows in (quick, full):
        assert {r.scene for r in rows} == set(sweep.SCENES)
        assert {r.backend for r in rows} == set(sweep.BACKENDS)
        assert {r.shading for r in rows} >= {"flat", "gouraud", "phong", "pbr", "exact"}
        tess = {r.tessellation for r in rows}
        assert {4, 256, "auto"} <= tess
    assert {r.size for r in quick} == {256, 512, 1024}
    assert {r.size for r in full} == {256, 512, 1024, 2048}
    assert len(quick) < len(full) / 2
    # --quick at 1024: the chapter's 50 and auto, Gouraud (pyrender's PBR, the truth) only
    big = [r for r in quick if r.size == 1024]
    assert {r.shading for r in big} == {"gouraud", "pbr", "exact"}
    assert {r.tessellation for r in big} == {50, "auto", "-"} and len(big) == 6 * len(sweep.SCENES)
    assert not any(r.backend == "legacy" and r.shading == "phong" for r in full)   # per-vertex only


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    r = run_cli("bench", "--quick", "--scenes", "specular", "--backends", "gl,pyrender,analytic",
                "--sizes", "256", "--out", out)
    return out, r


@pytest.mark.process
def test_bench_writes_the_csv_the_side_file_and_the_charts(small_run):
    out, r = small_run
    assert r.returncode == 0, r.stderr
    with open(out / "bench.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    need = ["scene", "backend", "shading", "tessellation", "width", "height", "ms_median", "err_mean",
            "err_max", "flip_mean"]
    assert list(rows[0])[:4] == need[:4] and set(need) <= set(rows[0])
    assert {row["backend"] for row in rows} == {"gl", "pyrender", "analytic"}
    machine = json.loads((out / "machine.json").read_text())
    assert "Mesa" in machine["gl_version"] and machine["cpu"] and machine["cores"] >= 1
    for name in ("error_vs_time_specular", "scaling_pixels", "scaling_triangles"):
        png = (out / f"{name}.png").read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
    assert "bench:" in r.stderr and "%|" in r.stderr            # the progress bar ran


@pytest.mark.process
def test_bench_rows_measure_what_they_say(small_run):
    out, _ = small_run
    rows = sweep.read_csv(out / "bench.csv")
    truth = [r for r in rows if r["backend"] == "analytic"]
    assert len(truth) == 1 and truth[0]["err_max"] == 0 and truth[0]["flip_mean"] == 0
    for r in rows:
        assert r["ms_median"] > 0 and int(r["frames"]) >= sweep.QUICK_FRAMES[0]
        assert 0 <= r["err_mean"] <= r["err_max"] <= 255
        # --quick: FLIP for the chapter's 50x50, auto and the truth only
        flipped = r["tessellation"] in {str(t) for t in sweep.QUICK_FLIP}
        assert (0 <= r["flip_mean"] <= 1) if flipped else np.isnan(r["flip_mean"]), r
    assert any(r["tessellation"] == "50" and r["flip_mean"] > 0 for r in rows)
    gl = {(r["shading"], r["tessellation"]): r for r in rows if r["backend"] == "gl"}
    # a coarse flat sphere is far from the truth, Phong on 128x128 close to it
    assert gl[("flat", "8")]["err_mean"] > 10 * gl[("phong", "128")]["err_mean"]
    assert gl[("phong", "128")]["within2"] >= 0.995
    assert gl[("phong", "auto")]["within2"] >= 0.99
    assert int(gl[("gouraud", "8")]["silhouette_px"]) > int(gl[("gouraud", "128")]["silhouette_px"])
    # pyrender's PBR colours differ from the chapter's model: a large error, yet the same outline
    pr = {r["tessellation"]: r for r in rows if r["backend"] == "pyrender"}
    assert pr["128"]["err_mean"] > gl[("gouraud", "128")]["err_mean"]
    assert int(pr["128"]["silhouette_px"]) == int(gl[("gouraud", "128")]["silhouette_px"])


@pytest.mark.process
def test_chart_again_from_the_csv(small_run, tmp_path):
    out, _ = small_run
    (out / "scaling_pixels.png").unlink()
    r = run_cli("chart", "--in", out)
    assert r.returncode == 0, r.stderr
    assert (out / "scaling_pixels.png").exists()


@pytest.mark.process
@pytest.mark.parametrize("args", [
    ["chart", "--in", "{tmp}/missing"],
    ["chart", "--in", "{tmp}/bad"],
    ["bench", "--quick", "--scenes", "teapot", "--out", "{tmp}/o"],
    ["bench", "--quick", "--sizes", "8", "--out", "{tmp}/o"],
    ["bench", "--quick", "--out", "/proc/shadelab-bench"],
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, args):
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "bench.csv").write_text("a,b\n1,2\n")
    r = run_cli(*[a.format(tmp=tmp_path) for a in args])
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "o").exists()


class Unstartable:
    """A backend that cannot start on this machine (no device, no library): it says so."""

    def __init__(self, platform):
        raise UsageError("no such device here")


def test_a_backend_that_cannot_start_is_skipped_and_named(monkeypatch, capsys):
    from shadelab import backends
    monkeypatch.setitem(backends.REGISTRY, "numpy", ("test_bench", "Unstartable"))
    monkeypatch.delitem(backends._instances, ("numpy", "egl"), raising=False)
    ok = sweep.available_backends(["gl", "numpy"])
    assert ok == ["gl"]
    assert "skipping backend numpy: no such device here" in capsys.readouterr().err


points = st.lists(st.tuples(st.floats(0.01, 1e4), st.floats(1e-3, 255)), min_size=1, max_size=40)


@given(points)
def test_the_pareto_front_holds_exactly_the_undominated_points(pts):
    front = charts.pareto_front(pts)
    for t, e in front:      # nothing is at least as fast and strictly better, or faster and as good
        assert not any((t2 <= t and e2 < e) or (t2 < t and e2 <= e) for t2, e2 in pts)
    for t, e in pts:        # every point is matched or beaten by a point on the front
        assert any(t2 <= t and e2 <= e for t2, e2 in front)
    assert [t for t, _ in front] == sorted(t for t, _ in front)
    assert np.all(np.diff([e for _, e in front]) < 0)


# ------------------------------------------------------------------ sensitivity

@pytest.mark.slow
def test_sensitivity_portable_mode_catches_the_required_changes():
    """Done when: in portable mode a light moved by 0.1 (x, y and z), shininess 64 -> 60 and an
    inverted 4x4 block inside the sphere still fail the reference tests (renders of this stack;
    softpipe's: tests/test_compare.py and the sensitivity bench)."""
    from shadelab.bench import sensitivity as S
    from shadelab.qa.references import PORTABLE
    for t in S.targets(["sphere-gouraud", "specular-phong", "shadow-flat"]):
        assert not S.caught(t, PORTABLE, [t.base]), t.name            # unchanged, it passes
        assert S.caught(t, PORTABLE, S.changed(t, "light", 0.1)), t.name
        assert S.caught(t, PORTABLE, S.changed(t, "block", 4)), t.name
        if t.name.startswith("specular"):
            assert S.REF.request_scene(t.request).shininess == 64.0
            assert S.caught(t, PORTABLE, S.changed(t, "shininess", 4.0))
        else:
            assert not S.applicable(t.request, "shininess")


@pytest.mark.slow
def test_sensitivity_bisection_finds_the_smallest_caught_on_the_ladder():
    from shadelab.bench import sensitivity as S
    rows = S.measure_here(["specular-gouraud"], ("exact", "portable"))
    assert {(r["mode"], r["mutation"]) for r in rows} == {(m, k) for m in ("exact", "portable") for k in S.MUTATIONS}
    (t,) = S.targets(["specular-gouraud"])
    for r in rows:
        assert r["baseline_passes"] and r["smallest"] is not None, r
        ladder = S.LADDERS[r["mutation"]]
        i = ladder.index(r["smallest"])
        assert S.caught(t, r["mode"], S.changed(t, r["mutation"], ladder[i]))
        if i:
            assert not S.caught(t, r["mode"], S.changed(t, r["mutation"], ladder[i - 1])), r
        if r["mode"] == "portable" and r["mutation"] in S.REQUIRED:
            assert r["meets_required"] is True
    table = S.table(rows)
    assert table[0].startswith("reference") and table[-1].startswith("specular-gouraud")


@pytest.mark.process
def test_bench_sensitivity_writes_csv_json_and_chart(tmp_path):
    r = run_cli("bench", "--sensitivity", "--references", "sphere-lighting-off", "--stacks", "here",
                "--out", tmp_path, "--no-progress")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "sensitivity.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert {(row["mode"], row["mutation"]) for row in rows} == {(m, k) for m in ("exact", "portable")
                                                                for k in ("light", "shininess", "colour", "block")}
    by = {(row["mode"], row["mutation"]): row for row in rows}
    assert by[("portable", "light")]["note"] == "not applicable"      # lighting off: the light cannot show
    assert float(by[("exact", "block")]["smallest"]) >= 1
    j = json.loads((tmp_path / "sensitivity.json").read_text())
    assert j["required"] == {"light": 0.1, "shininess": 4.0, "block": 4.0} and j["shortfalls"] == []
    png = (tmp_path / "sensitivity.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
    assert "sensitivity: sphere-lighting-off" in r.stderr
    r = run_cli("bench", "--sensitivity", "--references", "nope", "--out", tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("shadelab: error: --references") and r.stderr.count("\n") == 1


@pytest.mark.process
def test_the_mesh_speed_rows_time_every_stage_of_a_small_mesh():
    """bench --meshes's speed rows on a small torus: the numpy geometry stages of every draw, timed."""
    from shadelab.bench.meshes import speed_rows
    r = speed_rows(triangles=2000, size=64, frames=3)
    assert r["triangles"] >= 2000 and 0 < r["numpy_geometry_ms"] and 0 < r["gl_ms"]
