"""The reference set: reference_images/NAME.png made by the gl backend on EGL, and manifest.json
recording for each the exact render request and its command line, where it was made (renderer,
Mesa version, CPU vendor, date), the drift measured for it and the thresholds derived from it.

    python -m shadelab.references [--measure] [--dry-run] [NAME ...]    (scripts/update-references)

rewrites only the references that are missing or fail against a fresh render and says, for
each, what changed and by how much; --measure measures the drift again (repeated renders, a
fresh process running the manifest's command, OSMesa instead of EGL, the fixed-function witness
instead of GLSL) and derives the thresholds from it. SHADELAB_REFERENCE_DIR points it at
another directory (the tests use a copy).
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

# Each chapter scene in each shading, plus the chapter's toggles that change its picture.
# ("specular off" changes only the specular scene: the others have no specular material.)
MOVED_LIGHT = (-3.0, 4.0, 5.0, 1.0)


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

    info = get_backend("gl", platform).ctx.info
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


def compare_with_reference(name: str, new: np.ndarray, directory: str | Path | None = None,
                           flip: bool = True) -> tuple:
    """(Comparison, reference ImageBuf, new ImageBuf) for one reference and a fresh render."""
    directory = Path(directory or reference_dir())
    return compare_with_reference_entry(load_manifest(directory)["images"][name], new, directory, flip, name)


def compare_with_reference_entry(entry: dict, new: np.ndarray, directory: str | Path | None = None,
                                 flip: bool = True, name: str | None = None) -> tuple:
    directory = Path(directory or reference_dir())
    name = name or Path(entry["file"]).stem
    ref = C.open_image(directory / entry["file"])
    buf = C.buf_from_array(new)
    c = C.compare_bufs(ref, buf, C.Thresholds.from_dict(entry["thresholds"]), f"reference {name}", "new render",
                       flip=flip)
    return c, ref, buf


# ------------------------------------------------------------------------------ drift

def steps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-pixel largest channel difference of two uint8 renders, in 1/255 steps."""
    return np.abs(a.astype(int) - b.astype(int)).max(axis=-1)


def drift_of(base: np.ndarray, other: np.ndarray, source: str) -> dict:
    d = steps(base, other)
    F = C.compare_bufs(C.buf_from_array(base), C.buf_from_array(other), C.Thresholds(), flip=True)
    return {"source": source, "max_steps": int(d.max()), "pixels_differing": int((d > 0).sum()),
            "pixels_over_1_step": int((d > 1).sum()), "npixels": int(d.size),
            "flip_mean": F.flip_mean, "flip_max": F.flip_max}


def render_fresh_process(req: dict, tmp: str) -> np.ndarray:
    """The manifest's command line run as its own process: a repeat that shares no GL state, and
    proof that the recorded command makes the same picture."""
    import OpenImageIO as oiio

    out = os.path.join(tmp, req["name"] + ".png")
    argv = shlex.split(render_command(req))[1:-1] + [out]       # drop "shadelab"; -o into tmp
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    subprocess.run([sys.executable, "-m", "shadelab", *argv], check=True, env=env)
    return np.asarray(C.open_image(out).get_pixels(oiio.UINT8))


def measure(requests: list[dict], out: TextIO = sys.stdout) -> tuple[dict, dict]:
    """Drift of the same request through the roads that must agree with the reference, and the
    thresholds it gives: (drift summary, {name: drift rows})."""
    per_image = {}
    with tempfile.TemporaryDirectory(prefix="shadelab-drift-") as tmp:
        for req in requests:
            base = render_request(req)
            rows = [drift_of(base, render_request(req), "repeat, same process (EGL)"),
                    drift_of(base, render_fresh_process(req, tmp),
                             "repeat, fresh process running the manifest's command (EGL)"),
                    drift_of(base, render_request(req, platform="osmesa"), "OSMesa instead of EGL")]
            scene = request_scene(req)
            if scene.shading == "phong" or scene.specular_model == "phong":
                rows.append({"source": "legacy (fixed-function GL) instead of GLSL",
                             "skipped": "fixed-function GL lights per vertex: no Phong shading to compare"})
            else:
                rows.append(drift_of(base, render_request(req, backend="legacy"),
                                     "legacy (fixed-function GL) instead of GLSL"))
            per_image[req["name"]] = rows
            print(f"measured {req['name']}: " + "; ".join(
                f"{r['source']}: {r['max_steps']} steps max, {r['pixels_differing']} px differ"
                if "max_steps" in r else f"{r['source']}: skipped" for r in rows), file=out, flush=True)
    measured = [r for rows in per_image.values() for r in rows if "max_steps" in r]
    max_steps = max(r["max_steps"] for r in measured)
    sources = sorted({r["source"] for rows in per_image.values() for r in rows})
    drift = {
        "date": today(), "environment": environment(),
        "max_steps": max_steps, "thresholds": thresholds_from(measured),
        "sources": sources,
        "largest": {src: max((r["max_steps"] for r in measured if r["source"] == src), default=None)
                    for src in sources},
        "rule": ("fail = (largest per-pixel drift measured, in 1/255 steps, + 0.5) / 255, so a pixel "
                 "one quantisation step further off fails; failpercent = the largest share of pixels "
                 "over fail in any measured drift; hardfail = fail; warn = half a step: every pixel "
                 "that moved at all is counted as a warning. FLIP is reported, not judged."),
    }
    return drift, per_image


def thresholds_from(measured: list[dict]) -> dict:
    """The thresholds the measured drift rows give (see the rule in measure)."""
    max_steps = max(r["max_steps"] for r in measured)
    fail = (max_steps + 0.5) * STEP
    over = [share_over(r, fail) for r in measured]
    return {"fail": fail, "failpercent": 100.0 * max(over), "hardfail": fail, "warn": 0.5 * STEP,
            "warnpercent": 0.0}


def share_over(row: dict, threshold: float) -> float:
    """The share of a drift row's pixels that differ by more than `threshold`: its counts over 0
    and over 1 step bound it (a row records no finer histogram)."""
    if row["max_steps"] * STEP <= threshold:
        return 0.0
    count = row["pixels_over_1_step"] if threshold >= STEP else row["pixels_differing"]
    return count / row["npixels"]


def mesa_report() -> str:
    """One line: the renderer and Mesa here, and whether the manifest's references were made with
    the same (the image tests are bit-exact to one stack)."""
    here = environment()
    made = load_manifest().get("drift", {}).get("environment", {})
    line = f"Mesa {here['mesa_version'] or '?'} ({here['renderer']})"
    if not made:
        return f"{line}; no reference manifest to compare with"
    if (made.get("mesa_version"), made.get("renderer")) == (here["mesa_version"], here["renderer"]):
        return f"{line}: the references were made with this Mesa"
    return (f"{line}; the references were made with Mesa {made.get('mesa_version')} ({made.get('renderer')}): "
            "expect the image tests' exact thresholds to fail here")


# ------------------------------------------------------------------------------ update

def update(names: list[str], remeasure: bool = False, dry_run: bool = False, out: TextIO = sys.stdout) -> int:
    directory = reference_dir()
    directory.mkdir(parents=True, exist_ok=True)
    manifest = load_manifest(directory)
    images = manifest.setdefault("images", {})
    requests = reference_requests()
    known = {r["name"] for r in requests}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UsageError(f"unknown reference {', '.join(unknown)} (known: {', '.join(sorted(known))})")
    chosen = [r for r in requests if not names or r["name"] in names]

    per_image = {}
    if remeasure or "drift" not in manifest:
        manifest["drift"], per_image = measure(requests, out)
    th_dict = manifest["drift"]["thresholds"]
    env = environment()
    samples = gl_samples()

    counts = {"added": 0, "changed": 0, "unchanged": 0}
    for req in chosen:
        name, file = req["name"], req["name"] + ".png"
        path = directory / file
        new = render_request(req)
        if path.exists() and name in images:
            c, _, _ = compare_with_reference_entry(images[name] | {"thresholds": th_dict}, new, directory)
            if c.passed:
                counts["unchanged"] += 1
                images[name]["thresholds"] = th_dict      # the thresholds follow the measurement
                images[name]["samples"] = samples
                for old in ("multisampling", "text"):     # literals earlier manifests carried
                    images[name].pop(old, None)
                if name in per_image:
                    images[name]["drift"] = per_image[name]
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
        images[name] = {
            "file": file,
            "request": {"scene": req["scene"], "overrides": req["overrides"], "backend": req["backend"],
                        "platform": req["platform"], "size": [w, h], "float_target": False},
            "command": render_command(req),
            "renderer": env["renderer"], "gl_version": env["gl_version"], "mesa_version": env["mesa_version"],
            "cpu_vendor": env["cpu_vendor"], "cpu_model": env["cpu_model"], "date": today(),
            "samples": samples,
            "thresholds": th_dict,
            "drift": per_image.get(name, images.get(name, {}).get("drift", [])),
        }
    for name in sorted(set(images) - known):
        print(f"stale {name}: in the manifest but no longer requested (left alone)", file=out)
    manifest["images"] = dict(sorted(images.items()))
    if not dry_run:
        save_manifest(manifest, directory)
    print(f"{counts['added']} added, {counts['changed']} changed, {counts['unchanged']} unchanged"
          + (" (dry run)" if dry_run else ""), file=out)
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="scripts/update-references",
                                description="Rewrite only the references that are missing or fail; say by how much.")
    p.add_argument("names", nargs="*", metavar="NAME", help="only these references (default: all)")
    p.add_argument("--measure", action="store_true",
                   help="measure the drift again and derive the thresholds from it")
    p.add_argument("--dry-run", action="store_true", help="say what would change, write nothing")
    p.add_argument("--mesa", action="store_true",
                   help="only say which Mesa renders here and whether the references were made with it")
    args = p.parse_args(argv)
    try:
        if args.mesa:
            print(mesa_report())
            return 0
        return update(args.names, args.measure, args.dry_run)
    except UsageError as e:
        print(f"update-references: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
