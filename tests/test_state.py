"""Every render sets all the state it depends on: the same request gives the same bytes,
whatever was rendered before in the same process, in every backend (the one test of it); and
the platforms (EGL, OSMesa) give identical images (the one test of that)."""

import itertools
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from helpers import read_png, render, run_cli, scene

REQUESTS = [
    ("sphere", {}),
    ("shadow", {}),
    ("specular", {}),
    ("specular", dict(shininess=128.0, viewer="local", shading="flat")),
    ("shadow", dict(angle=30.0, lighting=False, width=300, height=200)),
    ("sphere", dict(light_position=(1.0, 1.0, 1.0, 0.0), attenuation=(1.0, 0.5, 0.1))),
]


def requests_for(backend: str) -> list:
    """REQUESTS as each backend takes them: the ray caster and pyrender draw no axes or marker;
    the ones on the CPU at a smaller size."""
    if backend in ("gl", "legacy"):
        return REQUESTS
    small = {} if backend == "pyrender" else dict(width=96, height=72)
    return [(n, {**small, **kw, "axes": False, "marker": False}) for n, kw in REQUESTS]


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["gl", "legacy", "numpy", "analytic", "pyrender"])
def test_order_does_not_matter(backend):
    """The same request gives the same bytes whatever the same backend rendered before, in any
    order, and with another backend's render (a second GL context in this process) in between."""
    requests = requests_for(backend)
    first = [render(n, backend=backend, **kw) for n, kw in requests]
    for order in itertools.islice(itertools.permutations(range(len(requests))), 1, 4):
        for i in order:
            n, kw = requests[i]
            assert np.array_equal(render(n, backend=backend, **kw), first[i]), (backend, order, i)
    render("sphere", backend="gl" if backend != "gl" else "numpy", width=64, height=64)
    reversed_again = [render(n, backend=backend, **kw) for n, kw in reversed(requests)][::-1]
    for a, b in zip(first, reversed_again):
        assert np.array_equal(a, b)


@pytest.mark.process
@pytest.mark.parametrize("backend", ["gl", "legacy"])
@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_in_process_equals_fresh_process(tmp_path, backend, name):
    # pollute this process's context first with a render that sets different state
    render("specular", backend=backend, shininess=2.0, lighting=True, shading="flat", viewer="local")
    ours = render(name, backend=backend)
    r = run_cli("render", name, "--backend", backend, "-o", tmp_path / "fresh.png")
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_png(tmp_path / "fresh.png"), ours[..., :3])


# the shadow pass with the fixes: its stencil and blend calls go through each platform's own
# loader (eglGetProcAddress, OSMesaGetProcAddress)
SHADOW_FIXES = ("shadow", dict(width=128, height=128, shadow_stencil=True, shadow_blend=True,
                               polygon_offset=(-1.0, -1.0)))
RENDER_ALL = """import json, sys
import numpy as np
from shadelab.qa.references import render_request
out, backend, platform, requests = sys.argv[1], sys.argv[2], sys.argv[3], json.loads(sys.argv[4])
for k, req in enumerate(requests):
    np.save(f"{out}/{k}.npy", render_request(req, backend=backend, platform=platform))
"""


@pytest.mark.process
@pytest.mark.parametrize("backend", ["gl", "legacy"])
def test_osmesa_equals_egl(tmp_path, backend):
    """The same bytes on both platforms: every reference request and the shadow fixes (gl), the
    requests above and the shadow fixes (legacy), each platform in a process of its own (the
    witness holds one platform per process)."""
    from shadelab.qa.references import reference_requests
    asked = (reference_requests() if backend == "gl" else
             [{"name": n, "scene": n, "overrides": kw} for n, kw in REQUESTS]) + \
        [{"name": "shadow-fixes", "scene": SHADOW_FIXES[0], "overrides": SHADOW_FIXES[1]}]
    for platform in ("egl", "osmesa"):
        (tmp_path / platform).mkdir()
        argv = [tmp_path / platform, backend, platform, json.dumps(asked)]
        r = subprocess.run([sys.executable, "-c", RENDER_ALL, *argv], capture_output=True, text=True, timeout=600,
                           env=clean_env())
        assert r.returncode == 0, r.stderr[-2000:]
    for k, req in enumerate(asked):
        egl, osmesa = (np.load(tmp_path / p / f"{k}.npy") for p in ("egl", "osmesa"))
        assert egl.shape[0] > 0 and np.array_equal(egl, osmesa), (backend, req["name"])


def clean_env() -> dict:
    return {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}


def test_legacy_refuses_a_second_platform_in_one_process():
    from shadelab.backends import get_backend
    from shadelab.errors import UsageError
    get_backend("legacy", "egl")
    with pytest.raises(UsageError, match="one platform per process"):
        get_backend("legacy", "osmesa")


def test_gl_skips_a_draw_beyond_one_clip_plane_without_changing_the_picture(monkeypatch):
    """The marker at the light (5, 5, 5) is off-screen in every chapter scene: gl does not send
    it, and each image equals the one with every draw sent."""
    from shadelab.backends import get_backend, gl
    from shadelab.frame import beyond_one_clip_plane, build_frame

    backend = get_backend("gl")
    for name in ("sphere", "shadow", "specular"):
        frame = build_frame(scene(name, width=128, height=128))
        assert [d.name for d in frame.draws if beyond_one_clip_plane(d)] == ["marker"], name
        skipped = backend.render(frame).to_uint8().copy()
        monkeypatch.setattr(gl, "beyond_one_clip_plane", lambda d: False)
        assert np.array_equal(backend.render(frame).to_uint8(), skipped), name
        monkeypatch.undo()


def test_gl_uniforms_written_once_hold_whatever_ran_between():
    """A uniform is written only when it differs from what the backend last wrote into that
    program: renders of other programs, scenes and lights in between leave every request's
    bytes as a fresh context gives them."""
    from shadelab.backends import get_backend
    from shadelab.backends.gl import GLBackend
    from shadelab.frame import build_frame

    requests = [("specular", dict(shading="phong", light_position=(1.0, 2.0, 3.0, 0.0))),
                ("sphere", dict(attenuation=(1.0, 0.2, 0.0), shininess=5.0)),
                ("shadow", dict(shading="flat", angle=30.0, shadow_blend=True)),
                ("sphere", dict(viewer="local", specular_model="phong", shading="phong")),
                ("specular", dict(shininess=0.0, attenuation=(1.0, 0.1, 0.05)))]
    frames = [build_frame(scene(n, width=96, height=72, **kw)) for n, kw in requests]
    shared = get_backend("gl")
    seen = [shared.render(f).to_uint8().copy() for f in frames + frames[::-1]]
    for k, f in enumerate(frames):
        fresh = GLBackend("egl").render(f).to_uint8()
        assert np.array_equal(seen[k], fresh) and np.array_equal(seen[-1 - k], fresh), requests[k]
