"""Fuzzed whole command lines and scene files, and hypothesis-made scenes on every backend.

Every `shadelab render ...` ends one of two ways: exit 0 (3 with --strict and a warning) and a
complete image file of the asked size, or exit 2 with one `shadelab: error:` line and no file;
stderr carries nothing else but `shadelab: warning:` lines, and no Python warning is raised
(NumPy's RuntimeWarnings included). Informational lines (--time's median, the sweep's summary,
--tessellation auto's choice) go to stdout, so they need no exception here.

Cases: 300 with fixed seeds (the `ci` hypothesis profile, the default), SHADELAB_FUZZ=long for 3000;
random seeds with `--hypothesis-profile=explore` (tests/conftest.py).
SHADELAB_FUZZ_CATALOGUE=path.json writes the count of bad inputs tried, by kind, and of exits.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import warnings
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from shadelab.cli import main as cli
from shadelab.output import files

LONG = os.environ.get("SHADELAB_FUZZ") == "long"
CASES = 3000 if LONG else 300
CATALOGUE: Counter = Counter()
QUIET = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)   # not shown by default

# ------------------------------------------------------------------ values, each with its kind


def one_in(n: int):
    """True once in n draws: hypothesis favours 0 in integers(0, n), not an index into this."""
    return st.sampled_from([False] * (n - 1) + [True])


def tagged(kind, values):
    return st.sampled_from(values).map(lambda v: (v, kind))


GOOD = st.floats(-10, 10, allow_nan=False, width=32).map(lambda x: (repr(float(x)), "ok"))
EDGE = tagged("ok", ["0", "-0", "1", "0.5", "1e-30", "3e37", "1e18", "-1e18", "1.0000001", "5"])
NUMBER_BAD = st.one_of(
    tagged("non-finite", ["nan", "inf", "-inf", "NaN", "-nan", "infinity"]),
    tagged("float32-overflow", ["1e39", "-3.5e38", "1e300"]),
    tagged("float32-subnormal", ["1e-40", "-1e-45", "1.1e-38"]),
    tagged("float32-zero", ["1e-46", "-1e-50"]),
    tagged("beyond-1e18", ["1e19", "-3e20", "1e30"]),
    tagged("malformed-number", ["", "abc", "1..2", "0x10", "1e", "--1", "1,", " ", "1_0_", "+-1"]),
)
NUMBER = st.one_of(GOOD, GOOD, GOOD, GOOD, GOOD, EDGE, EDGE, NUMBER_BAD)


@st.composite
def vector(draw, counts):
    wrong = draw(one_in(8))
    n = draw(st.sampled_from((counts[0] - 1, counts[-1] + 1) if wrong else counts))
    parts = [draw(NUMBER) for _ in range(max(n, 1))]
    kinds = (["vector-length"] if wrong else []) + [k for _, k in parts if k != "ok"]
    return ",".join(t for t, _ in parts), kinds[0] if kinds else "ok"


@st.composite
def size_text(draw):
    if not draw(one_in(6)):
        w, h = draw(st.integers(1, 48)), draw(st.integers(1, 48))
        if draw(one_in(31)):
            w, h = draw(st.sampled_from([(8192, 1), (1, 8192), (8192, 2)]))
        return f"{w}x{h}", "ok", (w, h)
    text, kind = draw(st.one_of(tagged("size-range", ["0x8", "8x0", "9000x8", "8x8193"]),
                                tagged("size-malformed", ["8", "8x", "x8", "8X8", "-8x8", "8x8x8", " 8x8", "axb",
                                                          "8.0x8", "1e3x8"])))
    return text, kind, None


def choice(options, bad=("", "GOURAUD", "none", "x")):
    return st.one_of(*(tagged("ok", list(options)) for _ in range(7)), tagged("unknown-choice", list(bad)))


def number_in(lo, hi):
    inside = st.floats(lo, hi, allow_nan=False).map(lambda x: (repr(float(x)), "ok"))
    outside = tagged("out-of-range", [repr(lo - 1), repr(hi * 2 + 1), "-1e6", "1e6"])
    return st.one_of(inside, inside, inside, inside, inside, inside, outside, NUMBER_BAD)


FLAGS = {
    "--light": vector((3, 4)), "--attenuation": vector((3,)), "--polygon-offset": vector((2,)),
    "--angle": NUMBER, "--shininess": number_in(0, 128), "--crease": number_in(0, 180),
    "--error-budget": number_in(0, 100),
    "--shading": choice(("gouraud", "phong", "flat")), "--specular-model": choice(("blinn", "phong")),
    "--viewer": choice(("infinite", "local")), "--interpolation": choice(("perspective", "scanline")),
    "--normals": choice(("chapter", "angle", "area", "face", "file")),
    "--depth-bits": choice(("16", "24"), ("8", "32")),
    "--tessellation": st.one_of(tagged("ok", ["auto", "8", "12x6", "3x2", "16"]),
                                tagged("tessellation-bad", ["2", "2000", "0x5", "autox", "8x1", "1025x4", "a"])),
    "--time": st.one_of(tagged("ok", ["1", "2"]), tagged("count-bad", ["0", "-1", "1e3", "abc", "100001"])),
    "--platform": choice(("egl", "egl", "egl", "osmesa"), ("glx", "")),
}
SWITCHES = ["--specular", "--no-specular", "--lighting", "--no-lighting", "--axes", "--no-axes", "--marker",
            "--no-marker", "--shadow-stencil", "--shadow-blend", "--shadow-clip", "--strict"]
BACKENDS = ["gl"] * 6 + ["numpy", "numpy", "legacy", "analytic", "pyrender"]


# ------------------------------------------------------------------ scene files and mesh files

def literal(value) -> str:
    """A Python value as a TOML literal."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(literal(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return str(value)


TOML_FLOAT = st.one_of(st.floats(-10, 10, allow_nan=False), st.sampled_from([0.0, 1.0, 0.5, 5.0, 2.0, 0.1]))
TOML_BAD = st.one_of(tagged("non-finite", [math.nan, math.inf, -math.inf]),
                     tagged("float32-overflow", [1e39, -1e300]), tagged("float32-subnormal", [1e-40]),
                     tagged("float32-zero", [1e-46]), tagged("beyond-1e18", [1e19]),
                     tagged("wrong-type", ["big", True, [1.0], {"a": 1}]))
UNIT = st.floats(0, 1, allow_nan=False)

KEYS = {   # table -> key -> strategy of a good value
    "output": {"size": st.tuples(st.integers(1, 40), st.integers(1, 40)).map(list),
               "clear_color": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list), "depth_bits": st.sampled_from([16, 24])},
    "camera": {"eye": st.tuples(TOML_FLOAT, TOML_FLOAT, TOML_FLOAT).map(list),
               "center": st.tuples(TOML_FLOAT, TOML_FLOAT, TOML_FLOAT).map(list),
               "up": st.tuples(TOML_FLOAT, TOML_FLOAT, TOML_FLOAT).map(list),
               "fovy": st.floats(1, 179), "near": st.floats(0.01, 1), "far": st.floats(2, 1000)},
    "light0": {"position": st.tuples(TOML_FLOAT, TOML_FLOAT, TOML_FLOAT, st.sampled_from([0.0, 1.0])).map(list),
               "ambient": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list),
               "diffuse": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list),
               "attenuation": st.tuples(st.floats(0, 2), st.floats(0, 2), st.floats(0, 2)).map(list)},
    "light_model": {"ambient": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list),
                    "viewer": st.sampled_from(["infinite", "local"])},
    "material": {"specular": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list), "shininess": st.floats(0, 128)},
    "sphere": {"radius": st.floats(0.05, 3), "color": st.tuples(UNIT, UNIT, UNIT).map(list),
               "slices": st.integers(3, 40), "stacks": st.integers(2, 40)},
    "mesh": {"path": st.sampled_from(["sample:cube", "sample:prism", "m.obj", "missing.obj", "sample:nope"]),
             "normals": st.sampled_from(["chapter", "angle", "face", "file"]), "fit": st.booleans(),
             "scale": st.one_of(st.floats(0.1, 3), st.sampled_from([1e-30, 1e30])),
             "translate": st.tuples(TOML_FLOAT, TOML_FLOAT, TOML_FLOAT).map(list)},
    "marker": {"radius": st.floats(0.01, 1), "slices": st.integers(3, 20), "stacks": st.integers(2, 20)},
    "axes": {"color": st.tuples(UNIT, UNIT, UNIT).map(list)},
    "floor": {"height": st.floats(-3, 0), "size": st.floats(0.5, 10), "subdivisions": st.integers(1, 4)},
    "shadow": {"lift": st.floats(0, 0.1), "color": st.tuples(UNIT, UNIT, UNIT, UNIT).map(list)},
    "toggles": {"lighting": st.booleans(), "specular": st.booleans(), "axes": st.booleans(),
                "marker": st.booleans(), "angle": st.floats(-360, 360),
                "shading": st.sampled_from(["gouraud", "phong", "flat"]),
                "shadow_stencil": st.booleans(), "shadow_blend": st.booleans(),
                "polygon_offset": st.tuples(st.floats(-2, 2), st.floats(-2, 2)).map(list)},
}


@st.composite
def bad_value(draw, good):
    """A wrong value in place of `good`: a bad number inside it, or a wrong type, length or key."""
    bad, kind = draw(TOML_BAD)
    if isinstance(good, list) and not isinstance(bad, (list, dict)) and draw(st.booleans()):
        v = list(good)
        v[draw(st.integers(0, len(v) - 1))] = bad
        return v, kind
    if isinstance(good, list) and draw(st.booleans()):
        return good + [1.0], "vector-length"
    return bad, kind


@st.composite
def scene_file(draw):
    """(text, kinds, size or None): a TOML scene, mostly well formed."""
    if draw(one_in(8)):
        return draw(st.sampled_from(["[camera\neye = [1, 2, 3]\n", "a = = 1\n", "[output]\nsize = [8, 8\n",
                                     "\x00\x01", "[[camera]]\n", "name = 'x'\nname = 'y'\n"])), ["toml-malformed"], None
    lines, kinds, size = [], [], None
    tables = draw(st.lists(st.sampled_from(list(KEYS)), max_size=5, unique=True))
    if not draw(one_in(3)) and "output" not in tables:
        tables.append("output")                # mostly small images
    for table in tables:
        lines.append(f"[{table}]")
        keys = KEYS[table]
        chosen = draw(st.lists(st.sampled_from(list(keys)), min_size=1 if table == "output" else 0, max_size=4,
                               unique=True))
        if table == "output" and "size" not in chosen and not draw(one_in(4)):
            chosen.append("size")
        for key in chosen:
            value = draw(keys[key])
            if draw(one_in(7)):
                value, kind = draw(bad_value(value))
                kinds.append(kind)
            elif table == "output" and key == "size":
                size = tuple(value)
            if isinstance(value, dict):
                lines.append(f"{key} = {{ a = 1 }}")
            else:
                lines.append(f"{key} = {literal(value)}")
        if draw(one_in(21)):
            lines.append("zoom = 2")
            kinds.append("unknown-key")
    if draw(one_in(21)):
        lines.append("[lights]\nx = 1")
        kinds.append("unknown-table")
    if "mesh" in tables and "sphere" in tables:
        kinds.append("mesh-and-sphere")
    return "\n".join(lines) + "\n", kinds or ["ok"], size


@st.composite
def obj_file(draw):
    """(text, kinds): a small OBJ, its vertices from NUMBER's pool."""
    n = draw(st.integers(3, 6))
    kinds = []
    vertices = []
    for _ in range(n):
        coords = []
        for _ in range(3):
            if draw(one_in(13)):
                text, kind = draw(st.sampled_from([("nan", "mesh-non-finite"), ("1e39", "mesh-float32-overflow"),
                                                   ("1e30", "mesh-beyond-1e18"),
                                                   ("1e-40", "mesh-float32-subnormal")]))
                kinds.append(kind)
            else:
                text = repr(draw(st.floats(-2, 2, allow_nan=False)))
            coords.append(text)
        vertices.append("v " + " ".join(coords))
    faces = []
    for _ in range(draw(st.integers(0, 4))):
        idx = draw(st.lists(st.integers(-1, n + 1), min_size=3, max_size=4))
        if any(i < 1 or i > n for i in idx):
            kinds.append("mesh-bad-index")
        faces.append("f " + " ".join(map(str, idx)))
    if not faces:
        kinds.append("mesh-no-faces")
    return "\n".join(vertices + faces) + "\n", kinds or ["ok"]


# ------------------------------------------------------------------ whole command lines

@dataclass
class Case:
    argv: list
    files: dict = field(default_factory=dict)     # name -> text, written into the case's folder
    kinds: list = field(default_factory=list)
    size: tuple | None = None                     # the size asked for, where the request is good
    output: str = ""
    frames: int = 0                               # a sweep's frames


@st.composite
def cases(draw):
    c = Case(argv=["render"])
    scene_kind = draw(st.sampled_from(["builtin"] * 5 + ["toml"] * 4 + ["sample", "obj", "odd"]))
    default_size = (512, 512)
    if scene_kind == "builtin":
        scene = draw(st.sampled_from(["sphere", "shadow", "specular"]))
    elif scene_kind == "sample":
        scene = draw(st.sampled_from(["sample:cube", "sample:torus", "sample:nope"]))
        c.kinds.append("unknown-sample" if scene == "sample:nope" else "ok")
    elif scene_kind == "toml":
        text, kinds, size = draw(scene_file())
        c.files["s.toml"] = text
        if "m.obj" in text:
            c.files["m.obj"] = draw(obj_file())[0]
        c.kinds += kinds
        scene, default_size = "{d}/s.toml", size or (512, 512)
    elif scene_kind == "obj":
        text, kinds = draw(obj_file())
        c.files["m.obj"] = text
        c.kinds += kinds
        scene = "{d}/m.obj"
    else:
        scene, kind = draw(st.sampled_from([("{d}/missing.toml", "scene-missing"), ("{d}", "scene-directory"),
                                            ("{d}/s.txt", "scene-suffix"), ("frobnicate", "scene-unknown"),
                                            ("{d}/fifo.toml", "scene-fifo")]))
        c.kinds.append(kind)
    c.argv.append(scene)
    size = None
    if not draw(one_in(5)):
        text, kind, size = draw(size_text())
        c.argv += ["--size", text]
        c.kinds.append(kind)
    backend = draw(st.sampled_from(BACKENDS))
    if backend != "gl" or draw(one_in(5)):
        c.argv += ["--backend", backend if not draw(one_in(21)) else "vulkan"]
    for flag in draw(st.lists(st.sampled_from(list(FLAGS)), max_size=4, unique=True)):
        text, kind = draw(FLAGS[flag])
        c.argv.append(f"{flag}={text}" if text.startswith("-") or not text else flag)
        if not (text.startswith("-") or not text):
            c.argv.append(text)
        c.kinds.append(kind)
    c.argv += draw(st.lists(st.sampled_from(SWITCHES), max_size=3, unique=True))
    if draw(one_in(41)):
        c.argv.append("--frobnicate")
        c.kinds.append("unknown-flag")
    if draw(one_in(13)):   # a short sweep
        angles, n = draw(st.sampled_from([("0:30:10", 3), ("10:-10:-10", 2), ("0:1:1", 1)]))
        if draw(one_in(6)):
            angles, n = draw(st.sampled_from(["0:0:1", "0:1:0", "a:b:c", "0:1e39:1e38", "0:100000:1"])), 0
            c.kinds.append("sweep-bad")
        c.argv += ["--sweep-angle", angles]
        c.frames = n
        c.output = draw(st.sampled_from(["f%03d.png", "spin.gif", "spin.mp4", "f%03d.exr", "f.png"]))
    else:
        c.output = draw(st.sampled_from(["o.png"] * 6 + ["o.tif", "o.exr", "o.jpg", "o", "nodir/o.png", ""]))
    if c.output in ("o.jpg", "o", "nodir/o.png", "f.png"):
        c.kinds.append("output-bad")
    if c.output:
        c.argv += ["-o", "{d}/" + c.output]
    else:                                # the default output: SCENE.png in the working folder
        c.argv += ["-o", "{d}/default.png"]
        c.output = "default.png"
    c.size = size or default_size
    return c


def expected_files(case: Case) -> list:
    if case.frames and "%" in case.output:
        return [case.output % k for k in range(case.frames)]
    return [case.output]


def check_outcome(case: Case, folder: Path, status: int, out: str, err: str, caught: list) -> None:
    """The contract of every command line (module docstring)."""
    inputs = set(case.files) | {"fifo.toml"}
    made = sorted(p.name for p in folder.iterdir() if p.name not in inputs)
    lines = err.splitlines()
    shown = [w for w in caught if not issubclass(w.category, QUIET)]
    assert not shown, [f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in shown]
    assert status in (0, 2, 3), (status, err)
    if status == 2:
        assert len(lines) >= 1 and lines[-1].startswith("shadelab: error: "), err
        assert all(line.startswith("shadelab: warning: ") for line in lines[:-1]), err
        assert made == [], made
        return
    assert all(line.startswith("shadelab: warning: ") for line in lines), err
    assert status == 0 or ("--strict" in case.argv and lines), (status, err)
    want = expected_files(case)
    assert made == sorted(want), (made, want)
    import OpenImageIO as oiio
    for name in want:
        path = folder / name
        files.verify(path)
        if name.endswith((".gif", ".mp4")):
            import imageio.v2 as iio
            reader = iio.get_reader(path)
            frames = [np.asarray(f) for f in reader]
            assert frames[0].shape[:2] == case.size[::-1], (frames[0].shape, case.size)
            if name.endswith(".gif"):     # Pillow merges identical consecutive frames, adding their times
                from shadelab.output.animate import FPS
                times = [reader.get_meta_data(k)["duration"] for k in range(len(frames))]
                assert all(t % (1000 / FPS) == 0 for t in times), times            # whole frames only
                assert sum(times) == case.frames * 1000 / FPS and len(frames) <= case.frames, times
            else:
                assert len(frames) == case.frames, (len(frames), case.frames)
            continue
        inp = oiio.ImageInput.open(str(path))
        assert inp is not None, oiio.geterror()
        spec = inp.spec()
        pixels = inp.read_image(oiio.FLOAT)
        inp.close()
        assert (spec.width, spec.height, spec.nchannels) == (*case.size, 3), (spec.width, spec.height, case.size)
        assert pixels is not None and np.all(np.isfinite(pixels)), name


def materialise(case: Case, folder: Path) -> list:
    for name, text in case.files.items():
        (folder / name).write_text(text)
    if "{d}/fifo.toml" in case.argv:
        os.mkfifo(folder / "fifo.toml")
    return [a.replace("{d}", str(folder)) for a in case.argv]


def record(case: Case, status: int) -> None:
    for k in case.kinds:
        CATALOGUE[k] += 1
    CATALOGUE[f"exit {status}"] += 1
    CATALOGUE["cases"] += 1


@pytest.fixture(scope="module", autouse=True)
def catalogue():
    yield
    path = os.environ.get("SHADELAB_FUZZ_CATALOGUE")
    if path:
        Path(path).write_text(json.dumps(dict(sorted(CATALOGUE.items())), indent=2) + "\n")


@pytest.mark.slow
@settings(max_examples=CASES, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                                 HealthCheck.data_too_large, HealthCheck.filter_too_much])
@given(case=cases())
def test_every_command_line_ends_in_a_picture_or_one_error_line(capfd, case):
    folder = Path(tempfile.mkdtemp(prefix="shadelab-fuzz-"))
    try:
        argv = materialise(case, folder)
        capfd.readouterr()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            status = cli.main(argv)
        out, err = capfd.readouterr()
        record(case, status)
        check_outcome(case, folder, status, out, err, caught)
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.mark.process
@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck))
@given(case=cases())
def test_command_lines_in_a_process_of_their_own(case):
    """A few cases through a real process: what reaches file descriptor 2 from start to exit."""
    folder = Path(tempfile.mkdtemp(prefix="shadelab-fuzz-"))
    try:
        argv = materialise(case, folder)
        e = dict(os.environ)
        e.pop("PYOPENGL_PLATFORM", None)
        r = subprocess.run([sys.executable, "-m", "shadelab", *argv], capture_output=True, text=True, env=e,
                           timeout=300)
        check_outcome(case, folder, r.returncode, r.stdout, r.stderr, [])
    finally:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.mark.slow
def test_the_fuzz_meets_every_kind_of_bad_input():
    """The strategies above reach every kind they name (a fuzz that never makes a NaN tests nothing)."""
    seen: Counter = Counter()

    @settings(max_examples=1000, deadline=None, database=None, suppress_health_check=list(HealthCheck))
    @given(case=cases())
    def collect(case):
        seen.update(case.kinds)

    collect()
    for kind in ("non-finite", "float32-overflow", "float32-subnormal", "float32-zero", "beyond-1e18",
                 "malformed-number", "out-of-range", "unknown-choice", "size-range", "size-malformed",
                 "vector-length", "wrong-type", "toml-malformed", "output-bad", "mesh-bad-index"):
        assert seen[kind] > 0, (kind, seen)


# ------------------------------------------------------------------ NaN and inf never reach a pixel

def magnitude():
    return st.one_of(st.sampled_from([0.0, 1.0, -1.0, 0.5, 5.0, 1e-30, 1e-19, 1e18, -1e18, 3e38, 1.2e-38, 1e-40]),
                     st.floats(-1e18, 1e18, allow_nan=False),
                     st.builds(lambda e, s: s * 10.0 ** e, st.floats(-38, 19), st.sampled_from([1, -1])))


VEC3 = st.tuples(magnitude(), magnitude(), magnitude())
POSITIVE = st.floats(1e-38, 1e18) | st.sampled_from([1e-30, 1e-10, 1e18, 1.0])
FIELDS = st.fixed_dictionaries({}, optional={
    "eye": VEC3, "center": VEC3, "up": VEC3,
    "light_position": st.tuples(magnitude(), magnitude(), magnitude(), st.sampled_from([0.0, 1.0]) | magnitude()),
    "fovy": st.floats(1e-30, 180) | st.sampled_from([180.0, 1e-30, 179.9999]),
    "near": POSITIVE, "far": POSITIVE, "sphere_radius": POSITIVE, "marker_radius": POSITIVE,
    "attenuation": st.tuples(st.floats(0, 3e38) | st.just(0.0), st.floats(0, 3e38) | st.just(0.0),
                             st.floats(0, 3e38) | st.just(0.0)),
    "shininess": st.floats(0, 128), "angle": st.floats(-3e38, 3e38) | st.sampled_from([0.0, 45.0, 1e30]),
    "shading": st.sampled_from(["gouraud", "phong", "flat"]), "specular_model": st.sampled_from(["blinn", "phong"]),
    "viewer": st.sampled_from(["infinite", "local"]), "specular": st.booleans(), "lighting": st.booleans(),
    "floor_height": magnitude(), "floor_size": POSITIVE, "shadow_lift": magnitude(),
    "slices": st.integers(3, 12), "stacks": st.integers(2, 12),
})


@pytest.mark.slow
@pytest.mark.parametrize("backend,examples", [("gl", 60), ("numpy", 60), ("legacy", 40), ("analytic", 40),
                                              ("pyrender", 30)])
def test_no_nan_reaches_a_pixel(backend, examples):
    """Scenes of any float32 magnitude, refused (UsageError) or rendered into a float target
    with every pixel finite and no RuntimeWarning; a non-finite pixel only where the request was
    warned of it (the eye on the sphere with a near plane float32 cannot resolve)."""
    from shadelab.backends import get_backend
    from shadelab.errors import UsageError
    from shadelab.frame import build_frame
    from shadelab.request.warnings import findings
    from shadelab.scene import load_scene, with_overrides

    counts = Counter()

    @settings(max_examples=examples, deadline=None, suppress_health_check=list(HealthCheck))
    @given(name=st.sampled_from(["sphere", "shadow", "specular"]), f=FIELDS)
    # found by this test: the eye in the plane of a floor 3.4e7 wide; the clipper's float32
    # cancellation left a vertex at w = 0, and numpy's setup took its NaN window position
    @example(name="shadow", f={"eye": (0.0, 0.0, 5.0), "stacks": 2, "slices": 3, "shadow_lift": 0.0,
                               "floor_size": 33554435.0, "floor_height": 0.0})
    # and a directional light with no direction (pyrender's light pose turned NaN)
    @example(name="sphere", f={"light_position": (0.0, 0.0, 0.0, 0.0)})
    # and fovy 180 (cot 90 degrees is 6e-17: GL itself gave NaN inside the sphere with near 1e-30)
    @example(name="sphere", f={"eye": (1.0, 0.0, 0.0), "fovy": 180.0, "near": 1e-30, "sphere_radius": 2.0})
    # and the shadow of a far light over a sphere of radius 1e-30: w' ~ 1e-30, so pyrender's flattened
    # vertices went past float32 (overflow in the cast)
    @example(name="shadow", f={"light_position": (0.0, 0.0, 1017814.0, 1.0), "sphere_radius": 1e-30})
    # and the eye on a vertex of a 3x2 sphere with near 1e-8: gl and real fixed-function GL give NaN
    # (warned as near-plane-resolution, the one case a non-finite pixel is allowed)
    @example(name="sphere", f={"eye": (0.0, 0.0, 1.0), "center": (0.0, 1.0, 0.0), "slices": 3, "stacks": 2,
                               "near": 1e-8})
    def one(name, f):
        if name != "shadow":
            f = {k: v for k, v in f.items() if not k.startswith(("floor", "shadow"))}
        if backend in ("analytic", "pyrender"):
            f["axes"] = False
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                s = with_overrides(load_scene(name), width=16, height=16, **f)
                rgba = get_backend(backend).render(build_frame(s), float_target=True).rgba
            except UsageError:
                counts["refused"] += 1
                return
        shown = [w for w in caught if not issubclass(w.category, QUIET)]
        assert not shown, [f"{w.message} ({w.filename}:{w.lineno})" for w in shown]
        if not np.all(np.isfinite(rgba)):
            assert "near-plane-resolution" in [x.mode for x in findings(s)], f
            counts["warned"] += 1
        counts["rendered"] += 1

    one()
    assert counts["rendered"] > 0 and counts["refused"] > 0, counts


def test_mesh_vertices_are_checked_in_float32(tmp_path, capsys):
    for text, word in (("v 1e39 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", "1e+39"),
                       ("v 1e30 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n", "1e+18")):
        p = tmp_path / "m.obj"
        p.write_text(text)
        assert cli.main(["render", str(p), "--size", "16x16", "-o", str(tmp_path / "o.png")]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and word in err and "float32" in err, err
    p.write_text("v 0.5 0 0\nv 0 0.5 0\nv 0 0 0.5\nf 1 2 3\n")
    scene = tmp_path / "s.toml"
    scene.write_text('[mesh]\npath = "m.obj"\nscale = 1.2e-38\n[output]\nsize = [16, 16]\n')
    assert cli.main(["render", str(scene), "-o", str(tmp_path / "o.png")]) == 2     # 6e-39: subnormal
    assert "subnormal" in capsys.readouterr().err
    scene.write_text('[mesh]\npath = "m.obj"\nscale = 1e-30\n[output]\nsize = [16, 16]\n')
    assert cli.main(["render", str(scene), "-o", str(tmp_path / "o.png")]) == 0     # tiny, and drawn


@pytest.mark.parametrize("args,word", [
    (["--light", "1e39,1,1"], "float32"), (["--attenuation", "0,0,1e-46"], "float32"),
    (["--light", "1e19,1,1"], "1e+18"), (["--angle", "3.5e38"], "float32"), (["--angle", "1e-40"], "subnormal"),
    (["--polygon-offset", "1e-40,0"], "subnormal"), (["--sweep-angle", "0:1e39:1e37"], "float32"),
    (["--sweep-angle", "0:1e-39:1e-40"], "subnormal"), (["--light", "nan,1,1"], "finite"),
    (["--shininess", "inf"], "finite"),
])
def test_command_line_numbers_are_checked_in_float32(tmp_path, capsys, args, word):
    scene = "shadow" if "--polygon-offset" in args else "sphere"
    out = "f%03d.png" if "--sweep-angle" in args else "o.png"
    assert cli.main(["render", scene, *args, "--size", "16x16", "-o", str(tmp_path / out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and word in err, err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("camera,word", [
    ("near = 1.0\nfar = 1.00000001", "float32"),                          # equal in float32
    ("eye = [0.0, 0.0, 0.0]\ncenter = [1e-23, 0.0, 0.0]", "too close in float32"),   # |f|^2 is 0 in float32
    ("eye = [0.0, 0.0, 1e18]\nup = [0.0, 1e-30, 1.0]", "parallel"),
    ("eye = [0.0, 0.0, 1e18]\nfovy = 1e-30", "clip space"),
])
def test_spanning_checks_hold_in_float32(tmp_path, capsys, camera, word):
    p = tmp_path / "s.toml"
    p.write_text(f"[camera]\n{camera}\n[output]\nsize = [16, 16]\n")
    assert cli.main(["render", str(p), "-o", str(tmp_path / "o.png")]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("shadelab: warning: ")]
    assert len(err) == 1 and word in err[0], err


@pytest.mark.process
def test_numpy_warnings_stay_off_stderr(tmp_path):
    """near = 1e-30: the numpy backend divides by w = 0 for vertices the clipper drops."""
    p = tmp_path / "near.toml"
    p.write_text("[camera]\nnear = 1e-30\n[output]\nsize = [64, 64]\n")
    e = dict(os.environ)
    e.pop("PYOPENGL_PLATFORM", None)
    r = subprocess.run([sys.executable, "-m", "shadelab", "render", str(p), "--backend", "numpy", "-o",
                        str(tmp_path / "o.png")], capture_output=True, text=True, env=e, timeout=300)
    assert r.returncode == 0, r.stderr
    assert all(re.match(r"shadelab: warning: ", line) for line in r.stderr.splitlines()), r.stderr


@pytest.mark.parametrize("change,word", [({"shininess": 1e-40}, "subnormal"), ({"angle": 1e39}, "float32"),
                                         ({"near": 1.0, "far": 1.00000001}, "float32"),
                                         ({"light_position": (1e19, 0.0, 0.0, 1.0)}, "1e+18"),
                                         ({"attenuation": (0.0, 0.0, 1e-46)}, "all zero")])
def test_scenes_made_by_replace_are_checked_when_framed(change, word):
    """The atlas, the bench and the sweep make Scenes with dataclasses.replace, past validate():
    build_frame checks each in float32 again."""
    import dataclasses

    from shadelab.errors import UsageError
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene

    with pytest.raises(UsageError, match=re.escape(word)):
        build_frame(dataclasses.replace(load_scene("sphere"), **change))
