"""The student's pages in a real headless Chromium (Debian's chromium, WebGL2 through ANGLE on
SwiftShader), one browser for the whole module: the docs page lays out its MathML; the playground
compiles and links every program in both profiles as GLSL ES 3.00 with no console errors, splices
glsl/ by the same include rule as shaders.py, builds gluSphere and the matrices bit for bit as
geometry.py and glmath.py do, lets the URL set every control, maps its editor's compile errors to
chunk lines, and its canvas matches `shadelab render` of the same request (at least 99.5% of pixels
within 2/255, axes and marker off; the drift is recorded in reference_images/manifest.json under
"playground_drift" by `shadelab playground --measure --record`). Its controls: a compile error shows once, above
the canvas, with its line marked; edits survive a reload and compile as you type; the chunk menu lists
chunks/ (the rest behind "show all"); the specular controls are off where the demo has no specular
material; a slider redraws the canvas alone at 512 x 512, the views deferred (timed against
the 33 ms goal, the figure printed)."""

from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest

from shadelab import shaders
from shadelab.frame import build_frame
from shadelab.maths import geometry
from shadelab.scene import load_scene, with_overrides
from shadelab.teach import playground as PG


def problems(console):
    return PG.console_problems(console)


def open_ready(browser, url, w=1280, h=1000):
    page = browser.open(url, w, h)
    page.evaluate(PG.WAIT_READY)
    return page


@pytest.mark.browser
def test_docs_page_lays_out_its_mathml(browser, tmp_path):
    from shadelab.cli.main import main
    from shadelab.teach import explain
    assert main(["docs", "-o", str(tmp_path)]) == 0
    page = browser.open((tmp_path / explain.DOCS_PAGE).as_uri(), 1400, 1000)
    attrs = page.evaluate("Object.assign({}, document.body.dataset)")
    n = len(explain.EQUATIONS)
    assert attrs["loaded"] == "yes" and int(attrs["equations"]) == n
    assert int(attrs["math"]) == n and int(attrs["mathLaidOut"]) == n, attrs
    assert int(attrs["fractions"]) > 0 and attrs["fractionsStacked"] == attrs["fractions"], attrs
    assert not problems(page.console())
    page.close()


@pytest.mark.browser
def test_every_program_compiles_and_links_in_webgl2(browser, page_url):
    page = open_ready(browser, page_url + "?scene=shadow&size=128x128")
    results = page.evaluate("shadelab.compileAll()")
    assert len(results) == 2 * len(shaders.PROGRAMS)
    assert all(r["ok"] for r in results), [r for r in results if not r["ok"]]
    assert page.evaluate("document.getElementById('log').textContent").startswith(
        f"compiled {len(shaders.PROGRAMS)} programs")
    assert page.evaluate("document.getElementById('canvas').getContext('webgl2').getContextAttributes()") == {
        **page.evaluate("document.getElementById('canvas').getContext('webgl2').getContextAttributes()"),
        "antialias": False, "preserveDrawingBuffer": True}
    assert not problems(page.console()), page.console()
    page.close()


@pytest.mark.browser
def test_the_page_splices_glsl_by_the_same_include_rule(browser, page_url):
    page = open_ready(browser, page_url + "?bare=1&size=8x8", 8, 8)
    for profile in shaders.PROFILES:
        for program, (vert, frag) in shaders.PROGRAMS.items():
            py = shaders.program_shaders(program, "es300", profile)
            for stage, name, shader in zip(shaders.STAGES, (vert, frag), py):
                js = page.evaluate(f"shadelab.assemble({json.dumps(name)}, {json.dumps(stage)}, 'es300', "
                                   f"{json.dumps(profile)}, {{}})")
                assert js["text"] == shader.text, (program, stage, profile)
                assert [tuple(o) for o in js["origins"]] == list(shader.origins)
    page.close()


def test_the_glsl_files_are_inlined_verbatim_and_nothing_is_fetched():
    html = PG.build_html()
    for path, text in PG.glsl_files().items():
        assert f'data-path="{path}">{text}</script>' in html, path
    assert not re.search(r'(src|href)\s*=\s*"(?!#)', html), "the page loads nothing from elsewhere"
    assert not re.search(r"\b(fetch|XMLHttpRequest|import\s*\()", html)


def test_the_page_script_is_every_js_file_once_in_the_order_of_js_files():
    """The script is the files of teach/playground/ joined in playground.JS_FILES' order: a new file
    left out of the list, or one listed twice, fails here before a page misses it."""
    assert sorted(PG.JS_FILES) == sorted(p.name for p in PG.ASSETS.glob("*.js"))
    assert len(set(PG.JS_FILES)) == len(PG.JS_FILES)
    html = PG.build_html()
    at = [html.index((PG.ASSETS / name).read_text()) for name in PG.JS_FILES]
    assert at == sorted(at) and html.count('"use strict";') == 1


SPHERES = ((1.0, 50, 50), (2.5, 50, 50), (0.1, 50, 50), (1.0, 7, 5), (1.0, 5, 9))
FRAME_JS = """(q => { const st = shadelab.State.fromURL(q); const f = shadelab.buildFrame(shadelab.State.scene(st));
  return f.draws.map(d => ({name: d.name, program: d.program, space: d.light_space, mvp: Array.from(d.mvp),
    mv: Array.from(d.modelview), nm: d.normal_matrix && Array.from(d.normal_matrix),
    position: Array.from(d.light0.position), L: Array.from(d.light0.L), H: Array.from(d.light0.H),
    cn: d.current_normal && Array.from(d.current_normal), P: Array.from(d.mesh.positions),
    T: Array.from(d.mesh.indices)})); })"""


@pytest.mark.browser
def test_gluSphere_and_the_matrices_equal_pythons_bit_for_bit(browser, page_url):
    page = open_ready(browser, page_url + "?bare=1&size=8x8", 8, 8)
    for r, sl, st in SPHERES:
        js = page.evaluate("(m => ({P: Array.from(m.positions), N: Array.from(m.normals), "
                           f"T: Array.from(m.indices)}}))(shadelab.gluSphere({r}, {sl}, {st}))")
        m = geometry.glu_sphere(r, sl, st)
        assert np.array_equal(np.float32(js["P"]).reshape(-1, 3), m.positions), (r, sl, st)
        assert np.array_equal(np.float32(js["N"]).reshape(-1, 3), m.normals), (r, sl, st)
        assert np.array_equal(np.uint32(js["T"]).reshape(-1, 3), m.indices), (r, sl, st)
    cases = [("shadow", {"angle": 30.0}), ("specular", {"light_position": (1.0, 2.0, 3.0, 0.0)}),
             ("sphere", {"angle": 123.4, "light_position": (-3.0, 4.0, 5.0, 1.0)}),
             ("shadow", {"shading": "flat", "angle": 77.0, "width": 300, "height": 200}),
             ("specular", {"slices": 7, "stacks": 5, "specular_model": "phong"})]
    for name, ov in cases:
        scene = with_overrides(load_scene(name), **ov)
        js = page.evaluate(FRAME_JS + f"({json.dumps(PG.query(scene))})")
        frame = build_frame(scene)
        assert [d["name"] for d in js] == [d.name for d in frame.draws]
        for j, d in zip(js, frame.draws):
            assert (j["program"], j["space"]) == (d.program, d.light_space), (name, d.name)
            pairs = {"mvp": d.mvp, "mv": d.modelview, "position": d.light0.position, "L": d.light0.L,
                     "H": d.light0.H, "P": d.mesh.positions, "T": d.mesh.indices}
            if d.normal_matrix is not None:
                pairs["nm"] = d.normal_matrix
            if d.current_normal is not None:
                pairs["cn"] = d.current_normal
            for k, expected in pairs.items():
                got = np.asarray(j[k], np.asarray(expected).dtype).ravel()
                assert np.array_equal(got, np.asarray(expected).ravel()), (name, d.name, k)
    page.close()


@pytest.mark.browser
def test_the_url_sets_every_control(browser, page_url):
    q = ("?scene=specular&size=320x240&shading=flat&specular_model=phong&light=-2,3.5,4,0&brillo=17&especular=0"
         "&lighting=1&angle=42&tessellation=20x10&axes=0&marker=1&profile=exact")
    page = open_ready(browser, page_url + q)
    values = page.evaluate("""(() => { const v = id => { const e = document.getElementById(id);
        return e.type === 'checkbox' ? e.checked : e.value; };
      return {scene: v('scene'), size: v('size'), shading: v('shading'), model: v('specular-model'),
        x: v('light-x'), y: v('light-y'), z: v('light-z'), w: v('light-w'), brillo: v('brillo'),
        especular: v('especular'), lighting: v('lighting'), angle: v('angle'), tessellation: v('tessellation'),
        axes: v('axes'), marker: v('marker'), profile: v('profile'),
        command: document.getElementById('command').textContent,
        canvas: [document.getElementById('canvas').width, document.getElementById('canvas').height]}; })()""")
    assert values == {"scene": "specular", "size": "320x240", "shading": "flat", "model": "phong", "x": "-2",
                      "y": "3.5", "z": "4", "w": "0", "brillo": "17", "especular": False, "lighting": True,
                      "angle": "42", "tessellation": "20x10", "axes": False, "marker": True, "profile": "exact",
                      "command": values["command"], "canvas": [320, 240]}
    # (with the specular term off its model and shininess change nothing: the line leaves them out)
    assert values["command"] == ("shadelab render specular --size 320x240 --shading flat --light -2,3.5,4,0 "
                                 "--no-specular --angle 42 --tessellation 20x10 --no-axes")
    assert page.evaluate("location.search").startswith("?scene=specular&size=320x240&shading=flat")
    page.close()
    bad = open_ready(browser, page_url + "?scene=teapot")
    assert bad.evaluate("document.getElementById('log').textContent").startswith("URL: scene=teapot")
    bad.close()


@pytest.mark.browser
def test_the_editor_maps_compile_errors_to_chunk_lines(browser, page_url):
    page = open_ready(browser, page_url + "?scene=sphere&size=128x128")
    log = page.evaluate("""(() => { const $ = id => document.getElementById(id);
      $('chunk').value = 'chunks/lambert.glsl'; $('chunk').dispatchEvent(new Event('change'));
      $('editor').value = $('editor').value.replace('max(dot(N, L), 0.0)', 'max(dot(N, L), zero)');
      $('compile').click(); return $('log').textContent; })()""")
    assert "chunks/lambert.glsl (edited):4" in log, log
    log = page.evaluate("""(() => { const $ = id => document.getElementById(id);
      $('editor').value = $('editor').value.replace('max(dot(N, L), zero)', 'max(dot(N, L), 0.0)');
      $('compile').click();
      return $('log').textContent; })()""")
    assert log.startswith(f"compiled {len(shaders.PROGRAMS)} programs"), log
    assert not problems(page.console()), page.console()
    page.close()


AGREEMENT = [(s, sh) for s in ("sphere", "shadow", "specular") for sh in ("gouraud", "phong")]


@pytest.mark.browser
@pytest.mark.parametrize("profile", ["plain", "exact"])
def test_the_canvas_matches_shadelab_render(browser, page_url, profile):
    for name, shading in AGREEMENT if profile == "plain" else AGREEMENT[3:4]:
        scene = with_overrides(load_scene(name), width=256, height=256, shading=shading, axes=False, marker=False)
        r = PG.agreement_with_render(page_url, scene, browser, profile)
        print(f"{name} {shading} [{profile}]: within 1/255 {r['within1']:.4%}, within 2/255 {r['within2']:.4%}, "
              f"max {r['max_diff']}/255")
        assert r["within2"] >= PG.BAR["within2"], (name, shading, r)
        assert not r["console"], r["console"]


def test_the_recorded_drift_is_what_measure_measures_now():
    """reference_images/manifest.json's playground_drift is a run of `shadelab playground
    --measure` over today's PG.DRIFT_REQUESTS (each in both profiles, in order), every row within
    the bar with no console error, and its summary the figures of its rows."""
    from shadelab.qa import manifest as MF
    drift = MF.load_manifest().get(PG.MANIFEST_KEY)
    assert drift, "shadelab playground --measure --record records it"
    rows = drift["requests"]
    assert [(r["command"].split()[2], r["profile"]) for r in rows] == \
        [(name, profile) for name, _ in PG.DRIFT_REQUESTS for profile in ("plain", "exact")], \
        "PG.DRIFT_REQUESTS changed: run shadelab playground --measure --record"
    from shadelab.qa.references import _cli_flags
    asked = [ov for _, ov in PG.DRIFT_REQUESTS for _ in ("plain", "exact")]
    assert all(f" {' '.join(_cli_flags(ov))} " in r["command"] for r, ov in zip(rows, asked))
    assert all(r["within2"] >= PG.BAR["within2"] and not r["console"] for r in rows), \
        [r["command"] for r in rows if r["within2"] < PG.BAR["within2"] or r["console"]]
    assert drift["min_within2"] == min(r["within2"] for r in rows)
    assert drift["min_within1"] == min(r["within1"] for r in rows)
    assert drift["max_steps"] == max(r["max_diff"] for r in rows)


SLIDER_BAR_MS = 33.0    # a slider's redraw at 512 x 512 in headless Chromium (SwiftShader)
SLIDER_MOVES = """(async (id, moves) => { const A = shadelab.App, gl = A.renderer.gl, el = document.getElementById(id);
  const lo = Number(el.min), hi = Number(el.max), out = [], pairs = [], px = new Uint8Array(4);
  // a one-pixel read waits until SwiftShader has drawn the whole frame (gl.finish alone may not)
  const drawn = () => {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); };
  for (let k = 0; k < moves; k++) {
    await new Promise(r => requestAnimationFrame(r));
    let t = performance.now();
    el.value = String(lo + (hi - lo) * ((k * 7) % moves) / moves);
    el.dispatchEvent(new Event('input'));
    drawn();
    out.push({ms: performance.now() - t, frame: A.timing.frame, submit: A.timing.render});
    if (k >= 3 && k % 3 === 0) {      // beside this move, on the same loaded machine: the canvas and the views
      await new Promise(r => requestAnimationFrame(r));
      t = performance.now(); A.draw(true); drawn();
      pairs.push([out[k].ms, performance.now() - t]);
    }
  }
  const views = [];
  for (let k = 0; k < 5; k++) {
    const t = performance.now(); A.views(); drawn();
    views.push(performance.now() - t);
  }
  const mid = a => a.slice().sort((x, y) => x - y)[a.length >> 1];
  return {moves: out, pairs, views: mid(views), both: mid(pairs.map(p => p[1]))}; })"""


@pytest.mark.browser
@pytest.mark.parametrize("query,slider", [("scene=sphere", "light-x"), ("scene=shadow", "angle"),
                                          ("scene=specular&shading=phong", "brillo")])
def test_a_slider_redraws_the_canvas_alone_timed_at_512(browser, page_url, query, slider):
    page = open_ready(browser, page_url + f"?{query}&size=512x512", 1280, 900)
    r = page.evaluate(SLIDER_MOVES + f"({json.dumps(slider)}, 43)")
    page.close()
    ms = sorted(m["ms"] for m in r["moves"][3:])          # three moves to warm SwiftShader's shader cache
    median, p90 = ms[len(ms) // 2], ms[int(len(ms) * 0.9)]
    js = max(m["frame"] + m["submit"] for m in r["moves"][3:])
    print(f"{query} {slider}: redraw median {median:.1f} ms, 90th percentile {p90:.1f} ms, max {ms[-1]:.1f} ms "
          f"(JavaScript: the frame and the draw calls at most {js:.1f} ms; the rest is SwiftShader drawing); "
          f"the views (two more renders, read back, |difference|), deferred until the slider rests: "
          f"{r['views']:.1f} ms; the canvas and the views at once: {r['both']:.1f} ms; this machine's load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"goal: a median redraw within {SLIDER_BAR_MS:.0f} ms: {'met' if median <= SLIDER_BAR_MS else 'missed'}")
    # A timed bar alone goes red with the machine's other work; what a run can show whatever the
    # load is the ratio: a move redraws the canvas alone, cheaper than the canvas and the views
    # that it defers, each pair timed one after the other in the same page (a move that drew the
    # views too would be about 1).
    ratios = sorted(move / both for move, both in r["pairs"])
    print(f"a move over the canvas and the views beside it: median {ratios[len(ratios) // 2]:.2f} "
          f"({len(ratios)} pairs)")
    assert ratios[len(ratios) // 2] < 0.8, r["pairs"]


@pytest.mark.browser
def test_a_compile_error_shows_once_above_the_canvas_with_its_line_marked(browser, page_url):
    page = open_ready(browser, page_url + "?scene=sphere", 1280, 1000)
    r = page.evaluate("""(() => { const $ = id => document.getElementById(id);
      const before = $('canvas').getBoundingClientRect().top;
      $('chunk').value = 'chunks/basic_lighting.glsl'; $('chunk').dispatchEvent(new Event('change'));
      $('editor').value = $('editor').value.replace('return clamp(vec4(I, Kd.a), 0.0, 1.0);',
                                                    'return clamp(vec4(I, Kd.a), 0.0, 1.0)');
      $('compile').click();
      const b = $('banner').getBoundingClientRect(), c = $('canvas').getBoundingClientRect();
      return {rows: [...$('banner').querySelectorAll('.error')].map(e => e.textContent),
              log: $('log').textContent.split('\\n'), banner: [b.top, b.bottom], canvas: c.top, before,
              marked: [...$('gutter').querySelectorAll('.err')].map(s => Number(s.textContent)),
              stale: $('picture').classList.contains('stale')}; })()""")
    lines = (shaders.glsl_dir() / "chunks/basic_lighting.glsl").read_text().splitlines()
    semicolon = next(k for k, x in enumerate(lines, 1) if x.strip().startswith("return clamp("))
    assert len(r["rows"]) == 1 and len(r["log"]) == 1, r          # one missing ';': one line, not one per stage
    assert r["rows"][0].startswith("chunks/basic_lighting.glsl:")
    assert f"line {semicolon} ends without ';'" in r["rows"][0]
    assert semicolon in r["marked"], r
    assert 0 <= r["banner"][0] and r["banner"][1] <= r["canvas"] < 1000, r     # above the picture, in the window
    assert r["stale"]
    page.evaluate("(() => { document.getElementById('reset').click(); return 1; })()")
    assert page.evaluate("document.getElementById('banner').hidden")
    page.close()


@pytest.mark.browser
def test_the_editor_keeps_edits_over_a_reload_and_compiles_as_you_type(browser, page_url):
    page = open_ready(browser, page_url + "?scene=sphere&size=64x64")
    page.evaluate("""new Promise(ok => { const $ = id => document.getElementById(id); localStorage.clear();
      $('chunk').value = 'chunks/ambient.glsl'; $('chunk').dispatchEvent(new Event('change'));
      $('editor').value = $('editor').value.replace('return Ka * Ia;', 'return 0.5 * Ka * Ia;');
      $('editor').dispatchEvent(new Event('input'));
      setTimeout(() => ok(1), 1000); })""")
    assert page.evaluate("'chunks/ambient.glsl' in shadelab.App.overrides")          # compiled with no click
    page.close()
    again = open_ready(browser, page_url + "?scene=sphere&size=64x64")
    assert "0.5 * Ka * Ia" in again.evaluate("shadelab.App.overrides['chunks/ambient.glsl'] || ''")
    bare = open_ready(browser, page_url + "?scene=sphere&size=64x64&bare=1", 64, 64)
    assert bare.evaluate("Object.keys(shadelab.App.overrides).length") == 0     # a render request: no edits
    bare.close()
    again.evaluate("""(() => { const $ = id => document.getElementById(id);
      $('chunk').value = 'chunks/ambient.glsl'; $('chunk').dispatchEvent(new Event('change'));
      $('reset').click(); return 1; })()""")
    assert again.evaluate("localStorage.getItem('shadelab-playground:edits')") == "{}"
    again.close()


@pytest.mark.browser
def test_the_chunk_menu_lists_what_a_student_reads_and_the_rest_behind_show_all(browser, page_url):
    page = open_ready(browser, page_url + "?scene=specular&size=64x64")
    short = page.evaluate("[...document.getElementById('chunk').options].map(o => o.value)")
    page.evaluate("(() => { const a = document.getElementById('show-all'); a.checked = true; "
                  "a.dispatchEvent(new Event('change')); return 1; })()")
    full = page.evaluate("[...document.getElementById('chunk').options].map(o => o.value)")
    page.close()
    assert short == sorted(p for p in PG.glsl_files() if p.startswith("chunks/")), short
    assert not any(p.startswith(("harness/", "preludes/", "exact/", "es300/")) for p in short)
    assert sorted(full) == sorted(PG.glsl_files())


@pytest.mark.browser
def test_the_specular_controls_are_off_where_the_demo_has_no_specular_material(browser, page_url):
    for name in ("sphere", "shadow", "specular"):
        page = open_ready(browser, page_url + f"?scene={name}&size=64x64")
        r = page.evaluate("""['brillo', 'especular', 'specular-model'].map(id => [document.getElementById(id).disabled,
                              document.getElementById(id + '-label').title])""")
        page.close()
        none = not any(load_scene(name).material_specular[:3])
        assert all(d == none for d, _ in r), (name, r)
        assert all(("no specular material" in t) == none for _, t in r), (name, r)
