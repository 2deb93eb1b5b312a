"""The planar shadow's fixes as render options (issue 11): Kilgard's stencil, blending, polygon
offset, the depth buffer's bits and the clip plane. Each one equals real fixed-function GL
(legacy; the clip plane has no fixed-function form, see backends/legacy.py), numpy equals gl, and
the physics each one promises is measured: a tenth of the floor under the blended shadow, no
shadow off the floor, the double blend, the depth ties, no false shadow from below the floor."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import agreement, render

SIZE = dict(width=256, height=256)
VIEWS = {"default": {}, "angle30": dict(angle=30.0), "light261": dict(light_position=(2.0, 6.0, 1.0, 1.0))}
GREY = dict(clear_color=(0.5, 0.5, 0.5, 1.0))
OFF_FLOOR = dict(GREY, light_position=(4.0, 2.0, 4.0, 1.0))   # throws part of the shadow past the floor
FIXES = {
    "stencil+blend": dict(shadow_stencil=True, shadow_blend=True),
    "stencil": dict(shadow_stencil=True),
    "blend": dict(shadow_blend=True),
    "offset": dict(polygon_offset=(-1.0, -1.0)),
    "depth16": dict(depth_bits=16),
    "depth16+blend": dict(depth_bits=16, shadow_blend=True),
    # the offset at the edge of the lift: it pushes the shadow back by 0.6 of a 16-bit step and the
    # floor wins on some tens of pixels, so the offset's arithmetic decides pixels
    "offset-edge16": dict(depth_bits=16, polygon_offset=(0.0, 0.3)),
}
BAR = 0.999     # the project's bar: >= 99.9% of pixels within 1/255, none beyond 3/255


def close(a, b):
    r = agreement(a, b)
    return r["within1"] >= BAR and r["max"] <= 3, r


@pytest.mark.parametrize("view", list(VIEWS) + ["off-floor"])
@pytest.mark.parametrize("fix", FIXES)
def test_fix_equals_fixed_function_gl_and_numpy_equals_gl(fix, view):
    kw = dict(SIZE, **(OFF_FLOOR if view == "off-floor" else VIEWS[view]), **FIXES[fix])
    gl, legacy, numpy = (render("shadow", backend=b, **kw) for b in ("gl", "legacy", "numpy"))
    ok, r = close(gl, legacy)
    assert ok, ("gl vs legacy", r)
    ok, r = close(numpy, gl)
    assert ok, ("numpy vs gl", r)


@pytest.mark.parametrize("fix,view", [("stencil", OFF_FLOOR), ("blend", {}), ("offset-edge16", {})])
def test_each_fix_changes_the_picture(fix, view):
    """Each option acts (the agreement above would also hold for options that did nothing)."""
    plain = render("shadow", **SIZE, **view)
    img = render("shadow", **SIZE, **view, **FIXES[fix])
    assert (img[..., :3] != plain[..., :3]).any(-1).sum() > 20


# ------------------------------------------------------------------------- the physics

def mul_unorm8(a, b):
    t = np.asarray(a, np.int64) * b
    return (t + (t >> 8) + 128) >> 8


def floor_and_shadow(backend, **kw):
    """The floor without the shadow pass (same request, no [shadow]), and with it; no axes (lit
    with the current normal, which the shadow pass's gluSphere changes) and no marker."""
    kw = dict(kw, axes=False, marker=False)
    floor = render("shadow", backend=backend, shadow=False, **{k: v for k, v in kw.items() if not
                                                                k.startswith(("shadow_", "polygon"))})
    return floor[..., :3].astype(np.int64), render("shadow", backend=backend, **kw)[..., :3].astype(np.int64)


@pytest.mark.parametrize("backend", ["gl", "legacy", "numpy"])
@pytest.mark.parametrize("view", VIEWS)
def test_stencil_and_blend_leave_a_tenth_of_the_lit_floor(backend, view):
    """glColor4f(0, 0, 0, 0.9) blended once onto the floor leaves 0.1 of it. Tolerance 1/255 per
    channel: the 8-bit alpha is round(0.9 x 255) = 230, which leaves 25/255 = 0.098 of the floor
    (0.5/255 short of 0.1 on a full channel), and the product is rounded to 8 bits (0.5/255).
    Measured: at most 0.9/255 off, on every shadowed pixel."""
    floor, img = floor_and_shadow(backend, **SIZE, **VIEWS[view], **FIXES["stencil+blend"])
    shadow = (img != floor).any(-1)
    assert shadow.sum() > 500
    assert np.abs(img[shadow] - 0.1 * floor[shadow]).max() <= 1.0
    blue = shadow & (floor[..., 2] >= 100)          # the floor is blue: the ratio where it is resolvable
    ratio = img[blue, 2] / floor[blue, 2]
    assert abs(ratio.mean() - 0.1) <= 0.005 and ratio.min() >= 0.095 and ratio.max() <= 0.105
    assert (img[shadow] == mul_unorm8(floor[shadow], 255 - 230)).all()   # once per pixel, in 8-bit fixed point
    assert (floor[shadow][:, 2] > 0).all() and (floor[shadow][:, 0] == 0).all()   # on the floor only


@pytest.mark.parametrize("backend", ["gl", "legacy", "numpy"])
def test_stencil_keeps_the_shadow_on_the_floor(backend):
    """On a grey background, with the light at (4, 2, 4), the flattened sphere reaches past the
    8 x 8 floor: the chapter's pass draws black there (2719 pixels at 256 x 256, in all three);
    with the stencil, none."""
    floor, plain = floor_and_shadow(backend, **SIZE, **OFF_FLOOR)
    _, stencil = floor_and_shadow(backend, **SIZE, **OFF_FLOOR, shadow_stencil=True)
    background = (floor == 128).all(-1)
    off = lambda img: int((background & (img == 0).all(-1)).sum())
    assert off(plain) > 2000
    assert off(stencil) == 0
    assert (stencil[background] == 128).all()


def blend_counts(backend, depth_bits, view):
    """Shadowed floor pixels blended once and twice (where the floor's blue is >= 40, once and
    twice differ by at least 3/255), and any other."""
    floor, img = floor_and_shadow(backend, **SIZE, **VIEWS[view], depth_bits=depth_bits, shadow_blend=True)
    shadow = (img != floor).any(-1) & (floor[..., 2] >= 40)
    once = (img == mul_unorm8(floor, 25)).all(-1) & shadow
    twice = (img == mul_unorm8(mul_unorm8(floor, 25), 25)).all(-1) & shadow
    return int(shadow.sum()), int(once.sum()), int(twice.sum())


@pytest.mark.parametrize("view", VIEWS)
def test_blend_without_stencil_blends_the_two_layers_twice(view):
    """The flattened sphere has two layers, its near and far halves, coplanar on the floor; the
    second passes GL_LEQUAL wherever its depth ties or wins, and blends again: 0.01 of the floor
    instead of 0.1. Measured 0.73-0.76 of the shadow at 256 x 256, speckled with single blends
    where the depths differ by a step."""
    n, once, twice = blend_counts("gl", 24, view)
    assert once + twice == n
    assert 0.6 <= twice / n <= 0.9 and once > 100


@pytest.mark.parametrize("view", VIEWS)
def test_16_bit_depth_ties_the_layers_more(view):
    """16-bit depth has 256 times coarser steps: the two layers tie almost everywhere and the
    blended shadow is double nearly everywhere (>= 98%)."""
    n16, _, twice16 = blend_counts("gl", 16, view)
    n24, _, twice24 = blend_counts("gl", 24, view)
    assert twice16 / n16 >= 0.98 > twice24 / n24


def floor_wins(depth_bits, lift, offset=(0.0, 0.0), backend="gl"):
    """Floor pixels that win over the (opaque) shadow, inside the shadow's outline."""
    kw = dict(SIZE, **GREY, axes=False, marker=False, shadow_lift=lift)
    floor, _ = floor_and_shadow(backend, **kw)
    ref = render("shadow", backend=backend, polygon_offset=(-4.0, -16.0), **kw)[..., :3]
    inside = (floor[..., 0] == 0) & (floor[..., 2] > 0) & (ref == 0).all(-1)
    img = render("shadow", backend=backend, depth_bits=depth_bits, polygon_offset=offset, **kw)[..., :3]
    return int((inside & ~(img == 0).all(-1)).sum()), int(inside.sum())


def test_the_lift_and_polygon_offset_against_depth_fighting():
    """With the chapter's GL_LEQUAL the shadow, drawn after the floor, wins every depth tie, and
    llvmpipe interpolates depth in float32 before it rounds it to the buffer's bits: rounding is
    monotone, so a coarser buffer makes more ties, not more losses. The 0.01 lift wins every pixel
    at 16 and at 24 bits; without it the floor wins where rounding puts the shadow behind (at 24
    bits; no more at 16), and glPolygonOffset(-1, -1) removes it."""
    assert floor_wins(24, 0.01)[0] == 0 and floor_wins(16, 0.01)[0] == 0
    lost24, inside = floor_wins(24, 0.0)
    assert inside > 1000 and lost24 > 10
    assert floor_wins(16, 0.0)[0] <= lost24
    assert floor_wins(24, 0.0, (-1.0, -1.0))[0] == 0
    assert floor_wins(16, 0.0, (-1.0, -1.0))[0] == 0
    assert floor_wins(24, 0.0, (0.0, 1.0))[0] > inside // 2      # pushed back a step: the floor wins


# ------------------------------------------------------------------------- the clip plane

THROUGH = "[floor]\nheight = -0.5\nsize = 4.0\ncolor = [0.0, 0.0, 1.0]\n[shadow]\nlift = 0.01\n" \
          "color = [0.0, 0.0, 0.0, 0.9]\n[camera]\neye = [2.0, 6.0, 12.0]\n" \
          "[light0]\nambient = [0.3, 0.3, 0.3, 1.0]\ndiffuse = [0.7, 0.7, 0.7, 1.0]\n" \
          "[toggles]\naxes = false\nmarker = false\n[output]\nclear_color = [0.5, 0.5, 0.5, 1.0]\n"


@pytest.fixture(scope="module")
def through(tmp_path_factory):
    """The sphere pushed through a floor at y = -0.5."""
    p = tmp_path_factory.mktemp("scenes") / "through.toml"
    p.write_text(THROUGH)
    return str(p)


@pytest.mark.parametrize("light", [(4.0, 2.0, 4.0, 1.0), (1.0, 3.0, 6.0, 1.0), (5.0, 5.0, 5.0, 1.0)])
def test_clip_casts_only_the_part_above_the_plane(through, light):
    """myShadowMatrix flattens the whole sphere, the part below the floor too, onto the floor:
    a false shadow beside the true one (16-77 pixels measured). Clipped at the plane first, the
    shadow is the truth's (the analytic ray test from each floor point towards the light) but
    for the tessellated outline; numpy equals gl."""
    kw = dict(SIZE, light_position=light)
    floor = render(through, shadow=False, **kw)
    on_floor = (floor[..., 0] == 0) & (floor[..., 2] > 0)
    black = lambda img: on_floor & (img[..., :3] == 0).all(-1)
    truth = black(render(through, backend="analytic", **kw))
    plain = black(render(through, **kw))
    clip_gl = render(through, shadow_clip=True, **kw)
    clipped = black(clip_gl)
    assert (plain & ~truth).sum() >= 10                   # the false shadow
    assert (clipped & ~truth).sum() == 0                  # gone
    assert (truth & ~clipped).sum() <= 0.05 * truth.sum()  # the outline of 50 x 50 quads
    ok, r = close(render(through, backend="numpy", shadow_clip=True, **kw), clip_gl)
    assert ok, r


def test_clip_changes_nothing_above_the_floor():
    """The chapter's sphere lies wholly above its floor: the clip plane cuts nothing."""
    assert np.array_equal(render("shadow", **SIZE, shadow_clip=True), render("shadow", **SIZE))


def test_legacy_refuses_the_clip_plane():
    from shadelab.backends import get_backend
    from shadelab.errors import UsageError
    from shadelab.frame import build_frame

    from helpers import scene
    with pytest.raises(UsageError, match="shadow-clip"):
        get_backend("legacy").render(build_frame(scene("shadow", shadow_clip=True, **SIZE)))


@pytest.mark.parametrize("backend,flags", [("analytic", dict(shadow_blend=True)),
                                           ("analytic", dict(shadow_stencil=True)),
                                           ("pyrender", dict(shadow_clip=True))])
def test_backends_without_the_state_refuse_it(backend, flags):
    from shadelab.backends import get_backend
    from shadelab.errors import UsageError
    from shadelab.frame import build_frame

    from helpers import scene
    with pytest.raises(UsageError, match="--shadow-"):
        get_backend(backend).render(build_frame(scene("shadow", axes=False, **SIZE, **flags)))


# ------------------------------------------------------------------------- llvmpipe's blend

def test_8_bit_blend_model_equals_llvmpipe_for_every_value():
    """fragment_ops.blend_unorm8 against llvmpipe itself: 256 alphas x 256 destinations x 3
    channels, with GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA (a float model matched 75% of them)."""
    import moderngl

    from shadelab.backends import get_backend
    from shadelab.backends.gl import GL
    from shadelab.frame import Blend
    from shadelab.rasterizer.fragment_ops import blend_unorm8

    ctx = get_backend("gl").ctx
    with ctx:
        fbo = ctx.simple_framebuffer((256, 256))
        prog = ctx.program(vertex_shader="#version 330 core\nin vec2 p; void main() { gl_Position = vec4(p, 0, 1); }",
                           fragment_shader="#version 330 core\nuniform sampler2D t; uniform vec3 src; out vec4 o;\n"
                                           "void main() { vec4 c = texelFetch(t, ivec2(gl_FragCoord.xy), 0);\n"
                                           "  o = src.x < 0.0 ? c : vec4(src, c.a); }")
        quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], "f4"))
        vao = ctx.vertex_array(prog, [(quad, "2f", "p")])
        v = np.arange(256)
        x, y = np.meshgrid(v, v)
        dst = np.stack([x, 255 - x, (7 * x + y) % 256, np.full((256, 256), 255)], -1).astype(np.uint8)
        alpha = np.zeros((256, 256, 4), np.uint8)
        alpha[..., 3] = v[:, None]
        src = (0.3, 0.7, 1.0)
        fbo.use()
        ctx.viewport = (0, 0, 256, 256)
        ctx.enable_only(moderngl.NOTHING)             # the state this draw depends on, whatever came before
        ctx.polygon_offset = (0.0, 0.0)
        for enum in ("GL_STENCIL_TEST", "GL_CLIP_DISTANCE0"):
            ctx.disable_direct(GL[enum])
        tex = ctx.texture((256, 256), 4, dst.tobytes())
        tex.use(0)
        prog["src"].value = (-1.0, 0.0, 0.0)
        vao.render(moderngl.TRIANGLE_STRIP)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        tex2 = ctx.texture((256, 256), 4, alpha.tobytes())
        tex2.use(0)
        prog["src"].value = src
        vao.render(moderngl.TRIANGLE_STRIP)
        ctx.disable(moderngl.BLEND)
        out = np.frombuffer(fbo.read(components=4), np.uint8).reshape(256, 256, 4)
        for o in (tex, tex2, vao, quad, prog, fbo):
            o.release()
    s = np.zeros((256 * 256, 4), np.int64)
    s[:, :3] = np.rint(np.float32(src) * np.float32(255))
    s[:, 3] = alpha[..., 3].reshape(-1)
    model = blend_unorm8(Blend(), s, dst.reshape(-1, 4).astype(np.int64)).reshape(256, 256, 4)
    assert (model[..., :3] == out[..., :3]).all()


# ------------------------------------------------------------------------- state and frames

def test_options_off_add_nothing_to_the_frame():
    from shadelab.frame import build_frame

    from helpers import scene
    f = build_frame(scene("shadow"))
    assert all(d.stencil is d.blend is d.polygon_offset is d.clip_plane is None for d in f.draws)
    assert (f.depth_bits, f.stencil_bits, f.depth_format) == (24, 0, "GL_DEPTH_COMPONENT24")
    f = build_frame(scene("shadow", shadow_stencil=True, shadow_blend=True, polygon_offset=(-1.0, -2.0)))
    d = {x.name: x for x in f.draws}
    floor, shadow = d["floor"].stencil, d["shadow"].stencil
    assert (floor.func, floor.ref, floor.sfail, floor.dpfail, floor.dppass) == ("GL_ALWAYS", 3, "GL_KEEP", "GL_KEEP",
                                                                                "GL_REPLACE")
    assert (shadow.func, shadow.ref, shadow.sfail, shadow.dpfail, shadow.dppass) == ("GL_LESS", 2, "GL_REPLACE",
                                                                                     "GL_REPLACE", "GL_REPLACE")
    assert d["shadow"].blend.src == "GL_SRC_ALPHA" and d["shadow"].polygon_offset.units == -2.0
    assert d["sphere"].stencil is None and d["axes"].blend is None
    assert (f.stencil_bits, f.depth_format) == (8, "GL_DEPTH24_STENCIL8")
    f = build_frame(scene("shadow", shadow_stencil=True, lighting=False))   # l == 0: no shadow pass
    assert all(x.stencil is None for x in f.draws) and f.stencil_bits == 0


@pytest.mark.parametrize("backend", ["gl", "legacy"])
def test_a_render_with_the_fixes_leaves_no_state_behind(backend):
    before = render("shadow", backend=backend, **SIZE)
    fixes = dict(SIZE, shadow_stencil=True, shadow_blend=True, polygon_offset=(-1.0, -1.0))
    with_fixes = render("shadow", backend=backend, **fixes)
    if backend == "gl":
        render("shadow", backend=backend, shadow_clip=True, depth_bits=16, **SIZE)
    assert np.array_equal(render("shadow", backend=backend, **SIZE), before)
    assert np.array_equal(render("shadow", backend=backend, **fixes), with_fixes)


# ------------------------------------------------------------------------- the command line

@pytest.mark.process
def test_flags_and_scene_file_toggles_give_the_same_render(tmp_path):
    from importlib import resources

    from helpers import read_png, run_cli
    r = run_cli("render", "shadow", "--size", "96x96", "--shadow-stencil", "--shadow-blend", "--polygon-offset",
                "-1,-2", "-o", tmp_path / "flags.png")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    text = resources.files("shadelab.scenes").joinpath("shadow.toml").read_text()
    text = text.replace('shading = "gouraud"', 'shading = "gouraud"\nshadow_stencil = true\nshadow_blend = true\n'
                        'polygon_offset = [-1.0, -2.0]')
    (tmp_path / "fixed.toml").write_text(text)
    r = run_cli("render", tmp_path / "fixed.toml", "--size", "96x96", "-o", tmp_path / "file.png")
    assert r.returncode == 0, r.stderr
    api = render("shadow", width=96, height=96, shadow_stencil=True, shadow_blend=True, polygon_offset=(-1.0, -2.0))
    assert np.array_equal(read_png(tmp_path / "flags.png"), api[..., :3])
    assert np.array_equal(read_png(tmp_path / "file.png"), api[..., :3])
    r = run_cli("render", "shadow", "--size", "96x96", "--depth-bits", "16", "--shadow-clip", "--backend", "numpy",
                "-o", tmp_path / "numpy.png")
    assert r.returncode == 0, r.stderr
