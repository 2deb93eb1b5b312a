"""shadelab compare: OpenImageIO's figures judged by idiff's rule, FLIP, diff maps, exit codes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from shadelab.qa import compare as C
from shadelab.qa import manifest as MF
from shadelab.qa import references as REF

from helpers import read_png, run_cli

MANIFEST = MF.load_manifest()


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
    th = MF.thresholds_of(MANIFEST["images"][name], "exact")
    flags = ["--fail", th["fail"], "--failpercent", th["failpercent"], "--hardfail", th["hardfail"],
             "--warn", th["warn"]]
    return {"dir": d, "ref": ref, "moved": moved, "small": small, "flags": flags}


JSON_FIELDS = {"maxerror", "meanerror", "rms_error", "PSNR", "nfail", "nwarn", "worst_pixel", "flip_mean", "flip_max"}


@pytest.mark.process
def test_compare_identical_gives_0(pair):
    r = run_cli("compare", pair["ref"], pair["ref"], *pair["flags"], "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert JSON_FIELDS <= set(j)
    assert j["maxerror"] == 0 and j["nfail"] == 0 and j["nwarn"] == 0 and j["flip_mean"] == 0 and j["flip_max"] == 0
    assert j["PSNR"] is None and j["passed"] is True      # infinite PSNR for identical images


@pytest.mark.process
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


@pytest.mark.process
def test_compare_different_sizes_gives_1_first(pair):
    r = run_cli("compare", pair["ref"], pair["small"], "--json")
    assert r.returncode == 1
    j = json.loads(r.stdout)
    assert "different sizes" in j["reason"] and "512x512" in j["reason"] and "256x256" in j["reason"]
    assert j["maxerror"] is None and j["nfail"] is None        # nothing measured over a union
    r = run_cli("compare", pair["ref"], pair["small"], "--diff", pair["dir"] / "nodiff.png")
    assert r.returncode == 1 and "different sizes" in r.stderr and r.stderr.count("\n") == 1
    assert not (pair["dir"] / "nodiff.png").exists()


@pytest.mark.process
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


@pytest.mark.process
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
    ref = C.open_image(MF.reference_dir() / "sphere-gouraud.png")
    same = C.buf_from_array(np.asarray(ref.get_pixels(oiio.UINT8)))
    c = C.compare_bufs(ref, same, C.Thresholds())
    assert c.passed and c.flip_mean == 0 and c.flip_max == 0




# ------------------------------------------------------------------ --edges

def step_image(shift: int = 0, size: int = 128) -> np.ndarray:
    """A stand-in for a silhouette: dark left, bright red right with a soft ramp in green (a step
    every 4 columns); `shift` moves the edge right by that many pixels."""
    a = np.zeros((size, size, 3), np.uint8)
    a[:, 12 + shift:, 0] = 200
    a[:, 12 + shift:, 1] = np.arange(size - 12 - shift, dtype=np.uint8)[None, :] // 4   # 0..4 steps a column
    return a


def edges_verdict(a, b, **th):
    return C.compare_bufs(C.buf_from_array(a), C.buf_from_array(b), C.Thresholds(**th), flip=False)


@pytest.mark.parametrize("px", [1, 2, 3])
def test_neighbourhood_range_is_oiios_erode_and_dilate(px):
    """The edge zone's min and max filters give OpenImageIO's erode and dilate, border included."""
    import OpenImageIO as oiio
    pixels = np.random.default_rng(px).random((37, 23, 3), dtype=np.float32)
    pixels[5:9, :, 1] = 0.0                               # a flat run, as renders have
    buf = C.buf_from_array(pixels)
    lo, hi = C.neighbourhood_range(buf, px)
    k = 2 * px + 1
    assert np.array_equal(lo, np.asarray(oiio.ImageBufAlgo.erode(buf, k, k).get_pixels(oiio.FLOAT)))
    assert np.array_equal(hi, np.asarray(oiio.ImageBufAlgo.dilate(buf, k, k).get_pixels(oiio.FLOAT)))


def test_compare_edges_excuses_an_edge_a_pixel_away_and_counts_it():
    a, b = step_image(0), step_image(1)
    b[:, 13:, 1] = a[:, 13:, 1]              # the same ramp: only the edge column moved
    assert not edges_verdict(a, b, fail=0.006).passed           # 128 pixels differ by 200/255
    c = edges_verdict(a, b, fail=0.006, edges=1)
    assert c.passed, c.reason
    g = c.edge_groups
    assert g["edges"]["ndiffer"] == 128 and g["edges"]["nfail"] == 0 and g["off_edges"]["nfail"] == 0
    assert g["edges"]["npixels"] == 128 * 3                     # columns 11..13: within 1 px of the edge in A or B
    # the count is bounded: 128 of 16384 pixels is 0.78%
    c = edges_verdict(a, b, fail=0.006, edges=1, edge_failpercent=0.7)
    assert not c.passed and "at edges" in c.reason
    assert edges_verdict(a, b, fail=0.006, edges=1, edge_failpercent=0.8).passed
    # two pixels away is no shift a one-pixel neighbourhood explains; a two-pixel one does
    far = step_image(2)
    far[:, 14:, 1] = a[:, 14:, 1]
    c = edges_verdict(a, far, fail=0.006, edges=1, edge_failpercent=100)
    assert not c.passed and c.edge_groups["edges"]["nfail"] == 2 * 128, c.edge_groups     # columns 12 and 13
    assert edges_verdict(a, far, fail=0.006, edges=2, edge_failpercent=100).passed


def test_compare_edges_still_catches_an_inverted_block_that_makes_its_own_edges():
    """An inverted block is an edge in the image that holds it, but its colours lie outside the
    other image's neighbourhood: caught, whether it sits on an edge or away from one, in A or B."""
    a = step_image(0)
    for x0 in (20, 11):                       # in the bright part; across the edge
        b = a.copy()
        b[10:12, x0:x0 + 2] = 255 - b[10:12, x0:x0 + 2]
        for first, second in ((a, b), (b, a)):
            c = edges_verdict(first, second, fail=0.006, edges=1, edge_failpercent=100)
            assert not c.passed, (x0, c.reason)
            assert c.edge_groups["edges"]["nfail"] >= 1 and c.edge_groups["edges"]["outside_maxerror"] > 0.5


def test_compare_edges_judges_pixels_off_edges_as_before():
    a = step_image(0)
    b = a.copy()
    b[20:22, 20:25, 1] += 2                   # 10 pixels 2 steps off, in the ramp, away from the edge
    c = edges_verdict(a, b, fail=0.006, edges=1)
    assert not c.passed and c.edge_groups["off_edges"]["nfail"] == 10
    assert edges_verdict(a, b, fail=0.006, failpercent=0.1, edges=1).passed         # 10 of 16384 < 0.1%
    assert not edges_verdict(a, b, fail=0.006, failpercent=0.1, hardfail=0.007, edges=1).passed
    # the ramp's own contrast (a step every 4 columns) is no edge at the default contrast
    assert edges_verdict(a, a, edges=1).edge_groups["edges"]["npixels"] == 128 * 2


@pytest.mark.process
def test_compare_edges_json_gives_both_groups_and_bad_input_gives_2(tmp_path):
    a, b = step_image(0), step_image(1)
    b[:, 13:, 1] = a[:, 13:, 1]
    pa, pb = tmp_path / "a.png", tmp_path / "b.png"
    C.write_pixels(pa, a)
    C.write_pixels(pb, b)
    r = run_cli("compare", pa, pb, "--fail", "0.006", "--edges", "1", "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["thresholds"]["edges"] == 1 and j["thresholds"]["edge_contrast"] == C.EDGE_CONTRAST
    g = j["edge_groups"]
    assert set(g) == {"px", "contrast", "edges", "off_edges"}
    assert g["edges"]["npixels"] + g["off_edges"]["npixels"] == j["npixels"]
    assert {"ndiffer", "nfail", "maxerror", "outside_maxerror", "allowed_percent"} <= set(g["edges"])
    assert {"nfail", "maxerror", "meanerror"} <= set(g["off_edges"])
    r = run_cli("compare", pa, pb, "--fail", "0.006", "--edges", "1")
    assert r.returncode == 0 and "edges (1 px" in r.stdout
    for flags in (["--edges", "-1"], ["--edges", "1.5"], ["--edges", "x"], ["--edge-failpercent", "200"],
                  ["--edge-contrast", "nan"]):
        r = run_cli("compare", pa, pb, *flags)
        assert r.returncode == 2 and r.stderr.startswith("shadelab: error:") and r.stderr.count("\n") == 1, r.stderr


SOFTPIPE_RENDERS = """
import sys
from shadelab.backends import get_backend
from shadelab.qa.compare import write_pixels
from shadelab.frame import build_frame
from shadelab.scene import load_scene, with_overrides
gl = get_backend("gl", "egl")
print(gl.ctx.info["GL_RENDERER"])
for name, scene, ov in (("sphere", "sphere", {}), ("shadow", "shadow", {}), ("specular", "specular", {}),
                        ("sphere-moved", "sphere", {"light_position": (5.1, 5.0, 5.0, 1.0)}),
                        ("specular-60", "specular", {"shininess": 60.0})):
    img = gl.render(build_frame(with_overrides(load_scene(scene), **ov)))
    write_pixels(f"{sys.argv[1]}/{name}.png", img.to_uint8()[..., :3])
"""


@pytest.fixture(scope="module")
def softpipe(tmp_path_factory):
    """The chapter's three scenes and two mutations rendered by softpipe (one process of its own:
    GALLIUM_DRIVER is read when the driver loads), and the scenes by llvmpipe here."""
    import os
    import subprocess
    import sys

    from helpers import render
    d = tmp_path_factory.mktemp("softpipe")
    env = {k: v for k, v in os.environ.items() if k not in REF.DRIVER_VARIABLES} | {"GALLIUM_DRIVER": "softpipe"}
    r = subprocess.run([sys.executable, "-c", SOFTPIPE_RENDERS, str(d)], env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[0] == "softpipe"
    for scene in ("sphere", "shadow", "specular"):
        C.write_pixels(d / f"{scene}-ref.png", render(scene)[..., :3])
    return d


@pytest.mark.process
def test_compare_edges_passes_softpipe_and_fails_the_three_mutations(softpipe):
    """Done when: `shadelab compare ref.png softpipe.png --fail 0.006 --edges 1` passes for the
    chapter's scenes, and fails for a light moved by 0.1, shininess 64 -> 60 and an inverted 4x4
    block inside the sphere (all rendered by softpipe)."""
    from shadelab.bench.sensitivity import invert_block, sphere_centre
    d = softpipe
    flags = ["--fail", "0.006", "--edges", "1", "--json"]
    for scene in ("sphere", "shadow", "specular"):
        r = run_cli("compare", d / f"{scene}-ref.png", d / f"{scene}.png", *flags)
        j = json.loads(r.stdout)
        assert r.returncode == 0, (scene, j["reason"])
        assert j["nfail"] > 200 and j["maxerror"] > 0.5       # softpipe moves the outlines ...
        assert j["edge_groups"]["off_edges"]["maxerror"] <= 1.5 / 255      # ... and nothing else by over a step
    req = {"name": "sphere", "scene": "sphere", "overrides": {}, "backend": "gl", "platform": "egl"}
    C.write_pixels(d / "sphere-block.png", invert_block(read_png(d / "sphere.png"), 4, sphere_centre(req)))
    for ref, mutated in (("sphere", "sphere-moved"), ("specular", "specular-60"), ("sphere", "sphere-block")):
        r = run_cli("compare", d / f"{ref}-ref.png", d / f"{mutated}.png", *flags)
        assert r.returncode == 1, (mutated, r.stdout[-500:])
        assert not json.loads(r.stdout)["passed"]
