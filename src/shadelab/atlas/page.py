"""The atlas's charts (matplotlib) and its page, index.html: one card per mode, in the chapter's
order (shadelab.atlas.CHAPTERS), each a small lesson: what the pictures show in one sentence, the
formula the prediction comes from (MathML), the pictures, the figures in words, the command that
reproduces the method's picture and a link into the playground at that setup, the chart, the
fix and the test that guards it. Self-contained: images by relative path, no external resources;
when loaded, a script writes onto <body> how many images resolved (data-loaded, data-images,
data-images-ok, data-images-broken) for a headless browser's check."""

from __future__ import annotations

import dataclasses
import html
from pathlib import Path
from typing import TYPE_CHECKING

from shadelab.output import files
from shadelab.qa.report import ONLOAD  # counts the images that resolved onto <body>

if TYPE_CHECKING:
    from shadelab.atlas import Mode, Result


# ------------------------------------------------------------------ the chart

def _unit_of(label: str, r: Result, unit: str) -> str:
    return r.units.get(label, unit)


def panels(m: Mode, r: Result) -> tuple[dict[str, list], dict[str, dict[str, list]]]:
    """The series beside the metric on its own axis (those in the metric's unit), and the others
    by unit ({unit: {label: values}}), ms/frame among them: one panel each."""
    same: dict[str, list] = {}
    others: dict[str, dict[str, list]] = {}
    for label, y in r.series.items():
        u = _unit_of(label, r, m.unit)
        (same if u == m.unit else others.setdefault(u, {}))[label] = y
    if r.ms:
        others["ms/frame"] = dict(r.ms)
    return same, others


def y_scale(measured: list, beside: list) -> tuple[str, float]:
    """("linear", 0) when the metric spans at least a twentieth of its panel's height; else
    ("symlog", t): linear below t (a tenth of the metric's smallest positive value), logarithmic
    above, so that a bound far above the metric leaves the metric readable."""
    ms = [abs(v) for v in measured if isinstance(v, (int, float))]
    top = max([abs(v) for v in beside if isinstance(v, (int, float))] + ms, default=0.0)
    if not ms or max(ms) == 0 or max(ms) >= top / 20:
        return "linear", 0.0
    return "symlog", min(v for v in ms if v > 0) / 10


def chart(m: Mode, r: Result, path: Path) -> Path:
    """The metric alone on its axis (measured, predicted, fixed, the threshold, and further
    series in the same unit); every series in another unit in a panel of its own below, one panel
    per unit (ms/frame too); each legend beside its panel, where it hides no line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = list(range(len(r.values))) if any(isinstance(v, str) for v in r.values) else r.values
    same, others = panels(m, r)
    panels_n = 1 + len(others)
    fig, axes = plt.subplots(panels_n, 1, figsize=(8.6, 3.3 + 2.3 * (panels_n - 1)), sharex=True,
                             gridspec_kw={"height_ratios": [1.5] + [1] * (panels_n - 1)}, squeeze=False)
    axes = axes[:, 0]

    def line(ax, y, **kw):
        pts = [(a, b) for a, b in zip(x, y) if b is not None]
        if pts:
            ax.plot(*zip(*pts), **kw)

    ax = axes[0]
    line(ax, r.measured, marker="o", color="tab:red", lw=2, label="measured", zorder=3)
    if r.predicted and any(p is not None for p in r.predicted):
        line(ax, r.predicted, ls="--", marker="x", color="black", label="predicted")
    if r.fix_measured:
        line(ax, r.fix_measured, marker="s", color="tab:green", label=f"fixed: {m.fix.split(':')[0].split(' (')[0]}"
             if m.fix else "fixed")
    for k, (label, y) in enumerate(same.items()):
        line(ax, y, marker=".", color=f"C{k + 4}", alpha=0.85, label=label)
    if m.threshold is not None:
        ax.axhline(m.threshold, color="grey", ls=":", lw=1.5, label=f"threshold {_amount(m.threshold, m.unit)}")
    beside = [v for ys in (r.predicted or [], r.fix_measured or [], *same.values()) for v in ys]
    scale, linthresh = y_scale(r.measured, beside + ([m.threshold] if m.threshold is not None else []))
    if scale == "symlog":
        ax.set_yscale("symlog", linthresh=linthresh)
        if min(v for v in [*r.measured, *beside] if isinstance(v, (int, float))) >= 0:
            ax.set_ylim(bottom=0, top=2 * max(v for v in [*r.measured, *beside] if isinstance(v, (int, float))))
    ax.set_ylabel(_wrap(f"{m.unit}" + (" (log above " + f"{linthresh:.2g})" if scale == "symlog" else ""), 22))
    ax.set_title(_wrap(f"{m.metric} ({m.unit})", 80), fontsize=9.5)
    k = 0
    for axo, (unit, group) in zip(axes[1:], others.items()):
        for label, y in group.items():
            line(axo, y, marker=".", color=f"C{k % 10}", label=label)
            k += 1
        axo.set_ylabel(_wrap(unit, 22))
    for a in axes:
        a.grid(True, alpha=0.3)
        if m.log_x:
            a.set_xscale("log")
        a.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, frameon=False)
    last = axes[-1]
    if x is not r.values:
        last.set_xticks(x, [str(v) for v in r.values], rotation=20, fontsize=7.5)
    last.set_xlabel(m.parameter)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def _wrap(text: str, width: int) -> str:
    import textwrap
    return "\n".join(textwrap.wrap(text, width)) or text


# ------------------------------------------------------------------ the command and the playground

PLAYGROUND_FIELDS = {"width", "height", "shading", "specular_model", "light_position", "shininess", "specular",
                     "material_specular", "lighting", "angle", "slices", "stacks", "axes", "marker"}


def _num(v) -> str:
    """The shortest text that reads back as the same float."""
    short = f"{float(v):g}"
    return short if float(short) == float(v) else repr(float(v))


def flags_for(s, base) -> list[str] | None:
    """The `shadelab render` flags that turn `base` into `s`, or None where a field differs that
    no flag sets (then the scene's TOML file reproduces it)."""
    out = []
    diff = {f.name for f in dataclasses.fields(s) if f.compare and getattr(s, f.name) != getattr(base, f.name)}
    if {"width", "height"} & diff:
        out.append(f"--size {s.width}x{s.height}")
    if "light_position" in diff:
        out.append("--light " + ",".join(_num(v) for v in s.light_position))
    if "specular" in diff:
        out.append("--specular" if s.specular else "--no-specular")
    if "shininess" in diff:
        out.append(f"--shininess {_num(s.shininess)}")
    simple = {"lighting": "lighting", "axes": "axes", "marker": "marker", "shadow_stencil": "shadow-stencil",
              "shadow_blend": "shadow-blend", "shadow_clip": "shadow-clip"}
    for name, flag in simple.items():
        if name in diff:
            out.append(f"--{flag}" if getattr(s, name) else f"--no-{flag}")
    for name in ("angle",):
        if name in diff:
            out.append(f"--angle {_num(s.angle)}")
    for name, flag in (("shading", "shading"), ("specular_model", "specular-model"), ("viewer", "viewer"),
                       ("interpolation", "interpolation"), ("depth_bits", "depth-bits")):
        if name in diff:
            out.append(f"--{flag} {getattr(s, name)}")
    if "attenuation" in diff:
        out.append("--attenuation " + ",".join(_num(v) for v in s.attenuation))
    if "polygon_offset" in diff:
        out.append("--polygon-offset " + ",".join(_num(v) for v in s.polygon_offset))
    if {"slices", "stacks"} & diff:
        out.append(f"--tessellation {s.slices}x{s.stacks}")
    handled = {"width", "height", "light_position", "specular", "material_specular", "shininess", "angle",
               "attenuation", "polygon_offset", "slices", "stacks", *simple, "shading", "specular_model", "viewer",
               "interpolation", "depth_bits"}
    if "material_specular" in diff and "specular" not in diff:
        return None
    return None if diff - handled else out


def scene_toml(s) -> str:
    """The whole Scene as a scene file `shadelab render` reads (every table the Scene fills)."""
    from shadelab.scene import SCHEMA

    def value(v) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(float(v)) if isinstance(v, float) else str(v)
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        return "[" + ", ".join(value(x) for x in v) + "]"

    lines = [f"name = {value(s.name)}", "# written by shadelab atlas: the scene of the method's picture"]
    for table, keys in SCHEMA.items():
        if not table or (table in ("floor",) and not s.floor) or (table == "shadow" and not s.shadow):
            continue
        if table == "mesh" and not s.mesh_path:
            continue
        if table == "sphere" and s.mesh_path:
            continue
        lines.append(f"\n[{table}]")
        for key, (target, _) in keys.items():
            if target is None:
                continue
            v = tuple(getattr(s, t) for t in target) if isinstance(target, tuple) else getattr(s, target)
            if v is None:
                continue
            lines.append(f"{key} = {value(v)}")
    return "\n".join(lines) + "\n"


def reproduce(r: Result, mode_id: str, d: Path) -> dict:
    """The command that renders the method's picture again, the scene file it may need
    (d/worst.toml), and the playground's query for that setup where the playground can draw it
    (else why not)."""
    from shadelab.scene import load_scene
    from shadelab.teach import playground

    s = r.scene
    if s is None:
        if r.play is not None:
            return {"command": "", "playground": playground.query(r.play, bare=False), "playground_note": r.play_note,
                    "playground_why": ""}
        return {"command": "", "playground": "", "playground_why": "no render flag draws this picture (the notes say "
                "what does)"}
    files.write_text(d / "worst.toml", scene_toml(s))
    backend = "" if r.backend == "gl" else f" --backend {r.backend}"
    try:
        base = load_scene(s.name)
    except Exception:   # noqa: BLE001 - a mesh scene or a name with no shipped file: the TOML says it all
        base = None
    flags = flags_for(s, base) if base is not None else None
    if flags is not None:
        command = " ".join(["shadelab render", s.name, *flags, f"-o {mode_id}.png"]) + backend
    else:
        command = f"shadelab render {mode_id}/worst.toml -o {mode_id}.png{backend}"
    why = ""
    if base is None or s.name not in ("sphere", "shadow", "specular"):
        why = "the playground draws the chapter's three scenes only"
    elif r.backend != "gl":
        why = f"the picture comes from the {r.backend} backend"
    else:
        diff = {f.name for f in dataclasses.fields(s) if f.compare and getattr(s, f.name) != getattr(base, f.name)}
        beyond = sorted(diff - PLAYGROUND_FIELDS)
        if beyond:
            why = "the playground has no control for " + ", ".join(b.replace("_", " ") for b in beyond)
    query = "" if why else playground.query(s, bare=False) + "&profile=exact"
    return {"command": command, "playground": query, "playground_why": why, "playground_note": ""}


# ------------------------------------------------------------------ the page

STYLE = """
* { box-sizing: border-box; }
body { font: 15px/1.5 system-ui, sans-serif; margin: 0; background: #f6f7f9; color: #1d1d1d; }
header { background: #243447; color: #eef3f8; padding: .8em 1.5em; }
header h1 { font-size: 1.5em; margin: 0 0 .2em; } header p { margin: .2em 0; font-size: 13.5px; }
header a { color: #bcd8ff; }
main { max-width: 72em; margin: 0 auto; padding: .5em 1.5em 3em; }
nav.toc { font-size: 13.5px; margin: .8em 0; } nav.toc div { margin: .15em 0; }
nav.toc a { margin-right: .9em; white-space: nowrap; }
h2.chapter { font-size: 1.3em; margin: 1.6em 0 .4em; border-bottom: 2px solid #c9d3de; }
.card { background: #fff; border: 1px solid #cfd6de; border-radius: 6px; padding: .9em 1.2em; margin: 1em 0; }
.card h3 { font-size: 1.12em; margin: 0 0 .3em; } .card h3 .id { color: #667; font-weight: normal; font-size: 13px; }
.card p { margin: .35em 0; }
.card p.lesson { font-size: 1.05em; }
.card .formula { margin: .3em 0 .5em; overflow-x: auto; }
.card .formula .label, .card .part { font-weight: 600; font-size: 13px; color: #3c4a5a; }
.card figure { display: inline-block; margin: .3em .4em .3em 0; text-align: center; font-size: 12px; color: #444;
               vertical-align: top; width: 200px; }
.card figure img { width: 200px; height: 200px; image-rendering: pixelated; display: block; background: #000; }
.card img.chart { max-width: 100%; display: block; margin-top: .5em; }
.card pre { background: #f0f2f5; border: 1px solid #dde1e6; border-radius: 4px; padding: .45em .7em;
            white-space: pre-wrap; overflow-wrap: anywhere; margin: .2em 0 .4em; font-size: 12.5px; }
table.figs { border-collapse: collapse; font-size: 12.5px; margin-top: .4em; }
table.figs td, table.figs th { border: 1px solid #ddd; padding: 2px 7px; text-align: right; }
table.figs th { background: #f0f2f5; }
details { margin: .4em 0; } summary { cursor: pointer; color: #2a5b8f; font-size: 13.5px; }
code { font-size: 12.5px; }
"""


def _e(x) -> str:
    return html.escape(str(x), quote=True)


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _amount(v, unit: str) -> str:
    """A figure with its unit as a person writes it: 2/255, 0.5 px, 1 % of the image."""
    if unit == "1/255":
        return f"{_fmt(v)}/255"
    return f"{_fmt(v)} {unit}"


def card(e: dict) -> str:
    from shadelab.teach.mathml import mathml

    unit = e["unit"]
    rows = ["<tr><th>" + _e(e["parameter"]) + f"</th><th>measured ({_e(unit)})</th>"
            + (f"<th>predicted ({_e(unit)})</th>" if e["predicted"] else "")
            + (f"<th>fixed ({_e(unit)})</th>" if e["fix_measured"] else "") + "</tr>"]
    for k, v in enumerate(e["values"]):
        rows.append(f"<tr><td>{_e(_fmt(v))}</td><td>{_e(_fmt(e['measured'][k]))}</td>"
                    + (f"<td>{_e(_fmt(e['predicted'][k]))}</td>" if e["predicted"] else "")
                    + (f"<td>{_e(_fmt(e['fix_measured'][k]))}</td>" if e["fix_measured"] else "") + "</tr>")
    captions = e.get("captions", {})
    figs = "".join(f'<figure><img src="{_e(p)}" alt="{_e(captions.get(p, Path(p).stem))}">'
                   f"<figcaption>{_e(captions.get(p, Path(p).stem))}</figcaption></figure>" for p in e["pictures"])
    formula = (f'<div class="formula"><span class="label">The formula</span>{mathml(e["formula"])}</div>'
               if e.get("formula") else '<div class="formula"><span class="label">The formula</span>'
               "<p>none in closed form: the exact picture is the figure.</p></div>")
    threshold = (f" The threshold is {_e(_amount(e['threshold'], unit))}." if e["threshold"] is not None else "")
    said = f'<p class="said"><span class="part">The figures.</span> {_e(e.get("said", ""))}{threshold}</p>'
    command = (f'<p class="part">Reproduce the method\'s picture (in the atlas folder):</p>'
               f'<pre class="command">{_e(e["command"])}</pre>' if e.get("command") else "")
    if e.get("playground"):
        play = f'<p><a class="playground" href="playground.html{_e(e["playground"])}">Open this setup in the ' \
               "playground</a> (Gouraud | Phong | |difference| side by side, the chunk editor beside)" \
               + (f": {_e(e['playground_note'])}" if e.get("playground_note") else "") + ".</p>"
    else:
        play = f'<p class="no-playground">No playground link: {_e(e.get("playground_why", ""))}.</p>'
    fix = f"<p><b>Fix:</b> {_e(e['fix'])}</p>" if e["fix"] else "<p><b>Fix:</b> none in the renderer.</p>"
    notes = f"<p>{_e(e['notes'])}</p>" if e.get("notes") else ""
    return (f'<div class="card" id="{_e(e["id"])}"><h3>{_e(e["title"])} <span class="id">{_e(e["id"])}, '
            f'chapter {_e(e["equation"])}</span></h3>'
            f'<p class="lesson">{_e(e.get("lesson", ""))}</p>{formula}'
            f'<div class="pictures">{figs}</div>{said}{command}{play}'
            f'<img class="chart" src="{_e(e["chart"])}" alt="chart: {_e(e["metric"])} against {_e(e["parameter"])}">'
            f"{fix}{notes}"
            f'<details><summary>every value</summary><table class="figs">{"".join(rows)}</table></details>'
            f'<p>Guarded by <code>{_e(e["test"])}</code>.</p></div>')


def write_index(atlas: dict, path: Path) -> None:
    from shadelab.atlas import CHAPTERS

    m = atlas["machine"]
    by_id = {e["id"]: e for e in atlas["modes"]}
    groups = [(title, [by_id[i] for i in ids if i in by_id]) for _, title, ids in CHAPTERS]
    placed = {i for _, _, ids in CHAPTERS for i in ids}
    rest = [e for e in atlas["modes"] if e["id"] not in placed]
    if rest:
        groups.append(("Other modes", rest))
    groups = [(t, es) for t, es in groups if es]
    toc = "".join(f"<div><b>{_e(t)}:</b> " + "".join(f'<a href="#{_e(e["id"])}">{_e(e["id"])}</a>' for e in es)
                  + "</div>" for t, es in groups)
    body = ["<header><h1>Where the chapter's methods fail</h1>",
            f"<p>{len(atlas['modes'])} failure modes, in the chapter's order. Each card: what the pictures show, "
            "the formula that predicts it, the pictures at the worst value, the figures, how to reproduce it, "
            "the chart and the fix. Rendered on "
            f"{_e(m.get('renderer', ''))}, Mesa {_e(m.get('mesa_version', ''))}; "
            f"{'quick' if m.get('quick') else 'full'} run of {_e(m.get('wall_s'))} s, "
            f"{_e(m.get('date', ''))} (<code>shadelab atlas"
            f"{' --quick' if m.get('quick') else ''}</code>).</p>"
            '<p><a href="playground.html">The playground</a></p></header><main>',
            f'<nav class="toc">{toc}</nav>']
    for title, es in groups:
        body.append(f'<h2 class="chapter">{_e(title)}</h2>')
        body += [card(e) for e in es]
    body.append("</main>")
    files.write_text(path, f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>shadelab atlas'
                           f"</title><style>{STYLE}</style>{ONLOAD}</head>\n<body>\n" + "\n".join(body)
                     + "\n</body></html>\n")

