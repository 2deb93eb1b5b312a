"""The reference set: reference_images/NAME.png made by the gl backend on EGL, and manifest.json
recording for each the exact render request and its command line, where it was made (renderer,
Mesa version, CPU vendor, date), the drift measured for it and the thresholds derived from it,
for two modes:

- exact: this stack (the references' renderer and Mesa version): every pixel judged, the
  thresholds from the drift of the roads that must give this stack's picture (repeats, a fresh
  process, OSMesa, the fixed-function witness, llvmpipe on one thread);
- portable: another rasterizer: the pixels at edges judged apart (shadelab.qa.compare, --edges),
  the thresholds from the drift of every source, other rasterizers included (llvmpipe with
  128-bit vectors, softpipe; NVIDIA EGL where its vendor library is installed).

    python -m shadelab.qa.update [--measure | --failing] [--dry-run] [NAME ...]    (scripts/update-references)

rewrites only the references that are missing or fail against a fresh render and says, for
each, what changed and by how much; --measure measures the drift again and derives the
thresholds of both modes from it, saying per reference the drift per source; --failing
rewrites only the references whose image test fails, printing each one's difference first. The image tests
use `exact` when the renderer and Mesa version equal the manifest's, `portable` otherwise;
SHADELAB_IMAGE_MODE=exact|portable forces one. SHADELAB_REFERENCE_DIR points it at another
directory (the tests use a copy). Top-level manifest keys other than "images" and "drift" are
kept as they are.
"""

from __future__ import annotations

import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import numpy as np

from shadelab.errors import UsageError
from shadelab.numbers import STEP
from shadelab.output import files
from shadelab.qa import compare as C
from shadelab.qa import pixeldiff
from shadelab.qa.manifest import EXACT, PORTABLE, environment, today

if TYPE_CHECKING:
    from shadelab.scene import Scene

EDGE_PX = 1                 # two rasterizers place an edge at most a pixel apart (tests/test_references.py)
EDGE_HEADROOM = 2.0         # edge_failpercent = this x the largest share measured to differ at edges

# Each chapter scene in each shading, plus the chapter's toggles that change its picture.
# ("specular off" changes only the specular scene: the others have no specular material.)
MOVED_LIGHT = (-3.0, 4.0, 5.0, 1.0)
# The paths of the lighting model and the shadow pass the chapter's toggles never take, each
# a picture the mutation campaign (shadelab.bench.mutation) showed the set above cannot see:
# the distance factor, Phong's (R.V)^n, the local viewer, a directional light (w = 0), a mesh
# in the sphere's place, the stencilled, blended shadow, a lower shininess (the highlight's
# N.L > 0 test), a 16-bit depth buffer (where the shadow's depth ties the floor's) and a light
# near enough for its marker to be on screen.
PATH_REQUESTS = [
    ("specular-attenuated", "specular", {"attenuation": (0.5, 0.1, 0.01)}),
    ("specular-phong-model", "specular", {"specular_model": "phong"}),
    ("specular-local-viewer", "specular", {"viewer": "local"}),
    ("specular-directional", "specular", {"light_position": (5.0, 5.0, 5.0, 0.0)}),
    ("mesh-torus", "sample:torus", {"angle": 30.0}),
    ("shadow-stencil-blend", "shadow", {"shadow_stencil": True, "shadow_blend": True}),
    ("specular-shininess-4", "specular", {"shininess": 4.0}),         # a highlight wide enough to reach N.L <= 0
    ("shadow-depth-16", "shadow", {"depth_bits": 16}),                 # shadow and floor at equal depth: GL_LEQUAL
    ("sphere-light-near", "sphere", {"light_position": (1.6, 1.4, 1.8, 1.0)}),   # the marker on screen, lit
]


def reference_requests() -> list[dict]:
    reqs = []
    for s in ("sphere", "shadow", "specular"):
        for shading in ("gouraud", "phong", "flat"):
            reqs.append((f"{s}-{shading}", s, {"shading": shading}))
        if s == "specular":
            reqs.append((f"{s}-specular-off", s, {"specular": False}))
        reqs.append((f"{s}-lighting-off", s, {"lighting": False}))
        reqs.append((f"{s}-angle-30", s, {"angle": 30.0}))
        reqs.append((f"{s}-light-moved", s, {"light_position": MOVED_LIGHT}))
    reqs += PATH_REQUESTS
    return [{"name": n, "scene": s, "overrides": o, "backend": "gl", "platform": "egl"} for n, s, o in reqs]


def _cli_flags(overrides: dict) -> list[str]:
    flags = []
    for k, v in overrides.items():
        flag = "--" + k.replace("_", "-")
        if k == "light_position":
            flag = "--light"
        if isinstance(v, bool):
            flags.append(flag if v else "--no-" + flag[2:])
        elif isinstance(v, (list, tuple)):
            flags += [flag, ",".join(f"{x:g}" for x in v)]
        else:
            flags += [flag, f"{v:g}" if isinstance(v, float) else str(v)]
    return flags


def render_command(request: dict) -> str:
    """The shadelab render command line that makes the same picture."""
    flags = _cli_flags(request["overrides"])
    return " ".join(["shadelab", "render", request["scene"], *flags, "--backend", request["backend"],
                     "--platform", request["platform"], "-o", request["name"] + ".png"])


def request_scene(request: dict, **extra: object) -> Scene:
    from shadelab.scene import load_scene, with_overrides

    ov = {k: tuple(v) if isinstance(v, list) else v for k, v in request["overrides"].items()}
    ov.update(extra)
    return with_overrides(load_scene(request["scene"]), **ov)


def render_request(request: dict, backend: str | None = None, platform: str | None = None,
                   **extra) -> np.ndarray:
    """The request rendered: (H, W, 3) uint8, as the PNG holds it. `extra` overrides more."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    b = get_backend(backend or request["backend"], platform or request["platform"])
    return b.render(build_frame(request_scene(request, **extra))).to_uint8()[..., :3]


# ------------------------------------------------------------------------------ drift

# The sources of drift. In this process: a repeat, OSMesa, the witness. In a process of its own:
# the manifest's command line, and each driver setting, which Mesa reads when the GL driver
# loads (src/gallium/drivers/llvmpipe/lp_screen.c reads LP_NUM_THREADS and, through gallivm,
# LP_NATIVE_VECTOR_WIDTH; src/gallium/auxiliary/target-helpers/sw_helper.h GALLIUM_DRIVER).
SAME_PROCESS = "repeat, same process (EGL)"
FRESH_PROCESS = "repeat, fresh process running the manifest's command (EGL)"
OSMESA = "OSMesa instead of EGL"
LEGACY = "legacy (fixed-function GL) instead of GLSL"
DRIVER_SOURCES = {
    "llvmpipe, one thread (LP_NUM_THREADS=1)": {"LP_NUM_THREADS": "1"},
    "llvmpipe, 128-bit vectors (LP_NATIVE_VECTOR_WIDTH=128)": {"LP_NATIVE_VECTOR_WIDTH": "128"},
    "softpipe (GALLIUM_DRIVER=softpipe)": {"GALLIUM_DRIVER": "softpipe"},
}
NVIDIA_EGL = "NVIDIA EGL (__EGL_VENDOR_LIBRARY_FILENAMES=10_nvidia.json)"
NVIDIA_EGL_VENDOR = "/usr/share/glvnd/egl_vendor.d/10_nvidia.json"
# what a driver source's process must not inherit from ours
DRIVER_VARIABLES = ("GALLIUM_DRIVER", "LP_NUM_THREADS", "LP_NATIVE_VECTOR_WIDTH", "LIBGL_ALWAYS_SOFTWARE",
                    "MESA_LOADER_DRIVER_OVERRIDE", "__EGL_VENDOR_LIBRARY_FILENAMES", "PYOPENGL_PLATFORM")

RULE_EXACT = ("fail = (largest per-pixel drift measured on this stack, in 1/255 steps, + 0.5) / 255, so a "
              "pixel one quantisation step further off fails; failpercent = the largest share of pixels "
              "over fail in any measured drift; hardfail = fail; warn = half a step: every pixel that moved "
              "at all is counted as a warning. FLIP is reported, not judged. This stack: the sources whose "
              "renderer and Mesa version are the references'.")
RULE_PORTABLE = (f"edges = {EDGE_PX} px (shadelab.qa.compare --edges): a pixel whose 3x3 neighbourhood, in either "
                 "image, spans more than edge_contrast is at an edge; it may differ but must lie inside the "
                 "other image's neighbourhood (+ fail); edge_contrast = min(32/255 (0.125), (r - 0.5)/255), r "
                 "the smallest neighbourhood range at any pixel of this reference that drifted more than one "
                 "step in any source (never below 1.5/255), so that every such pixel is at an edge; fail = "
                 "(largest drift off edges or outside the neighbourhood, any source and reference, + 0.5) / "
                 "255, failpercent = the largest share over fail off edges, hardfail = fail, warn = half a "
                 f"step (the exact rule, off edges); edge_failpercent = {EDGE_HEADROOM:g} x the largest share "
                 "of this reference's pixels measured to differ by more than fail at edges (another "
                 "rasterizer may disagree on more of an outline than these did). Sources: all.")


def driver_sources() -> tuple[dict, list]:
    """({label: environment} of the driver sources to measure here, [{"source", "why"}] of those
    that cannot be)."""
    sources = dict(DRIVER_SOURCES)
    skipped = []
    if os.path.exists(NVIDIA_EGL_VENDOR):
        sources[NVIDIA_EGL] = {"__EGL_VENDOR_LIBRARY_FILENAMES": NVIDIA_EGL_VENDOR}
    else:
        skipped.append({"source": NVIDIA_EGL,
                        "why": f"no NVIDIA EGL vendor library ({NVIDIA_EGL_VENDOR}): no GPU on this machine"})
    return sources, skipped


def render_all_into(directory: str, names: list[str]) -> None:
    """The named references rendered into directory/NAME.png, and directory/environment.json:
    the work of a driver source's own process."""
    d = Path(directory)
    for req in reference_requests():
        if req["name"] in names:
            C.write_pixels(d / f"{req['name']}.png", render_request(req))
    files.write_json(d / "environment.json", environment())


def render_with_driver(requests: list[dict], variables: dict, tmp: str) -> tuple[dict, dict]:
    """({name: (H, W, 3) uint8}, environment) of the requests rendered in a process of their own
    with these driver variables."""
    import OpenImageIO as oiio

    d = tempfile.mkdtemp(dir=tmp)
    env = {k: v for k, v in os.environ.items() if k not in DRIVER_VARIABLES} | variables
    code = "import sys; from shadelab.qa.references import render_all_into; render_all_into(sys.argv[1], sys.argv[2:])"
    r = subprocess.run([sys.executable, "-c", code, d, *(q["name"] for q in requests)], env=env,
                       capture_output=True, text=True)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or ["no message"])[-1]
        raise RuntimeError(f"exit {r.returncode}: {last}")
    images = {q["name"]: np.asarray(C.open_image(os.path.join(d, q["name"] + ".png")).get_pixels(oiio.UINT8))
              for q in requests}
    return images, json.loads(Path(d, "environment.json").read_text())


def render_fresh_process(req: dict, tmp: str) -> np.ndarray:
    """The manifest's command line run as its own process: a repeat that shares no GL state, and
    proof that the recorded command makes the same picture."""
    import OpenImageIO as oiio

    out = os.path.join(tmp, req["name"] + ".png")
    argv = shlex.split(render_command(req))[1:-1] + [out]       # drop "shadelab"; -o into tmp
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    subprocess.run([sys.executable, "-m", "shadelab", *argv], check=True, env=env)
    return np.asarray(C.open_image(out).get_pixels(oiio.UINT8))


def drift_of(base: np.ndarray, other: np.ndarray, source: str, env: dict) -> tuple[dict, dict]:
    """The drift row of one source for one reference, and the per-pixel arrays the edge split
    needs: (row, {"d": steps, "range": neighbourhood range in steps, either image, "outside":
    steps outside the other image's neighbourhood})."""
    d = pixeldiff.steps(base, other)
    A, B = C.buf_from_array(base), C.buf_from_array(other)
    F = C.compare_bufs(A, B, C.Thresholds(), flip=True)
    lo_a, hi_a = C.neighbourhood_range(A, EDGE_PX)
    lo_b, hi_b = C.neighbourhood_range(B, EDGE_PX)
    rng = np.rint(255 * np.maximum(C.spread(lo_a, hi_a), C.spread(lo_b, hi_b))).astype(int)
    outside = np.rint(255 * C.outside_neighbourhood(base / 255.0, other / 255.0, lo_a, hi_a, lo_b, hi_b)).astype(int)
    over1 = d > 1
    row = {"source": source, "renderer": env.get("renderer", ""), "mesa_version": env.get("mesa_version", ""),
           "max_steps": int(d.max()), "pixels_differing": int((d > 0).sum()),
           "pixels_over_1_step": int(over1.sum()), "npixels": int(d.size),
           "flip_mean": F.flip_mean, "flip_max": F.flip_max,
           "range_min_over_1_step": int(rng[over1].min()) if over1.any() else None}
    return row, {"d": d, "range": rng, "outside": outside}


def edge_contrast(rows: list[dict]) -> float:
    """The portable edge contrast of one reference (RULE_PORTABLE): every pixel that drifted more
    than a step in any source lies at an edge, smooth shading (up to 30/255 across 3x3) does not."""
    r = [row["range_min_over_1_step"] for row in rows if row.get("range_min_over_1_step") is not None]
    if not r:
        return C.EDGE_CONTRAST
    return min(C.EDGE_CONTRAST, max(min(r) - 0.5, 1.5) / 255.0)


def split_at_edges(row: dict, arrays: dict, contrast: float) -> None:
    """Add row["edges"]: the row's drift at edges and off them, for the portable mode."""
    d, rng, outside = arrays["d"], arrays["range"], arrays["outside"]
    zone = rng > contrast * 255.0
    off = ~zone
    row["edges"] = {
        "px": EDGE_PX, "contrast": contrast, "pixels": int(zone.sum()),
        "differing": int((zone & (d > 0)).sum()), "over_1_step": int((zone & (d > 1)).sum()),
        "outside_max_steps": int(outside[zone].max()) if zone.any() else 0,
        "off_edges": {"max_steps": int(d[off].max()) if off.any() else 0,
                      "pixels_differing": int((off & (d > 0)).sum()),
                      "pixels_over_1_step": int((off & (d > 1)).sum()), "npixels": int(d.size)},
    }


def describe(row: dict) -> str:
    """One source's drift for one reference, in words."""
    if "max_steps" not in row:
        return f"{row['source']}: not measured ({row.get('skipped', '')})"
    text = f"{row['source']}: {row['max_steps']}/255 max, {row['pixels_differing']} px differ"
    e = row.get("edges")
    if e and row["pixels_differing"]:
        o = e["off_edges"]
        text += (f" ({e['differing']} at edges, {e['outside_max_steps']} steps outside the neighbourhood at most; "
                 f"off edges {o['max_steps']} max, {o['pixels_differing']} px)")
    return text


def measure(requests: list[dict], out: TextIO = sys.stdout) -> tuple[dict, list]:
    """Drift of each request through every source: ({name: rows}, [sources not measured]).
    Prints, per reference, the drift per source."""
    here = environment()
    drivers, skipped = driver_sources()
    per_image = {}
    with tempfile.TemporaryDirectory(prefix="shadelab-drift-") as tmp:
        driven = {}
        for label, variables in drivers.items():
            try:
                driven[label] = render_with_driver(requests, variables, tmp)
            except RuntimeError as e:
                skipped.append({"source": label, "why": f"its process failed: {e}"})
        for req in requests:
            base = render_request(req)
            others = [(SAME_PROCESS, render_request(req), here),
                      (FRESH_PROCESS, render_fresh_process(req, tmp), here),
                      (OSMESA, render_request(req, platform="osmesa"), here)]
            scene = request_scene(req)
            legacy_row = None
            if scene.shading == "phong" or scene.specular_model == "phong":
                legacy_row = {"source": LEGACY,
                              "skipped": "fixed-function GL lights per vertex: no Phong shading to compare"}
            else:
                others.append((LEGACY, render_request(req, backend="legacy"), here))
            others += [(label, images[req["name"]], env) for label, (images, env) in driven.items()]
            measured = [drift_of(base, px, label, env) for label, px, env in others]
            contrast = edge_contrast([r for r, _ in measured])
            for r, arrays in measured:
                split_at_edges(r, arrays, contrast)
            rows = [r for r, _ in measured]
            if legacy_row:
                rows.insert(3, legacy_row)
            per_image[req["name"]] = rows
            print(f"measured {req['name']} (portable edge contrast {contrast * 255:.1f}/255):", file=out)
            for r in rows:
                print(f"  {describe(r)}", file=out)
            out.flush()
    for s in skipped:
        print(f"not measured: {s['source']}: {s['why']}", file=out)
    return per_image, skipped


def this_stack(row: dict, env: dict) -> bool:
    """A drift row rendered with the references' renderer and Mesa version (exact mode's)."""
    return (row.get("renderer"), row.get("mesa_version")) == (env.get("renderer"), env.get("mesa_version"))


def summarize(per_image: dict, skipped: list) -> dict:
    """The manifest's "drift": where it was measured, the sources, the largest drift per source,
    and per mode its sources, rule and the figures every reference shares."""
    env = environment()
    measured = [r for rows in per_image.values() for r in rows if "max_steps" in r]
    exact = [r for r in measured if this_stack(r, env)]
    sources = sorted({r["source"] for r in measured})
    off = [r["edges"]["off_edges"] | {"max_steps": max(r["edges"]["off_edges"]["max_steps"],
                                                      r["edges"]["outside_max_steps"])} for r in measured]
    m = max(r["max_steps"] for r in off)
    fail = (m + 0.5) * STEP
    return {
        "date": today(), "environment": env, "sources": sources, "not_measured": skipped,
        "largest": {s: max(r["max_steps"] for r in measured if r["source"] == s) for s in sources},
        "renderers": {s: sorted({r["renderer"] for r in measured if r["source"] == s}) for s in sources},
        "modes": {
            EXACT: {"sources": sorted({r["source"] for r in exact}), "max_steps": max(r["max_steps"] for r in exact),
                    "thresholds": thresholds_from(exact), "rule": RULE_EXACT},
            PORTABLE: {"sources": sources, "edges": EDGE_PX, "max_steps_off_edges": m, "fail": fail,
                       "failpercent": 100.0 * max(row_share_beyond(r, fail) for r in off), "rule": RULE_PORTABLE},
        },
    }


def thresholds_from(measured: list[dict]) -> dict:
    """The exact thresholds the measured drift rows give (RULE_EXACT)."""
    max_steps = max(r["max_steps"] for r in measured)
    fail = (max_steps + 0.5) * STEP
    over = [row_share_beyond(r, fail) for r in measured]
    return {"fail": fail, "failpercent": 100.0 * max(over), "hardfail": fail, "warn": 0.5 * STEP,
            "warnpercent": 0.0}


def portable_thresholds(rows: list[dict], drift: dict) -> dict:
    """One reference's portable thresholds (RULE_PORTABLE) from its drift rows."""
    p = drift["modes"][PORTABLE]
    fail = p["fail"]
    measured = [r for r in rows if "edges" in r]
    contrasts = {r["edges"]["contrast"] for r in measured}
    if len(contrasts) != 1:
        raise UsageError("the drift rows of one reference disagree on its edge contrast: measure again")
    # pixels over fail at edges: a row counts those over 0 and over 1 step (an upper bound above 1)
    share = max((r["edges"]["over_1_step"] if fail >= STEP else r["edges"]["differing"]) / r["npixels"]
                for r in measured)
    return {"fail": fail, "failpercent": p["failpercent"], "hardfail": fail, "warn": 0.5 * STEP,
            "warnpercent": 0.0, "edges": p["edges"], "edge_contrast": contrasts.pop(),
            "edge_failpercent": EDGE_HEADROOM * 100.0 * share}


def thresholds_for(rows: list[dict], drift: dict) -> dict:
    """{"exact": ..., "portable": ...} for one reference."""
    return {EXACT: drift["modes"][EXACT]["thresholds"], PORTABLE: portable_thresholds(rows, drift)}


def row_share_beyond(row: dict, threshold: float) -> float:
    """The share of a drift row's pixels that differ by more than `threshold`: its counts over 0
    and over 1 step bound it (a row records no finer histogram)."""
    if row["max_steps"] * STEP <= threshold:
        return 0.0
    count = row["pixels_over_1_step"] if threshold >= STEP else row["pixels_differing"]
    return count / row["npixels"]


def largest_per_scene(per_image: dict) -> list[str]:
    """Lines: per source and scene, the largest drift of its references (steps max; px differing
    at edges; steps max off edges)."""
    scenes = {}
    for name, rows in per_image.items():
        for r in rows:
            if "max_steps" not in r:
                continue
            k = (r["source"], name.split("-")[0])
            e = r["edges"]
            cur = scenes.get(k, (0, 0, 0))
            scenes[k] = (max(cur[0], r["max_steps"]), max(cur[1], e["differing"]),
                         max(cur[2], e["off_edges"]["max_steps"], e["outside_max_steps"]))
    return [f"  {src} / {scene}: {a}/255 max, {b} px differ at edges, {c}/255 max off edges"
            for (src, scene), (a, b, c) in sorted(scenes.items())]
