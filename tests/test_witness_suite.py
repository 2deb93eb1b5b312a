"""The generated equivalence suite: GL --shading gouraud (and flat) against real fixed-function
GL on hundreds of requests (hypothesis, fixed seeds unless explored). Each case records the share of
pixels within 1/255, the largest difference and where it sits; the distribution over the whole
suite is written to test-output/witness-suite.json."""

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from shadelab.errors import UsageError
from shadelab.qa.check import check

from helpers import ROOT, scene

RESULTS: list = []
HISTOGRAM: Counter = Counter()


def _unit(v):
    v = np.array(v, float)
    n = np.linalg.norm(v)
    return v / n if n > 1e-6 else np.array([0.0, 0.0, 1.0])


direction = st.tuples(*[st.floats(-1, 1)] * 3).map(_unit)


@st.composite
def light(draw, radius):
    kind = draw(st.sampled_from(["front", "behind", "inside", "surface", "directional", "far", "near"]))
    d = draw(direction)
    if kind == "front":
        p = np.array([3.0, 2.5, 6.0]) * draw(st.floats(0.3, 1.2)) + d
    elif kind == "behind":
        p = np.array([-3.0, -1.0, -6.0]) * draw(st.floats(0.5, 1.5)) + d
    elif kind == "inside":
        p = d * radius * draw(st.floats(0.0, 0.9))
    elif kind == "surface":
        p = d * radius
    elif kind == "far":
        p = d * draw(st.floats(30, 90))
    elif kind == "near":
        p = d * radius * draw(st.floats(1.01, 1.3))
    else:
        return kind, tuple(float(x) for x in d) + (0.0,)
    return kind, tuple(float(x) for x in p) + (1.0,)


@st.composite
def request(draw):
    name = draw(st.sampled_from(["sphere", "shadow", "specular"]))
    radius = {"sphere": 1.0, "shadow": 1.0, "specular": 2.5}[name]
    kind, pos = draw(light(radius))
    kw = dict(
        light_position=pos,
        shininess=float(draw(st.sampled_from([0, 1, 5, 64, 128]))),
        angle=draw(st.one_of(st.just(0.0), st.floats(-360, 360, width=32))),
        width=draw(st.integers(48, 160)), height=draw(st.integers(48, 160)),
        lighting=draw(st.booleans() | st.just(True)),
        specular=draw(st.booleans()),
        axes=draw(st.booleans()), marker=draw(st.booleans()),
        viewer=draw(st.sampled_from(["infinite", "infinite", "local"])),
        shading=draw(st.sampled_from(["gouraud", "gouraud", "gouraud", "flat"])),
    )
    if draw(st.booleans()):
        kw["attenuation"] = (1.0, draw(st.floats(0, 0.5)), draw(st.floats(0, 0.2)))
    if draw(st.integers(0, 3)) == 0:
        # stacks <= slices: for stacks > slices SGI GLU's gluSphere reads sinCache2a[stacks],
        # an entry it never initialised, for the bottom apex normal (quad.c): the witness
        # itself is then not deterministic (seen: 1 fresh run in 6 off by 22/255 at a pixel)
        kw["slices"] = draw(st.integers(3, 80))
        kw["stacks"] = draw(st.integers(2, kw["slices"]))
    return name, kind, kw


@pytest.mark.slow
@settings(max_examples=220, suppress_health_check=[HealthCheck.too_slow], database=None)
@given(request())
def test_gouraud_equals_fixed_function(req):
    name, kind, kw = req
    try:
        s = scene(name, **{**kw, "specular_model": "blinn"})
    except UsageError:                                   # a coordinate below float32's normal range
        assume(False)
    assume(not light_on_a_vertex_with_attenuation(s))   # undefined: see the test below
    r = check(s, ("gl", "legacy"))
    RESULTS.append({"scene": name, "light": kind, **{k: v for k, v in kw.items()},
                    "within1": r["within1"], "max_diff": r["max_diff"], "max_at": r["max_at"],
                    "coverage_diff": r["coverage_diff"]})
    HISTOGRAM.update({int(k): v for k, v in r["histogram"].items()})
    _write_summary()
    assert r["max_diff"] <= 3, r
    assert r["within1"] >= 0.999, r


def light_on_a_vertex_with_attenuation(s) -> bool:
    """dist = 0 at that vertex: the distance factor divides by zero, and Mesa's fixed-function
    program and our GLSL resolve the resulting NaN differently (measured below)."""
    from shadelab.frame import build_frame
    if tuple(s.attenuation) == (1.0, 0.0, 0.0) or s.light_position[3] == 0 or not s.lighting:
        return False
    f = build_frame(s)
    L = f.light.position[:3] / f.light.position[3]
    for d in f.draws:
        if d.lit:
            P = d.mesh.positions @ d.modelview[:3, :3].T + d.modelview[:3, 3]
            if np.min(np.linalg.norm(P - L, axis=1)) < 1e-6:
                return True
    return False


def test_light_on_a_vertex_with_attenuation_is_the_one_known_residue():
    """The light at the sphere's north pole vertex with kl = 0.5: real GL makes the pole vertex
    white, ours black; the difference stays inside the triangles that touch that vertex."""
    s = scene("sphere", light_position=(0.0, 0.0, 1.0, 1.0), attenuation=(1.0, 0.5, 0.0),
              axes=False, marker=False)
    assert light_on_a_vertex_with_attenuation(s)
    r = check(s, ("gl", "legacy"))
    assert r["max_diff"] > 100                       # the NaN, resolved differently
    assert r["within1"] > 0.9995                     # ... on about 90 pixels of 262144
    # without attenuation GL skips the factor, and the pole vertex agrees exactly
    r1 = check(scene("sphere", light_position=(0.0, 0.0, 1.0, 1.0), axes=False, marker=False),
               ("gl", "legacy"))
    assert r1["max_diff"] <= 1


def _write_summary():
    total = sum(HISTOGRAM.values())
    within1 = sum(v for k, v in HISTOGRAM.items() if k <= 1)
    out = Path(ROOT) / "test-output"
    out.mkdir(exist_ok=True)
    (out / "witness-suite.json").write_text(json.dumps({
        "cases": len(RESULTS), "pixels": total,
        "within1": within1 / total if total else math.nan,
        "histogram": {str(k): HISTOGRAM[k] for k in sorted(HISTOGRAM)},
        "worst": sorted(RESULTS, key=lambda r: (-r["max_diff"], r["within1"]))[:10],
    }, indent=1, default=str))
