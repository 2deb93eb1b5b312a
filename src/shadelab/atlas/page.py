"""The atlas's charts (matplotlib) and its page, index.html: one card per mode with the formula,
the pictures, the chart, the test that guards it and the fix. Self-contained: images by relative
path, no external resources; when loaded, a script writes onto <body> how many images resolved
(data-loaded, data-images, data-images-ok, data-images-broken) for a headless browser's check."""

from __future__ import annotations

import html
from pathlib import Path
from typing import TYPE_CHECKING

from shadelab.output import files
from shadelab.qa.report import ONLOAD  # counts the images that resolved onto <body>

if TYPE_CHECKING:
    from shadelab.atlas import Mode, Result


def chart(m: Mode, r: Result, path: Path) -> Path:
    """The metric against the parameter, with the threshold, the prediction, the fixed method
    and any further series; ms/frame on a second axis where a fix costs time."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    x = list(range(len(r.values))) if any(isinstance(v, str) for v in r.values) else r.values

    def line(y, **kw):
        pts = [(a, b) for a, b in zip(x, y) if b is not None]
        if pts:
            ax.plot(*zip(*pts), **kw)

    line(r.measured, marker="o", color="tab:red", label="measured")
    if r.predicted:
        line(r.predicted, ls="--", color="black", label="predicted")
    if r.fix_measured:
        line(r.fix_measured, marker="s", color="tab:green", label=f"fixed: {m.fix.split(':')[0]}" if m.fix else "fixed")
    for k, (label, y) in enumerate(r.series.items()):
        line(y, marker=".", color=f"C{k + 2}", alpha=0.8, label=label)
    if m.threshold is not None:
        ax.axhline(m.threshold, color="grey", ls=":", label=f"threshold {m.threshold:g} {m.unit}")
    if x is not r.values:
        ax.set_xticks(x, [str(v) for v in r.values], rotation=30, fontsize=7)
    if m.log_x:
        ax.set_xscale("log")
    ax.set_xlabel(m.parameter)
    ax.set_ylabel(f"{m.metric} ({m.unit})")
    ax.set_title(f"{m.id}: {m.title}", fontsize=9)
    ax.grid(True, alpha=0.3)
    if r.ms:
        ax2 = ax.twinx()
        for k, (label, y) in enumerate(r.ms.items()):
            pts = [(a, b) for a, b in zip(x, y) if b is not None]
            if pts:
                ax2.plot(*zip(*pts), ls="-.", color=f"C{k + 6}", label=f"{label} ms/frame")
        ax2.set_ylabel("ms/frame")
        ax2.legend(fontsize=6.5, loc="lower right")
    ax.legend(fontsize=6.5, loc="best")
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 1.5em; background: #fafafa; color: #222; }
h1 { font-size: 1.5em; margin: 0 0 .2em; }
.card { background: #fff; border: 1px solid #ccc; border-radius: 6px; padding: 1em; margin: 1em 0; }
.card h2 { font-size: 1.15em; margin: 0 0 .3em; }
.card .eq { color: #555; }
.card figure { display: inline-block; margin: .3em; text-align: center; font-size: 11px; color: #555; }
.card figure img { width: 192px; height: 192px; image-rendering: pixelated; display: block; background: #000; }
.card img.chart { width: 480px; display: block; margin-top: .5em; }
table.figs { border-collapse: collapse; font-size: 12px; margin-top: .4em; }
table.figs td, table.figs th { border: 1px solid #ddd; padding: 2px 6px; }
code { font-size: 12px; }
"""

LABELS = {"truth": "truth", "method": "the chapter's method", "diff": "|difference| x16",
          "fixed": "fixed", "fixed_diff": "fixed: |difference| x16"}


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def card(e: dict) -> str:
    rows = ["<tr><th>" + _e(e["parameter"]) + "</th><th>measured</th>"
            + ("<th>predicted</th>" if e["predicted"] else "") + ("<th>fixed</th>" if e["fix_measured"] else "")
            + "</tr>"]
    for k, v in enumerate(e["values"]):
        rows.append(f"<tr><td>{_e(_fmt(v))}</td><td>{_e(_fmt(e['measured'][k]))}</td>"
                    + (f"<td>{_e(_fmt(e['predicted'][k]))}</td>" if e["predicted"] else "")
                    + (f"<td>{_e(_fmt(e['fix_measured'][k]))}</td>" if e["fix_measured"] else "") + "</tr>")
    figs = "".join(f'<figure><img src="{_e(p)}" alt="{_e(p)}"><figcaption>{_e(LABELS.get(Path(p).stem, Path(p).stem))}'
                   f"</figcaption></figure>" for p in e["pictures"])
    worst = ", ".join(f"{k} {_fmt(v)}" for k, v in e["worst"].items())
    fix = f"<p><b>Fix:</b> {_e(e['fix'])}</p>" if e["fix"] else "<p><b>Fix:</b> none in the renderer (see notes)</p>"
    notes = f"<p>{_e(e['notes'])}</p>" if e.get("notes") else ""
    return (f'<div class="card" id="{_e(e["id"])}"><h2>{_e(e["id"])}: {_e(e["title"])}</h2>'
            f'<p class="eq">Chapter {_e(e["equation"])}. Metric: {_e(e["metric"])} ({_e(e["unit"])}); threshold '
            f'{_e(_fmt(e["threshold"]))}. Worst: {_e(worst)}.</p>{figs}'
            f'<img class="chart" src="{_e(e["chart"])}" alt="chart">'
            f'<table class="figs">{"".join(rows)}</table>{fix}{notes}'
            f'<p>Guarded by <code>{_e(e["test"])}</code>.</p></div>')


def write_index(atlas: dict, path: Path) -> None:
    m = atlas["machine"]
    body = ["<h1>Where the chapter's methods fail</h1>",
            f"<p>{len(atlas['modes'])} modes; {_e(m.get('renderer', ''))}, Mesa {_e(m.get('mesa_version', ''))}, "
            f"{_e(m.get('cpu_model', ''))}; {'quick' if m.get('quick') else 'full'} run of {_e(m.get('wall_s'))} s, "
            f"{_e(m.get('date', ''))}.</p>",
            "<p>" + " | ".join(f'<a href="#{_e(e["id"])}">{_e(e["id"])}</a>' for e in atlas["modes"]) + "</p>"]
    body += [card(e) for e in atlas["modes"]]
    files.write_text(path, f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>shadelab atlas'
                           f"</title><style>{STYLE}</style>{ONLOAD}</head>\n<body>\n" + "\n".join(body)
                     + "\n</body></html>\n")
