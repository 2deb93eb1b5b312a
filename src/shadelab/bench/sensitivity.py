"""How small a change each reference test still catches, per mode.

For every reference and mode (exact, portable) and each kind of change, the smallest change on a
ladder that makes the comparison with the reference fail:

    light       the light moved by d (scene units) along x, y and z: caught when all three fail
    shininess   the shininess n lowered by dn (64 -> 64 - dn); only where the material has a
                highlight (the specular scene with Especular on, lighting on)
    colour      the sphere's red channel moved by dc/255 towards grey (1 -> 1 - dc/255)
    block       a k x k block inverted at the sphere's centre on screen

Each series is a render stack and a mode: `exact` and `portable` in this process (this stack, the
references'), and `portable` on another rasterizer in a process of its own (softpipe:
GALLIUM_DRIVER=softpipe, read when the GL driver loads). The smallest caught value is found by
bisection on the ladder (a change is taken to be caught from some size on); the unchanged render
must pass first, or the series says the reference fails unchanged. The portable mode must catch
a light moved by 0.1, n 64 -> 60 and an inverted 4x4 block (REQUIRED).

    shadelab bench --sensitivity [--out DIR] [--scenes A,B] [--references A,B] [--stacks here,softpipe]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

from shadelab.qa import manifest as MF
from shadelab.qa import references as REF

MUTATIONS = ("light", "shininess", "colour", "block")
LADDERS = {
    "light": (0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0),
    "shininess": (0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0),
    "colour": (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 24.0, 32.0, 64.0),
    "block": (1.0, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0),
}
UNITS = {"light": "scene units", "shininess": "dn", "colour": "1/255", "block": "px"}
REQUIRED = {"light": 0.1, "shininess": 4.0, "block": 4.0}     # portable must catch these
# the other stacks: label -> the driver variables of their process
STACKS = {"softpipe": {"GALLIUM_DRIVER": "softpipe"}}
COLUMNS = ("reference", "scene", "stack", "renderer", "mode", "mutation", "unit", "smallest", "ladder_max",
           "baseline_passes", "required", "meets_required", "note")


@dataclass
class Target:
    """One reference: its request, manifest entry and the unchanged render of this process."""
    name: str
    request: dict
    entry: dict
    base: np.ndarray


def applicable(request: dict, mutation: str) -> bool:
    """Whether a change of this kind can show in the reference at all."""
    s = REF.request_scene(request)
    if mutation == "light":
        return s.lighting            # with lighting off the light only places the off-screen marker
    if mutation == "shininess":
        spec, n = s.effective_specular
        return s.lighting and n > 0 and max(spec[:3]) > 0
    return True


def sphere_centre(request: dict) -> tuple[int, int]:
    """(x, y), top row first, of the pixel the sphere's centre projects to."""
    from shadelab.frame import Sphere, build_frame

    f = build_frame(REF.request_scene(request))
    d = next(d for d in f.draws if isinstance(d.shape, Sphere) and d.name == "sphere")
    c = d.mvp.astype(np.float64) @ np.array([0.0, 0.0, 0.0, 1.0])
    x = (c[0] / c[3] + 1.0) * 0.5 * f.width
    y = (1.0 - (c[1] / c[3] + 1.0) * 0.5) * f.height
    return int(x), int(y)


def invert_block(pixels: np.ndarray, k: int, centre: tuple[int, int]) -> np.ndarray:
    """A copy with the k x k block about `centre` inverted (255 - value)."""
    out = pixels.copy()
    x0, y0 = centre[0] - k // 2, centre[1] - k // 2
    out[y0:y0 + k, x0:x0 + k] = 255 - out[y0:y0 + k, x0:x0 + k]
    return out


def changed(t: Target, mutation: str, v: float) -> list[np.ndarray]:
    """The renders with change `v` of kind `mutation` (three for the light: x, y, z)."""
    s = REF.request_scene(t.request)
    if mutation == "light":
        out = []
        for axis in range(3):
            P = list(s.light_position)
            P[axis] += v
            out.append(REF.render_request(t.request, light_position=tuple(P)))
        return out
    if mutation == "shininess":
        return [REF.render_request(t.request, shininess=s.shininess - v)]
    if mutation == "colour":
        c = list(s.sphere_color)
        c[0] = c[0] - v / 255.0 if c[0] >= 0.5 else c[0] + v / 255.0
        return [REF.render_request(t.request, sphere_color=tuple(c))]
    return [invert_block(t.base, int(v), sphere_centre(t.request))]


def caught(t: Target, mode: str, renders: list[np.ndarray]) -> bool:
    return all(not MF.compare_with_reference_entry(t.entry, px, flip=False, name=t.name, mode=mode)[0].passed
               for px in renders)


def smallest_caught(t: Target, mode: str, mutation: str) -> float | None:
    """The smallest ladder value whose change fails the comparison (bisection); None when even
    the largest passes."""
    ladder = LADDERS[mutation]
    if not caught(t, mode, changed(t, mutation, ladder[-1])):
        return None
    lo, hi = 0, len(ladder) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if caught(t, mode, changed(t, mutation, ladder[mid])):
            hi = mid
        else:
            lo = mid + 1
    return ladder[lo]


def targets(names: list[str] | None = None) -> list[Target]:
    manifest = MF.load_manifest()
    out = []
    for req in REF.reference_requests():
        if names and req["name"] not in names:
            continue
        out.append(Target(req["name"], req, manifest["images"][req["name"]], REF.render_request(req)))
    return out


def measure_here(names: list[str] | None, modes: tuple[str, ...], stack: str = "here",
                 progress: bool = False) -> list[dict]:
    """The sensitivity rows of this process's renders, in each mode."""
    renderer = REF.environment()["renderer"]
    rows = []
    for t in targets(names):
        for mode in modes:
            base_ok = MF.compare_with_reference_entry(t.entry, t.base, flip=False, name=t.name, mode=mode)[0].passed
            for m in MUTATIONS:
                row = {"reference": t.name, "scene": t.request["scene"], "stack": stack, "renderer": renderer,
                       "mode": mode, "mutation": m, "unit": UNITS[m], "ladder_max": LADDERS[m][-1],
                       "baseline_passes": base_ok, "required": REQUIRED.get(m) if mode == REF.PORTABLE else None,
                       "note": ""}
                if not applicable(t.request, m):
                    row["smallest"] = None
                    row["meets_required"] = None
                    row["note"] = "not applicable"
                elif not base_ok:
                    row["smallest"] = 0.0
                    row["meets_required"] = False
                    row["note"] = "fails unchanged"
                else:
                    row["smallest"] = smallest_caught(t, mode, m)
                    req = row["required"]
                    row["meets_required"] = (None if req is None else
                                             row["smallest"] is not None and row["smallest"] <= req)
                rows.append(row)
            if progress:
                print(f"sensitivity: {t.name} {mode} ({stack})", file=sys.stderr, flush=True)
    return rows


def measure_elsewhere(stack: str, names: list[str] | None, modes: tuple[str, ...] = (REF.PORTABLE,)) -> list[dict]:
    """The rows of another stack's renders, measured in a process of its own."""
    env = {k: v for k, v in os.environ.items() if k not in REF.DRIVER_VARIABLES} | STACKS[stack]
    env.pop(MF.MODE_ENV, None)
    code = ("import json, sys; from shadelab.bench.sensitivity import measure_here; "
            "a = json.loads(sys.argv[1]); print(json.dumps(measure_here(a['names'], tuple(a['modes']), a['stack'])))")
    arg = json.dumps({"names": names, "modes": list(modes), "stack": stack})
    r = subprocess.run([sys.executable, "-c", code, arg], env=env, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"the {stack} process failed: {(r.stderr.strip().splitlines() or ['?'])[-1]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def sensitivity(names: list[str] | None = None, stacks: tuple[str, ...] = ("here", "softpipe"),
                progress: bool = False) -> list[dict]:
    """Every series: exact and portable here, portable on each other stack."""
    rows = []
    for stack in stacks:
        if stack == "here":
            rows += measure_here(names, (REF.EXACT, REF.PORTABLE), progress=progress)
        else:
            rows += measure_elsewhere(stack, names)
    return rows


def series(row: dict) -> str:
    return f"{row['mode']} ({row['stack']})" if row["stack"] != "here" else row["mode"]


def table(rows: list[dict]) -> list[str]:
    """Lines: per reference and mutation, the smallest change caught in each series."""
    names = list(dict.fromkeys(r["series"] if "series" in r else series(r) for r in rows))
    cells = {(r["reference"], r["mutation"], series(r)): r for r in rows}
    refs = list(dict.fromkeys(r["reference"] for r in rows))
    width = max(len(n) for n in refs)
    head = f"{'reference':{width}}  " + "  ".join(f"{m + ' (' + UNITS[m] + ')':>28}" for m in MUTATIONS)
    lines = [head, f"{'':{width}}  " + "  ".join(f"{' / '.join(names):>28}" for _ in MUTATIONS)]
    for ref in refs:
        parts = []
        for m in MUTATIONS:
            vals = []
            for s in names:
                r = cells.get((ref, m, s))
                vals.append("?" if r is None else fmt(r))
            parts.append(f"{' / '.join(vals):>28}")
        lines.append(f"{ref:{width}}  " + "  ".join(parts))
    return lines


def fmt(row: dict) -> str:
    if row.get("note") == "not applicable":
        return "-"
    if row.get("note") == "fails unchanged":
        return "FAILS"
    return f">{row['ladder_max']:g}" if row["smallest"] is None else f"{row['smallest']:g}"


def shortfalls(rows: list[dict]) -> list[dict]:
    """The portable rows that miss REQUIRED."""
    return [r for r in rows if r.get("meets_required") is False]
