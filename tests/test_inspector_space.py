"""The pixel inspector over the lighting model's parameter space, in a real headless Chromium:
at every sampled lit pixel, the intensity I it reads out (Inspector.at: light0Color of the
playground's lighting.js, in float32) equals the pixel the page's WebGL2 render wrote
(readPixels) within 1/255 under Phong shading and 2/255 under Gouraud, for the distance factor
d = kc + kl dist + kq dist^2 with each of kc, kl, kq non-zero (5.1.3), a directional light (w = 0:
d = 1, whatever k), the local and the infinite viewer, Blinn's N.H and Phong's R.V highlight,
at several angles and light positions, on the three demos (each at its own tessellation).

One page load: each case is a Scene built in the page from a demo's data with the case's values,
its frame rendered into an offscreen target with the page's own programs and read back."""

from __future__ import annotations

import json

import pytest

from shadelab.teach import playground as PG

pytestmark = pytest.mark.browser

TOLERANCE = {"phong": 1.0, "gouraud": 2.0}     # in 1/255 steps
SIZE, STEP = 192, 16                           # a 12 x 12 grid of samples on a 192 x 192 render
MIN_PIXELS = 10

# (demo, overrides): each dimension of the space varied against the others
CASES = [
    ("specular", {"attenuation": [2.5, 0.0, 0.0], "angle": 30.0}),                        # kc alone
    ("specular", {"attenuation": [0.2, 0.15, 0.0], "light_position": [-4.0, 2.0, 3.0, 1.0]}),   # kl
    ("specular", {"attenuation": [0.1, 0.0, 0.02], "angle": -60.0}),                      # kq
    ("specular", {"attenuation": [0.3, 0.05, 0.01], "viewer": "local", "angle": 135.0}),
    ("specular", {"specular_model": "phong", "angle": 20.0, "shininess": 16.0}),
    ("specular", {"specular_model": "phong", "viewer": "local", "attenuation": [0.5, 0.0, 0.015],
                  "light_position": [3.0, 6.0, 1.0, 1.0]}),
    ("specular", {"light_position": [1.0, 1.0, 2.0, 0.0], "attenuation": [0.2, 0.3, 0.4]}),  # directional
    ("specular", {"light_position": [-1.0, 2.0, 1.0, 0.0], "viewer": "local", "specular_model": "phong",
                  "angle": 75.0, "shininess": 8.0}),
    ("specular", {"light_position": [8.0, 6.0, 10.0, 2.0], "attenuation": [0.5, 0.05, 0.0]}),    # w = 2
    ("sphere", {"attenuation": [0.4, 0.0, 0.03], "angle": 45.0}),
    ("sphere", {"viewer": "local", "light_position": [0.0, 6.0, 4.0, 1.0], "attenuation": [0.6, 0.1, 0.0]}),
    ("shadow", {"attenuation": [0.2, 0.0, 0.02], "angle": 10.0}),
    ("shadow", {"light_position": [2.0, 4.0, 1.0, 1.0], "viewer": "local", "attenuation": [1.0, 0.1, 0.01]}),
]

MEASURE = """((cases, size, step) => { const A = shadelab.App, r = A.renderer, gl = r.gl, out = [];
  for (const [name, over, shading] of cases) {
    const s = Object.assign({}, DATA.scenes[name], {width: size, height: size, axes: false, marker: false,
                                                    shading}, over);
    const frame = buildFrame(s);
    r.render(frame, "plain", r.target(size, size));
    const px = r.read(frame), rows = [];
    for (let y = step / 2; y < size; y += step) for (let x = step / 2; x < size; x += step) {
      const at = shadelab.Inspector.at(frame, x, y);
      if (!at.hit || !at.N) continue;                  // lit surfaces only
      const k = (y * size + x) * 4;
      rows.push({x, y, draw: at.draw, program: at.program, d: at.d,
                 err: Math.max(...[0, 1, 2].map(c => Math.abs(at.I[c] * 255 - px[k + c])))});
    }
    out.push(rows);
  }
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return out; })"""


@pytest.fixture(scope="module")
def measured(browser, page_url):
    """{(case index, shading): the sampled rows} for every case under both shadings."""
    runs = [(name, over, shading) for shading in ("phong", "gouraud") for name, over in CASES]
    page = browser.open(page_url + "?scene=specular&axes=0", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    rows = page.evaluate(f"{MEASURE}({json.dumps(runs)}, {SIZE}, {STEP})")
    assert not PG.console_problems(page.console())
    page.close()
    return {(i % len(CASES), shading): r for i, ((_, _, shading), r) in enumerate(zip(runs, rows))}


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
def test_the_inspector_reads_the_rendered_pixel_over_the_parameter_space(measured, shading):
    worst = []
    for i, (name, over) in enumerate(CASES):
        rows = measured[(i, shading)]
        assert len(rows) >= MIN_PIXELS, (name, over, len(rows))
        assert {r["program"] for r in rows} == {shading}
        w = max(rows, key=lambda r: r["err"])
        print(f"{shading} {name} {over}: {len(rows)} pixels, max |I - pixel| {w['err']:.3f}/255 "
              f"at ({w['x']}, {w['y']})")
        if w["err"] > TOLERANCE[shading]:
            worst.append((name, over, w))
    assert not worst, worst


def test_the_cases_reach_the_distance_factor(measured):
    """The space is really visited: d differs from 1 where k does, and is 1 for a directional light."""
    for i, (name, over) in enumerate(CASES):
        ds = {round(r["d"], 6) for r in measured[(i, "phong")] if r["draw"] == "sphere"}
        k = over.get("attenuation", [1.0, 0.0, 0.0])
        directional = over.get("light_position", [1.0])[-1] == 0.0
        if directional or k == [1.0, 0.0, 0.0]:
            assert ds == {1.0}, (name, over, ds)
        elif k[1:] == [0.0, 0.0]:
            assert ds == {k[0]}, (name, over, ds)
        else:                                 # d grows with the distance to the light
            assert 1.0 not in ds and len(ds) > 1, (name, over, ds)


def test_no_highlight_where_N_L_is_zero(browser, page_url):
    """basic_lighting.glsl's rule, which the read-out follows: no highlight unless N.L > 0, even
    where N.H or R.V is positive (N perpendicular to a directional light, the viewer between)."""
    page = browser.open(page_url + "?scene=specular&axes=0", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    out = page.evaluate("""(() => {
      const f = shadelab.App.frame, draw = f.draws.find(d => d.name === "sphere");
      const u = Object.assign(uniformValues(f, draw, "plain"), {"light0.position": Float32Array.from([1, 0, 0, 0])});
      return [0, 1].map(model => { const r = light0Color(Object.assign({}, u, {specular_model: model}),
                                                         [0, 0, -5], [0, 0, 1]);
                                   return [r.NdotL, r.cosine, r.highlight, r.specular]; }); })()""")
    page.close()
    for NdotL, cosine, highlight, specular in out:
        assert NdotL == 0 and highlight == 0 and specular == [0, 0, 0], (NdotL, cosine, highlight)
    assert out[0][1] > 0                        # Blinn's N.H is positive there: only the N.L rule holds it
