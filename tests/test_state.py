"""Every render sets all the state it depends on: the same request gives the same bytes,
whatever was rendered before in the same process, in both GL backends; and the platforms
(EGL, OSMesa) give identical images."""

import itertools

import numpy as np
import pytest

from conftest import read_png, render, run_cli, scene

REQUESTS = [
    ("sphere", {}),
    ("shadow", {}),
    ("specular", {}),
    ("specular", dict(shininess=128.0, viewer="local", shading="flat")),
    ("shadow", dict(angle=30.0, lighting=False, width=300, height=200)),
    ("sphere", dict(light_position=(1.0, 1.0, 1.0, 0.0), attenuation=(1.0, 0.5, 0.1))),
]


@pytest.mark.parametrize("backend", ["gl", "legacy"])
def test_order_does_not_matter(backend):
    first = [render(n, backend=backend, **kw) for n, kw in REQUESTS]
    for order in itertools.islice(itertools.permutations(range(len(REQUESTS))), 1, 4):
        for i in order:
            n, kw = REQUESTS[i]
            assert np.array_equal(render(n, backend=backend, **kw), first[i]), (backend, order, i)
    reversed_again = [render(n, backend=backend, **kw) for n, kw in reversed(REQUESTS)][::-1]
    for a, b in zip(first, reversed_again):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("backend", ["gl", "legacy"])
@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_in_process_equals_fresh_process(tmp_path, backend, name):
    # pollute this process's context first with a render that sets different state
    render("specular", backend=backend, shininess=2.0, lighting=True, shading="flat", viewer="local")
    ours = render(name, backend=backend)
    r = run_cli("render", name, "--backend", backend, "-o", tmp_path / "fresh.png")
    assert r.returncode == 0, r.stderr
    assert np.array_equal(read_png(tmp_path / "fresh.png"), ours[..., :3])


@pytest.mark.parametrize("backend", ["gl", "legacy"])
@pytest.mark.parametrize("name", ["sphere", "shadow", "specular"])
def test_osmesa_equals_egl(tmp_path, backend, name):
    for platform in ("egl", "osmesa"):
        r = run_cli("render", name, "--backend", backend, "--platform", platform, "-o", tmp_path / f"{platform}.png")
        assert r.returncode == 0, r.stderr
    assert np.array_equal(read_png(tmp_path / "egl.png"), read_png(tmp_path / "osmesa.png"))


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
