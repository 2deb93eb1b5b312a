"""Image tests: every reference in reference_images/ re-rendered and compared (OpenImageIO's
compare with idiff's rule and the manifest's measured thresholds, FLIP as a figure), the
manifest, and a nested run that shows a broken reference fails the suite and the report. The
module is marked `image`: `scripts/test -m image` runs them, and nothing else. (OSMesa's bytes
equal EGL's for every reference request: test_state.py.)
(`shadelab compare`: test_compare.py; scripts/update-references: test_references.py; the
report pages in headless Chromium: test_report.py.)

Each run writes test-output/images/ (new, reference, diff x16, FLIP map per test) and
test-output/report.html, failed rows first; test-output/backends.html compares backends.
SHADELAB_REFERENCE_DIR points the tests at another reference directory (a copy, below) and
SHADELAB_TEST_OUTPUT at another output directory.

Two modes (shadelab.qa.references): `exact` when this run's renderer and Mesa version are the
manifest's, `portable` (pixels at edges judged apart, shadelab.qa.compare --edges) otherwise;
SHADELAB_IMAGE_MODE=exact|portable forces one. The mode and why are printed at the end of the run
(tests/conftest.py) and head test-output/report.html.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from shadelab.qa import bundle, report, summary
from shadelab.qa import compare as C
from shadelab.qa import manifest as MF
from shadelab.qa import references as REF
from shadelab.shaders import PROGRAMS

from helpers import ROOT, fresh_clone, invert_block, read_png, request_of, run_cli

pytestmark = pytest.mark.image

REFDIR = MF.reference_dir()
OUT = Path(os.environ.get("SHADELAB_TEST_OUTPUT") or ROOT / "test-output")
NESTED = os.environ.get("SHADELAB_IMAGE_NESTED") == "1"   # inside the done-when test's own run
MANIFEST = MF.load_manifest(REFDIR)
NAMES = sorted(MANIFEST["images"])
SPHERE_SCENE = [n for n in NAMES if MANIFEST["images"][n]["request"]["scene"] == "sphere"]
_rows: list = []        # report rows of this session's image tests
_candidates: dict = {}  # the failing ones' new pictures, for the candidate bundle
CANDIDATES = "candidates"   # test-output/candidates/: the bundle scripts/update-references --from applies
IMAGE_MODE: dict = {}   # {"mode", "why"} once a test asked; tests/conftest.py prints it


def mode() -> str:
    """exact or portable, for this run (MF.image_mode), decided once."""
    if not IMAGE_MODE:
        IMAGE_MODE["mode"], IMAGE_MODE["why"] = MF.image_mode(MANIFEST)
    return IMAGE_MODE["mode"]


def compare(name: str, new, flip: bool = True):
    """The reference `name` against a fresh render, judged in this run's mode."""
    return MF.compare_with_reference_entry(MANIFEST["images"][name], new, REFDIR, flip=flip, name=name, mode=mode())


def is_lit(name: str) -> bool:
    return REF.request_scene(request_of(MANIFEST, name)).lighting


def record(label: str, entry: dict, c, ref_buf, new_buf, new_px) -> dict:
    """Write new / reference / diff / FLIP under test-output/images/ and keep the report row."""
    import OpenImageIO as oiio
    imgdir = OUT / "images"
    imgdir.mkdir(parents=True, exist_ok=True)
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", label)
    files = {"new": f"images/{stem}.new.png", "reference": f"images/{stem}.reference.png"}
    C.write_pixels(OUT / files["new"], new_px)
    C.write_pixels(OUT / files["reference"], np.asarray(ref_buf.get_pixels(oiio.UINT8)))
    if c.metrics:
        files["diff"] = f"images/{stem}.diff.png"
        files["flip"] = f"images/{stem}.flip.png"
        C.write_pixels(OUT / files["diff"], C.diff_pixels(ref_buf, new_buf))
        C.write_pixels(OUT / files["flip"], C.flip_pixels(ref_buf, new_buf, c.flip_buf))
    made = f"reference: Mesa {entry['mesa_version']}, {entry['cpu_vendor']}, {entry['date']}; {mode()} mode"
    ref = REFDIR / entry["file"]
    row = {"name": label, "verdict": c.verdict, "reason": c.reason, "command": entry["command"],
           "made": made, "mode": mode(), "figures": c.to_json(),
           "file": str(ref.relative_to(ROOT)) if ref.is_relative_to(ROOT) else str(ref), "tags": tags(entry),
           **files}
    _rows.append(row)
    if not c.passed:
        _candidates[label] = (new_px, ref, c.to_json(), entry["command"])
    return row


def tags(entry: dict) -> dict:
    """What a reference shares with others, for the report's groups: its scene, shading, each flag
    it sets, and the GLSL program that lights it (shadelab.shaders.PROGRAMS)."""
    req = entry["request"]
    scene = REF.request_scene(req)
    program = scene.shading if scene.lighting else "unlit"
    return {"scene": req["scene"], "shading": scene.shading, "program": "glsl/" + PROGRAMS[program][1],
            "flag": [k for k in req["overrides"] if k != "shading"]}


@pytest.fixture(scope="module", autouse=True)
def image_report():
    """After the module: test-output/report.html with one row per image test that compared, and
    where some failed, the candidate bundle test-output/candidates/ (shadelab.qa.bundle)."""
    yield
    if _rows:
        report.write_report(_rows, OUT, mode=IMAGE_MODE.get("mode"), mode_why=IMAGE_MODE.get("why"))
        shutil.rmtree(OUT / CANDIDATES, ignore_errors=True)     # an earlier run's bundle is not this run's
    if _candidates:
        made = {"commit": bundle.commit_of(ROOT), "mode": IMAGE_MODE.get("mode"), "mode_why": IMAGE_MODE.get("why"),
                "date": MF.today(), "environment": REF.environment()}
        bundle.write_bundle(OUT / CANDIDATES, _candidates, made)


def where_made(entry: dict) -> str:
    env = REF.environment()
    return (f"reference made with Mesa {entry['mesa_version']} ({entry['renderer']}) on {entry['cpu_vendor']}; "
            f"this run: Mesa {env['mesa_version']} ({env['renderer']}) on {env['cpu_vendor']}; "
            f"{mode()} mode ({IMAGE_MODE['why']})")


# ------------------------------------------------------------------ each reference, re-rendered

@pytest.mark.parametrize("name", NAMES)
def test_image_matches_reference(name):
    entry = MANIFEST["images"][name]
    new = REF.render_request(request_of(MANIFEST, name))
    c, ref, buf = compare(name, new)
    record(name, entry, c, ref, buf, new)
    assert c.passed, f"{name}: {c.reason}; {c.summary()}; {where_made(entry)}; see {OUT / report.REPORT_PAGE}"


@pytest.mark.parametrize("name", [n for n in NAMES if is_lit(n)])
@pytest.mark.parametrize("axis", [0, 1, 2], ids=["x", "y", "z"])
def test_image_light_moved_a_tenth_fails(name, axis):
    """Done when: moving the light by a tenth of a unit (along x, y or z) fails the comparison,
    in either mode."""
    req = request_of(MANIFEST, name)
    P = list(REF.request_scene(req).light_position)
    P[axis] += 0.1
    c, _, _ = compare(name, REF.render_request(req, light_position=tuple(P)), flip=False)
    assert not c.passed, f"{name}: light moved 0.1 along {'xyz'[axis]} still passes in {mode()} mode: {c.summary()}"
    assert c.nfail > 0


@pytest.mark.parametrize("name", [n for n in NAMES if not is_lit(n)])
def test_image_unlit_reference_does_not_see_the_light(name):
    """Why the moved-light check leaves out the lighting-off references: with lighting off the
    light only places the marker, which is off screen here, so the picture is the same."""
    req = request_of(MANIFEST, name)
    P = list(REF.request_scene(req).light_position)
    P[0] += 0.1
    a = REF.render_request(req)
    b = REF.render_request(req, light_position=tuple(P))
    assert np.array_equal(a, b)


# ------------------------------------------------------------------ the manifest

def test_image_manifest_covers_every_request_and_records_where_it_was_made():
    requests = {r["name"]: r for r in REF.reference_requests()}
    assert set(requests) == set(NAMES)
    scenes = {MANIFEST["images"][n]["request"]["scene"] for n in NAMES}
    assert scenes >= {"sphere", "shadow", "specular"}     # the chapter's three, each in every shading
    for scene in ("sphere", "shadow", "specular"):
        shadings = {REF.request_scene(request_of(MANIFEST, n)).shading for n in NAMES
                    if MANIFEST["images"][n]["request"]["scene"] == scene}
        assert shadings == {"gouraud", "phong", "flat"}
    for name in NAMES:
        e = MANIFEST["images"][name]
        assert e["request"]["scene"] == requests[name]["scene"]
        assert e["request"]["overrides"] == json.loads(json.dumps(requests[name]["overrides"]))
        assert e["request"]["backend"] == "gl" and e["samples"] == MF.gl_samples()   # as rendered now
        assert "llvmpipe" in e["renderer"] and re.fullmatch(r"\d+\.\d+\.\d+.*", e["mesa_version"])
        assert e["cpu_vendor"] and re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", e["date"])
        assert set(e["thresholds"]) == set(MF.MODES)
        for m in MF.MODES:
            assert set(MF.thresholds_of(e, m)) >= {"fail", "failpercent", "hardfail", "warn"}
        assert {"edges", "edge_contrast", "edge_failpercent"} <= set(MF.thresholds_of(e, REF.PORTABLE))
        px = read_png(REFDIR / e["file"])
        assert px.shape == (e["request"]["size"][1], e["request"]["size"][0], 3)   # RGB, no alpha


@pytest.mark.parametrize("name", [n for n in NAMES if not is_lit(n)])
def test_image_reference_has_no_multisampling_or_text(name):
    """With lighting off every pixel is one of the scene's flat colours: no edge is blended
    (no MSAA, no smoothing) and nothing else (no text) is drawn."""
    s = REF.request_scene(request_of(MANIFEST, name))
    colours = [s.clear_color[:3], s.sphere_color, s.axes_color, s.marker_color]
    colours += [s.floor_color] if s.floor else []
    colours += [s.shadow_color[:3]] if s.shadow else []
    allowed = {tuple(int(round(v * 255)) for v in c) for c in colours}
    px = read_png(REFDIR / MANIFEST["images"][name]["file"])
    found = {tuple(int(v) for v in c) for c in np.unique(px.reshape(-1, 3), axis=0)}
    assert found <= allowed, found - allowed


def test_image_thresholds_follow_the_measured_drift():
    """exact: fail = (largest drift on this stack + half a step) / 255, from EGL vs OSMesa, repeated
    runs (same process and fresh process), gl vs the fixed-function witness and llvmpipe on one
    thread. portable: the same rule off edges over every source, other rasterizers included; the
    edge contrast holds every pixel that drifted further; the edge count bounded at twice the
    largest measured."""
    drift = MANIFEST["drift"]
    env = drift["environment"]
    exact, portable = drift["modes"]["exact"], drift["modes"]["portable"]
    assert {REF.OSMESA, REF.SAME_PROCESS, REF.FRESH_PROCESS, REF.LEGACY} <= set(exact["sources"])
    assert set(REF.DRIVER_SOURCES) <= set(portable["sources"]) == set(drift["sources"])
    # the one-thread llvmpipe is this stack (same renderer string): exact mode holds it too
    assert "llvmpipe, one thread (LP_NUM_THREADS=1)" in exact["sources"]
    assert REF.NVIDIA_EGL in {s["source"] for s in drift["not_measured"]} | set(drift["sources"])
    rows = {n: [r for r in MANIFEST["images"][n]["drift"] if "max_steps" in r] for n in NAMES}
    measured = [r for n in NAMES for r in rows[n]]
    assert {r["source"] for r in measured} == set(drift["sources"])
    on_stack = [r for r in measured if REF.this_stack(r, env)]
    assert {r["source"] for r in on_stack} == set(exact["sources"])
    largest = max(r["max_steps"] for r in on_stack)
    assert largest == exact["max_steps"]
    off = max(max(r["edges"]["off_edges"]["max_steps"], r["edges"]["outside_max_steps"]) for r in measured)
    assert off == portable["max_steps_off_edges"]
    for n in NAMES:
        th = MF.thresholds_of(MANIFEST["images"][n], "exact")
        assert th["fail"] == pytest.approx((largest + 0.5) / 255)
        # the share allowed over fail is the largest share any measured drift put over it
        assert th["failpercent"] == pytest.approx(100 * max(REF.row_share_beyond(r, th["fail"]) for r in on_stack))
        p = MF.thresholds_of(MANIFEST["images"][n], "portable")
        assert p["fail"] == p["hardfail"] == pytest.approx((off + 0.5) / 255) and p["edges"] == 1
        # every pixel that drifted more than a step, in any source, lies at an edge
        r_min = min((r["range_min_over_1_step"] for r in rows[n] if r["range_min_over_1_step"] is not None),
                    default=None)
        assert r_min is None or r_min > p["edge_contrast"] * 255
        assert p["edge_contrast"] <= C.EDGE_CONTRAST
        assert all(r["edges"]["off_edges"]["max_steps"] <= off for r in rows[n])
        share = max(r["edges"]["over_1_step"] / r["npixels"] for r in rows[n])
        assert p["edge_failpercent"] == pytest.approx(REF.EDGE_HEADROOM * 100 * share)
    # softpipe moves outlines (255 steps), nothing else by more than a step
    soft = [r for r in measured if r["source"] == "softpipe (GALLIUM_DRIVER=softpipe)"]
    assert soft and max(r["max_steps"] for r in soft) > 100 and off <= 1


@pytest.mark.process
def test_image_manifest_command_reproduces_the_reference(tmp_path):
    """The command line recorded in the manifest, run as its own process, makes a picture that
    `shadelab compare` passes against the reference with the manifest's thresholds."""
    for name in ("specular-light-moved", "shadow-angle-30"):
        e = MANIFEST["images"][name]
        argv = e["command"].split()[1:-1] + [tmp_path / f"{name}.png"]
        r = run_cli(*argv)
        assert r.returncode == 0, r.stderr
        th = MF.thresholds_of(e, mode())
        flags = ["--fail", th["fail"], "--failpercent", th["failpercent"], "--hardfail", th["hardfail"],
                 "--warn", th["warn"]]
        if "edges" in th:
            flags += ["--edges", th["edges"], "--edge-contrast", th["edge_contrast"],
                      "--edge-failpercent", th["edge_failpercent"]]
        r = run_cli("compare", REFDIR / e["file"], tmp_path / f"{name}.png", *flags)
        assert r.returncode == 0, f"{mode()} mode: " + r.stdout + r.stderr


# ------------------------------------------------------------------ done when: an inverted block

STEP_SUMMARY = "step-summary.md"     # the nested run's $GITHUB_STEP_SUMMARY, in its output folder


def run_image_suite(refdir: Path | None, outdir: Path, forced_mode: str | None = None, checkout: Path = ROOT,
                    base_env: dict | None = None) -> subprocess.CompletedProcess:
    """`scripts/test -m image` of `checkout` (in base_env) on another reference directory (None:
    the checkout's own reference_images/), in its own process (in this run's environment: its
    renderer picks the mode, unless forced_mode forces one)."""
    env = dict(base_env or os.environ, SHADELAB_TEST_OUTPUT=str(outdir), SHADELAB_IMAGE_NESTED="1",
               GITHUB_ACTIONS="true", GITHUB_STEP_SUMMARY=str(outdir / STEP_SUMMARY))
    if refdir is not None:
        env["SHADELAB_REFERENCE_DIR"] = str(refdir)
    env.pop("PYOPENGL_PLATFORM", None)
    env.pop(MF.MODE_ENV, None)
    for k in [k for k in env if k.startswith("PYTEST_XDIST")]:      # this run's worker, not the nested run's
        env.pop(k)
    if forced_mode:
        env[MF.MODE_ENV] = forced_mode
    # (the image marker is this module's alone: naming it spares collecting the others)
    argv = [str(checkout / "scripts" / "test"), "-n", "0", "-q", "-rf", "-p", "no:cacheprovider", "-m", "image",
            str(checkout / "tests" / Path(__file__).name)]
    return subprocess.run(argv, capture_output=True, text=True, cwd=checkout, env=env, timeout=900)


@pytest.fixture(scope="module", params=["own", "portable"], ids=["own-mode", "forced-portable"])
def inverted_run(request, tmp_path_factory):
    """The nested run: in this run's own mode, and with SHADELAB_IMAGE_MODE=portable."""
    if NESTED:
        pytest.skip("this is the nested run the done-when test starts")
    forced = None if request.param == "own" else request.param
    if forced and os.environ.get(MF.MODE_ENV, mode()) == forced:
        pytest.skip(f"this run is itself in {forced} mode: the own-mode run is that run")
    tmp = tmp_path_factory.mktemp("inverted")
    refs = tmp / "reference_images"
    shutil.copytree(REFDIR, refs)        # a copy: the committed references are never touched
    blocks = {n: invert_block(refs / MANIFEST["images"][n]["file"]) for n in SPHERE_SCENE}
    # and two references made with the light a tenth of a unit away (as if the renderer moved it)
    moved = {n: axis for n, axis in (("shadow-gouraud", 0), ("specular-phong", 2)) if n in NAMES}
    for n, axis in moved.items():
        P = list(REF.request_scene(request_of(MANIFEST, n)).light_position)
        P[axis] += 0.1
        C.write_pixels(refs / MANIFEST["images"][n]["file"],
                       REF.render_request(request_of(MANIFEST, n), light_position=tuple(P)))
    r = run_image_suite(refs, tmp / "test-output", forced)
    return {"result": r, "out": tmp / "test-output", "blocks": blocks, "moved": moved,
            "mode": forced or os.environ.get(MF.MODE_ENV) or mode(), "refs": refs, "forced": forced, "tmp": tmp}


@pytest.mark.process
def test_image_inverted_block_or_moved_light_fails_the_suite_and_shows_in_the_report(inverted_run):
    """Done when: an 8x8 block inverted in the middle of every sphere-scene reference, or a
    reference whose light sits a tenth of a unit away, makes `scripts/test -m image` fail, and
    test-output/report.html shows it: in this run's own mode and in portable mode."""
    r, out, blocks, moved, m, refs = (inverted_run[k] for k in ("result", "out", "blocks", "moved", "mode", "refs"))
    assert r.returncode == 1, r.stdout[-3000:] + r.stderr[-2000:]
    assert re.search(rf"^image tests: {m} mode ", r.stdout, re.M), r.stdout[-2000:]
    failed = set(re.findall(r"^FAILED \S+::(\S+)", r.stdout, re.M))
    broken = set(blocks) | set(moved)
    expected = {f"test_image_matches_reference[{n}]" for n in broken} | \
               {f"test_image_reference_has_no_multisampling_or_text[{n}]" for n in blocks if not is_lit(n)}
    # (a reference made with the light moved matches a render with the light moved: that
    # check of the moved-light test fails too, and only that one)
    moved_checks = {t for t in failed if t.startswith("test_image_light_moved_a_tenth_fails[")}
    assert moved_checks == {f"test_image_light_moved_a_tenth_fails[{'xyz'[axis]}-{n}]" for n, axis in moved.items()}
    assert failed - moved_checks == expected, r.stdout[-3000:]
    # the report: those rows failed, and first; it says the mode
    page = (out / report.REPORT_PAGE).read_text()
    assert f'<p class="mode" id="mode" data-mode="{m}">' in page
    rows = re.findall(r'<tr class="(\w+)" id="[^"]*" data-name="([^"]+)"', page)
    main_rows = [name for _, name in rows if "(" not in name]
    assert sorted(main_rows) == NAMES
    failing = [name for v, name in rows if v == "fail"]
    assert set(failing) == broken
    assert [v for v, _ in rows[:len(failing)]] == ["fail"] * len(failing), "failed rows come first"
    # hovering swaps: the New cell holds new then reference, the Reference cell the other way round
    for name in blocks:
        row = re.search(rf'<tr [^>]*data-name="{name}".*?</tr>', page, re.S).group(0)
        cells = re.findall(r'<div class="swap">.*?</div></div>', row, re.S)
        srcs = [re.findall(r'<img class="(a|b)" src="([^"]+)"', c) for c in cells]
        assert srcs == [[("a", f"images/{name}.new.png"), ("b", f"images/{name}.reference.png")],
                        [("a", f"images/{name}.reference.png"), ("b", f"images/{name}.new.png")]]
    assert ".swap:hover img.a { display: none; }" in page and ".swap:hover img.b { display: block; }" in page
    # and its diff image shows the 8x8 block, nothing else (on another rasterizer: nothing else
    # but pixels at edges and the one step of drift allowed off them; the diff is x16)
    for name, (x0, y0) in blocks.items():
        diff = read_png(out / "images" / f"{name}.diff.png").max(axis=-1)
        block = np.zeros(diff.shape, bool)
        block[y0:y0 + 8, x0:x0 + 8] = True
        assert diff[block].all()
        if mode() == REF.EXACT:
            assert not diff[~block].any()
        else:
            th = C.Thresholds.from_dict(MF.thresholds_of(MANIFEST["images"][name], REF.PORTABLE))
            new = C.open_image(out / "images" / f"{name}.new.png")
            _, _, zone = C.edge_groups(C.open_image(REFDIR / f"{name}.png"), new, th)
            assert not (diff[~block & ~zone] > 16).any()      # off edges: at most the step of drift allowed
        assert (out / "images" / f"{name}.flip.png").stat().st_size > 0
    assert f"{len(expected) + len(moved_checks)} failed" in r.stdout
    # where a pull request is read: the job summary's table, one ::error line per failing reference
    text = (out / STEP_SUMMARY).read_text()
    assert text.startswith("## shadelab image tests: FAIL") and f"**{m} mode**" in text, text
    assert f"{len(NAMES) - len(broken)} of {len(NAMES)} references passed, {len(broken)} failed" in text, text
    table = re.findall(r"^\| (\S+) \| (\d+) \(.*?\) \| ([\d.]+)/255 at \((\d+), (\d+)\) \| ([\d.]+) \| `(.+)` \|$",
                       text, re.M)
    assert len(table) == min(len(broken), summary.TABLE_ROWS) and {t[0] for t in table} <= broken, text
    largest = [float(t[2]) for t in table]
    assert largest == sorted(largest, reverse=True) and min(largest) > 0, "largest difference first"
    for name, over, _, x, y, _, command in table:
        assert int(over) > 0 and command == MANIFEST["images"][name]["command"]
        if name in blocks:
            x0, y0 = blocks[name]
            assert x0 <= int(x) < x0 + 8 and y0 <= int(y) < y0 + 8, (name, x, y, blocks[name])
    errors = re.findall(r"^::error file=([^,]+),title=image (\S+) differs from its reference::(.+)$", r.stdout, re.M)
    assert sorted(e[1] for e in errors) == sorted(broken), r.stdout[-3000:]
    assert all(Path(f) == refs / MANIFEST["images"][n]["file"] for f, n, _ in errors)
    assert all("largest difference" in why for _, _, why in errors)


def _apply(checkout: Path, env: dict, folder: Path, *args: str) -> subprocess.CompletedProcess:
    """`scripts/update-references --from FOLDER` in `checkout`, on its own reference_images/."""
    return subprocess.run([str(checkout / "scripts" / "update-references"), "--from", str(folder), *args],
                          capture_output=True, text=True, cwd=checkout, env=env, timeout=900)


def _tree(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def _resigned(src: Path, dst: Path, edit) -> Path:
    """A copy of the bundle in SRC with EDIT(body) applied to bundle.json and its digest made again:
    what a forger who knows the format makes."""
    shutil.copytree(src, dst)
    body = json.loads((dst / bundle.BUNDLE).read_text())
    body.pop("digest")
    edit(body)
    (dst / bundle.BUNDLE).write_text(json.dumps(body | {"digest": bundle.digest(body)}))
    return dst


@pytest.mark.process
def test_image_a_failing_run_leaves_a_bundle_that_update_references_applies_and_the_next_run_passes(inverted_run):
    """Done when: the broken references' run leaves test-output/candidates/ (the new pictures, their
    SHA-256 and provenance); a bundle edited after it was made, one from another Mesa, and one
    naming a file outside reference_images/ are refused in one line with nothing written;
    in a fresh `git clone` whose reference_images/ are the broken ones (as if committed),
    `scripts/update-references --from` applies the real one, and that clone's image run passes."""
    if inverted_run["forced"]:
        pytest.skip("the own-mode run's bundle is the one applied (the check is the same in either mode)")
    out, refs, tmp, blocks, moved = (inverted_run[k] for k in ("out", "refs", "tmp", "blocks", "moved"))
    cand = out / CANDIDATES
    body = json.loads((cand / bundle.BUNDLE).read_text())
    assert set(body["images"]) == set(blocks) | set(moved)
    env = REF.environment()
    assert body["made"]["environment"]["mesa_version"] == env["mesa_version"] and body["made"]["mode"] == mode()
    assert body["made"]["commit"] == bundle.commit_of(ROOT)
    for name, e in body["images"].items():
        assert e["sha256"] == bundle.sha256((cand / e["file"]).read_bytes())
        assert e["reference_sha256"] == bundle.sha256((refs / MANIFEST["images"][name]["file"]).read_bytes())
        assert e["figures"]["nfail"] > 0 and e["command"] == MANIFEST["images"][name]["command"]

    clone, clone_env = fresh_clone(tmp / "clone")
    fresh = clone / "reference_images"
    shutil.rmtree(fresh)
    shutil.copytree(refs, fresh)
    before = _tree(fresh)
    name = sorted(body["images"])[0]
    edited_png = tmp / "edited-png"
    shutil.copytree(cand, edited_png)
    png = bytearray((edited_png / f"{name}.png").read_bytes())
    png[-20] ^= 1
    (edited_png / f"{name}.png").write_bytes(bytes(png))
    edited_json = tmp / "edited-json"
    shutil.copytree(cand, edited_json)
    text = (edited_json / bundle.BUNDLE).read_text()
    (edited_json / bundle.BUNDLE).write_text(text.replace(env["mesa_version"], "99.0.0"))
    other_mesa = _resigned(cand, tmp / "other-mesa", lambda b: b["made"]["environment"].update(mesa_version="99.0.0"))
    outside = _resigned(cand, tmp / "outside", lambda b: b["images"].update({"../escape": b["images"][name]}))
    refused = {edited_png: f"bundle picture {name}.png was edited after the bundle was made",
               edited_json: "bundle.json was edited after the bundle was made",
               other_mesa: f"the bundle was rendered with {env['renderer']}, Mesa 99.0.0; the references with",
               outside: "bundle image name '../escape' is not a plain name"}
    for folder, why in refused.items():
        r = _apply(clone, clone_env, folder)
        lines = [x for x in r.stderr.strip().splitlines() if not x.startswith("Mesa ")]   # (setup's status line)
        assert r.returncode == 2 and len(lines) == 1 and why in lines[0], (folder.name, r.stderr)
        assert "Traceback" not in r.stderr and _tree(fresh) == before, folder.name
    assert not (clone / "escape.png").exists()

    r = _apply(clone, clone_env, cand)
    assert r.returncode == 0, r.stderr
    assert f"{len(body['images'])} pictures checked" in r.stdout
    manifest = MF.load_manifest(fresh)
    for n, e in body["images"].items():
        assert bundle.sha256((fresh / e["file"]).read_bytes()) == e["sha256"]
        assert manifest["images"][n]["accepted_from"]["sha256"] == e["sha256"]
        assert manifest["images"][n]["mesa_version"] == env["mesa_version"]
    after = _tree(fresh)
    assert sorted(n for n in before if before[n] != after[n]) == sorted(
        [e["file"] for e in body["images"].values()] + [MF.MANIFEST]), "only the bundle's pictures and the manifest"
    again = run_image_suite(None, tmp / "test-output-after", checkout=clone, base_env=clone_env)
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-2000:]
    assert not (tmp / "test-output-after" / CANDIDATES).exists()


# ------------------------------------------------------------------ backends side by side

def test_image_backends_page_compares_gl_legacy_and_numpy():
    """test-output/backends.html: every request through gl, legacy and numpy. The witness and
    the rasterizer agree with gl within the drift the thresholds were measured from (legacy
    refuses Phong shading, and says so)."""
    if NESTED:
        pytest.skip("the nested run checks the reference comparisons; this page compares backends")
    requests = [request_of(MANIFEST, n) for n in NAMES]
    judge = {n: C.Thresholds.from_dict(MF.thresholds_of(MANIFEST["images"][n], REF.PORTABLE)) for n in NAMES}
    info = report.write_backends_page(requests, OUT, judge=judge)
    page = info["path"].read_text()
    largest = MANIFEST["drift"]["modes"]["exact"]["max_steps"]
    assert "<th>gl</th><th>legacy</th><th>numpy</th>" in page
    for n in NAMES:
        assert f'data-name="{n}"' in page
        assert (OUT / "backends" / f"{n}-numpy.png").exists()
        numpy_cell = info["cells"][(n, "numpy")]
        # on this stack within the exact drift; on another (numpy follows llvmpipe's edge rules)
        # within the portable thresholds
        assert numpy_cell["max_steps"] <= largest or (mode() == "portable" and numpy_cell["passed"]), (n, numpy_cell)
        cell = info["cells"][(n, "legacy")]
        s = REF.request_scene(request_of(MANIFEST, n))
        if s.shading == "phong":
            assert "phong" in cell["note"].lower()     # the witness lights per vertex only
        elif s.specular_model == "phong":
            assert "blinn" in cell["note"].lower()     # ... and has only Blinn's half vector
        elif mode() == "exact":
            assert cell["max_steps"] <= largest, (n, cell)
        elif not s.floor:
            # gl splits the floor's GL_QUADS along the diagonal llvmpipe's draw module takes;
            # another driver may take the other one (softpipe: shadow-angle-30 and -light-moved,
            # up to 9/255 across the floor), so off this stack the witness is judged where no
            # floor is drawn
            assert cell["passed"], (n, cell)
