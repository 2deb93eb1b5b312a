"""shadelab doctor on this machine, and under real faults in their own processes: each line names
the cause that was found, and --json holds the same facts as the text."""

import json
import os
import re
from pathlib import Path

import pytest

from shadelab.backends import glprobe
from shadelab.backends.packages import package_of, packages
from shadelab.cli import doctor

from helpers import run_cli

ROOT = Path(__file__).resolve().parent.parent


def doctor_json(env: dict) -> tuple[int, dict]:
    r = run_cli("doctor", "--json", env=env)
    assert r.returncode in (0, 1, 3), r.stderr
    assert r.returncode == doctor.status(json.loads(r.stdout)) and "Traceback" not in r.stderr
    return r.returncode, json.loads(r.stdout)


@pytest.mark.process
def test_this_machine():
    """Each in a fresh process, as a user runs it (llvmpipe's threads are counted as its first
    context starts them)."""
    status, facts = doctor_json({})
    assert status == 0
    r = run_cli("doctor")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    text = r.stdout
    assert text.splitlines() == doctor.report(facts)      # the text and --json: the same facts
    assert "shadelab render: works here, with the gl backend on EGL (the default)" in text
    assert facts["default_render"] == {**facts["default_render"], "ok": True, "uses": "the gl backend on EGL"}
    probes = {p["name"]: p for p in facts["egl"]["probes"] + [facts["osmesa"]]}
    assert set(probes) >= {"egl-device", "egl-surfaceless", "osmesa"}     # Mesa offers both headless platforms
    for p in probes.values():
        assert p["ok"], p
        assert p["renderer"] in text and glprobe.version_of(p["glsl_version"]) >= (3, 30)
        assert re.fullmatch(r"\d+\.\d+\.\d+\S*", p["mesa_version"]), p
    # llvmpipe's threads as Mesa decides them (lp_screen.c): one per CPU this process may run on,
    # none on one, LP_NUM_THREADS when set
    usable = len(os.sched_getaffinity(0))
    expected = int(os.environ.get("LP_NUM_THREADS", usable if usable > 1 else 0))
    assert facts["llvmpipe"]["threads"] == min(expected, 32), facts["llvmpipe"]    # LP_MAX_THREADS, lp_limits.h
    assert f"llvmpipe, Mesa's CPU renderer: {facts['llvmpipe']['threads']} rasterizer threads" in text
    mode = facts["image_tests"]["mode"]
    assert mode in ("exact", "portable") and f"image tests: {mode} mode: " in text
    assert facts["numpy_backend"]["ok"] and "numpy backend (no GL, --backend numpy): renders" in text
    missing = facts["debian_packages"]["missing"]
    assert ("Debian packages: all" in text) == (not missing)


@pytest.mark.process
def test_missing_driver_path_is_named():
    status, facts = doctor_json({"LIBGL_DRIVERS_PATH": "/nonexistent"})
    assert status == 3                                   # shadelab render works, through the fallback
    first = facts["default_render"]["roads"][0]
    assert not first["ok"] and first["cause"].startswith("LIBGL_DRIVERS_PATH=/nonexistent: /nonexistent does not "
                                                         "exist, and Mesa's loader looks for swrast_dri.so only there")
    assert first["fix"].startswith("unset LIBGL_DRIVERS_PATH")
    assert facts["default_render"]["uses"] == "the gl backend on OSMesa"
    assert all(p["cause"] == first["cause"] and p["step"] == "initialize" for p in facts["egl"]["probes"])
    assert any("swrast_dri.so" in x for p in facts["egl"]["probes"] for x in p["log"])   # Mesa's own words kept
    assert facts["osmesa"]["ok"]
    assert facts["image_tests"]["mode"] is None
    text = "\n".join(doctor.report(facts))
    assert f"does not start: {first['cause']}" in text and "falls back to the gl backend on OSMesa" in text
    assert text.startswith("shadelab render: works here only through a fallback, the gl backend on OSMesa: ")


@pytest.mark.process
def test_gl_version_override_is_named():
    status, facts = doctor_json({"MESA_GL_VERSION_OVERRIDE": "3.0"})
    assert status == 3
    for p in facts["egl"]["probes"] + [facts["osmesa"]]:
        assert not p["ok"] and p["gl_version"].startswith("3.0 Mesa"), p        # what the context Mesa gave says
        assert "below 3.3" in p["cause"] and "MESA_GL_VERSION_OVERRIDE=3.0 caps it" in p["cause"]
        assert p["fix"] == "unset MESA_GL_VERSION_OVERRIDE"
    assert facts["default_render"]["uses"] == "the numpy backend (no GL)"
    assert facts["environment"] == {**facts["environment"], "MESA_GL_VERSION_OVERRIDE": "3.0"}


@pytest.mark.process
def test_unloadable_libraries_are_named(tmp_path):
    """libEGL and libOSMesa (both its sonames) that dlopen refuses: each named with dlerror's words."""
    d = tmp_path / "lib"
    d.mkdir()
    for name in ("libEGL.so.1", "libOSMesa.so.8", "libOSMesa.so.6"):
        (d / name).write_text("not an ELF file\n")
    status, facts = doctor_json({"LD_LIBRARY_PATH": str(d)})
    assert status == 3
    [probe] = facts["egl"]["probes"]
    osmesa = facts["osmesa"]
    for p, lib in ((probe, "libEGL.so.1"), (osmesa, "libOSMesa.so.8")):
        assert p["step"] == "load" and p["cause"].startswith(f"{lib} cannot be loaded (dlopen: {d}/{lib}: "), p
        assert p["fix"] == f"{d}/{lib} comes from LD_LIBRARY_PATH={d}: remove it from LD_LIBRARY_PATH"
    assert facts["egl"]["platforms"] == {}
    assert facts["default_render"]["uses"] == "the numpy backend (no GL)" and facts["numpy_backend"]["ok"]


def test_packages_come_from_the_one_list():
    """scripts/setup installs the packages of debian-packages.txt, the list doctor checks."""
    setup = (ROOT / "scripts" / "setup").read_text()
    assert "src/shadelab/debian-packages.txt" in setup and "libosmesa6" not in setup
    names = [p for p, _, _ in packages()]
    assert {"libegl1", "libegl-mesa0", "libgl1-mesa-dri", "libosmesa6", "chromium", "glslang-tools"} <= set(names)
    assert package_of("libOSMesa.so.8") == "libosmesa6"


def empty_strings(value, path="") -> list[str]:
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in empty_strings(v, f"{path}.{k}")]
    if isinstance(value, list):
        return [p for k, v in enumerate(value) for p in empty_strings(v, f"{path}[{k}]")]
    return [path] if value == "" else []


@pytest.mark.process
def test_the_json_says_null_not_empty_and_its_devices_are_the_texts():
    status, facts = doctor_json({})
    assert empty_strings(facts) == []
    text = "\n".join(doctor.report(facts))
    [device] = facts["egl"]["devices"]        # Mesa's one software device here
    assert device["kind"].startswith("software: Mesa's llvmpipe") and "EGL_MESA_device_software" in device["extensions"]
    assert f"device 0: {device['kind']} (the one shadelab takes)" in text
    assert "window-system platforms, not needed here" in text and "not here" not in text


@pytest.mark.process
def test_the_legacy_and_pyrender_backends_are_reported():
    status, facts = doctor_json({})
    text = "\n".join(doctor.report(facts))
    for name in ("legacy", "pyrender"):
        b = facts["backends"][name]
        assert b["ok"] is True and b["cause"] is None, b
        assert f"{name} backend (" in text and "): starts" in text


def test_the_status_is_the_roads():
    """0: the default as is; 3: only through a fallback; 1: no road (errors.EXIT_STATUSES' rows)."""
    def facts(ok, uses):
        return {"default_render": {"ok": ok, "uses": uses}}
    assert doctor.status(facts(True, "the gl backend on EGL")) == 0
    assert doctor.status(facts(False, "the numpy backend (no GL)")) == 3
    assert doctor.status(facts(False, None)) == 1
