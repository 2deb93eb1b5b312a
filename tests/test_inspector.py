"""The playground's pixel inspector in a real headless Chromium: its intensity I, re-computed in
the page in float32 from the frame data the draws used (the triangle GL rasterised at the pixel,
its perspective-correct weights, light0_color of chunks/basic_lighting.glsl), equals the pixel the
page's WebGL2 render wrote (readPixels) within 1/255 under Phong shading and 2/255 under Gouraud
(from the three vertex intensities and their weights), at every sampled pixel of the three scenes;
a click on the canvas shows the numbers and draws N, L, V, H and R over the picture."""

from __future__ import annotations

import pytest

from shadelab.teach import playground as PG

pytestmark = pytest.mark.browser

TOLERANCE = {"phong": 1.0, "gouraud": 2.0}     # in 1/255 steps
MIN_PIXELS = 20

SAMPLE = """(step => { const A = shadelab.App, gl = A.renderer.gl, f = A.frame, w = f.width, h = f.height;
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  const px = new Uint8Array(w * h * 4); gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const rows = [];
  for (let y = step / 2; y < h; y += step) for (let x = step / 2; x < w; x += step) {
    const r = shadelab.Inspector.at(f, x, y);
    if (!r.hit || !r.N) continue;                       // lit surfaces only (not the shadow, not the clear colour)
    const k = ((h - 1 - y) * w + x) * 4;
    rows.push({x, y, draw: r.draw, program: r.program, I: r.I.slice(0, 3).map(v => v * 255),
               pixel: [px[k], px[k + 1], px[k + 2]], weights: r.weights,
               vertexI: r.vertexLights ? r.vertexLights.map(l => l.I.slice(0, 3)) : null});
  }
  return rows; })"""


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
@pytest.mark.parametrize("scene", ["sphere", "shadow", "specular"])
def test_the_inspectors_I_is_the_rendered_pixel(browser, page_url, scene, shading):
    page = browser.open(page_url + f"?scene={scene}&shading={shading}&axes=0&size=512x512", 1280, 900)
    page.evaluate(PG.WAIT_READY)
    rows = page.evaluate(SAMPLE + "(16)")
    page.close()
    assert len(rows) >= MIN_PIXELS, len(rows)
    assert {r["program"] for r in rows} == {shading}
    worst = max(rows, key=lambda r: max(abs(a - b) for a, b in zip(r["I"], r["pixel"])))
    err = max(abs(a - b) for a, b in zip(worst["I"], worst["pixel"]))
    draws = sorted({r["draw"] for r in rows})
    print(f"{scene} {shading}: {len(rows)} pixels on {', '.join(draws)}, max |I - pixel| {err:.3f}/255 "
          f"at ({worst['x']}, {worst['y']})")
    assert err <= TOLERANCE[shading], worst
    if shading == "gouraud":         # I is the weights' mix of the three vertex intensities
        for r in rows:
            assert abs(sum(r["weights"]) - 1) < 1e-9 and min(r["weights"]) >= 0
            mixed = [sum(w * v[c] for w, v in zip(r["weights"], r["vertexI"])) * 255 for c in range(3)]
            assert max(abs(a - b) for a, b in zip(mixed, r["I"])) < 1e-3, r
    if scene == "shadow":
        assert draws == ["floor", "sphere"]


def click(page, x, y):
    for kind in ("mousePressed", "mouseReleased"):
        page.browser.call("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left",
                                                        "clickCount": 1}, page.session)


def test_a_click_shows_the_numbers_and_the_arrows(browser, page_url):
    for shading, extra in (("phong", "N interpolated"), ("gouraud", "three vertex intensities")):
        page = browser.open(page_url + f"?scene=specular&shading={shading}&axes=0", 1280, 900)
        page.evaluate(PG.WAIT_READY)
        box = page.evaluate("(b => [b.left, b.top])(document.getElementById('canvas').getBoundingClientRect())")
        click(page, box[0] + 230.5, box[1] + 200.5)
        text = page.evaluate("document.getElementById('inspector').textContent")
        assert "pixel (230, 200)" in text and "sphere" in text, text
        for word in ("N.L =", "N.H =", "(N.H)^64", "d =", "ambient", "diffuse", "specular", extra):
            assert word in text, (word, text)
        # the arrows: something drawn on the overlay, in the colours of N, L, V, H, R
        painted = page.evaluate("""(() => { const o = document.getElementById('overlay');
          const d = o.getContext('2d').getImageData(0, 0, o.width, o.height).data; let n = 0;
          for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++; return n; })()""")
        assert painted > 200, painted
        assert not PG.console_problems(page.console())
        page.close()
