"""The atlas's charts (matplotlib) and its page, index.html: one card per mode, in the chapter's
order (shadelab.atlas.modes.CHAPTERS), each a small lesson: what the pictures show in one sentence, the
formula the prediction comes from (MathML), the pictures, the figures in words, the command that
reproduces the method's picture and a link into the playground at that setup, the chart, the
fix and the test that guards it. The HTML is the templates atlas.html and atlas-card.html
(shadelab.templates). Self-contained: images by relative path, no external resources; when
loaded, a script writes onto <body> how many images resolved (data-loaded, data-images,
data-images-ok, data-images-broken) for a headless browser's check."""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

from markupsafe import Markup

from shadelab import templates
from shadelab.atlas.modes import CHAPTERS, chapter_of
from shadelab.output import files
from shadelab.scene import SCHEMA, load_scene
from shadelab.teach import playground
from shadelab.teach.mathml import mathml

if TYPE_CHECKING:
    from shadelab.atlas.modes import Mode, Result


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
    return "\n".join(textwrap.wrap(text, width)) or text


# ------------------------------------------------------------------ the command and the playground

PLAYGROUND_FIELDS = {"width", "height", "shading", "specular_model", "light_position", "shininess", "specular",
                     "material_specular", "lighting", "angle", "slices", "stacks", "axes", "marker", "attenuation"}
# the lesson's parts whose every card links the playground: the chapter's sections 5.1 to 5.4 (where a
# card's picture needs what the page does not draw, the link says what differs)
LINKED_PARTS = ("5.1", "5.2", "5.3", "5.4")


def flags_for(s, base) -> list[str] | None:
    """The `shadelab render` flags that turn `base` into `s`, or None where a field differs that
    no flag sets (then the scene's TOML file reproduces it)."""
    out = []
    diff = {f.name for f in dataclasses.fields(s) if f.compare and getattr(s, f.name) != getattr(base, f.name)}
    if {"width", "height"} & diff:
        out.append(f"--size {s.width}x{s.height}")
    if "light_position" in diff:
        out.append("--light " + ",".join(playground.number_text(v) for v in s.light_position))
    if "specular" in diff:
        out.append("--specular" if s.specular else "--no-specular")
    if "shininess" in diff:
        out.append(f"--shininess {playground.number_text(s.shininess)}")
    simple = {"lighting": "lighting", "axes": "axes", "marker": "marker", "shadow_stencil": "shadow-stencil",
              "shadow_blend": "shadow-blend", "shadow_clip": "shadow-clip"}
    for name, flag in simple.items():
        if name in diff:
            out.append(f"--{flag}" if getattr(s, name) else f"--no-{flag}")
    for name in ("angle",):
        if name in diff:
            out.append(f"--angle {playground.number_text(s.angle)}")
    for name, flag in (("shading", "shading"), ("specular_model", "specular-model"), ("viewer", "viewer"),
                       ("interpolation", "interpolation"), ("depth_bits", "depth-bits")):
        if name in diff:
            out.append(f"--{flag} {getattr(s, name)}")
    if "attenuation" in diff:
        out.append("--attenuation " + ",".join(playground.number_text(v) for v in s.attenuation))
    if "polygon_offset" in diff:
        out.append("--polygon-offset " + ",".join(playground.number_text(v) for v in s.polygon_offset))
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
    if base is None or s.name not in ("sphere", "shadow", "specular"):
        return {"command": command, "playground": "", "playground_why": "the playground draws the chapter's three "
                "scenes only", "playground_note": ""}
    apart = []          # what the page cannot give the card's picture
    if r.backend != "gl":
        apart.append(f"the picture comes from the {r.backend} backend")
    diff = {f.name for f in dataclasses.fields(s) if f.compare and getattr(s, f.name) != getattr(base, f.name)}
    beyond = sorted(diff - PLAYGROUND_FIELDS)
    if beyond:
        apart.append("the playground has no control for " + ", ".join(b.replace("_", " ") for b in beyond))
    if apart and chapter_of(mode_id)[0] not in LINKED_PARTS:
        return {"command": command, "playground": "", "playground_why": "; ".join(apart), "playground_note": ""}
    note = ""
    if r.backend != "gl":
        note = f"the page draws it as GL does, the card's picture is the {r.backend} backend's"
    if beyond:
        note += ("; " if note else "") + "it opens with the scene's own " + ", ".join(
            f"{b.replace('_', ' ')} {_value(getattr(base, b))} (the card's: {_value(getattr(s, b))})" for b in beyond)
    return {"command": command, "playground": playground.query(s, bare=False) + "&profile=exact",
            "playground_why": "", "playground_note": note}


def _value(v) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    return ", ".join(playground.number_text(x) for x in v) if isinstance(v, (tuple, list)) else str(v)


# ------------------------------------------------------------------ the page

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


def card_view(e: dict) -> SimpleNamespace:
    """The values atlas-card.html lays out, from one atlas.json entry: the figures as text, the
    formula as MathML (attributes, which the template reads without a dictionary's lookups)."""
    unit = e["unit"]
    columns = [(f"predicted ({unit})", e["predicted"]), (f"fixed ({unit})", e["fix_measured"])]
    columns = [(head, ys) for head, ys in columns if ys]
    captions = e.get("captions", {})
    return SimpleNamespace(
        id=e["id"], title=e["title"], equation=e["equation"], lesson=e.get("lesson", ""),
        formula=Markup(mathml(e["formula"])) if e.get("formula") else None,
        pictures=[(p, captions.get(p, Path(p).stem)) for p in e["pictures"]],
        said=e.get("said", ""),
        threshold=_amount(e["threshold"], unit) if e["threshold"] is not None else "",
        command=e.get("command", ""), playground=e.get("playground", ""),
        playground_note=e.get("playground_note", ""), playground_why=e.get("playground_why", ""),
        chart=e["chart"], metric=e["metric"], parameter=e["parameter"], fix=e["fix"],
        notes=e.get("notes", ""), test=e["test"],
        head=[e["parameter"], f"measured ({unit})", *(head for head, _ in columns)],
        rows=[[_fmt(v), _fmt(e["measured"][k]), *(_fmt(ys[k]) for _, ys in columns)]
              for k, v in enumerate(e["values"])],
    )


def card(e: dict) -> str:
    """One mode's card, from its atlas.json entry."""
    return str(templates.macro("atlas-card.html", "card")(card_view(e)))


def write_index(atlas: dict, path: Path) -> None:
    by_id = {e["id"]: e for e in atlas["modes"]}
    groups = [(title, [by_id[i] for i in ids if i in by_id]) for _, title, ids in CHAPTERS]
    placed = {i for _, _, ids in CHAPTERS for i in ids}
    rest = [e for e in atlas["modes"] if e["id"] not in placed]
    if rest:
        groups.append(("Other modes", rest))
    groups = [(t, [card_view(e) for e in es]) for t, es in groups if es]
    m = atlas["machine"]
    files.write_text(path, templates.render("atlas.html", modes=len(atlas["modes"]), machine=m,
                                            quick=bool(m.get("quick")), groups=groups))
