"""The NumPy rasterizer stage by stage (src/shadelab/rasterizer/), each rule measured
against real llvmpipe through the gl backend where llvmpipe is the authority: snapping and the
tie rule, clipping, 24-bit depth with GL_LEQUAL, 1-pixel lines, output rounding; and the
chapter's scanline Gouraud form against screen-linear barycentric interpolation."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from shadelab import rasterizer
from shadelab.backends import get_backend
from shadelab.frame import build_frame
from shadelab.maths.geometry import Mesh
from shadelab.rasterizer import batching, clipping, fallback, fragment_ops, interpolation, spans, triangles, winners
from shadelab.rasterizer.setup import Setup

from helpers import agreement, render, scene

W, H = 64, 48
IDENTITY = np.eye(4, dtype=np.float32)


def unlit_frame(prims, colors=None, kind="triangles", width=W, height=H):
    """A frame of unlit draws straight in clip space (identity matrices): one draw per
    primitive group in `prims` (each (n, 3) positions), in order, each in its own colour."""
    base = build_frame(scene("sphere", width=width, height=height, axes=False, marker=False))
    template = base.draws[0]
    draws = []
    for i, P in enumerate(prims):
        P = np.asarray(P, np.float32)
        k = 3 if kind == "triangles" else 2
        mesh = Mesh(P, None, np.arange(len(P), dtype=np.uint32).reshape(-1, k), kind)
        color = np.asarray(colors[i] if colors else (1, 1, 1, 1), np.float32)
        draws.append(dataclasses.replace(template, name=f"t{i}", mesh=mesh, modelview=IDENTITY,
                                         mvp=IDENTITY, color=color, lit=False, program="unlit",
                                         current_normal=None))
    return dataclasses.replace(base, draws=tuple(draws))


def both(frame):
    gl = get_backend("gl").render(frame).to_uint8()
    nb = get_backend("numpy").render(frame).to_uint8()
    return gl, nb


# ------------------------------------------------------------------ 5. snapping

def test_snap_rounds_half_to_even_on_the_256_grid():
    # x_w - 0.5 = k / 256 + 1/512 exactly: ties go to the even neighbour
    x = np.array([0.5, 0.5 + 1 / 512, 0.5 + 3 / 512, 1.5, 10.5 - 1 / 512], np.float32)
    assert triangles.snap_to_fixed(x).tolist() == [0, 0, 2, 256, 2560 - 0]


def test_pixel_centres_on_shared_edges_are_drawn_exactly_once():
    """A square split along its diagonal, vertices on pixel centres, so that centres lie
    exactly on all edges: the two triangles together cover each pixel once (no gap, no double)."""
    c = lambda px, py: ((px + 0.5) / W * 2 - 1, (py + 0.5) / H * 2 - 1, 0.0)
    a, b, d, e = c(4, 4), c(40, 4), c(40, 30), c(4, 30)
    frame = unlit_frame([[a, b, d]], kind="triangles")
    s1 = rasterizer.render(frame)[..., 0] > 0
    frame = unlit_frame([[a, d, e]], kind="triangles")
    s2 = rasterizer.render(frame)[..., 0] > 0
    assert not (s1 & s2).any()
    union = s1 | s2
    # the closed square [4, 40] x [4, 30] minus its right and top edges (left/bottom rule)
    rows = H - 1 - np.arange(H)[:, None]
    cols = np.arange(W)[None, :]
    expected = (cols >= 4) & (cols < 40) & (rows >= 4) & (rows < 30)
    assert (union == expected).all()


@pytest.mark.parametrize("region", ["inside", "crossing", "on_the_grid"])
def test_coverage_equals_llvmpipe_on_random_triangles(region):
    """Triangles inside the viewport, crossing its border (clipped), and with vertices on pixel
    centres and pixel edges (every tie): coverage must equal llvmpipe's pixel for pixel."""
    rng = np.random.default_rng({"inside": 1, "crossing": 2, "on_the_grid": 3}[region])
    mismatched = 0
    for _ in range(60):
        if region == "inside":
            xy = rng.uniform(-0.98, 0.98, (3, 2))
        elif region == "crossing":
            xy = rng.uniform(-1.6, 1.6, (3, 2))
        else:
            xy = np.c_[rng.integers(0, 2 * W + 1, 3) / W - 1, rng.integers(0, 2 * H + 1, 3) / H - 1]
        P = np.c_[xy, rng.uniform(-0.9, 0.9, 3)]
        gl, nb = both(unlit_frame([P]))
        mismatched += int(((gl[..., 0] > 0) != (nb[..., 0] > 0)).any())
    assert mismatched == 0


@pytest.mark.parametrize("region", ["inside", "crossing"])
def test_one_pixel_lines_equal_llvmpipe(region):
    """GL_LINES, width 1: llvmpipe's diamond-exit parallelogram, endpoints included."""
    rng = np.random.default_rng(7 if region == "inside" else 8)
    mismatched = 0
    for _ in range(60):
        lim = 0.98 if region == "inside" else 1.5
        P = np.c_[rng.uniform(-lim, lim, (2, 2)), rng.uniform(-0.9, 0.9, 2)]
        gl, nb = both(unlit_frame([P], kind="lines"))
        mismatched += int(((gl[..., 0] > 0) != (nb[..., 0] > 0)).any())
    assert mismatched == 0


# ------------------------------------------------------------------ 3. clipping

def test_clipping_keeps_vertices_in_the_view_volume_and_the_varyings_linear():
    rng = np.random.default_rng(4)
    clip = np.c_[rng.uniform(-3, 3, (200, 3)), rng.uniform(-1, 3, (200, 1))].astype(np.float32)
    prims = np.concatenate([clip, clip @ rng.normal(size=(4, 2))], axis=1)   # varyings linear in clip
    flag = np.zeros((200, 1))                                               # made by the clipper: 0
    tris = np.concatenate([prims, flag], axis=1)[rng.integers(0, 200, (300, 3))]
    out, src = clipping.clip_polygons(tris.astype(np.float64))
    made = out[:, :, -1] == 1
    assert made.any() and not made.all()
    out = out[:, :, :-1]
    assert np.all(np.diff(src) >= 0)                         # draw order kept
    pos = out[:, :, :4]
    w = pos[..., 3]
    assert (w > 0).all()
    assert (np.abs(pos[..., :3]) <= w[..., None] * (1 + 1e-5) + 1e-6).all()
    # every varying is still the same linear function of the clip position
    M = np.linalg.lstsq(prims[:, :4], prims[:, 4:], rcond=None)[0]
    assert np.allclose(out[:, :, 4:], out[:, :, :4] @ M, atol=1e-4)


def test_a_triangle_behind_the_eye_and_one_through_it():
    """w <= 0 at some vertices: the near plane cuts them; no NaN, llvmpipe's coverage."""
    P = np.array([[-0.5, -0.5, 0.5], [0.5, -0.5, 0.5], [0.0, 0.6, 0.5]])
    M = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, -1, 0.4]], np.float32)  # w = 0.4 - z
    frame = unlit_frame([P])
    frame = dataclasses.replace(frame, draws=(dataclasses.replace(frame.draws[0], mvp=M),))
    gl, nb = both(frame)
    assert np.isfinite(get_backend("numpy").render(frame, float_target=True).rgba).all()
    assert ((gl[..., 0] > 0) == (nb[..., 0] > 0)).all()


def test_camera_inside_the_sphere():
    for eye, shading in (((0.0, 0.0, 0.3), "gouraud"), ((0.9, 0.3, 0.0), "phong")):
        s = scene("sphere", eye=eye, width=96, height=96, shading=shading)
        gl = get_backend("gl").render(build_frame(s)).to_uint8()
        nb = get_backend("numpy").render(build_frame(s)).to_uint8()
        a = agreement(gl, nb)
        assert a["within1"] == 1.0, a


# ------------------------------------------------------------------ 7. depth

def test_depth_ties_go_to_the_later_draw_and_nearer_wins():
    """GL_LEQUAL in draw order: the same triangle drawn twice shows the second colour; a
    farther triangle drawn later does not show; both as llvmpipe does it."""
    P = np.array([[-0.8, -0.8, 0.2], [0.8, -0.7, 0.2], [0.1, 0.8, 0.2]])
    far = P + [0.0, 0.0, 0.3]
    frame = unlit_frame([P, P, far], colors=[(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1)])
    gl, nb = both(frame)
    assert (gl == nb).all()
    inside = nb[..., :3].sum(-1) > 0
    assert (nb[inside][:, 1] == 255).all()         # green: the tie went to the later draw


def test_depth_is_24_bit():
    """Two triangles 2^-26 apart in z_w map to the same 24-bit value: the later one wins,
    as on llvmpipe (it would lose if depth were kept in float)."""
    z = 0.25
    dz = 2.0 ** -25                                      # in NDC: z_w differs by 2^-26
    A = np.array([[-0.8, -0.8, z], [0.8, -0.8, z], [0.0, 0.8, z]])
    B = A + [0.0, 0.0, dz]
    frame = unlit_frame([A, B], colors=[(1, 0, 0, 1), (0, 1, 0, 1)])
    gl, nb = both(frame)
    assert (gl == nb).all()
    assert (nb[..., 1] == 255).sum() > 100


# ------------------------------------------------------------------ 10. rounding

def test_output_rounding_is_round_half_even_of_float32_times_255():
    frame = unlit_frame([[[-1, -1, 0], [3, -1, 0], [-1, 3, 0]]],
                        colors=[(0.5 / 255, 1.5 / 255, 2.5 / 255, 1)])
    gl, nb = both(frame)
    assert (gl == nb).all()
    want = fragment_ops.to_unorm8(np.array([0.5, 1.5, 2.5], np.float32) / np.float32(255))
    assert nb[0, 0, :3].tolist() == want.tolist()


# ------------------------------------------------------------------ 8. the chapter's scanline form

def test_scanline_equals_screen_linear_barycentric_interpolation():
    """5.3: I_a and I_b along the edges, I_s along the span is the same function as
    screen-linear barycentric interpolation (to float64 precision)."""
    rng = np.random.default_rng(5)
    window = rng.uniform(0, 100, (5000, 3, 3))
    px = rng.integers(0, 100, 5000).astype(np.float64)
    py = rng.integers(0, 100, 5000).astype(np.float64)
    # keep the fragments inside their triangle (the scanline meets two edges there)
    planes = triangles.barycentric_planes(window)
    lam = planes[:, :, 0] * (px + 0.5)[:, None] + planes[:, :, 1] * (py + 0.5)[:, None] + planes[:, :, 2]
    inside = (lam >= 0).all(axis=1)
    W = interpolation.scanline_weights(window[inside], px[inside], py[inside])
    assert inside.sum() > 300
    assert np.allclose(W, lam[inside], rtol=0, atol=1e-9)


def scanline_span(Ia, Ib, xa: float, xb: float, x_first: float, count: int) -> np.ndarray:
    """The chapter's incremental span (5.3): I_s = I_{s-1} + dI_s, dI_s = (I_b - I_a) / (x_b - x_a),
    for `count` pixel centres starting at x_first. Returns (count, ...) intensities."""
    dI = (np.asarray(Ib, np.float64) - Ia) / (xb - xa)
    I = np.asarray(Ia, np.float64) + (x_first - xa) * dI        # the first pixel of the span
    out = [I]
    for _ in range(count - 1):
        I = I + dI                                               # I_s = I_{s-1} + dI_s
        out.append(I)
    return np.array(out)


def test_the_chapters_increments_equal_the_rasterizers_scanline_weights():
    """5.3: along a scanline, I_a and I_b from the two edges it crosses, then I_s = I_{s-1} + dI_s
    from pixel to pixel, give what interpolation.scanline_weights gives at each pixel centre."""
    window = np.array([[[3.2, 2.1, 0.0], [44.7, 9.6, 0.0], [20.3, 41.9, 0.0]]])
    I = np.array([[0.9, 0.1, 0.3], [0.2, 0.7, 0.3], [0.4, 0.4, 1.0]])
    ys = 20.5                                                    # the scanline through row 20
    (x1, y1), (x2, y2), (x4, y4) = window[0, 0, :2], window[0, 1, :2], window[0, 2, :2]
    # the edges 1-2 and 2-4 cross y = 20.5 (vertex 2 is the right-hand one, 4 the top)
    Ia = (I[1] * (ys - y4) + I[2] * (y2 - ys)) / (y2 - y4)       # along edge 2-4 (the chapter's I_a)
    xa = x4 + (ys - y4) * (x2 - x4) / (y2 - y4)
    Ib = (I[0] * (ys - y4) + I[2] * (y1 - ys)) / (y1 - y4)       # along edge 1-4
    xb = x4 + (ys - y4) * (x1 - x4) / (y1 - y4)
    (xa, Ia), (xb, Ib) = sorted([(xa, Ia), (xb, Ib)], key=lambda e: e[0])
    xs = np.arange(np.ceil(xa - 0.5), np.floor(xb - 0.5) + 1) + 0.5
    span = scanline_span(Ia, Ib, xa, xb, xs[0], len(xs))
    W = interpolation.scanline_weights(np.repeat(window, len(xs), axis=0), xs - 0.5, np.full(len(xs), 20.0))
    assert len(xs) > 10
    assert np.allclose(span, W @ I, rtol=0, atol=1e-12)


def departure(name, **overrides):
    """How far screen-linear (scanline) Gouraud departs from perspective-correct, in 1/255."""
    a = render(name, "numpy", interpolation="perspective", axes=False, marker=False, **overrides)
    b = render(name, "numpy", interpolation="scanline", axes=False, marker=False, **overrides)
    d = np.abs(a[..., :3].astype(int) - b[..., :3].astype(int)).max(-1)
    return d


@pytest.mark.parametrize("shading", ["gouraud", "phong"])
def test_screen_linear_departs_little_on_the_sphere_and_more_on_the_floor(shading):
    """Screen-linear interpolation against perspective-correct at 512x512: the sphere's 50x50
    triangles are small, so w hardly varies across one (within 2/255, under 0.1% of pixels over
    1/255); the floor's two triangles span a large depth range (3/255 or more, over 1% of pixels)."""
    sphere = departure("sphere", shading=shading)
    floor = departure("shadow", shadow=False, shading=shading)
    print(f"\n{shading}: scanline vs perspective, sphere: max {sphere.max()}/255, "
          f"{(sphere > 1).mean():.4%} of pixels over 1/255; floor scene: max {floor.max()}/255, "
          f"{(floor > 1).mean():.4%} over 1/255")
    assert sphere.max() <= 2 and (sphere > 1).mean() < 0.001
    assert floor.max() >= 3 and (floor > 1).mean() > 0.01


def test_scanline_renders_agree_with_gl_on_the_sphere():
    """With the chapter's form the sphere still agrees with GL (its triangles are small)."""
    a = agreement(render("sphere", "gl", width=256, height=256),
                  render("sphere", "numpy", width=256, height=256, interpolation="scanline"))
    assert a["within1"] >= 0.999, a


def test_a_line_outside_one_plane_at_both_ends_is_dropped():
    """Both ends equally far outside the far plane (or in front of the near plane, as the x axis
    is for a camera inside the sphere with a large near distance): nothing is drawn, although
    the clip distance is the same at both ends (no crossing to compute)."""
    P = np.array([[-0.5, 0.1, 1.5], [0.5, 0.1, 1.5], [-0.5, -0.3, -1.2], [0.7, -0.2, -1.2]])
    frame = unlit_frame([P[:2], P[2:]], kind="lines")
    gl, nb = both(frame)
    assert (gl == nb).all()
    assert nb[..., :3].max() == 0


@pytest.mark.slow
def test_one_pixel_lines_with_ends_on_the_half_pixel_grid():
    """The hard case: ends on pixel centres and pixel edges, so that the diamond-exit tests and
    the edge ties all sit on their boundaries. Measured here: 8 of 1500 such lines differ from
    llvmpipe, each by 1 to 8 pixels where the long edges pass exactly through pixel centres;
    the model of the end adjustments (lp_setup_line.c) is otherwise exact."""
    rng = np.random.default_rng(11)
    mismatched = 0
    for _ in range(100):
        P = np.c_[rng.integers(0, 4 * W + 1, 2) / (2 * W) - 1, rng.integers(0, 4 * H + 1, 2) / (2 * H) - 1,
                  np.zeros(2)]
        gl, nb = both(unlit_frame([P], kind="lines"))
        mismatched += int(((gl[..., 0] > 0) != (nb[..., 0] > 0)).any())
    assert mismatched <= 3


def test_a_draw_wholly_beyond_one_clip_plane_is_skipped_without_changing_the_picture(monkeypatch):
    """The marker at the light (5, 5, 5) is off-screen in the sphere scene: it is rejected whole,
    and the image equals the one drawn with every draw sent through the pipeline."""
    from shadelab import rasterizer
    from shadelab.frame import build_frame
    from shadelab.scene import load_scene, with_overrides
    frame = build_frame(with_overrides(load_scene("sphere"), width=128, height=128))
    assert [d.name for d in frame.draws if batching.beyond_one_clip_plane(d)] == ["marker"]
    fast = rasterizer.render(frame)
    monkeypatch.setattr(batching, "beyond_one_clip_plane", lambda draw: False)
    assert np.array_equal(fast, rasterizer.render(frame))
    # on-screen, the marker is drawn
    near = build_frame(with_overrides(load_scene("sphere"), width=128, height=128,
                                      light_position=(1.5, 1.5, 1.5, 1.0)))
    assert not any(batching.beyond_one_clip_plane(d) for d in near.draws)


# ------------------------------------------------------------------ what is in flight at once

@pytest.mark.slow
def test_spans_hold_exactly_the_centres_whose_edge_tests_pass():
    """Row runs (stage 7) against the pixel-by-pixel edge test over every bounding box, on random
    triangles from sub-pixel slivers to ones far larger than the screen (their fixed-point
    coordinates up to 2^20), and on random tame coefficients."""
    rng = np.random.default_rng(5)
    for scale, n in ((3, 3000), (40, 3000), (600, 1000), (1 << 20, 30)):
        X = rng.integers(-scale, scale + W * 256, (n, 3))
        Y = rng.integers(-scale, scale + H * 256, (n, 3))
        A, B, C, area = triangles.edge_functions(X, Y)
        live = area > 0
        bbox = triangles.bounding_boxes(X, Y, W, H)[live]
        setup = Setup(A[live], B[live], C[live], bbox, None, None, None, None, None, None, None,
                        np.zeros(live.sum(), np.float32), None)
        tri = np.arange(live.sum())
        assert fallback.tame_triangles(setup).all()
        t, px, py = spans.run_pixels(*spans.row_spans(setup, tri))
        which, cx, cy, counts = fallback.candidate_pixels(bbox)
        one = triangles.FIXED_ONE
        inside = fallback.edge_test(setup.A, setup.B, setup.C, cx * one, cy * one, counts)
        want = set(zip(which[inside].tolist(), cx[inside].tolist(), cy[inside].tolist()))
        assert set(zip(t.tolist(), px.tolist(), py.tolist())) == want
        assert len(t) == len(want)                          # each pixel once


@pytest.mark.filterwarnings("ignore:invalid value encountered", "ignore:divide by zero")   # w = 0
@pytest.mark.parametrize("case", ["sphere", "specular phong", "shadow fixes", "light on the sphere", "scanline"])
def test_batches_chunks_and_remade_setups_give_the_same_bytes(monkeypatch, case):
    """The geometry in batches of primitives (each batch's vertices by themselves), setups made
    again for shading instead of kept, fragments, rows and shaded fragments in small chunks: the
    same bytes as one batch, as memory bounds at 2048x2048 need them."""
    name, kw = {"sphere": ("sphere", {}), "specular phong": ("specular", {"shading": "phong"}),
                "shadow fixes": ("shadow", {"shadow_stencil": True, "shadow_blend": True,
                                            "polygon_offset": (-1.0, -1.0)}),
                "light on the sphere": ("shadow", {"light_position": (0.0, 0.0, 1.0, 1.0)}),
                "scanline": ("shadow", {"interpolation": "scanline", "shading": "phong"})}[case]
    frame = build_frame(scene(name, width=96, height=80, angle=25.0, **kw))
    whole = get_backend("numpy").render(frame).to_uint8()
    for name, value in (("MAX_PRIMITIVES", 700), ("MAX_KEPT", 1000), ("MAX_ROWS", 64), ("MAX_FRAGMENTS", 256),
                        ("MAX_SHADED", 300)):
        monkeypatch.setattr(batching, name, value)
    assert len(batching.batches(frame)) > len(frame.draws)
    assert np.array_equal(get_backend("numpy").render(frame).to_uint8(), whole)


def depth_keys(frame):
    """The frame's depth keys after the winners-only pass's stages 1-7."""
    keys, first = winners.cleared_keys(frame), 0
    for b in batching.batches(frame):
        setup = rasterizer.geometry_stages(frame, batching.batch_draw(frame, b))
        for tri in winners.front_then_back(keys, setup, frame.width, frame.depth_bits):
            for t, px, py, z in rasterizer.fragments(setup, frame.depth_bits, tri):
                winners.keep_nearest(keys, py * frame.width + px, z, t, first)
        first += len(setup.prim)
    return keys


def test_early_depth_rejection_changes_no_key(monkeypatch):
    """Hidden back faces dropped whole (early_z.py) leave every depth key as the full test does,
    and do drop most of the specular sphere's back faces."""
    from shadelab.rasterizer import early_z

    for name, kw in (("specular", {}), ("sphere", {"eye": (0.0, 0.0, 2.0)}), ("shadow", {"angle": 40.0})):
        frame = build_frame(scene(name, width=256, height=256, **kw))
        keys = []
        for limit in (1, 10 ** 9):
            monkeypatch.setattr(early_z, "MIN_TRIANGLES", limit)
            monkeypatch.setattr(early_z, "MIN_PIXELS", limit)
            keys.append(depth_keys(frame))
        assert np.array_equal(*keys), name
    monkeypatch.undo()
    frame = build_frame(scene("specular", width=256, height=256))
    setup = rasterizer.geometry_stages(frame, batching.batch_draw(frame, batching.batches(frame)[0]))
    away = early_z.facing_away(setup)
    keys = winners.cleared_keys(frame)
    for t, px, py, z in rasterizer.fragments(setup, 24, np.flatnonzero(~away)):
        winners.keep_nearest(keys, py * 256 + px, z, t, 0)
    hidden = early_z.hidden(keys, setup, np.flatnonzero(away), 256, 24)
    assert hidden.mean() > 0.5, hidden.mean()


# ------------------------------------------------------------------ the winners-only pass, the plain loop

FORWARD_CASES = {
    "sphere": ("sphere", {}),
    "specular phong": ("specular", {"shading": "phong", "angle": 30.0}),
    "flat, 16-bit depth, offset": ("shadow", {"shading": "flat", "depth_bits": 16, "polygon_offset": (-1.0, -1.0)}),
    "clip plane, scanline": ("shadow", {"shadow_clip": True, "interpolation": "scanline"}),
    "light on the sphere": ("shadow", {"light_position": (0.0, 0.0, 1.0, 1.0)}),
    "camera inside": ("sphere", {"eye": (0.0, 0.0, 0.3), "shading": "phong"}),
}


@pytest.mark.filterwarnings("ignore:invalid value encountered", "ignore:divide by zero")   # w = 0
@pytest.mark.parametrize("case", list(FORWARD_CASES))
@pytest.mark.parametrize("float_target", [False, True])
def test_the_winners_only_pass_gives_the_plain_loops_bytes(case, float_target):
    """render_winners is an optimisation of render_forward: on frames whose only per-fragment
    test is GL_LEQUAL (lines, clipping, flat shading, a vertex at w = 0 included) the same bytes,
    while the plain loop shades every fragment that passes at its turn."""
    name, kw = FORWARD_CASES[case]
    frame = build_frame(scene(name, width=120, height=90, **kw))
    assert winners.order_free(frame)
    ways = [f(frame, fragment_ops.clear_image(frame, float_target), float_target, frame.interpolation)
            for f in (rasterizer.render_forward, rasterizer.render_winners)]
    assert ways[0].dtype == ways[1].dtype and ways[0].tobytes() == ways[1].tobytes()
    assert len(np.unique(ways[0].reshape(-1, 4), axis=0)) > 1        # a picture, not a cleared frame


# ------------------------------------------------------------------ the package's shape

RASTERIZER = Path(rasterizer.__file__).parent


def test_the_submodules_import_no_name_from_the_spine():
    """The spine (__init__.py) imports its submodules; a submodule imports other submodules
    only, never a name defined in the spine, so that no import goes round in a circle."""
    import ast

    submodules = {p.stem for p in RASTERIZER.glob("*.py")} - {"__init__"}
    for stem in sorted(submodules):
        tree = ast.parse((RASTERIZER / f"{stem}.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module == "shadelab.rasterizer":
                assert {a.name for a in node.names} <= submodules, (stem, [a.name for a in node.names])
            if isinstance(node, ast.Import):
                assert all(a.name != "shadelab.rasterizer" for a in node.names), stem


def test_the_spine_fits_on_a_screen_and_no_module_is_long():
    """The spine at most 350 lines, every file of the rasterizer at most 400."""
    lengths = {p.name: len(p.read_text().splitlines()) for p in RASTERIZER.glob("*.py")}
    assert lengths["__init__.py"] <= 350, lengths
    assert max(lengths.values()) <= 400, lengths
