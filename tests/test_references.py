"""scripts/update-references (shadelab.qa.update): only failing or missing references are
rewritten, and the thresholds follow the measured drift."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

from shadelab.qa import compare as C
from shadelab.qa import manifest as MF
from shadelab.qa import references as REF

from helpers import ROOT, invert_block, read_png, request_of

REFDIR = MF.reference_dir()
MANIFEST = MF.load_manifest(REFDIR)
NAMES = sorted(MANIFEST["images"])


@pytest.mark.process
def test_update_references_rewrites_only_failing_or_missing(tmp_path):
    refs = tmp_path / "reference_images"
    shutil.copytree(REFDIR, refs)
    broken, missing = NAMES[0], NAMES[1]
    invert_block(refs / f"{broken}.png")
    (refs / f"{missing}.png").unlink()
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")}
    manifest_before = json.loads((refs / MF.MANIFEST).read_text())
    # a top-level key another tool keeps there rides along untouched
    manifest_before["playground_drift"] = {"kept": [1, 2, 3]}
    (refs / MF.MANIFEST).write_text(json.dumps(manifest_before, indent=2))
    env = dict(os.environ, SHADELAB_REFERENCE_DIR=str(refs))
    env.pop("PYOPENGL_PLATFORM", None)
    script = [str(ROOT / "scripts" / "update-references")]

    # (the dry run on the two it would write: the others it would not write anyway)
    r = subprocess.run(script + ["--dry-run", broken, missing], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    assert re.search(rf"^changed {broken}: ", r.stdout, re.M) and f"added {missing}: no reference yet" in r.stdout, \
        r.stdout
    assert {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")} == before

    r = subprocess.run(script, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert any(re.match(rf"changed {broken}: maxerror .* nfail 64 ", line) for line in lines), r.stdout
    assert f"added {missing}: no reference yet" in lines
    assert sum(line.startswith("unchanged ") for line in lines) == len(NAMES) - 2
    assert lines[-1] == f"1 added, 1 changed, {len(NAMES) - 2} unchanged"
    for p in refs.glob("*.png"):
        if p.stem in (broken, missing):
            assert np.array_equal(read_png(p), REF.render_request(request_of(MANIFEST, p.stem)))   # a fresh render
        else:
            assert (p.read_bytes(), p.stat().st_mtime_ns) == before[p.name]    # never rewritten
    after = json.loads((refs / MF.MANIFEST).read_text())
    assert after["drift"] == manifest_before["drift"]
    assert after["playground_drift"] == {"kept": [1, 2, 3]}
    for n in NAMES:
        if n not in (broken, missing):
            assert after["images"][n] == manifest_before["images"][n]



@pytest.mark.process
def test_update_references_failing_rewrites_only_references_whose_test_fails(tmp_path):
    """--failing: the reference whose image test fails is rewritten, its difference printed first
    (where and by how much); a missing one is not added; every passing one is left byte for byte,
    and the manifest keeps every other entry and the rewritten one's thresholds and drift."""
    refs = tmp_path / "reference_images"
    shutil.copytree(REFDIR, refs)
    broken, missing = NAMES[0], NAMES[1]
    x0, y0 = invert_block(refs / f"{broken}.png")
    (refs / f"{missing}.png").unlink()
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")}
    manifest_before = json.loads((refs / MF.MANIFEST).read_text())
    env = dict(os.environ, SHADELAB_REFERENCE_DIR=str(refs))
    for k in ("PYOPENGL_PLATFORM", MF.MODE_ENV):
        env.pop(k, None)
    script = [str(ROOT / "scripts" / "update-references"), "--failing"]

    r = subprocess.run(script + ["--dry-run", broken, missing], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    assert f"fails {broken}: " in r.stdout, r.stdout
    assert {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")} == before
    assert json.loads((refs / MF.MANIFEST).read_text()) == manifest_before

    r = subprocess.run(script, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("judging in exact mode")
    i = lines.index(next(line for line in lines if line.startswith(f"fails {broken}: ")))
    assert "nfail 64 " in lines[i], lines[i]
    # the difference, then the write: 64 px (the inverted 8 x 8 block), where the block is
    assert lines[i + 1].startswith("  difference: 64 px differ"), lines[i + 1]
    assert f"within x {x0}..{x0 + 7}, y {y0}..{y0 + 7}" in lines[i + 1], lines[i + 1]
    assert lines[i + 2] == f"  wrote {broken}.png"
    assert f"missing {missing}: not added" in "\n".join(lines)
    assert sum(line.startswith("passes ") for line in lines) == len(NAMES) - 2
    assert lines[-1] == f"1 failing rewritten, {len(NAMES) - 2} passing left alone, 1 missing not added"
    assert not (refs / f"{missing}.png").exists()
    for p in refs.glob("*.png"):
        if p.stem == broken:
            assert np.array_equal(read_png(p), REF.render_request(request_of(MANIFEST, broken)))
        else:
            assert (p.read_bytes(), p.stat().st_mtime_ns) == before[p.name]
    after = json.loads((refs / MF.MANIFEST).read_text())
    assert after["drift"] == manifest_before["drift"]
    for n in NAMES:
        if n != broken:
            assert after["images"][n] == manifest_before["images"][n]
    for k in ("thresholds", "drift", "request", "command", "file"):
        assert after["images"][broken][k] == manifest_before["images"][broken][k]

    # run again: the test passes now, nothing is rewritten
    r = subprocess.run(script + [broken], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0 and r.stdout.splitlines()[-1].startswith("0 failing rewritten"), r.stdout


@pytest.mark.process
def test_update_references_failing_refuses_measure():
    r = subprocess.run([str(ROOT / "scripts" / "update-references"), "--failing", "--measure"], capture_output=True,
                       text=True, timeout=120)
    last = r.stderr.strip().splitlines()[-1]       # after scripts/setup's own line
    assert r.returncode == 2 and last.startswith("update-references: error: --failing keeps"), r.stderr


def test_exact_thresholds_are_derived_from_the_drift_rows():
    """fail sits half a step above the largest drift; failpercent is the largest share over it."""
    rows = [{"max_steps": 1, "pixels_differing": 40, "pixels_over_1_step": 0, "npixels": 1000},
            {"max_steps": 0, "pixels_differing": 0, "pixels_over_1_step": 0, "npixels": 1000}]
    th = REF.thresholds_from(rows)
    assert th["fail"] == th["hardfail"] == 1.5 / 255 and th["failpercent"] == 0.0
    assert REF.row_share_beyond(rows[0], 0.5 / 255) == 0.04        # 40 of 1000 differ by more than half a step
    assert REF.row_share_beyond({"max_steps": 3, "pixels_differing": 50, "pixels_over_1_step": 7,
                           "npixels": 1000}, 1.5 / 255) == 0.007


def row(max_steps, differing, over1, edges=None, r_min=None, source="s", renderer="r"):
    base = {"source": source, "renderer": renderer, "mesa_version": "1", "max_steps": max_steps,
            "pixels_differing": differing, "pixels_over_1_step": over1, "npixels": 1000,
            "range_min_over_1_step": r_min}
    if edges:
        base["edges"] = edges
    return base


def test_portable_edge_contrast_holds_every_pixel_that_drifted_further():
    """The contrast sits half a step under the smallest neighbourhood range at a pixel that drifted
    more than a step (flat facets: a few steps), never above 32/255 (smooth shading stays off
    edges) nor under 1.5/255."""
    assert REF.edge_contrast([row(0, 0, 0)]) == C.EDGE_CONTRAST
    assert REF.edge_contrast([row(200, 900, 899, r_min=51), row(1, 5, 0)]) == C.EDGE_CONTRAST
    assert REF.edge_contrast([row(200, 900, 899, r_min=51), row(9, 5, 3, r_min=5)]) == 4.5 / 255
    assert REF.edge_contrast([row(9, 5, 3, r_min=1)]) == 1.5 / 255


def test_portable_thresholds_are_the_exact_rule_off_edges_and_bound_the_edges():
    e = {"px": 1, "contrast": 0.125, "pixels": 5000, "differing": 905, "over_1_step": 900,
         "outside_max_steps": 0, "off_edges": {"max_steps": 1, "pixels_differing": 30, "pixels_over_1_step": 0,
                                               "npixels": 1000}}
    rows = [row(160, 935, 900, e, r_min=51, source="softpipe", renderer="softpipe"),
            row(0, 0, 0, e | {"differing": 0, "over_1_step": 0, "off_edges": e["off_edges"] | {"max_steps": 0}})]
    drift = {"modes": {"portable": {"fail": 1.5 / 255, "failpercent": 0.0, "edges": 1}}}
    p = REF.portable_thresholds(rows, drift)
    assert p["fail"] == p["hardfail"] == 1.5 / 255 and p["failpercent"] == 0 and p["edges"] == 1
    assert p["edge_contrast"] == 0.125
    assert p["edge_failpercent"] == REF.EDGE_HEADROOM * 100 * 900 / 1000
    # with no drift off edges, fail is half a step and every differing edge pixel counts
    drift0 = {"modes": {"portable": {"fail": 0.5 / 255, "failpercent": 0.0, "edges": 1}}}
    assert REF.portable_thresholds(rows, drift0)["edge_failpercent"] == REF.EDGE_HEADROOM * 100 * 905 / 1000


@pytest.mark.process
def test_measuring_a_reference_again_gives_the_manifest_rows():
    """The drift rows are reproducible: sphere-flat (its edge contrast lowered to its facets)
    measured again, every source in its own process where it must be, gives the manifest's rows
    figure for figure."""
    import io
    req = next(r for r in REF.reference_requests() if r["name"] == "sphere-flat")
    out = io.StringIO()
    rows, skipped = REF.measure([req], out)
    assert rows["sphere-flat"] == MANIFEST["images"]["sphere-flat"]["drift"]
    text = out.getvalue()
    assert text.startswith("measured sphere-flat (portable edge contrast 4.5/255):")
    for source in [REF.SAME_PROCESS, REF.FRESH_PROCESS, REF.OSMESA, REF.LEGACY, *REF.DRIVER_SOURCES]:
        assert f"\n  {source}: " in text
    soft = next(r for r in rows["sphere-flat"] if r["source"].startswith("softpipe"))
    assert soft["renderer"] == "softpipe" and soft["edges"]["off_edges"]["max_steps"] <= 1
    assert {s["source"] for s in skipped} <= {REF.NVIDIA_EGL}
