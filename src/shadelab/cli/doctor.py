"""shadelab doctor [--json]: will shadelab render here, and if not, why.

Each way to a GL context is tried for real (shadelab.backends.glprobe: EGL on each headless platform
Mesa offers, OSMesa), then the roads `shadelab render` takes (shadelab.backends.fallback) as the render
itself opens them; then the Debian packages (debian-packages.txt, the list scripts/setup
installs), the environment variables that steer Mesa, llvmpipe's threads against the cores,
which mode the image tests use on this stack (shadelab.qa.manifest.image_mode), Chromium and
glslangValidator (the pages and the shader snippets), and the numpy backend, which needs no GL.

Exit status (shadelab.errors.EXIT_STATUSES, the user guide's "Exit statuses"): 0 when the default
render (the gl backend on EGL) starts as is; 3 when `shadelab render` renders only through a
fallback (gl on OSMesa, or numpy), with its one warning line; 1 when no road renders here.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from shadelab.backends import glprobe, native
from shadelab.backends.packages import package_of, packages
from shadelab.errors import FAIL, OK, STRICT

if TYPE_CHECKING:
    import argparse


def add_parser(sub: argparse._SubParsersAction) -> None:
    d = sub.add_parser("doctor", help="will it render here, and if not, why: each GL context, packages, tools",
                       description="Exit 0 when the default render (the gl backend on EGL) works as is, 3 when "
                                   "shadelab render works only through a fallback (gl on OSMesa, or numpy), 1 when "
                                   "nothing renders here.")
    d.add_argument("--json", action="store_true", help="the same facts as JSON")
    d.set_defaults(run=run)


# ------------------------------------------------------------------ facts

def egl_facts() -> dict:
    exts = native.client_extensions()
    offered = native.platforms(exts)
    probes = [glprobe.probe_egl(name).as_dict() for name in native.HEADLESS if name in offered]
    if not probes:     # no libEGL, or no headless platform: the device probe says which
        probes = [glprobe.probe_egl("device").as_dict()]
    return {"library": glprobe.loaded_path("libEGL.so.1"), "client_extensions": exts,
            "platforms": {name: {"needs": needs, "usable_here": _usable(name)} for name, needs in offered.items()},
            "devices": [_device(k, d) for k, d in enumerate(native.devices())], "probes": probes}


def _device(index: int, extensions: str) -> dict:
    """One EGL device (EGL_EXT_device_enumeration): what it is, from its extensions: Mesa's software
    device is EGL_MESA_device_software (llvmpipe), a GPU has EGL_EXT_device_drm."""
    names = extensions.split()
    kind = ("software: Mesa's llvmpipe, the CPU renderer" if "EGL_MESA_device_software" in names else
            "a GPU" if "EGL_EXT_device_drm" in names else None)
    return {"index": index, "kind": kind, "extensions": names}


def _usable(platform: str) -> bool:
    """Whether what the platform needs is here (the headless ones need nothing)."""
    if platform in native.HEADLESS:
        return True
    if platform == "gbm":
        return any(p.name.startswith("renderD") for p in Path("/dev/dri").glob("renderD*"))
    if platform in ("x11", "xcb"):
        return bool(os.environ.get("DISPLAY"))
    return bool(os.environ.get("WAYLAND_DISPLAY"))


def roads() -> list[dict]:
    """Each road of shadelab.backends.fallback.ROADS opened as `shadelab render` opens it."""
    from shadelab.backends import get_backend
    from shadelab.backends.fallback import LABEL, ROADS

    out = []
    for road in ROADS:
        entry = {"backend": road[0], "platform": road[1] if road[0] == "gl" else None, "label": LABEL[road]}
        try:
            with glprobe.captured_stderr():
                get_backend(*road)
            entry.update(ok=True)
        except glprobe.ContextError as e:
            entry.update(ok=False, cause=e.cause, fix=e.fix)
        except Exception as e:  # any other failure to open the road is the fact to report
            entry.update(ok=False, cause=native.one_line(e), fix=None)
        out.append(entry)
    return out


def cores() -> dict:
    """The CPUs: online, the ones this process may run on (what Mesa counts: src/util/u_cpu_detect.c
    sched_getaffinity), and the cgroup's CPU quota (what the kernel lets run at once)."""
    quota = None
    for path, parse in (("/sys/fs/cgroup/cpu.max", lambda t: t.split()),
                        ("/sys/fs/cgroup/cpu/cpu.cfs_quota_us", None)):
        try:
            text = Path(path).read_text()
        except OSError:
            continue
        if parse:
            limit, period = parse(text)
            quota = None if limit == "max" else int(limit) / int(period)
        else:
            limit = int(text)
            period = int(Path("/sys/fs/cgroup/cpu/cpu.cfs_period_us").read_text())
            quota = None if limit < 0 else limit / period
        break
    return {"online": os.cpu_count(), "usable": len(os.sched_getaffinity(0)), "cgroup_quota": quota}


def llvmpipe(probes: list[dict], cpu: dict) -> dict:
    """llvmpipe's rasterizer threads, counted in the probe's context, against the cores. llvmpipe
    starts one per CPU this process may run on, none on one CPU, LP_NUM_THREADS if set, at most
    LP_MAX_THREADS (src/gallium/drivers/llvmpipe/lp_screen.c llvmpipe_create_screen)."""
    counted = next((p for p in probes if p["ok"] and "llvmpipe" in p["renderer"] and p["threads"] is not None), None)
    threads = counted["threads"] if counted else None
    note = ""
    if threads is not None:
        limit = cpu["cgroup_quota"]
        if limit is not None and threads > max(1.0, limit):
            note = (f"{threads} threads for a CPU quota of {limit:g} cores: they cannot all run at once; "
                    f"LP_NUM_THREADS={max(1, int(limit))} matches the quota")
        elif threads > cpu["usable"]:
            note = f"{threads} threads for {cpu['usable']} usable cores (LP_NUM_THREADS is set)"
    return {"threads": threads, "counted_in": counted["name"] if counted else None,
            "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS"), "note": note or None, "cores": cpu}


def debian_packages() -> dict:
    names = [p for p, _, _ in packages()]
    if not shutil.which("dpkg-query"):
        return {"checked": False, "why": "no dpkg-query: not a Debian system", "missing": [], "install": None}
    r = subprocess.run(["dpkg-query", "-W", "-f=${Package} ${Status}\n", *names], capture_output=True, text=True)
    installed = {line.split()[0] for line in r.stdout.splitlines() if line.endswith(" installed")
                 and "ok installed" in line}
    missing = [n for n in names if n not in installed]
    return {"checked": True, "packages": names, "missing": missing,
            "install": f"sudo apt-get install {' '.join(missing)}" if missing else None}


def image_tests(default_ok: bool) -> dict:
    if not default_ok:
        return {"mode": None, "why": "they render with the gl backend on EGL, which does not start here, and fail"}
    from shadelab.errors import UsageError
    from shadelab.qa.manifest import image_mode

    try:
        with glprobe.captured_stderr():
            mode, why = image_mode()
    except UsageError as e:
        return {"mode": None, "why": str(e)}
    return {"mode": mode, "why": why}


def tool(name: str, path: str | None, version_args: list[str], what: str) -> dict:
    found = shutil.which(path or name)
    entry = {"name": name, "path": found, "for": what, "version": None}
    if found:
        try:
            r = subprocess.run([found, *version_args], capture_output=True, text=True, timeout=30)
            lines = (r.stdout or r.stderr).strip().splitlines()
            entry["version"] = lines[0].strip() if lines else None
        except (OSError, subprocess.TimeoutExpired) as e:
            entry["version"] = None
            entry["error"] = native.one_line(e)
    else:
        package = package_of(name)
        entry["fix"] = f"sudo apt-get install {package}" if package else f"install {name}"
    return entry


def numpy_backend() -> dict:
    """The numpy backend renders a small sphere: the road that needs no GL."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides

    try:
        image = get_backend("numpy", "egl").render(build_frame(with_overrides(load_scene("sphere"), width=32,
                                                                              height=32))).to_uint8()
        return {"ok": bool(np.any(image[..., :3] != image[0, 0, :3])), "numpy": np.__version__}
    except Exception as e:  # any failure of the road is the fact to report
        return {"ok": False, "numpy": np.__version__, "cause": native.one_line(e)}


# the backends beside the default's roads: what uses them, and how to get them
OTHER_BACKENDS = {"legacy": "fixed-function GL through PyOpenGL, the witness: shadelab check (default gl,legacy) "
                            "and bench",
                  "pyrender": "the peer (the peers extra): bench and check --backends ...,pyrender"}


def other_backends() -> dict:
    """legacy and pyrender, each started as check and bench start them (on EGL)."""
    from shadelab.backends import get_backend

    out = {}
    for name, what in OTHER_BACKENDS.items():
        entry = {"ok": False, "for": what, "cause": None}
        try:
            with glprobe.captured_stderr():
                get_backend(name, "egl")
            entry["ok"] = True
        except ImportError as e:
            entry["cause"] = f"not installed ({native.one_line(e)}): pip install -e '.[peers]'"
        except Exception as e:  # any failure to start is the fact to report
            entry["cause"] = native.one_line(e)
        out[name] = entry
    return out


def _nulls(value):
    """Every empty string of the facts as null: a fact not known, or none."""
    if isinstance(value, dict):
        return {k: _nulls(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_nulls(v) for v in value]
    return None if value == "" else value


def status(f: dict) -> int:
    """0: the default render starts as is; 3 (STRICT, render --strict's status for a fallback):
    shadelab render renders only through a fallback; 1: no road renders here."""
    d = f["default_render"]
    if d["ok"]:
        return OK
    return STRICT if d["uses"] else FAIL


def facts() -> dict:
    egl = egl_facts()
    osmesa = glprobe.probe_osmesa().as_dict()
    road = roads()
    default_ok = road[0]["ok"]
    used = next((r for r in road if r["ok"]), None)
    return _nulls({
        "default_render": {"ok": default_ok, "uses": used["label"] if used else None, "roads": road},
        "egl": egl, "osmesa": osmesa,
        "environment": {k: os.environ[k] for k in glprobe.ENVIRONMENT if k in os.environ},
        "llvmpipe": llvmpipe(egl["probes"] + [osmesa], cores()),
        "debian_packages": debian_packages(),
        "image_tests": image_tests(default_ok),
        "tools": [tool("chromium", "/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None,
                       ["--version"], "the pages, checked in a headless browser"),
                  tool("glslangValidator", None, ["--version"], "validation of the shaders and the pages' snippets")],
        "numpy_backend": numpy_backend(),
        "backends": other_backends(),
    })


# ------------------------------------------------------------------ the report

def _context_line(p: dict) -> str:
    name = p["name"].replace("egl-", "EGL ")
    if p["ok"]:
        n = p["threads"]
        threads = f", {n} llvmpipe thread{'' if n == 1 else 's'}" if n is not None else ""
        return (f"  {name}: starts a context: {p['renderer']}; OpenGL {p['gl_version']}; GLSL {p['glsl_version']}; "
                f"Mesa {p['mesa_version'] or '?'}{threads}")
    return f"  {name}: does not start: {p['cause']}" + (f"\n    fix: {p['fix']}" if p["fix"] else "")


def report(f: dict) -> list[str]:
    lines = []
    d = f["default_render"]
    if d["ok"]:
        lines.append("shadelab render: works here, with the gl backend on EGL (the default)")
    else:
        first = d["roads"][0]
        if d["uses"]:
            lines.append(f"shadelab render: works here only through a fallback, {d['uses']}: the default, the gl "
                         f"backend on EGL, does not start: {first['cause']}")
        else:
            lines.append(f"shadelab render: does not work here: no road renders; the default, the gl backend on "
                         f"EGL, does not start: {first['cause']}")
        if first["fix"]:
            lines.append(f"  fix: {first['fix']}")
        if d["uses"]:
            lines.append(f"  shadelab render falls back to {d['uses']} (one warning line); --backend gl or "
                         "--platform egl exit 2")
        for r in d["roads"][1:]:
            lines.append(f"  {r['label']}: " + ("starts" if r["ok"] else f"does not start: {r['cause']}"))
    egl = f["egl"]
    lines.append(f"EGL, the way to a GL context without a window ({egl['library'] or 'libEGL.so.1 not loaded'})")
    headless = [n for n, v in egl["platforms"].items() if n in native.HEADLESS]
    others = [f"{n} (needs {v['needs']})" for n, v in egl["platforms"].items() if n not in native.HEADLESS]
    lines.append(f"  headless platforms, the ones shadelab uses: {', '.join(headless) or 'none'}")
    if others:
        lines.append(f"  window-system platforms, not needed here (shadelab draws no window): {', '.join(others)}")
    for dev in egl["devices"]:
        lines.append(f"  device {dev['index']}: {dev['kind'] or 'unknown'}"
                     f"{' (the one shadelab takes)' if dev['index'] == 0 else ''}; extensions "
                     f"{' '.join(dev['extensions']) or 'none'}")
    lines += [_context_line(p) for p in egl["probes"]]
    lines.append("OSMesa, Mesa's off-screen library (the first fallback; --platform osmesa)")
    lines.append(_context_line(f["osmesa"]))
    lp = f["llvmpipe"]
    c = lp["cores"]
    quota = "no CPU quota" if c["cgroup_quota"] is None else f"a CPU quota of {c['cgroup_quota']:g} cores"
    if lp["threads"] is not None:
        how = (f"LP_NUM_THREADS={lp['LP_NUM_THREADS']}" if lp["LP_NUM_THREADS"] else
               "LP_NUM_THREADS unset: one per usable core, none when there is one")
        n = lp["threads"]
        lines.append(f"llvmpipe, Mesa's CPU renderer: {n} rasterizer thread{'' if n == 1 else 's'} ({how}); "
                     f"{c['online']} cores online, {c['usable']} usable by this process, {quota}")
        if lp["note"]:
            lines.append(f"  note: {lp['note']}")
    else:
        lines.append("llvmpipe, Mesa's CPU renderer: threads not counted (no llvmpipe context started, or its "
                     f"screen was open before); {c['online']} cores online, {c['usable']} usable")
    if f["environment"]:
        lines.append("environment: " + " ".join(f"{k}={v}" for k, v in f["environment"].items()))
    p = f["debian_packages"]
    if not p["checked"]:
        lines.append(f"Debian packages: not checked ({p['why']})")
    elif p["missing"]:
        lines.append(f"Debian packages: missing {' '.join(p['missing'])}: {p['install']}")
    else:
        lines.append(f"Debian packages: all {len(p['packages'])} installed")
    t = f["image_tests"]
    lines.append(f"image tests: {t['mode'] + ' mode' if t['mode'] else 'cannot run'}: {t['why']}")
    for tl in f["tools"]:
        lines.append(f"{tl['name']} ({tl['for']}): " + (f"{tl['path']}, {tl['version']}" if tl["path"]
                                                        else f"not found: {tl['fix']}"))
    n = f["numpy_backend"]
    lines.append("numpy backend (no GL, --backend numpy): " + ("renders" if n["ok"] else
                                                               f"does not render: {n.get('cause')}")
                 + f" (numpy {n['numpy']})")
    for name, b in f["backends"].items():
        lines.append(f"{name} backend ({b['for']}): " + ("starts" if b["ok"] else f"does not start: {b['cause']}"))
    return lines


def run(args: argparse.Namespace) -> int:
    f = facts()
    if args.json:
        print(json.dumps(f, indent=2))
    else:
        print("\n".join(report(f)))
    sys.stdout.flush()
    return status(f)

