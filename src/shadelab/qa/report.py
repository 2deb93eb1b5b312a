"""The image-test report people look at: test-output/report.html and test-output/backends.html.

report.html (after Blender's render-test report): one row per image test, failed rows first,
columns New | Reference | Diff (|new - reference| x 16) | FLIP (magma), hovering over New or
Reference swaps the two, and the figures of each comparison beside them.
backends.html: the same requests rendered by gl, legacy and numpy side by side, each with its
difference from gl. A backend that cannot render a request (legacy has no Phong shading) says
so in its cell.

Plain HTML and CSS, images by relative path, no external resources. When the page has loaded,
a small script counts the images that resolved and writes the counts onto <body> (data-loaded,
data-images, data-images-ok, data-images-broken), and the page's width against the window's
(data-scroll-width, data-window-width), so a headless browser can check them.
"""

from __future__ import annotations

import html
from pathlib import Path

BACKENDS_PAGE = "backends.html"
REPORT_PAGE = "report.html"

STYLE = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 12px; background: #fafafa; color: #222; }
h1 { font-size: 1.4em; margin: 0 0 .3em; }
p.summary { margin: .2em 0 1em; }
table { border-collapse: collapse; }
th, td { border: 1px solid #ccc; padding: 4px; vertical-align: top; background: #fff; }
th { background: #eee; text-align: left; }
tr.fail td.name { background: #fde2e2; }
tr.warn td.name { background: #fff4d6; }
tr.pass td.name { background: #e4f6e4; }
.badge { font-weight: bold; text-transform: uppercase; }
tr.fail .badge { color: #b00; } tr.warn .badge { color: #a60; } tr.pass .badge { color: #070; }
td.name { width: 150px; overflow-wrap: anywhere; }
td.name code { font-size: 11px; word-break: break-all; display: block; max-width: 150px; }
/* four 180 px images, the test and the figures columns fit a 1280 px window (test_report.py) */
img { width: 180px; height: auto; display: block; image-rendering: pixelated; background: #000; }
.swap img.b { display: none; }
.swap:hover img.a { display: none; }
.swap:hover img.b { display: block; }
.swap .caption { font-size: 11px; color: #666; }
.swap .caption .b { display: none; }
.swap:hover .caption .a { display: none; }
.swap:hover .caption .b { display: inline; }
table.figures td, table.figures th { border: none; padding: 0 4px 0 0; font-size: 11px; background: none; }
table.figures td { overflow-wrap: anywhere; }
td.figs { max-width: 290px; }
span.made { font-size: 11px; color: #666; display: block; max-width: 150px; }
td.note { color: #666; font-style: italic; max-width: 180px; }
"""

ONLOAD = """
<script>
window.addEventListener("load", function () {
  var imgs = Array.prototype.slice.call(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  var bad = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); });
  document.body.setAttribute("data-images", String(imgs.length));
  document.body.setAttribute("data-images-ok", String(ok.length));
  document.body.setAttribute("data-images-broken",
      bad.map(function (i) { return i.getAttribute("src"); }).join(" "));
  document.body.setAttribute("data-scroll-width", String(document.documentElement.scrollWidth));
  document.body.setAttribute("data-window-width", String(window.innerWidth));
  document.body.setAttribute("data-loaded", "yes");
});
</script>
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _page(title: str, body: str) -> str:
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>{_e(title)}</title>\n"
            f"<style>{STYLE}</style>{ONLOAD}</head>\n<body>\n{body}\n</body></html>\n")


def _write(path: Path, text: str) -> None:
    from shadelab.output.files import write_text
    write_text(path, text)


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)


def _img(src, cls="", alt="") -> str:
    return f'<a href="{_e(src)}"><img class="{cls}" src="{_e(src)}" alt="{_e(alt)}"></a>'


def _swap(first, second, label_first, label_second) -> str:
    """Two images in one cell; hovering shows the second in place of the first."""
    return (f'<div class="swap">{_img(first, "a", label_first)}{_img(second, "b", label_second)}'
            f'<div class="caption"><span class="a">{_e(label_first)} (hover: {_e(label_second)})</span>'
            f'<span class="b">{_e(label_second)}</span></div></div>')


def _fmt(v, spec=".5g") -> str:
    return "-" if v is None else format(v, spec)


def _figures(f: dict) -> str:
    th = f.get("thresholds") or {}
    if f.get("maxerror") is None:
        return f"<p>{_e(f.get('reason', ''))}</p>"
    w = f.get("worst_pixel") or {}
    n = f.get("npixels") or 1
    rows = [
        ("maxerror", f"{f['maxerror']:.5f} ({f['maxerror'] * 255:.1f}/255)"),
        ("worst pixel", f"({w.get('x')}, {w.get('y')}) channel {w.get('channel')}"),
        ("meanerror", _fmt(f.get("meanerror"))),
        ("rms_error", _fmt(f.get("rms_error"))),
        ("PSNR", "inf (identical)" if f.get("PSNR") is None else f"{f['PSNR']:.2f} dB"),
        ("nfail", f"{f['nfail']} ({100.0 * f['nfail'] / n:.3f}%) over {_fmt(th.get('fail'), '.4g')}"),
        ("nwarn", f"{f['nwarn']} ({100.0 * f['nwarn'] / n:.3f}%) over {_fmt(th.get('warn'), '.4g')}"),
        ("FLIP mean", _fmt(f.get("flip_mean"), ".5f")),
        ("FLIP max", _fmt(f.get("flip_max"), ".4f")),
        ("allowed", f"{_fmt(th.get('failpercent'), 'g')}% over fail; hardfail {_fmt(th.get('hardfail'), '.4g')}"),
    ]
    g = f.get("edge_groups")
    if g:
        e, o = g["edges"], g["off_edges"]
        rows += [
            ("edges", f"{g['px']} px, contrast {g['contrast'] * 255:.1f}/255: {e['npixels']} px"),
            ("differ at edges", f"{e['ndiffer']} ({e['differ_percent']:.3f}%), allowed {e['allowed_percent']:.3g}%"),
            ("outside nbhd", f"{e['nfail']} px, max {e['outside_maxerror'] * 255:.1f}/255"),
            ("off edges", f"nfail {o['nfail']}, max {o['maxerror'] * 255:.1f}/255"),
        ]
    cells = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
    return f'<table class="figures">{cells}</table>'


# ------------------------------------------------------------------------- report.html

def write_report(rows: list, outdir: Path | str, title: str = "shadelab image tests", mode: str | None = None,
                 mode_why: str | None = None, intro: tuple = (), backends_link: bool = True) -> Path:
    """rows: dicts with name, verdict (pass|warn|fail), reason, command, figures (Comparison.to_json()),
    and new, reference, diff, flip: image paths relative to outdir (diff/flip may be None).
    mode: the thresholds the run judged with (exact or portable) and why, shown under the title;
    intro: lines of text shown above the table; backends_link: link to backends.html."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    order = {"fail": 0, "warn": 1, "pass": 2}
    rows = sorted(rows, key=lambda r: (order.get(r["verdict"], 0), r["name"]))
    nfail = sum(r["verdict"] == "fail" for r in rows)
    body = [f"<h1>{_e(title)}</h1>",
            f'<p class="summary" id="summary">{len(rows)} image tests: <b>{nfail} failed</b>, '
            f'{len(rows) - nfail} passed. Failed rows first. Hover over New or Reference to swap them. '
            f'Diff is |new - reference| x 16.'
            + (f' <a href="{BACKENDS_PAGE}">Backends side by side</a>.' if backends_link else '') + '</p>',
            *([f'<p class="mode" id="mode" data-mode="{_e(mode)}"><b>{_e(mode)} mode</b>: {_e(mode_why or "")}. '
               + ("Every pixel judged against this stack's drift." if mode == "exact" else
                  "Pixels at edges judged apart: they may differ within the other image's neighbourhood, "
                  "their count bounded; every other pixel judged as in exact mode.") + "</p>"] if mode else []),
            *(f'<p class="intro">{_e(line)}</p>' for line in intro),
            "<table id=\"tests\"><tr><th>Test</th><th>New</th><th>Reference</th><th>Diff x16</th>"
            "<th>FLIP</th><th>Figures</th></tr>"]
    for r in rows:
        new_ref = _swap(r["new"], r["reference"], "new", "reference") if r.get("reference") else _img(r["new"])
        ref_new = _swap(r["reference"], r["new"], "reference", "new") if r.get("reference") else \
            '<span class="note">no reference</span>'
        diff = _img(r["diff"], alt="diff") if r.get("diff") else '<span class="note">-</span>'
        flip = _img(r["flip"], alt="FLIP") if r.get("flip") else '<span class="note">-</span>'
        body.append(
            f'<tr class="{_e(r["verdict"])}" id="row-{_e(_slug(r["name"]))}" data-name="{_e(r["name"])}" '
            f'data-verdict="{_e(r["verdict"])}"><td class="name"><b>{_e(r["name"])}</b><br>'
            f'<span class="badge">{_e(r["verdict"])}</span> {_e(r.get("reason", ""))}'
            f'<code>{_e(r.get("command", ""))}</code><span class="made">{_e(r.get("made", ""))}</span></td>'
            f"<td>{new_ref}</td><td>{ref_new}</td><td>{diff}</td><td>{flip}</td>"
            f"<td class=\"figs\">{_figures(r.get('figures') or {})}</td></tr>")
    body.append("</table>")
    path = outdir / REPORT_PAGE
    _write(path, _page(title, "\n".join(body)))
    return path


# ----------------------------------------------------------------------- backends.html

def write_backends_page(requests: list, outdir: Path | str,
                        backends: tuple[str, ...] = ("gl", "legacy", "numpy"), judge: dict | None = None) -> dict:
    """Render each request with each backend, write PNGs under outdir/backends/ and the page.
    Returns {"path", "cells": {(request, backend): figures, or {"note": why not}}}: a backend that
    refuses a request (legacy has no Phong shading) says so in its cell. judge: {request name:
    compare.Thresholds}: each cell also says whether it passes those against the first backend."""
    from shadelab.errors import UsageError
    from shadelab.names import plain_name
    from shadelab.qa import compare as C
    from shadelab.qa import pixeldiff, references

    outdir = Path(outdir)
    imgdir = outdir / "backends"
    imgdir.mkdir(parents=True, exist_ok=True)
    cells = {}
    body = ["<h1>Backends side by side</h1>",
            f'<p class="summary">The same render request through each backend; figures are against gl '
            f'(max difference in 1/255 steps, pixels that differ, FLIP mean). '
            f'<a href="{REPORT_PAGE}">Image tests</a>.</p>',
            '<table id="backends"><tr><th>Request</th>' + "".join(f"<th>{_e(b)}</th>" for b in backends) + "</tr>"]
    for req in requests:
        plain_name(req["name"], "reference request name")    # backends/NAME-BACKEND.png below
        row = [f'<tr data-name="{_e(req["name"])}"><td class="name"><b>{_e(req["name"])}</b>'
               f'<code>{_e(references.render_command(req))}</code></td>']
        base = None
        for b in backends:
            try:
                px = references.render_request(req, backend=b)
            except UsageError as e:   # a backend refusing a request (legacy: no Phong shading)
                why = " ".join(str(e).split())
                cells[(req["name"], b)] = {"note": why}
                row.append(f'<td class="note">{_e(why)}</td>')
                continue
            rel = f"backends/{req['name']}-{b}.png"
            C.write_pixels(outdir / rel, px)
            if b == backends[0]:
                base = px
            fig = {}
            if base is not None and b != backends[0]:
                d = pixeldiff.steps(base, px)
                th = (judge or {}).get(req["name"])
                c = C.compare_bufs(C.buf_from_array(base), C.buf_from_array(px), th or C.Thresholds(), flip=True)
                fig = {"max_steps": int(d.max()), "pixels_differing": int((d > 0).sum()),
                       "flip_mean": c.flip_mean}
                if th is not None:
                    fig |= {"passed": c.passed, "reason": c.reason}
                text = (f"vs {backends[0]}: max {fig['max_steps']}/255, {fig['pixels_differing']} px differ, "
                        f"FLIP mean {fig['flip_mean']:.5f}")
            else:
                text = f"{b}: the figures of the other columns are against this" if b == backends[0] else ""
            cells[(req["name"], b)] = fig
            row.append(f"<td>{_img(rel, alt=b)}<div class=\"caption\">{_e(text)}</div></td>")
        body.append("".join(row) + "</tr>")
    body.append("</table>")
    path = outdir / BACKENDS_PAGE
    _write(path, _page("shadelab backends side by side", "\n".join(body)))
    return {"path": path, "cells": cells}
