"""The image-test report people look at: test-output/report.html and test-output/backends.html.

report.html (after Blender's render-test report): one row per image test, failed rows first
(largest difference first), columns New | Reference | Diff (|new - reference| x 16) | FLIP
(magma), hovering over New or Reference swaps the two, and the figures of each comparison beside
them. Above the table, the failing rows grouped by what they share (a row's `tags`: its scene,
shading, a flag, the program or file that renders it; after Skia Gold's grouped view), largest
group first, and a "failed only" switch (CSS, no script) that hides the rest.
backends.html: the same requests rendered by gl, legacy and numpy side by side, each with its
difference from gl. A backend that cannot render a request (legacy has no Phong shading) says
so in its cell.

Plain HTML and CSS from the templates report.html and backends.html (shadelab.templates), images
by relative path, no external resources. When the page has loaded, a small script counts the
images that resolved and writes the counts onto <body> (data-loaded, data-images, data-images-ok,
data-images-broken), and the page's width against the window's (data-scroll-width,
data-window-width), so a headless browser can check them.
"""

from __future__ import annotations

from pathlib import Path

from shadelab import templates
from shadelab.errors import UsageError
from shadelab.names import plain_name
from shadelab.output import files
from shadelab.qa import compare as C
from shadelab.qa import pixeldiff, references

BACKENDS_PAGE = "backends.html"
REPORT_PAGE = "report.html"


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)


def _fmt(v, spec=".5g") -> str:
    return "-" if v is None else format(v, spec)


def figure_rows(f: dict) -> list[tuple[str, str]] | None:
    """A comparison's figures (Comparison.to_json()) as (name, text) rows; None where it has none
    (its reason says why)."""
    th = f.get("thresholds") or {}
    if f.get("maxerror") is None:
        return None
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
    return rows


# ------------------------------------------------------------------------- report.html

def largest_difference(row: dict) -> float:
    return (row.get("figures") or {}).get("maxerror") or 0.0


def order(rows: list) -> list:
    """Failed rows first, largest difference first; then warnings, then passes, by name."""
    rank = {"fail": 0, "warn": 1, "pass": 2}
    return sorted(rows, key=lambda r: (rank.get(r["verdict"], 0), -largest_difference(r) if r["verdict"] == "fail"
                                       else 0.0, r["name"]))


def failure_groups(rows: list) -> list[dict]:
    """The failing rows grouped by each tag (key, value; a list value: each of its items) that two
    or more of them share:
    [{"key", "value", "names", "largest"}], the largest group first, then the largest difference."""
    groups: dict = {}
    for r in rows:
        if r["verdict"] != "fail":
            continue
        for key, values in sorted((r.get("tags") or {}).items()):
            for value in values if isinstance(values, list) else [values]:
                groups.setdefault((key, str(value)), []).append(r)
    shown = [{"key": k, "value": v, "names": [r["name"] for r in order(members)],
              "largest": max(largest_difference(r) for r in members)}
             for (k, v), members in groups.items() if len(members) >= 2]
    return sorted(shown, key=lambda g: (-len(g["names"]), -g["largest"], g["key"], g["value"]))


def write_report(rows: list, outdir: Path | str, title: str = "shadelab image tests", mode: str | None = None,
                 mode_why: str | None = None, intro: tuple = (), backends_link: bool = True) -> Path:
    """rows: dicts with name, verdict (pass|warn|fail), reason, command, figures (Comparison.to_json()),
    and new, reference, diff, flip: image paths relative to outdir (diff/flip may be None).
    mode: the thresholds the run judged with (exact or portable) and why, shown under the title;
    intro: lines of text shown above the table; backends_link: link to backends.html. A row's
    tags ({key: value}, optional) are what failure_groups groups it by."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    rows = order(rows)
    shown = [{"name": r["name"], "slug": _slug(r["name"]), "verdict": r["verdict"], "reason": r.get("reason", ""),
              "command": r.get("command", ""), "made": r.get("made", ""), "new": r["new"],
              "reference": r.get("reference"), "diff": r.get("diff"), "flip": r.get("flip"),
              "figures": figure_rows(r.get("figures") or {}),
              "figures_reason": (r.get("figures") or {}).get("reason", "")}
             for r in rows]
    path = outdir / REPORT_PAGE
    files.write_text(path, templates.render(
        "report.html", title=title, rows=shown, nfail=sum(r["verdict"] == "fail" for r in rows), mode=mode,
        groups=[g | {"slugs": [_slug(n) for n in g["names"]], "largest255": g["largest"] * 255}
                for g in failure_groups(rows)],
        mode_why=mode_why, intro=intro, backends_link=backends_link, backends_page=BACKENDS_PAGE))
    return path


# ----------------------------------------------------------------------- backends.html

def write_backends_page(requests: list, outdir: Path | str,
                        backends: tuple[str, ...] = ("gl", "legacy", "numpy"), judge: dict | None = None) -> dict:
    """Render each request with each backend, write PNGs under outdir/backends/ and the page.
    Returns {"path", "cells": {(request, backend): figures, or {"note": why not}}}: a backend that
    refuses a request (legacy has no Phong shading) says so in its cell. judge: {request name:
    compare.Thresholds}: each cell also says whether it passes those against the first backend."""
    outdir = Path(outdir)
    imgdir = outdir / "backends"
    imgdir.mkdir(parents=True, exist_ok=True)
    cells = {}
    shown = []
    for req in requests:
        plain_name(req["name"], "reference request name")    # backends/NAME-BACKEND.png below
        row = {"name": req["name"], "command": references.render_command(req), "cells": []}
        shown.append(row)
        base = None
        for b in backends:
            try:
                px = references.render_request(req, backend=b)
            except UsageError as e:   # a backend refusing a request (legacy: no Phong shading)
                why = " ".join(str(e).split())
                cells[(req["name"], b)] = {"note": why}
                row["cells"].append({"note": why})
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
            row["cells"].append({"note": "", "src": rel, "backend": b, "text": text})
    path = outdir / BACKENDS_PAGE
    files.write_text(path, templates.render("backends.html", title="shadelab backends side by side", backends=backends,
                                            requests=shown, report_page=REPORT_PAGE))
    return {"path": path, "cells": cells}
