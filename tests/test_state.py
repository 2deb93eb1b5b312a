"""Every render sets all the state it depends on: the same request gives the same bytes,
whatever was rendered before in the same process, in both GL backends; and the platforms
(EGL, OSMesa) give identical images."""

import itertools

import numpy as np
import pytest

from conftest import read_png, render, run_cli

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
