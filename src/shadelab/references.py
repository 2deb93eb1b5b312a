"""The reference set: reference_images/NAME.png made by the gl backend on EGL, and manifest.json
recording for each the exact render request and its command line, where it was made (renderer,
Mesa version, CPU vendor, date), the drift measured for it and the thresholds derived from it,
for two modes:

- exact: this stack (the references' renderer and Mesa version): every pixel judged, the
  thresholds from the drift of the roads that must give this stack's picture (repeats, a fresh
  process, OSMesa, the fixed-function witness, llvmpipe on one thread);
- portable: another rasterizer: the pixels at edges judged apart (shadelab.compare, --edges),
  the thresholds from the drift of every source, other rasterizers included (llvmpipe with
  128-bit vectors, softpipe; NVIDIA EGL where its vendor library is installed).

    python -m shadelab.references [--measure | --failing] [--dry-run] [NAME ...]    (scripts/update-references)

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

import argparse
import datetime
import json
import os
import platform as _platform
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import numpy as np

from shadelab import compare as C
from shadelab import files
from shadelab.errors import UsageError

if TYPE_CHECKING:
    from shadelab.scene import Scene

ROOT = Path(__file__).resolve().parent.parent.parent
MANIFEST = "manifest.json"
STEP = 1.0 / 255.0
EXACT, PORTABLE = "exact", "portable"
MODES = (EXACT, PORTABLE)
MODE_ENV = "SHADELAB_IMAGE_MODE"
EDGE_PX = 1                 # two rasterizers place an edge at most a pixel apart (measured: softpipe)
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


def reference_dir() -> Path:
    """SHADELAB_REFERENCE_DIR when set (tests point it at a copy), else reference_images/."""
    return Path(os.environ.get("SHADELAB_REFERENCE_DIR") or ROOT / "reference_images")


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


def gl_samples(platform: str = "egl") -> int:
    """Samples per pixel of the framebuffer the gl backend renders references into."""
    from shadelab.backends import get_backend

    gl = get_backend("gl", platform)
    with gl.ctx:
        fbo = gl.target(16, 16, False)
        return int(fbo.samples)          # GL_SAMPLES of the bound framebuffer


def environment(platform: str = "egl") -> dict:
    """Where a reference was made: renderer string, Mesa version, CPU vendor and model."""
    from shadelab.backends import get_backend

    ctx = get_backend("gl", platform).ctx
    with ctx:                  # current: after a render another context may be
        info = ctx.info
    version = info.get("GL_VERSION", "")
    m = re.search(r"Mesa (\d+\.\d+\.\d+\S*)", version)
    cpu = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            k, _, v = line.partition(":")
            k = k.strip()
            if k in ("vendor_id", "model name") and k not in cpu:
                cpu[k] = v.strip()
    except OSError:
        pass
    return {"renderer": info.get("GL_RENDERER", ""), "gl_version": version,
            "mesa_version": m.group(1) if m else "", "cpu_vendor": cpu.get("vendor_id", _platform.processor()),
            "cpu_model": cpu.get("model name", ""), "machine": _platform.machine()}


def load_manifest(directory: str | Path | None = None) -> dict:
    path = Path(directory or reference_dir()) / MANIFEST
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        return {"images": {}}
    except (OSError, ValueError) as e:
        raise UsageError(f"cannot read {path}: {e}") from None


def save_manifest(manifest: dict, directory: str | Path | None = None) -> None:
    files.write_json(Path(directory or reference_dir()) / MANIFEST, manifest)


def today() -> str:
    return datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def thresholds_of(entry: dict, mode: str = EXACT) -> dict:
    """A manifest entry's thresholds for `mode` (a manifest from before the two modes held one
    flat set: the exact one)."""
    th = entry["thresholds"]
    if "fail" in th:                       # the earlier, single-mode layout
        th = {EXACT: th}
    if mode not in th:
        raise UsageError(f"the manifest has no {mode} thresholds for {entry.get('file')}: "
                         "run scripts/update-references --measure")
    return th[mode]


def image_mode(manifest: dict | None = None) -> tuple[str, str]:
    """(mode, why): `exact` when this run's renderer and Mesa version are the manifest's,
    `portable` otherwise; SHADELAB_IMAGE_MODE=exact|portable forces one."""
    forced = os.environ.get(MODE_ENV)
    if forced:
        if forced not in MODES:
            raise UsageError(f"{MODE_ENV} must be one of {', '.join(MODES)}, got {forced!r}")
        return forced, f"forced by {MODE_ENV}={forced}"
    manifest = manifest if manifest is not None else load_manifest()
    made = manifest.get("drift", {}).get("environment") or next(iter(manifest.get("images", {}).values()), {})
    here = environment()
    ours = f"{here['renderer']}, Mesa {here['mesa_version']}"
    theirs = f"{made.get('renderer')}, Mesa {made.get('mesa_version')}"
    if (made.get("renderer"), made.get("mesa_version")) == (here["renderer"], here["mesa_version"]):
        return EXACT, f"this run's renderer is the references' ({ours})"
    return PORTABLE, f"this run renders with {ours}; the references were made with {theirs}"


def compare_with_reference(name: str, new: np.ndarray, directory: str | Path | None = None,
                           flip: bool = True, mode: str = EXACT) -> tuple:
    """(Comparison, reference ImageBuf, new ImageBuf) for one reference and a fresh render."""
    directory = Path(directory or reference_dir())
    return compare_with_reference_entry(load_manifest(directory)["images"][name], new, directory, flip, name,
                                        mode)


def compare_with_reference_entry(entry: dict, new: np.ndarray, directory: str | Path | None = None,
                                 flip: bool = True, name: str | None = None, mode: str = EXACT) -> tuple:
    directory = Path(directory or reference_dir())
    name = name or Path(entry["file"]).stem
    ref = C.open_image(directory / entry["file"])
    buf = C.buf_from_array(new)
    c = C.compare_bufs(ref, buf, C.Thresholds.from_dict(thresholds_of(entry, mode)), f"reference {name}",
                       "new render", flip=flip)
    return c, ref, buf


# ------------------------------------------------------------------------------ drift

def steps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-pixel largest channel difference of two uint8 renders, in 1/255 steps."""
    return np.abs(a.astype(int) - b.astype(int)).max(axis=-1)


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
RULE_PORTABLE = (f"edges = {EDGE_PX} px (shadelab.compare --edges): a pixel whose 3x3 neighbourhood, in either "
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
    code = "import sys; from shadelab.references import render_all_into; render_all_into(sys.argv[1], sys.argv[2:])"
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
    d = steps(base, other)
    A, B = C.buf_from_array(base), C.buf_from_array(other)
    F = C.compare_bufs(A, B, C.Thresholds(), flip=True)
    lo_a, hi_a = C.neighbourhood_range(A, EDGE_PX)
    lo_b, hi_b = C.neighbourhood_range(B, EDGE_PX)
    rng = np.rint(255 * np.maximum((hi_a - lo_a).max(axis=-1), (hi_b - lo_b).max(axis=-1))).astype(int)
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
                       "failpercent": 100.0 * max(share_over(r, fail) for r in off), "rule": RULE_PORTABLE},
        },
    }


def thresholds_from(measured: list[dict]) -> dict:
    """The exact thresholds the measured drift rows give (RULE_EXACT)."""
    max_steps = max(r["max_steps"] for r in measured)
    fail = (max_steps + 0.5) * STEP
    over = [share_over(r, fail) for r in measured]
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


def share_over(row: dict, threshold: float) -> float:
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


def mesa_report() -> str:
    """One line: the renderer and Mesa here, whether the manifest's references were made with the
    same, and so which mode the image tests use here."""
    here = environment()
    manifest = load_manifest()
    made = manifest.get("drift", {}).get("environment", {})
    line = f"Mesa {here['mesa_version'] or '?'} ({here['renderer']})"
    if not made:
        return f"{line}; no reference manifest to compare with"
    mode, _ = image_mode(manifest)
    if (made.get("mesa_version"), made.get("renderer")) == (here["mesa_version"], here["renderer"]):
        return f"{line}: the references were made with this Mesa; the image tests use {mode} mode"
    return (f"{line}; the references were made with Mesa {made.get('mesa_version')} ({made.get('renderer')}): "
            f"the image tests use {mode} mode (edges excused)")


# ------------------------------------------------------------------------------ update

ENTRY_KEYS = ("file", "request", "command", "renderer", "gl_version", "mesa_version", "cpu_vendor", "cpu_model",
              "date", "samples", "thresholds", "drift")


def update(names: list[str], remeasure: bool = False, dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    directory = reference_dir()
    directory.mkdir(parents=True, exist_ok=True)
    manifest = load_manifest(directory)          # other top-level keys ride along untouched
    images = manifest.setdefault("images", {})
    requests = reference_requests()
    known = {r["name"] for r in requests}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UsageError(f"unknown reference {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    chosen = [r for r in requests if not names or r["name"] in names]

    # every reference's drift rows: measured now, or as the manifest holds them
    rows = {n: images[n]["drift"] for n in known if n in images and any("edges" in r for r in images[n]["drift"])}
    two_modes = "modes" in manifest.get("drift", {})
    todo = requests if (remeasure or not two_modes) else [r for r in requests if r["name"] not in rows]
    fresh = {}
    if todo:
        fresh, skipped = measure(todo, out)
        rows.update(fresh)
        manifest["drift"] = summarize({n: rows[n] for n in known if n in rows}, skipped)
        print("largest drift per source and scene:", file=out)
        for line in largest_per_scene(rows):
            print(line, file=out)
    drift = manifest["drift"]
    env = environment()
    samples = gl_samples()

    counts = {"added": 0, "changed": 0, "unchanged": 0}
    for req in chosen:
        name, file = req["name"], req["name"] + ".png"
        path = directory / file
        new = render_request(req)
        th = thresholds_for(rows[name], drift)
        if path.exists() and name in images:
            c, _, _ = compare_with_reference_entry(images[name] | {"thresholds": th}, new, directory)
            if c.passed:
                counts["unchanged"] += 1
                images[name]["thresholds"] = th           # the thresholds follow the measurement
                images[name]["samples"] = samples
                for old in ("multisampling", "text"):     # literals earlier manifests carried
                    images[name].pop(old, None)
                if name in fresh:
                    images[name]["drift"] = fresh[name]
                print(f"unchanged {name}: {c.summary()}", file=out)
                continue
            status, how = "changed", c.summary()
        elif path.exists():
            status, how = "changed", "not in the manifest"
        else:
            status, how = "added", "no reference yet"
        counts[status] += 1
        print(f"{status} {name}: {how}" + (" (dry run: not written)" if dry_run else ""), file=out)
        if dry_run:
            continue
        C.write_pixels(path, new)
        h, w = new.shape[:2]
        images[name] = {k: v for k, v in images.get(name, {}).items() if k not in ENTRY_KEYS} | {
            "file": file,
            "request": {"scene": req["scene"], "overrides": req["overrides"], "backend": req["backend"],
                        "platform": req["platform"], "size": [w, h], "float_target": False},
            "command": render_command(req),
            "renderer": env["renderer"], "gl_version": env["gl_version"], "mesa_version": env["mesa_version"],
            "cpu_vendor": env["cpu_vendor"], "cpu_model": env["cpu_model"], "date": today(),
            "samples": samples,
            "thresholds": th,
            "drift": rows[name],
        }
    for name in sorted(set(images) - known):
        print(f"stale {name}: in the manifest but no longer requested (left alone)", file=out)
    manifest["images"] = dict(sorted(images.items()))
    if not dry_run:
        save_manifest(manifest, directory)
    print(f"{counts['added']} added, {counts['changed']} changed, {counts['unchanged']} unchanged"
          + (" (dry run)" if dry_run else ""), file=out)
    return 0


def difference(ref_px: np.ndarray, new: np.ndarray) -> str:
    """Where and by how much a fresh render differs from its reference, in words."""
    if ref_px.shape != new.shape:
        return f"size {ref_px.shape[1]}x{ref_px.shape[0]} -> {new.shape[1]}x{new.shape[0]}"
    d = steps(ref_px, new)
    ys, xs = np.nonzero(d)
    if not len(xs):
        return "no pixel differs"
    return (f"{len(xs)} px differ ({100.0 * len(xs) / d.size:.3f}%), max {int(d.max())}/255, mean "
            f"{d[d > 0].mean():.1f}/255 where they differ; over 1, 4, 16, 64 steps: "
            f"{', '.join(str(int((d > k).sum())) for k in (1, 4, 16, 64))}; within x {xs.min()}..{xs.max()}, "
            f"y {ys.min()}..{ys.max()} (row 0 at the top)")


def update_failing(names: list[str], dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    """Rewrite only the references whose image test fails (tests/test_images.py: this run's mode,
    the manifest's thresholds), printing the difference of each before it is written. A missing
    reference is not added and nothing is measured: each rewritten entry keeps its thresholds and
    drift, and takes this run's render, command and environment."""
    import OpenImageIO as oiio

    directory = reference_dir()
    manifest = load_manifest(directory)
    images = manifest.get("images", {})
    requests = {r["name"]: r for r in reference_requests()}
    unknown = [n for n in names if n not in requests]
    if unknown:
        raise UsageError(f"unknown reference {', '.join(unknown)} (known: {', '.join(sorted(requests))})")
    mode, why = image_mode(manifest)
    print(f"judging in {mode} mode ({why})", file=out)
    env, samples = None, None
    counts = {"rewritten": 0, "passing": 0, "missing": 0}
    for name in names or sorted(requests):
        req, path = requests[name], directory / f"{name}.png"
        if name not in images or not path.exists():
            counts["missing"] += 1
            print(f"missing {name}: not added (--failing rewrites failing references only; run without it to add "
                  "missing ones)", file=out)
            continue
        new = render_request(req)
        c, ref, _ = compare_with_reference_entry(images[name], new, directory, flip=False, name=name, mode=mode)
        if c.passed:
            counts["passing"] += 1
            print(f"passes {name}: left alone", file=out)
            continue
        counts["rewritten"] += 1
        ref_px = np.asarray(ref.get_pixels(oiio.UINT8))[..., :3]
        print(f"fails {name}: {c.reason}; {c.summary()}", file=out)
        print(f"  difference: {difference(ref_px, new)}", file=out)
        if dry_run:
            print(f"  (dry run: {file_name(name)} not written)", file=out)
            continue
        env = env or environment()
        samples = samples if samples is not None else gl_samples()
        C.write_pixels(path, new)
        h, w = new.shape[:2]
        images[name] = images[name] | {
            "request": {"scene": req["scene"], "overrides": req["overrides"], "backend": req["backend"],
                        "platform": req["platform"], "size": [w, h], "float_target": False},
            "command": render_command(req), "renderer": env["renderer"], "gl_version": env["gl_version"],
            "mesa_version": env["mesa_version"], "cpu_vendor": env["cpu_vendor"], "cpu_model": env["cpu_model"],
            "date": today(), "samples": samples}
        print(f"  wrote {file_name(name)}", file=out)
    if counts["rewritten"] and not dry_run:
        save_manifest(manifest, directory)
    print(f"{counts['rewritten']} failing rewritten, {counts['passing']} passing left alone, {counts['missing']} "
          "missing not added" + (" (dry run)" if dry_run else ""), file=out)
    return 0


def file_name(name: str) -> str:
    return f"{name}.png"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/update-references",
                                description="Rewrite only the references that are missing or fail; say by how much.")
    p.add_argument("names", nargs="*", metavar="NAME", help="only these references (default: all)")
    p.add_argument("--measure", action="store_true",
                   help="measure the drift again (every source, both modes) and derive the thresholds from it")
    p.add_argument("--dry-run", action="store_true", help="say what would change, write nothing")
    p.add_argument("--failing", action="store_true",
                   help="rewrite only the references whose image test fails (this run's mode, the manifest's "
                        "thresholds), printing each one's difference first; add nothing, measure nothing")
    p.add_argument("--mesa", action="store_true",
                   help="only say which Mesa renders here, whether the references were made with it, "
                        "and so which mode the image tests use")
    args = p.parse_args(argv)
    try:
        if args.mesa:
            print(mesa_report())
            return 0
        if args.failing:
            if args.measure:
                raise UsageError("--failing keeps the measured thresholds: it cannot be combined with --measure")
            return update_failing(args.names, args.dry_run)
        return update(args.names, args.measure, args.dry_run)
    except UsageError as e:
        print(f"update-references: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
