"""The playground's controls against `shadelab render`, in a real headless Chromium: the distance
factor's kc, kl, kq (5.1.3) set the picture as --attenuation does; the "same picture" line lists only
the flags that change the picture (shadelab render's own rule, request.warnings.flag_findings), so
that, run through the command line, it warns of no flag and renders the page's picture."""

from __future__ import annotations

import base64
import shlex

import pytest

from shadelab.request.warnings import marker_in_view
from shadelab.scene import load_scene, with_overrides
from shadelab.teach import playground as PG
from shadelab.teach.browser import png_pixels

from helpers import read_png

pytestmark = pytest.mark.browser

CANVAS_PNG = "document.getElementById('canvas').toDataURL('image/png').split(',')[1]"


def open_ready(browser, url, w=1280, h=1000):
    page = browser.open(url, w, h)
    page.evaluate(PG.WAIT_READY)
    return page


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_the_distance_factor_draws_the_picture_shadelab_render_draws(browser, page_url, shading):
    """k != (1, 0, 0) with the light near the sphere, so that dist matters: the canvas against
    `shadelab render --attenuation` at the playground's bar; and k dims the picture (so the
    uniform reaches the page's programs)."""
    k = (0.2, 0.15, 0.06)
    scene = with_overrides(load_scene("sphere"), width=256, height=256, shading=shading, axes=False, marker=False,
                           light_position=(1.5, 2.0, 2.5, 1.0), attenuation=k)
    r = PG.agreement_with_render(page_url, scene, browser)
    print(f"sphere {shading} k={k}: within 1/255 {r['within1']:.4%}, within 2/255 {r['within2']:.4%}, "
          f"max {r['max_diff']}/255")
    assert r["within2"] >= PG.BAR["within2"], r
    assert not r["console"], r["console"]
    near, _ = PG.canvas_pixels(page_url, scene, browser)
    plain, _ = PG.canvas_pixels(page_url, with_overrides(scene, attenuation=(1.0, 0.0, 0.0)), browser)
    assert near[..., 0].astype(int).sum() != plain[..., 0].astype(int).sum()


def test_the_url_sets_kc_kl_kq_and_refuses_a_bad_one(browser, page_url):
    page = open_ready(browser, page_url + "?scene=sphere&light=1,2,2&attenuation=0.5,0.25,0.125")
    got = page.evaluate("""(() => { const v = id => document.getElementById(id).value;
        return {k: [v('kc'), v('kl'), v('kq')], frame: Array.from(shadelab.App.frame.light.k),
                readout: document.getElementById('k-value').textContent,
                command: document.getElementById('command').textContent, url: location.search}; })()""")
    assert got["k"] == ["0.5", "0.25", "0.125"] and got["frame"] == [0.5, 0.25, 0.125]
    assert "dist = 3.00" in got["readout"] and "d = 2.38" in got["readout"], got["readout"]   # 0.5 + 0.75 + 1.125
    assert got["command"] == "shadelab render sphere --light 1,2,2,1 --attenuation 0.5,0.25,0.125"
    assert "attenuation=0.5%2C0.25%2C0.125" in got["url"]
    # a directional light has no distance: the controls are off and say why
    off = page.evaluate("""(() => { const w = document.getElementById('light-w'); w.value = '0';
        w.dispatchEvent(new Event('change'));
        return {disabled: document.getElementById('kq').disabled,
                why: document.getElementById('kq-label').title}; })()""")
    assert off["disabled"] and "directional" in off["why"]
    # a value the command line refuses is not taken: the input is marked, the picture kept
    kept = page.evaluate("""(() => { const w = document.getElementById('light-w'); w.value = '1';
        w.dispatchEvent(new Event('change'));
        const kc = document.getElementById('kc'); kc.value = '-1'; kc.dispatchEvent(new Event('input'));
        return {valid: kc.checkValidity(), k: shadelab.App.state.k}; })()""")
    assert kept == {"valid": False, "k": [0.5, 0.25, 0.125]}
    assert not PG.console_problems(page.console())
    page.close()
    for bad in ("-1,0,0", "0,0,0", "1,0", "1,0,x"):
        p = open_ready(browser, page_url + f"?scene=sphere&attenuation={bad}")
        assert p.evaluate("document.getElementById('log').textContent").startswith(f"URL: attenuation={bad}")
        p.close()


def test_the_marker_rule_is_shadelab_renders(browser, page_url):
    """frame.js markerInView, which the line uses, answers as request.warnings.marker_in_view, on
    the light in view, behind the camera, beside the view and past the far plane."""
    page = open_ready(browser, page_url + "?scene=sphere&size=128x128&bare=1", 128, 128)
    answers = set()
    for scene_name, light, angle in [("sphere", (5, 5, 5, 1), 0), ("sphere", (2, 2, 2, 1), 0),
                                     ("sphere", (6, 5, 12, 1), 0),
                                     ("sphere", (-20, 0, 0, 1), 0), ("sphere", (3, 2.5, 60, 1), 0),
                                     ("shadow", (0.5, 3, 0.5, 1), 75), ("specular", (9, -9, 3, 1), 200),
                                     ("sphere", (0, 0, 300, 1), 0)]:
        scene = with_overrides(load_scene(scene_name), light_position=light, angle=float(angle))
        js = page.evaluate(f"""(() => {{ const st = shadelab.State.fromURL({PG.query(scene)!r});
            return markerInView(shadelab.State.scene(st)); }})()""")
        assert js == marker_in_view(scene), (scene_name, light, angle)
        answers.add(js)
    assert answers == {True, False}
    page.close()


# the states the line is run for: (query, a warning the command may print about the picture itself)
STATES = [
    ("scene=sphere&size=256x256&axes=0", None),                      # the line that warned of three flags
    ("scene=sphere&size=256x256&axes=0&brillo=40&especular=0&specular_model=phong", None),
    ("scene=sphere&size=256x256&axes=0&marker=0&light=6,5,12", None),  # the marker was off the screen
    ("scene=sphere&size=256x256&axes=0&light=1.5,2,2.5&attenuation=0.2,0.15,0.06&shading=phong", None),
    ("scene=shadow&size=256x256&axes=0&lighting=0&light=2,7,1&attenuation=1,0.5,0&shading=flat", None),
    ("scene=shadow&size=256x256&axes=0&marker=0&angle=30", None),
    ("scene=sphere&size=256x256&axes=0&light=3,4,5,0&attenuation=1,0.5,0", None),   # a directional light
    ("scene=specular&size=256x256&axes=0&especular=0&brillo=17&specular_model=phong&shading=phong", None),
    ("scene=specular&size=256x256&axes=0&marker=0&brillo=20", "gouraud-highlight"),
]


@pytest.mark.parametrize("query,picture_warning", STATES)
def test_the_same_picture_line_warns_of_no_flag_and_renders_the_pages_picture(
        browser, page_url, tmp_path, capsys, query, picture_warning):
    """The line, run through the command line as it stands (plus -o), prints no flag-ignored
    warning (`shadelab: warning:` at all, but for a warning about the picture itself where the state
    asks for one), and its picture is the page's canvas at the playground's bar."""
    from shadelab.cli.main import main
    from shadelab.qa.check import agreement

    page = open_ready(browser, page_url + "?" + query)
    command = page.evaluate("document.getElementById('command').textContent")
    shot = png_pixels(base64.b64decode(page.evaluate(CANVAS_PNG)))[..., :3]
    assert not PG.console_problems(page.console())
    page.close()
    args = shlex.split(command)
    assert args[:2] == ["shadelab", "render"] and "--no-axes" in args
    capsys.readouterr()
    assert main([*args[1:], "-o", str(tmp_path / "line.png")]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if line.startswith("shadelab: warning:")]
    assert [w.split(":")[2].strip() for w in warnings] == ([picture_warning] if picture_warning else []), \
        (command, warnings)
    rendered = read_png(tmp_path / "line.png")[..., :3]
    a = agreement(shot, rendered)
    print(f"{command}: within 2/255 {a['within2']:.4%}, max {a['max_diff']}/255")
    assert a["within2"] >= PG.BAR["within2"], (command, a)


def test_the_line_says_when_the_editors_edits_are_not_in_it(browser, page_url):
    page = open_ready(browser, page_url + "?scene=sphere&size=128x128")
    page.evaluate("localStorage.clear()")
    note = "document.getElementById('command-note').textContent"
    assert page.evaluate(note) == ""
    page.evaluate("""(() => { const $ = id => document.getElementById(id);
        $('chunk').value = 'chunks/lambert.glsl'; $('chunk').dispatchEvent(new Event('change'));
        $('editor').value = $('editor').value.replace('max(dot(N, L), 0.0)', '0.5 * max(dot(N, L), 0.0)');
        $('compile').click(); return 1; })()""")
    assert "not your edits" in page.evaluate(note)
    page.evaluate("(() => { document.getElementById('reset').click(); return 1; })()")
    assert page.evaluate(note) == ""
    page.evaluate("localStorage.clear()")
    page.close()
