"""shadelab compare: OpenImageIO's figures judged by idiff's rule, FLIP, diff maps, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shadelab import compare as C
from shadelab import references as REF

from conftest import read_png, run_cli

MANIFEST = REF.load_manifest()


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """The sphere scene as the CLI renders it, and the same with the light moved a tenth along x
    (rendered here, not read from the reference set, which the done-when test corrupts)."""
    d = tmp_path_factory.mktemp("compare")
    name = "sphere-gouraud"
    ref = d / "ref.png"
    assert run_cli("render", "sphere", "-o", ref).returncode == 0
    moved = d / "moved.png"
    r = run_cli("render", "sphere", "--light", "5.1,5,5", "-o", moved)
    assert r.returncode == 0, r.stderr
    small = d / "small.png"
    assert run_cli("render", "sphere", "--size", "256x256", "-o", small).returncode == 0
    th = REF.thresholds_of(MANIFEST["images"][name], "exact")
    flags = ["--fail", th["fail"], "--failpercent", th["failpercent"], "--hardfail", th["hardfail"],
             "--warn", th["warn"]]
    return {"dir": d, "ref": ref, "moved": moved, "small": small, "flags": flags}


JSON_FIELDS = {"maxerror", "meanerror", "rms_error", "PSNR", "nfail", "nwarn", "worst_pixel", "flip_mean", "flip_max"}


def test_compare_identical_gives_0(pair):
    r = run_cli("compare", pair["ref"], pair["ref"], *pair["flags"], "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert JSON_FIELDS <= set(j)
    assert j["maxerror"] == 0 and j["nfail"] == 0 and j["nwarn"] == 0 and j["flip_mean"] == 0 and j["flip_max"] == 0
    assert j["PSNR"] is None and j["passed"] is True      # infinite PSNR for identical images


def test_compare_moved_light_gives_1_with_the_figures(pair):
    r = run_cli("compare", pair["ref"], pair["moved"], *pair["flags"], "--json")
    assert r.returncode == 1, r.stderr
    j = json.loads(r.stdout)
    assert JSON_FIELDS <= set(j) and j["passed"] is False
    assert j["nfail"] > 0 and j["nwarn"] >= j["nfail"] and j["maxerror"] > pair["flags"][1]
    assert 0 < j["meanerror"] <= j["rms_error"] <= j["maxerror"] and 40 < j["PSNR"] < 100
    assert 0 < j["flip_mean"] < j["flip_max"] <= 1
    w = j["worst_pixel"]
    a, b = read_png(pair["ref"]).astype(int), read_png(pair["moved"]).astype(int)
    worst = abs(a[w["y"], w["x"], w["channel"]] - b[w["y"], w["x"], w["channel"]]) / 255
    assert worst == pytest.approx(j["maxerror"], rel=1e-5)
    # the default (idiff's): any difference fails; the text form says why on stderr
    r = run_cli("compare", pair["ref"], pair["moved"])
    assert r.returncode == 1 and "FAIL" in r.stderr and "maxerror" in r.stdout


def test_compare_different_sizes_gives_1_first(pair):
    r = run_cli("compare", pair["ref"], pair["small"], "--json")
    assert r.returncode == 1
    j = json.loads(r.stdout)
    assert "different sizes" in j["reason"] and "512x512" in j["reason"] and "256x256" in j["reason"]
    assert j["maxerror"] is None and j["nfail"] is None        # nothing measured over a union
    r = run_cli("compare", pair["ref"], pair["small"], "--diff", pair["dir"] / "nodiff.png")
    assert r.returncode == 1 and "different sizes" in r.stderr and r.stderr.count("\n") == 1
    assert not (pair["dir"] / "nodiff.png").exists()


def test_compare_bad_input_gives_2(pair, tmp_path):
    cases = [(pair["ref"], tmp_path / "missing.png"), (tmp_path / "missing.png", pair["ref"])]
    junk = tmp_path / "junk.png"
    junk.write_text("not an image")
    cases.append((pair["ref"], junk))
    cases.append((pair["ref"], tmp_path))
    for a, b in cases:
        r = run_cli("compare", a, b)
        assert r.returncode == 2, (a, b, r.stderr)
        assert r.stderr.startswith("shadelab: error: cannot read image") and r.stderr.count("\n") == 1
        assert "Traceback" not in r.stderr
    for flags in (["--fail", "nan"], ["--failpercent", "101"], ["--hardfail", "-1"]):
        r = run_cli("compare", pair["ref"], pair["ref"], *flags)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
    r = run_cli("compare", pair["ref"], pair["moved"], "--diff", tmp_path / "no" / "d.png")
    assert r.returncode == 2 and "cannot write" in r.stderr
    assert not list(tmp_path.glob("**/d*.png"))


def test_compare_diff_is_x16_and_flip_map_beside_it(pair, tmp_path):
    d = tmp_path / "d.png"
    r = run_cli("compare", pair["ref"], pair["moved"], *pair["flags"], "--diff", d, "--flip")
    assert r.returncode == 1
    a, b = read_png(pair["ref"]).astype(int), read_png(pair["moved"]).astype(int)
    assert np.array_equal(read_png(d).astype(int), np.minimum(np.abs(a - b) * 16, 255))
    flip = read_png(tmp_path / "d.flip.png")
    assert flip.shape == a.shape and flip.reshape(-1, 3).std(axis=0).max() > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.flip.png", "d.png"]     # no stray temp files


def test_compare_idiff_rule():
    """fail when more than P percent of the pixels exceed T, or any exceeds H."""
    a = np.full((100, 100, 3), 100, np.uint8)
    b = a.copy()
    b[:2, :5, 0] += 26                      # 10 pixels (0.1%) off by 0.102
    A, B = C.buf_from_array(a), C.buf_from_array(b)
    verdict = lambda **th: C.compare_bufs(A, B, C.Thresholds(**th), flip=False)
    assert verdict(fail=0.05, failpercent=0.2).passed
    assert not verdict(fail=0.05, failpercent=0.05).passed
    assert not verdict(fail=0.05, failpercent=0.2, hardfail=0.1).passed
    assert verdict(fail=0.05, failpercent=0.2, hardfail=0.11).passed
    assert verdict(fail=0.11).verdict == "warn"          # passes, but all 10 pixels warn
    c = verdict(fail=0.05)
    assert (c.nfail, c.nwarn, c.worst_pixel["channel"]) == (10, 10, 0)


def test_compare_flip_is_zero_for_the_same_pixels_from_file_and_array():
    """FLIP_diff converts each input from its tagged colour space: a PNG read from disk and the
    same bytes from a render must still compare as identical."""
    import OpenImageIO as oiio
    ref = C.open_image(REF.reference_dir() / "sphere-gouraud.png")
    same = C.buf_from_array(np.asarray(ref.get_pixels(oiio.UINT8)))
    c = C.compare_bufs(ref, same, C.Thresholds())
    assert c.passed and c.flip_mean == 0 and c.flip_max == 0


