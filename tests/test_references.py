"""scripts/update-references (shadelab.references): only failing or missing references are
rewritten, and the thresholds follow the measured drift."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess

import numpy as np

from shadelab import references as REF

from conftest import ROOT, invert_block, read_png, request_of

REFDIR = REF.reference_dir()
MANIFEST = REF.load_manifest(REFDIR)
NAMES = sorted(MANIFEST["images"])


def test_update_references_rewrites_only_failing_or_missing(tmp_path):
    refs = tmp_path / "reference_images"
    shutil.copytree(REFDIR, refs)
    broken, missing = NAMES[0], NAMES[1]
    invert_block(refs / f"{broken}.png")
    (refs / f"{missing}.png").unlink()
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")}
    manifest_before = json.loads((refs / REF.MANIFEST).read_text())
    env = dict(os.environ, SHADELAB_REFERENCE_DIR=str(refs))
    env.pop("PYOPENGL_PLATFORM", None)
    script = [str(ROOT / "scripts" / "update-references")]

    r = subprocess.run(script + ["--dry-run"], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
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
    after = json.loads((refs / REF.MANIFEST).read_text())
    assert after["drift"] == manifest_before["drift"]
    for n in NAMES:
        if n not in (broken, missing):
            assert after["images"][n] == manifest_before["images"][n]




def test_thresholds_are_derived_from_the_drift_rows():
    """fail sits half a step above the largest drift; failpercent is the largest share over it."""
    rows = [{"max_steps": 1, "pixels_differing": 40, "pixels_over_1_step": 0, "npixels": 1000},
            {"max_steps": 0, "pixels_differing": 0, "pixels_over_1_step": 0, "npixels": 1000}]
    th = REF.thresholds_from(rows)
    assert th["fail"] == th["hardfail"] == 1.5 / 255 and th["failpercent"] == 0.0
    assert REF.share_over(rows[0], 0.5 / 255) == 0.04        # 40 of 1000 differ by more than half a step
    assert REF.share_over({"max_steps": 3, "pixels_differing": 50, "pixels_over_1_step": 7,
                           "npixels": 1000}, 1.5 / 255) == 0.007
