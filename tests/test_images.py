"""Image tests: every reference in reference_images/ re-rendered and compared (OpenImageIO's
compare with idiff's rule and the manifest's measured thresholds, FLIP as a figure), plus the
issue's "done when" checks, `shadelab compare`, scripts/update-references and the report in a
real headless Chromium. Every test name contains "image": `scripts/test -k image` runs them.

Each run writes test-output/images/ (new, reference, diff x16, FLIP map per test) and
test-output/report.html, failed rows first; test-output/backends.html compares backends.
SHADELAB_REFERENCE_DIR points the tests at another reference directory (a copy, below) and
SHADELAB_TEST_OUTPUT at another output directory.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT, read_png, run_cli
from shadelab import compare as C
from shadelab import report as R

pytestmark = pytest.mark.image

REFDIR = C.reference_dir()
OUT = Path(os.environ.get("SHADELAB_TEST_OUTPUT") or ROOT / "test-output")
NESTED = os.environ.get("SHADELAB_IMAGE_NESTED") == "1"   # inside the done-when test's own run
MANIFEST = C.load_manifest(REFDIR)
NAMES = sorted(MANIFEST["images"])
SPHERE_SCENE = [n for n in NAMES if MANIFEST["images"][n]["request"]["scene"] == "sphere"]
_rows: list = []        # report rows of this session's image tests


def request_of(name: str) -> dict:
    e = MANIFEST["images"][name]["request"]
    return {"name": name, "scene": e["scene"], "overrides": e["overrides"], "backend": e["backend"],
            "platform": e["platform"]}


def is_lit(name: str) -> bool:
    return C.request_scene(request_of(name)).lighting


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
        C.write_pixels(OUT / files["flip"], C.flip_pixels(ref_buf, new_buf))
    made = f"reference: Mesa {entry['mesa_version']}, {entry['cpu_vendor']}, {entry['date']}"
    row = {"name": label, "verdict": c.verdict, "reason": c.reason, "command": entry["command"],
           "made": made, "figures": c.to_json(), **files}
    _rows.append(row)
    return row


@pytest.fixture(scope="module", autouse=True)
def image_report():
    """After the module: test-output/report.html with one row per image test that compared."""
    yield
    if _rows:
        R.write_report(_rows, OUT)


def where_made(entry: dict) -> str:
    env = C.environment()
    return (f"reference made with Mesa {entry['mesa_version']} ({entry['renderer']}) on {entry['cpu_vendor']}; "
            f"this run: Mesa {env['mesa_version']} ({env['renderer']}) on {env['cpu_vendor']}")


# ------------------------------------------------------------------ each reference, re-rendered

@pytest.mark.parametrize("name", NAMES)
def test_image_matches_reference(name):
    entry = MANIFEST["images"][name]
    new = C.render_request(request_of(name))
    c, ref, buf = C.compare_with_reference_entry(entry, new, REFDIR, name=name)
    record(name, entry, c, ref, buf, new)
    assert c.passed, f"{name}: {c.reason}; {c.summary()}; {where_made(entry)}; see {OUT / R.REPORT_PAGE}"


@pytest.mark.parametrize("name", NAMES)
def test_image_osmesa_render_matches_egl_reference(name):
    """Done when: re-rendering on OSMesa instead of EGL passes."""
    entry = MANIFEST["images"][name]
    new = C.render_request(request_of(name), platform="osmesa")
    c, ref, buf = C.compare_with_reference_entry(entry, new, REFDIR, name=name, flip=False)
    if not c.passed:
        c, ref, buf = C.compare_with_reference_entry(entry, new, REFDIR, name=name)
        record(f"{name} (OSMesa)", entry, c, ref, buf, new)
    assert c.passed, f"{name} on OSMesa: {c.reason}; {c.summary()}"


@pytest.mark.parametrize("name", [n for n in NAMES if is_lit(n)])
@pytest.mark.parametrize("axis", [0, 1, 2], ids=["x", "y", "z"])
def test_image_light_moved_a_tenth_fails(name, axis):
    """Done when: moving the light by a tenth of a unit (along x, y or z) fails the comparison."""
    req = request_of(name)
    P = list(C.request_scene(req).light_position)
    P[axis] += 0.1
    c, _, _ = C.compare_with_reference_entry(MANIFEST["images"][name],
                                             C.render_request(req, light_position=tuple(P)),
                                             REFDIR, name=name, flip=False)
    assert not c.passed, f"{name}: light moved 0.1 along {'xyz'[axis]} still passes: {c.summary()}"
    assert c.nfail > 0


@pytest.mark.parametrize("name", [n for n in NAMES if not is_lit(n)])
def test_image_unlit_reference_does_not_see_the_light(name):
    """Why the moved-light check leaves out the lighting-off references: with lighting off the
    light only places the marker, which is off screen here, so the picture is the same."""
    req = request_of(name)
    P = list(C.request_scene(req).light_position)
    P[0] += 0.1
    a = C.render_request(req)
    b = C.render_request(req, light_position=tuple(P))
    assert np.array_equal(a, b)


# ------------------------------------------------------------------ the manifest

def test_image_k_image_selects_exactly_this_module():
    """`scripts/test -k image` runs the image tests and nothing else: every test here is
    named "image", and no test elsewhere is."""
    if NESTED:
        pytest.skip("this is the nested run the done-when test starts")
    here = [n for n in globals() if n.startswith("test_")]
    assert here and all("image" in n for n in here), [n for n in here if "image" not in n]
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                        "-k", "image"], capture_output=True, text=True, cwd=ROOT, timeout=300)
    ids = [line for line in r.stdout.splitlines() if "::" in line]
    assert ids and all(i.startswith("tests/test_images.py::") for i in ids), \
        [i for i in ids if not i.startswith("tests/test_images.py::")]


def test_image_manifest_covers_every_request_and_records_where_it_was_made():
    requests = {r["name"]: r for r in C.reference_requests()}
    assert set(requests) == set(NAMES)
    scenes = {MANIFEST["images"][n]["request"]["scene"] for n in NAMES}
    assert scenes == {"sphere", "shadow", "specular"}
    for scene in scenes:
        shadings = {C.request_scene(request_of(n)).shading for n in NAMES
                    if MANIFEST["images"][n]["request"]["scene"] == scene}
        assert shadings == {"gouraud", "phong", "flat"}
    for name in NAMES:
        e = MANIFEST["images"][name]
        assert e["request"]["scene"] == requests[name]["scene"]
        assert e["request"]["overrides"] == json.loads(json.dumps(requests[name]["overrides"]))
        assert e["request"]["backend"] == "gl" and e["multisampling"] == 0 and e["text"] is False
        assert "llvmpipe" in e["renderer"] and re.fullmatch(r"\d+\.\d+\.\d+.*", e["mesa_version"])
        assert e["cpu_vendor"] and re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", e["date"])
        assert set(e["thresholds"]) >= {"fail", "failpercent", "hardfail", "warn"}
        px = read_png(REFDIR / e["file"])
        assert px.shape == (e["request"]["size"][1], e["request"]["size"][0], 3)   # RGB, no alpha


@pytest.mark.parametrize("name", [n for n in NAMES if not is_lit(n)])
def test_image_reference_has_no_multisampling_or_text(name):
    """With lighting off every pixel is one of the scene's flat colours: no edge is blended
    (no MSAA, no smoothing) and nothing else (no text) is drawn."""
    s = C.request_scene(request_of(name))
    colours = [s.clear_color[:3], s.sphere_color, s.axes_color, s.marker_color]
    colours += [s.floor_color] if s.floor else []
    colours += [s.shadow_color[:3]] if s.shadow else []
    allowed = {tuple(int(round(v * 255)) for v in c) for c in colours}
    px = read_png(REFDIR / MANIFEST["images"][name]["file"])
    found = {tuple(int(v) for v in c) for c in np.unique(px.reshape(-1, 3), axis=0)}
    assert found <= allowed, found - allowed


def test_image_thresholds_follow_the_measured_drift():
    """fail = (largest measured drift + half a step) / 255, from EGL vs OSMesa, repeated runs
    (same process and fresh process) and gl vs the fixed-function witness."""
    drift = MANIFEST["drift"]
    sources = set(drift["sources"])
    assert {"OSMesa instead of EGL", "repeat, same process (EGL)",
            "repeat, fresh process running the manifest's command (EGL)",
            "legacy (fixed-function GL) instead of GLSL"} <= sources
    measured = [r for n in NAMES for r in MANIFEST["images"][n]["drift"] if "max_steps" in r]
    assert {r["source"] for r in measured} == sources
    largest = max(r["max_steps"] for r in measured)
    assert largest == drift["max_steps"]
    for n in NAMES:
        th = MANIFEST["images"][n]["thresholds"]
        assert th["fail"] == pytest.approx((largest + 0.5) / 255)
        # no measured drift crosses the fail threshold, so none is allowed
        over = [r for r in MANIFEST["images"][n]["drift"] if r.get("max_steps", 0) / 255 > th["fail"]]
        assert not over and th["failpercent"] == 0.0


def test_image_manifest_command_reproduces_the_reference(tmp_path):
    """The command line recorded in the manifest, run as its own process, makes a picture that
    `shadelab compare` passes against the reference with the manifest's thresholds."""
    for name in ("specular-light-moved", "shadow-angle-30"):
        e = MANIFEST["images"][name]
        argv = e["command"].split()[1:-1] + [tmp_path / f"{name}.png"]
        r = run_cli(*argv)
        assert r.returncode == 0, r.stderr
        th = e["thresholds"]
        r = run_cli("compare", REFDIR / e["file"], tmp_path / f"{name}.png", "--fail", th["fail"],
                    "--failpercent", th["failpercent"], "--hardfail", th["hardfail"], "--warn", th["warn"])
        assert r.returncode == 0, r.stdout + r.stderr


# ------------------------------------------------------------------ done when: an inverted block

def invert_block(path: Path, size: int = 8) -> tuple:
    """Invert a size x size block in the middle of the PNG in place; returns (x0, y0)."""
    px = read_png(path).copy()
    h, w = px.shape[:2]
    x0, y0 = w // 2 - size // 2, h // 2 - size // 2
    px[y0:y0 + size, x0:x0 + size] = 255 - px[y0:y0 + size, x0:x0 + size]
    C.write_pixels(path, px)
    return x0, y0


def run_image_suite(refdir: Path, outdir: Path) -> subprocess.CompletedProcess:
    """`scripts/test -k image` on another reference directory, in its own process."""
    env = dict(os.environ, SHADELAB_REFERENCE_DIR=str(refdir), SHADELAB_TEST_OUTPUT=str(outdir),
               SHADELAB_IMAGE_NESTED="1")
    env.pop("PYOPENGL_PLATFORM", None)
    return subprocess.run([str(ROOT / "scripts" / "test"), "-q", "-rf", "-p", "no:cacheprovider", "-k", "image"],
                          capture_output=True, text=True, cwd=ROOT, env=env, timeout=900)


@pytest.fixture(scope="module")
def inverted_run(tmp_path_factory):
    if NESTED:
        pytest.skip("this is the nested run the done-when test starts")
    tmp = tmp_path_factory.mktemp("inverted")
    refs = tmp / "reference_images"
    shutil.copytree(REFDIR, refs)        # a copy: the committed references are never touched
    blocks = {n: invert_block(refs / MANIFEST["images"][n]["file"]) for n in SPHERE_SCENE}
    # and two references made with the light a tenth of a unit away (as if the renderer moved it)
    moved = {n: axis for n, axis in (("shadow-gouraud", 0), ("specular-phong", 2)) if n in NAMES}
    for n, axis in moved.items():
        P = list(C.request_scene(request_of(n)).light_position)
        P[axis] += 0.1
        C.write_pixels(refs / MANIFEST["images"][n]["file"],
                       C.render_request(request_of(n), light_position=tuple(P)))
    r = run_image_suite(refs, tmp / "test-output")
    return {"result": r, "out": tmp / "test-output", "blocks": blocks, "moved": moved}


def test_image_inverted_block_or_moved_light_fails_the_suite_and_shows_in_the_report(inverted_run):
    """Done when: an 8x8 block inverted in the middle of every sphere-scene reference, or a
    reference whose light sits a tenth of a unit away, makes `scripts/test -k image` fail, and
    test-output/report.html shows it."""
    r, out, blocks, moved = (inverted_run[k] for k in ("result", "out", "blocks", "moved"))
    assert r.returncode == 1, r.stdout[-3000:] + r.stderr[-2000:]
    failed = set(re.findall(r"^FAILED \S+::(\S+)", r.stdout, re.M))
    broken = set(blocks) | set(moved)
    expected = {f"test_image_matches_reference[{n}]" for n in broken} | \
               {f"test_image_osmesa_render_matches_egl_reference[{n}]" for n in broken} | \
               {f"test_image_reference_has_no_multisampling_or_text[{n}]" for n in blocks if not is_lit(n)}
    # (a reference made with the light moved matches a render with the light moved: that
    # check of the moved-light test fails too, and only that one)
    moved_checks = {t for t in failed if t.startswith("test_image_light_moved_a_tenth_fails[")}
    assert moved_checks == {f"test_image_light_moved_a_tenth_fails[{'xyz'[axis]}-{n}]" for n, axis in moved.items()}
    assert failed - moved_checks == expected, r.stdout[-3000:]
    # the report: those rows failed, and first
    page = (out / R.REPORT_PAGE).read_text()
    rows = re.findall(r'<tr class="(\w+)" id="[^"]*" data-name="([^"]+)"', page)
    main_rows = [name for _, name in rows if "(" not in name]
    assert sorted(main_rows) == NAMES
    failing = [name for v, name in rows if v == "fail"]
    assert set(failing) == broken | {f"{n} (OSMesa)" for n in broken}
    assert [v for v, _ in rows[:len(failing)]] == ["fail"] * len(failing), "failed rows come first"
    # hovering swaps: the New cell holds new then reference, the Reference cell the other way round
    for name in blocks:
        row = re.search(rf'<tr [^>]*data-name="{name}".*?</tr>', page, re.S).group(0)
        cells = re.findall(r'<div class="swap">.*?</div></div>', row, re.S)
        srcs = [re.findall(r'<img class="(a|b)" src="([^"]+)"', c) for c in cells]
        assert srcs == [[("a", f"images/{name}.new.png"), ("b", f"images/{name}.reference.png")],
                        [("a", f"images/{name}.reference.png"), ("b", f"images/{name}.new.png")]]
    assert ".swap:hover img.a { display: none; }" in page and ".swap:hover img.b { display: block; }" in page
    # and its diff image shows the 8x8 block, nothing else
    for name, (x0, y0) in blocks.items():
        diff = read_png(out / "images" / f"{name}.diff.png").max(axis=-1)
        ys, xs = np.nonzero(diff)
        assert (xs.min(), xs.max(), ys.min(), ys.max()) == (x0, x0 + 7, y0, y0 + 7)
        assert (out / "images" / f"{name}.flip.png").stat().st_size > 0
    assert f"{len(expected) + len(moved_checks)} failed" in r.stdout


# ------------------------------------------------------------------ the report in a real browser

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars"]


def chromium(args, profile: Path) -> subprocess.CompletedProcess:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    assert exe, "Debian's chromium is needed for the report check (scripts/setup installs it)"
    profile.mkdir(parents=True, exist_ok=True)
    return subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args],
                          capture_output=True, text=True, timeout=180)


def test_image_report_loads_in_headless_chromium(inverted_run, tmp_path):
    out = inverted_run["out"]
    for page in (R.REPORT_PAGE, R.BACKENDS_PAGE):
        url = (out / page).as_uri()
        r = chromium(["--virtual-time-budget=15000", "--dump-dom", url], tmp_path / f"profile-{page}")
        assert r.returncode == 0, r.stderr[-2000:]
        body = re.search(r"<body([^>]*)>", r.stdout)
        assert body, f"{page}: no <body> in the dumped DOM"
        attrs = dict(re.findall(r'([\w-]+)="([^"]*)"', body.group(1)))
        assert attrs.get("data-loaded") == "yes", f"{page}: the load handler did not run"
        n, ok = int(attrs["data-images"]), int(attrs["data-images-ok"])
        assert n > 0 and ok == n, f"{page}: {n - ok} of {n} images did not resolve: {attrs['data-images-broken']}"
    # a screenshot of the report, top first: not empty, not one colour, the failed rows' tint in it
    shot = tmp_path / "report.png"
    r = chromium([f"--screenshot={shot}", "--window-size=1600,1400", (out / R.REPORT_PAGE).as_uri()],
                 tmp_path / "profile-shot")
    assert r.returncode == 0 and shot.exists() and shot.stat().st_size > 0, r.stderr[-2000:]
    px = read_png(shot)[..., :3]
    assert px.shape[:2] == (1400, 1600)
    assert len(np.unique(px.reshape(-1, 3), axis=0)) > 16, "the screenshot is (nearly) a single colour"
    fail_tint = np.all(px == (253, 226, 226), axis=-1)         # tr.fail td.name background
    assert fail_tint.sum() > 1000, "no failed row visible at the top of the report"


# ------------------------------------------------------------------ backends side by side

def test_image_backends_page_compares_gl_legacy_and_numpy_when_there():
    requests = [request_of(n) for n in NAMES]
    info = R.write_backends_page(requests, OUT)
    page = info["path"].read_text()
    assert info["present"][:2] == ["gl", "legacy"]
    from shadelab.report import backend_or_note
    numpy_backend, why = backend_or_note("numpy")
    if numpy_backend is None:
        assert "numpy" in info["notes"] and "numpy backend left out" in page
    else:
        assert "numpy" in info["present"]
    for n in NAMES:
        assert f'data-name="{n}"' in page
        cell = info["cells"][(n, "legacy")]
        if C.request_scene(request_of(n)).shading == "phong":
            assert "phong" in cell["note"].lower()     # the witness lights per vertex only
        else:
            # the witness agrees with gl within the drift the thresholds were measured from
            assert cell["max_steps"] <= MANIFEST["drift"]["max_steps"], (n, cell)


# ------------------------------------------------------------------ shadelab compare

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
    th = MANIFEST["images"][name]["thresholds"]
    flags = ["--fail", th["fail"], "--failpercent", th["failpercent"], "--hardfail", th["hardfail"],
             "--warn", th["warn"]]
    return {"dir": d, "ref": ref, "moved": moved, "small": small, "flags": flags}


JSON_FIELDS = {"maxerror", "meanerror", "rms_error", "PSNR", "nfail", "nwarn", "worst_pixel", "flip_mean", "flip_max"}


def test_compare_image_identical_gives_0(pair):
    r = run_cli("compare", pair["ref"], pair["ref"], *pair["flags"], "--json")
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert JSON_FIELDS <= set(j)
    assert j["maxerror"] == 0 and j["nfail"] == 0 and j["nwarn"] == 0 and j["flip_mean"] == 0 and j["flip_max"] == 0
    assert j["PSNR"] is None and j["passed"] is True      # infinite PSNR for identical images


def test_compare_image_moved_light_gives_1_with_the_figures(pair):
    r = run_cli("compare", pair["ref"], pair["moved"], *pair["flags"], "--json")
    assert r.returncode == 1, r.stderr
    j = json.loads(r.stdout)
    assert JSON_FIELDS <= set(j) and j["passed"] is False
    assert j["nfail"] > 0 and j["nwarn"] >= j["nfail"] and j["maxerror"] > pair["flags"][1]
    assert 0 < j["meanerror"] <= j["rms_error"] <= j["maxerror"] and 40 < j["PSNR"] < 100
    assert 0 < j["flip_mean"] < j["flip_max"] <= 1
    w = j["worst_pixel"]
    a, b = read_png(pair["ref"]).astype(int), read_png(pair["moved"]).astype(int)
    assert abs(a[w["y"], w["x"], w["channel"]] - b[w["y"], w["x"], w["channel"]]) / 255 == pytest.approx(j["maxerror"], rel=1e-5)
    # the default (idiff's): any difference fails; the text form says why on stderr
    r = run_cli("compare", pair["ref"], pair["moved"])
    assert r.returncode == 1 and "FAIL" in r.stderr and "maxerror" in r.stdout


def test_compare_image_different_sizes_gives_1_first(pair):
    r = run_cli("compare", pair["ref"], pair["small"], "--json")
    assert r.returncode == 1
    j = json.loads(r.stdout)
    assert "different sizes" in j["reason"] and "512x512" in j["reason"] and "256x256" in j["reason"]
    assert j["maxerror"] is None and j["nfail"] is None        # nothing measured over a union
    r = run_cli("compare", pair["ref"], pair["small"], "--diff", pair["dir"] / "nodiff.png")
    assert r.returncode == 1 and "different sizes" in r.stderr and r.stderr.count("\n") == 1
    assert not (pair["dir"] / "nodiff.png").exists()


def test_compare_image_bad_input_gives_2(pair, tmp_path):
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


def test_compare_image_diff_is_x16_and_flip_map_beside_it(pair, tmp_path):
    d = tmp_path / "d.png"
    r = run_cli("compare", pair["ref"], pair["moved"], *pair["flags"], "--diff", d, "--flip")
    assert r.returncode == 1
    a, b = read_png(pair["ref"]).astype(int), read_png(pair["moved"]).astype(int)
    assert np.array_equal(read_png(d).astype(int), np.minimum(np.abs(a - b) * 16, 255))
    flip = read_png(tmp_path / "d.flip.png")
    assert flip.shape == a.shape and flip.reshape(-1, 3).std(axis=0).max() > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.flip.png", "d.png"]     # no stray temp files


def test_compare_image_idiff_rule():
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


def test_compare_image_flip_is_zero_for_the_same_pixels_from_file_and_array():
    """FLIP_diff converts each input from its tagged colour space: a PNG read from disk and the
    same bytes from a render must still compare as identical."""
    import OpenImageIO as oiio
    ref = C.open_image(REFDIR / MANIFEST["images"][NAMES[0]]["file"])
    same = C.buf_from_array(np.asarray(ref.get_pixels(oiio.UINT8)))
    c = C.compare_bufs(ref, same, C.Thresholds())
    assert c.passed and c.flip_mean == 0 and c.flip_max == 0


# ------------------------------------------------------------------ scripts/update-references

def test_image_update_references_rewrites_only_failing_or_missing(tmp_path):
    if NESTED:
        pytest.skip("this is the nested run the done-when test starts")
    refs = tmp_path / "reference_images"
    shutil.copytree(REFDIR, refs)
    broken, missing = NAMES[0], NAMES[1]
    invert_block(refs / f"{broken}.png")
    (refs / f"{missing}.png").unlink()
    before = {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in refs.glob("*.png")}
    manifest_before = json.loads((refs / C.MANIFEST).read_text())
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
            assert np.array_equal(read_png(p), C.render_request(request_of(p.stem)))   # a fresh render
        else:
            assert (p.read_bytes(), p.stat().st_mtime_ns) == before[p.name]    # never rewritten
    after = json.loads((refs / C.MANIFEST).read_text())
    assert after["drift"] == manifest_before["drift"]
    for n in NAMES:
        if n not in (broken, missing):
            assert after["images"][n] == manifest_before["images"][n]


def test_image_backends_page_leaves_out_a_backend_that_is_not_there(tmp_path, monkeypatch):
    """While a backend's module is not written yet, the page leaves it out and says why."""
    from shadelab import backends
    monkeypatch.setitem(backends.REGISTRY, "numpy", ("shadelab.backends.not_written_yet", "NumpyBackend"))
    monkeypatch.setattr(backends, "_instances", {k: v for k, v in backends._instances.items() if k[0] != "numpy"})
    info = R.write_backends_page([request_of(NAMES[0])], tmp_path)
    assert info["present"] == ["gl", "legacy"]
    assert "not available" in info["notes"]["numpy"]
    page = info["path"].read_text()
    assert 'id="absent-numpy"' in page and "numpy backend left out" in page
    assert "<th>numpy</th>" not in page
