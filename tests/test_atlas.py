"""The failure-mode atlas checks itself: one `shadelab atlas --quick` run (in this process, the
modes' own functions), then a test per mode holding its measured figure to its prediction or
stated bound, and the page in a real headless Chromium."""

from __future__ import annotations

import base64
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from helpers import colours, read_png, run_cli

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def atlas(tmp_path_factory):
    from shadelab import atlas as A
    A._load_modes()
    out = tmp_path_factory.mktemp("atlas")
    data = A.run_atlas(list(A.MODES), quick=True, out=out, progress=False)
    return {"out": out, "json": data, "modes": {m["id"]: m for m in data["modes"]}}


def entry(atlas, mode_id):
    return atlas["modes"][mode_id]


def series(e, name):
    return e["series"][name]


def test_every_mode_the_issue_names_is_there_with_its_fields(atlas):
    ids = set(atlas["modes"])
    named = {"gouraud-highlight", "mach-bands", "phong-vs-blinn", "shininess-zero", "dark-side-highlight",
             "unnormalised-normals", "sphere-poles", "outline-tessellation", "screen-linear-interpolation",
             "distance-factor", "shadow-light-height", "shadow-off-floor", "shadow-z-fighting",
             "shadow-double-blend", "shadow-below-plane", "shadow-colour", "rounding-ties", "depth-precision",
             "mesh-creases"}
    assert named <= ids, named - ids
    out = atlas["out"]
    for e in atlas["json"]["modes"]:
        for k in ("id", "title", "equation", "parameter", "values", "metric", "unit", "measured", "predicted",
                  "threshold", "worst", "pictures", "chart", "test", "fix", "fix_measured"):
            assert k in e, (e["id"], k)
        assert len(e["measured"]) == len(e["values"]) and e["pictures"] and e["worst"]
        for p in e["pictures"] + [e["chart"]]:
            assert (out / p).stat().st_size > 0, p
        name = e["test"].split("::")[1]
        assert name in globals(), e["test"]                  # the test the page names exists
    rows = (out / "atlas.csv").read_text().splitlines()
    assert len(rows) == 1 + sum(len(e["values"]) for e in atlas["json"]["modes"])


@pytest.mark.process
def test_list_and_bad_input():
    r = run_cli("atlas", "--list")
    assert r.returncode == 0 and "gouraud-highlight" in r.stdout and len(r.stdout.splitlines()) >= 18
    r = run_cli("atlas", "no-such-mode")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "atlas --list" in r.stderr


@pytest.mark.browser
def test_the_page_loads_in_headless_chromium(atlas, browser):
    from shadelab.teach.browser import LOADED
    page = browser.open((atlas["out"] / "index.html").as_uri(), 1280, 900)
    try:
        page.evaluate(LOADED, timeout=20)
        body = page.evaluate("Object.assign({}, document.body.dataset)")
    finally:
        page.close()
    n, ok = int(body["images"]), int(body["imagesOk"])
    assert n >= 3 * len(atlas["modes"]) and ok == n, body.get("imagesBroken")


@pytest.mark.browser
def test_the_cards_are_lessons_in_chromium(atlas, browser, tmp_path):
    """Every card, in the chapter's order, has its sentence, its formula laid out (or says there
    is none in closed form), at least three pictures that load, its figures in words with no raw
    key, the command, a playground link or the reason there is none, and its chart; every link
    resolves; each card's screenshot at 1280 px shows it whole, with no horizontal overflow; every
    playground link opens the playground with no complaint about its URL."""
    from shadelab import atlas as A
    from shadelab.teach import playground as PG
    from shadelab.teach.browser import LOADED, png_pixels

    out = atlas["out"]
    order = [e["id"] for e in atlas["json"]["modes"]]
    assert order == [m for m in A.ORDER if m in order]                      # the chapter's order
    raw_keys = {k for e in atlas["json"]["modes"] for k in e["worst"] if "_" in k}
    b = browser
    page = b.open((out / "index.html").as_uri(), 1280, 900)
    page.evaluate(LOADED)
    assert page.evaluate("document.documentElement.scrollWidth") <= 1280
    cards = page.evaluate("""Array.from(document.querySelectorAll('.card')).map(c => {
        const r = c.getBoundingClientRect();
        const math = c.querySelector('.formula math');
        return {id: c.id, lesson: (c.querySelector('p.lesson') || {}).textContent || '',
          formula: c.querySelector('.formula').textContent, math: !!math,
          math_laid: math ? math.getBoundingClientRect().width > 0 : false,
          figures: Array.from(c.querySelectorAll('figure img')).map(i => i.complete && i.naturalWidth > 0),
          said: (c.querySelector('p.said') || {}).textContent || '',
          command: (c.querySelector('pre.command') || {}).textContent || '',
          play: (c.querySelector('a.playground') || {}).href || '',
          noplay: (c.querySelector('.no-playground') || {}).textContent || '',
          chart: !!c.querySelector('img.chart') && c.querySelector('img.chart').naturalWidth > 0,
          x: r.left + window.scrollX, y: r.top + window.scrollY, w: r.width, h: r.height,
          sw: c.scrollWidth, cw: c.clientWidth}; })""")
    assert [c["id"] for c in cards] == order
    for c in cards:
        e = atlas["modes"][c["id"]]
        assert len(c["lesson"]) > 60 and c["lesson"].rstrip().endswith("."), c["id"]
        assert (c["math"] and c["math_laid"]) or (not e["formula"] and "none in closed form" in c["formula"]), c
        assert len(c["figures"]) >= 3 and all(c["figures"]), c["id"]
        assert len(c["said"]) > 40 and not any(k in c["said"] for k in raw_keys), (c["id"], c["said"])
        assert re.search(r"\d", c["said"]) and e["unit"].split()[0] in c["said"] + e["unit"], c["said"]
        assert c["command"] == e["command"], c["id"]
        assert c["play"] or len(c["noplay"]) > 20, c["id"]
        assert c["chart"] and c["sw"] <= c["cw"] + 1 and c["x"] + c["w"] <= 1280, c
        shot = b.call("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True, "clip": {
            "x": c["x"], "y": c["y"], "width": c["w"], "height": c["h"], "scale": 1}}, page.session)
        png = base64.b64decode(shot["data"])
        (tmp_path / f"{c['id']}.png").write_bytes(png)
        px = png_pixels(png)
        assert px.shape[1] == round(c["w"]) and colours(px) > 32, c["id"]
    hrefs = page.evaluate("Array.from(document.querySelectorAll('a')).map(a => a.getAttribute('href'))")
    ids = set(page.evaluate("Array.from(document.querySelectorAll('[id]')).map(e => e.id)"))
    for h in hrefs:
        if h.startswith("#"):
            assert h[1:] in ids, h
        else:
            assert (out / h.split("?")[0].split("#")[0]).is_file(), h
    page.close()
    plays = [c["play"] for c in cards if c["play"]]
    assert plays, "no card links the playground"
    for url in plays:
        p = b.open(url, 1280, 900)
        p.evaluate(PG.WAIT_READY)
        assert not p.evaluate("document.getElementById('log').textContent").startswith("URL:"), url
        p.close()


# the Scene fields a playground link carries (atlas.page.PLAYGROUND_FIELDS, the material's specular
# colour apart: the scene's own, which the page takes with the scene)
LINK_FIELDS = ("width", "height", "shading", "specular_model", "light_position", "shininess", "specular", "lighting",
               "angle", "slices", "stacks", "axes", "marker", "attenuation")


@pytest.mark.browser
def test_every_card_of_5_1_to_5_4_opens_the_playground_at_its_state(atlas, browser):
    """Each card of the chapter's sections 5.1 to 5.4 links the playground (the mesh's card apart:
    the page draws gluSphere only, and the card says so); opened in Chromium, the page's state is the
    card's picture's Scene (its worst.toml) in every field a link carries (the 5.1.3 card with its
    k); a field the page cannot set is named in the link's note, with the card's value."""
    from shadelab.atlas import page as P
    from shadelab.atlas.modes import chapter_of
    from shadelab.scene import load_scene
    from shadelab.teach import playground as PG

    out = atlas["out"]
    cards = [e for e in atlas["json"]["modes"] if chapter_of(e["id"])[0] in P.LINKED_PARTS]
    assert {e["id"] for e in cards} >= {"distance-factor", "shininess-zero", "phong-vs-blinn", "mach-bands"}
    linked = 0
    for e in cards:
        if e["id"] == "mesh-creases":
            assert not e["playground"] and "three scenes" in e["playground_why"], e
            continue
        assert e["playground"].startswith("?scene="), e["id"]
        page = browser.open((out / "playground.html").as_uri() + e["playground"], 1280, 900)
        page.evaluate(PG.WAIT_READY)
        assert not page.evaluate("document.getElementById('log').textContent").startswith("URL:"), e["id"]
        state = page.evaluate("shadelab.State.scene(shadelab.App.state)")
        page.close()
        toml = out / e["id"] / "worst.toml"
        if not toml.is_file():                     # a card drawn in the editor (its note says how)
            assert len(e["playground_note"]) > 20, e["id"]
            continue
        card = load_scene(str(toml))
        for f in LINK_FIELDS:
            want = getattr(card, f)
            got = state[f]
            same = [float(x) for x in got] == [float(x) for x in want] if isinstance(want, tuple) else got == want
            assert same, (e["id"], f, got, want)
        base = load_scene(card.name)
        for f in ("light_diffuse", "eye", "interpolation", "shadow"):
            if getattr(card, f) != getattr(base, f):
                assert f.replace("_", " ") in e["playground_note"], (e["id"], f, e["playground_note"])
        linked += 1
    assert entry(atlas, "distance-factor")["playground"] and "attenuation=0%2C0%2C1" in \
        entry(atlas, "distance-factor")["playground"]
    assert linked >= 9


def test_each_cards_command_reproduces_its_picture(atlas, monkeypatch, capsys):
    """The command on a card, run as written in the atlas folder, renders the method's picture:
    the same bytes, or (outline-tessellation shows a crop) an image the picture is cut from.
    Each runs through the command line's main() in this process, after the others (the console
    script is that function; test_cli and test_wheel run it as a process)."""
    import shlex

    from shadelab.cli.main import main

    out = atlas["out"]
    monkeypatch.chdir(out)
    ran = 0
    for e in atlas["json"]["modes"]:
        if not e["command"]:
            assert e["id"] == "unnormalised-normals", e["id"]        # the one drawn by a debug program
            continue
        args = shlex.split(e["command"])
        assert args[0] == "shadelab"
        status = main(args[1:])
        err = capsys.readouterr().err
        assert status == 0 and "error" not in err, (e["id"], err)
        got = read_png(out / args[args.index("-o") + 1])[..., :3]
        method = read_png(out / e["id"] / "method.png")[..., :3]
        if got.shape == method.shape:
            assert np.array_equal(got, method), e["id"]
        else:
            h, w = method.shape[:2]
            hits = [(y, x) for y in range(got.shape[0] - h + 1) for x in range(0, got.shape[1] - w + 1)
                    if np.array_equal(got[y, x, :], method[0, 0]) and np.array_equal(got[y:y + h, x:x + w], method)]
            assert hits, e["id"]
        ran += 1
    assert ran >= len(atlas["json"]["modes"]) - 1


def test_every_mode_has_its_place_in_the_lesson(atlas):
    from shadelab import atlas as A
    assert set(atlas["modes"]) <= set(A.ORDER), set(atlas["modes"]) - set(A.ORDER)
    assert len(A.ORDER) == len(set(A.ORDER))
    from shadelab.teach.mathml import mathml
    for m in A.MODES.values():
        assert m.lesson and (not m.formula or "\\" not in mathml(m.formula)), m.id    # every command known


def test_each_chart_keeps_the_metric_alone_on_its_axis(atlas):
    """The first panel holds the metric and only series in its unit; the metric is not squashed
    against them (its largest value at least a twentieth of the panel's); other units have panels
    of their own. outline-tessellation's slices and ms/frame are among those."""
    from shadelab.atlas import page
    for e in atlas["json"]["modes"]:
        units = e["units"]
        first = [e["measured"], e["predicted"] or [], e["fix_measured"] or []]
        first += [y for label, y in e["series"].items() if units.get(label, e["unit"]) == e["unit"]]
        values = [abs(v) for ys in first for v in ys if isinstance(v, (int, float))]
        if e["threshold"] is not None:
            values.append(abs(e["threshold"]))
        scale, t = page.y_scale(e["measured"], values)
        if scale == "linear":
            f = abs
        else:      # matplotlib's symlog: linear below t, one unit per decade above
            f = lambda y, t=t: abs(y) / t if abs(y) <= t else 1 + math.log10(abs(y) / t)
        top = max(map(f, values), default=0)
        measured = max((f(v) for v in e["measured"] if isinstance(v, (int, float))), default=0)
        assert measured == 0 or measured >= top / 20, (e["id"], scale, measured, top)
    o = atlas["modes"]["outline-tessellation"]
    assert o["units"]["auto: slices"] == "slices" and o["ms_per_frame"]


# ---------------------------------------------------------------------- one test per mode

def test_gouraud_highlight(atlas):
    e = entry(atlas, "gouraud-highlight")
    for t, m, p in zip(e["values"], e["measured"], e["predicted"]):
        assert m <= p + 2, (t, m, p)                        # no more than a quad's half diagonal allows
        if p > 10:
            assert m >= 0.3 * p, (t, m, p)                  # and the sweep of angles finds most of it
    assert e["measured"] == sorted(e["measured"], reverse=True)
    assert max(series(e, "flicker n = 64")) > 2            # the highlight flickers as the sphere turns


def test_mach_bands(atlas):
    e = entry(atlas, "mach-bands")
    assert all(m <= p for m, p in zip(e["measured"], e["predicted"])), e
    assert e["measured"][0] > e["threshold"] and e["measured"][0] > e["measured"][-1]


def test_phong_vs_blinn(atlas):
    e = entry(atlas, "phong-vs-blinn")
    k = dict(zip(e["values"], e["measured"]))
    assert abs(k[10] - 4.0) <= 0.3, k                     # 4n holds near the mirror direction
    assert k[120] < 3.0, k                                 # and breaks as L and V part
    local = dict(zip(e["values"], series(e, "fitted k, local viewer")))
    assert abs(local[10] - 4.0) <= 0.3, local


def test_shininess_zero(atlas):
    e = entry(atlas, "shininess-zero")
    for v, m, p in zip(e["values"], e["measured"], e["predicted"]):
        if v == "n=0 att":                                  # Mesa's (N.L)^(N.L)
            assert 0.4 * p <= m <= p, (v, m, p)
        else:
            assert m <= 1, (v, m)                           # no other convention differs
    assert max(series(e, "legacy vs gl (1/255)")) <= 1
    assert sum(series(e, "NaN pixels, numpy float")) == 0


def test_dark_side_highlight(atlas):
    e = entry(atlas, "dark-side-highlight")
    for n, m, p in zip(e["values"], e["measured"], e["predicted"]):
        assert 0.6 * p - 2 <= m <= p + 5, (n, m, p)


def test_unnormalised_normals(atlas):
    e = entry(atlas, "unnormalised-normals")
    for t, m, p in zip(e["values"], e["measured"], e["predicted"]):
        assert 0.4 * p <= m <= p, (t, m, p)


def test_screen_linear_interpolation(atlas):
    e = entry(atlas, "screen-linear-interpolation")
    assert all(m <= p for m, p in zip(e["measured"], e["predicted"])), e
    assert max(e["measured"]) > 2                            # the floor shows it; the sphere hardly
    assert max(series(e, "on the sphere (50x50)")) <= 1


def test_distance_factor(atlas):
    e = entry(atlas, "distance-factor")
    g, ph = dict(zip(e["values"], e["measured"])), dict(zip(e["values"], series(e, "Phong shading")))
    assert g[1.5] > e["threshold"] and g[1.05] > e["threshold"]
    assert all(v <= e["threshold"] for v in ph.values()), ph
    assert "0 NaN pixels" in e["notes"]


def test_outline_tessellation(atlas):
    e = entry(atlas, "outline-tessellation")
    for size, m, p, f in zip(e["values"], e["measured"], e["predicted"], e["fix_measured"]):
        assert m <= p, (size, m, p)
        assert f <= 1 / 3, (size, f)                        # auto keeps the mean within a third of a pixel
    old = series(e, "the edges-only rule (auto before), measured")
    assert old[-1] > 1 / 3 and old[-1] > e["fix_measured"][-1]       # the rule the diagonals replaced


def test_sphere_poles(atlas):
    e = entry(atlas, "sphere-poles")
    for st, m in zip(e["values"], e["measured"]):
        if st <= 16:
            assert m == 0, (st, m)                          # GLU and shadelab agree while stacks <= slices


def test_shadow_light_height(atlas):
    e = entry(atlas, "shadow-light-height")
    assert all(m <= 0.5 for m in e["measured"]), e["measured"]   # GL's clipping at w' = 0 keeps it right
    assert max(series(e, "numpy vs gl, px over 1/255")) == 0


def test_shadow_off_floor(atlas):
    e = entry(atlas, "shadow-off-floor")
    assert max(e["measured"]) > 100 and all(f == 0 for f in e["fix_measured"]), e
    for m, p in zip(e["measured"], e["predicted"]):
        assert abs(m - p) <= 0.1 * p + 30, (m, p)


def test_shadow_z_fighting(atlas):
    e = entry(atlas, "shadow-z-fighting")
    assert all(m <= p + 0.5 for m, p in zip(e["measured"], e["predicted"])), e
    assert all(f <= 0.5 for f in e["fix_measured"]), e["fix_measured"]
    assert e["measured"][0] == 0 and series(e, "16-bit depth")[0] == 0        # the chapter's 0.01: none
    assert e["measured"][-1] > 0.5                                            # no lift: the floor shows


def test_shadow_double_blend(atlas):
    e = entry(atlas, "shadow-double-blend")
    assert all(m > 10 for m in e["measured"]) and all(f == 0 for f in e["fix_measured"]), e
    ratios = [r for r in series(e, "stencil: shadowed / lit floor (x100)") if r is not None]
    assert ratios and all(abs(r - 10) <= 1 for r in ratios), ratios
    assert all(b >= a for a, b in zip(e["measured"], series(e, "16-bit depth: blended twice (%)")))


def test_shadow_below_plane(atlas):
    e = entry(atlas, "shadow-below-plane")
    m = dict(zip(e["values"], e["measured"]))
    assert m[-1.5] == 0 and m[0.7] > 1, m
    assert all(f <= 0.2 for f in e["fix_measured"]), e["fix_measured"]


def test_shadow_colour(atlas):
    e = entry(atlas, "shadow-colour")
    assert e["measured"] == e["predicted"], e


def test_rounding_ties(atlas):
    e = entry(atlas, "rounding-ties")
    for k, m, p in zip(e["values"], e["measured"], e["predicted"]):
        assert abs(m - p) <= 0.5, (k, m, p)
    assert dict(zip(e["values"], e["measured"]))[-1] == 0      # one ulp below is a tie: to even, no flip


def test_depth_precision(atlas):
    e = entry(atlas, "depth-precision")
    assert all(m <= p + 0.2 for m, p in zip(e["measured"], e["predicted"])), e
    assert e["measured"][0] == 0


def test_atlas_json_on_disk_matches(atlas):
    data = json.loads((atlas["out"] / "atlas.json").read_text())
    assert [m["id"] for m in data["modes"]] == list(atlas["modes"])
    assert Path(atlas["out"] / "index.html").read_text().count('class="card"') == len(atlas["modes"])


def test_mesh_creases(atlas):
    e = entry(atlas, "mesh-creases")
    share = dict(zip(e["values"], e["measured"]))
    prism = dict(zip(e["values"], series(e, "prism (all edges hard)")))
    cube = dict(zip(e["values"], series(e, "cube")))
    for rule in ("chapter+crease30", "angle+crease30", "area+crease30"):
        assert prism[rule] == 0 and cube[rule] == 0, (rule, prism, cube)        # every hard edge split
        assert share[rule] < share[rule.split("+")[0]], share                   # and the cylinder's rims too
    assert share["chapter"] > 30 and prism["chapter"] > 30, (share, prism)    # smoothing across hard edges
