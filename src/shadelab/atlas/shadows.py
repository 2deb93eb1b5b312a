"""Where the planar projected shadow fails (Kilgard's shadow matrix, the chapter's
myShadowMatrix): the light's height, the finite floor, depth ties, blending, geometry below the
plane, and the colour of a "shadow"."""

from __future__ import annotations

import dataclasses

import numpy as np

from shadelab.atlas import Context, Result, mode
from shadelab.atlas.common import covered, pictures, render, scene, steps, truth

GREY = (0.5, 0.5, 0.5, 1.0)       # a clear colour a black shadow shows on


def black(img: np.ndarray) -> np.ndarray:
    return np.all(img == 0, axis=-1)


def shadow_scene(size: int, **overrides):
    return scene("shadow", size, axes=False, marker=False, clear_color=GREY, **overrides)


def floor_region(s) -> np.ndarray:
    """The finite floor's pixels (lit or shadowed), from the truth without its shadow or sphere."""
    t = truth(dataclasses.replace(s, shadow=False, sphere_radius=1e-3))
    return covered(t, s.clear_color)


# ---------------------------------------------------------------------- shadow-light-height

@mode("shadow-light-height", "The light at and below the shadowed object's top", "5 (shadow matrix)",
      parameter="light height y (sphere top at 1, plane at -1.49)", metric="shadow pixels wrong against the truth",
      unit="% of the image", threshold=0.5, fix=None)
def shadow_light_height(ctx: Context) -> Result:
    """myShadowMatrix maps P to where the ray from the light through P meets the plane, with
    w' = P.L - (the plane's side): for vertices at or above the light w' <= 0 and the point is
    thrown through infinity to the other side (an anti-shadow); with the light on the plane the
    matrix has rank 1 (everything lands on one line); below the plane the shadow falls on the
    floor's underside, i.e. nowhere a viewer above sees, yet the pass draws it. The truth is a ray
    test from each plane point to the light (backends/analytic.py). Predicted: no more than the
    outline's tessellation noise (under 0.5% of the image) while the light is above the sphere's
    top; beyond, no bound. Series: numpy against gl (pixels over 1/255) where w' changes sign
    inside a triangle, which both clip at w = 0 as GL does. The render warns (shadow-light-height)."""
    size = ctx.size
    heights = ctx.pick([8.0, 4.0, 2.0, 1.2, 1.0, 0.6, 0.0, -1.0, -1.49, -2.5], [8.0, 2.0, 1.0, 0.0, -1.49, -2.5])
    measured, predicted, numpy_vs_gl, worst, pics = [], [], [], {}, {}
    for y in heights:
        s = shadow_scene(size, light_position=(1.2, float(y), 0.8, 1.0))
        t, g = truth(s), render(s)
        wrong = black(t) != black(g)
        measured.append(100.0 * wrong.mean())
        predicted.append(0.5 if y > s.sphere_radius else None)
        numpy_vs_gl.append(float((steps(render(s, "numpy"), g) > 1).sum()))
        if y <= s.sphere_radius and (not worst or measured[-1] > worst["wrong_pct"]):
            worst = {"value": y, "wrong_pct": measured[-1]}
            pics = pictures(t, g)
    return Result(heights, measured, predicted, worst, pics, series={"numpy vs gl, px over 1/255": numpy_vs_gl},
                  notes="No render option fixes it: the projection assumes the light above everything it "
                        "shadows. `shadelab render` warns (shadow-light-height).")


# ---------------------------------------------------------------------- shadow-off-floor

@mode("shadow-off-floor", "The shadow drawn beyond the finite floor", "5 (shadow matrix)",
      parameter="light height y", metric="shadow pixels off the floor", unit="px", threshold=0.0,
      fix="--shadow-stencil: the floor writes the stencil, the shadow draws only on it")
def shadow_off_floor(ctx: Context) -> Result:
    """The shadow matrix flattens the sphere onto the whole plane, not onto the floor quad: a
    low light throws the shadow past the floor's edge, where the chapter's black background hides
    it. On grey it shows. Predicted: the truth's shadow on an unbounded floor outside the finite
    floor's pixels; the fix, the stencil, leaves none."""
    size = ctx.size
    heights = ctx.pick([10.0, 6.0, 4.0, 3.0, 2.5, 2.0], [8.0, 4.0, 2.5, 2.0])
    measured, predicted, fixed, worst, pics = [], [], [], {}, {}
    for y in heights:
        s = shadow_scene(size, light_position=(3.0, float(y), 3.0, 1.0))
        g = render(s)
        region = floor_region(s)
        measured.append(int((black(g) & ~region).sum()))
        unbounded = truth(dataclasses.replace(s, floor_size=1e4))
        predicted.append(int((black(unbounded) & ~region).sum()))
        st = dataclasses.replace(s, shadow_stencil=True)
        fixed.append(int((black(render(st)) & ~region).sum()))
        if not worst or measured[-1] > worst["px"]:
            worst = {"value": y, "px": measured[-1]}
            pics = pictures(truth(s), g, render(st))
    return Result(heights, measured, predicted, worst, pics, fixed)


# ---------------------------------------------------------------------- shadow-z-fighting

@mode("shadow-z-fighting", "The shadow's lift over the floor against the depth buffer", "5 (shadow matrix)",
      parameter="lift of the shadow's plane", metric="shadow pixels the floor wins (24-bit depth)",
      unit="% of the shadow", threshold=0.0, fix="--polygon-offset -1,-1 on the shadow pass (or the stencil)",
      log_x=True)
def shadow_z_fighting(ctx: Context) -> Result:
    """The chapter lifts the shadow's plane 0.01 above the floor. Under GL_LEQUAL the shadow,
    drawn after the floor, wins exact ties, and llvmpipe rounds both depths from float, so a
    coarser buffer makes more ties, not more losses: the floor wins only where the two planes'
    interpolated depths round the wrong way, which takes a gap below one depth step. Predicted:
    the shadow pixels whose gap is below one 24-bit step (at risk: an upper bound). Series: the
    same at 16 bits (more ties, which the shadow wins). Fix: glPolygonOffset(-1, -1) on the pass."""
    from shadelab.atlas.precision import at_risk_bits

    size = ctx.size
    lifts = ctx.pick([1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 0.0], [1e-2, 1e-4, 0.0])
    measured, predicted, d16, fixed, worst, pics = [], [], [], [], {}, {}
    for lift in lifts:
        s = shadow_scene(size, shadow_lift=float(lift))
        # gl's own shadow, drawn well in front of the floor: the pixels the shadow should win
        shadow = black(render(dataclasses.replace(s, polygon_offset=(-4.0, -64.0)))) & floor_region(s)
        lost = {}
        for bits in (24, 16):
            g = render(dataclasses.replace(s, depth_bits=bits))
            lost[bits] = 100.0 * (shadow & ~black(g)).sum() / max(shadow.sum(), 1)
            if bits == 24:
                g24 = g
        off = render(dataclasses.replace(s, polygon_offset=(-1.0, -1.0)))
        measured.append(lost[24])
        d16.append(lost[16])
        fixed.append(100.0 * (shadow & ~black(off)).sum() / max(shadow.sum(), 1))
        predicted.append(100.0 * (at_risk_bits(s, 24) & shadow).sum() / max(shadow.sum(), 1))
        if not worst or measured[-1] > worst["lost_pct"]:
            worst = {"value": lift, "lost_pct": measured[-1]}
            pics = pictures(truth(dataclasses.replace(s, shadow_lift=0.01)), g24, off)
    return Result([max(v, 1e-7) for v in lifts], measured, predicted, worst, pics, fixed,
                  series={"16-bit depth": d16},
                  notes="Lift 0 is drawn at 1e-7 on the log axis. The chapter's 0.01 loses no pixel at 16 or "
                        "24 bits.")


# ---------------------------------------------------------------------- shadow-double-blend

@mode("shadow-double-blend", "Blending the alpha-0.9 shadow: both layers land", "5 (shadow matrix)",
      parameter="angulo (degrees)", metric="shadow pixels blended twice (0.01 of the floor left)",
      unit="% of the shadow", threshold=0.0,
      fix="--shadow-stencil with --shadow-blend: each pixel once, 0.1 of the lit floor")
def shadow_double_blend(ctx: Context) -> Result:
    """With blending, as the chapter's glColor4f(0, 0, 0, 0.9) intends, the flattened sphere's front
    and back both land on the plane at (nearly) the same depth: where GL_LEQUAL lets the second
    layer through it blends again and leaves 0.01 of the floor instead of 0.1, and where the
    rounded depths differ it does not: speckle (with 16-bit depth, more ties: nearly all of it).
    Predicted: every shadow pixel is covered twice (an upper bound: ties decide how many blend
    twice). Fix: the stencil lets each pixel be shadowed
    once; then a shadowed pixel is 0.1 of the lit floor."""
    size = ctx.size
    angles = ctx.pick([0.0, 15.0, 30.0, 45.0, 60.0], [0.0, 30.0])
    measured, fixed, ratio, twice16, worst, pics = [], [], [], [], {}, {}
    for a in angles:
        s = shadow_scene(size, angle=float(a), shadow_blend=True)
        lit = render(dataclasses.replace(s, shadow=False)).astype(float)[..., 2]
        shadow = black(truth(s)) & floor_region(s) & (lit > 20)
        g = render(s).astype(float)[..., 2]
        twice = shadow & (g <= 0.055 * lit)                 # about 0.01 of the lit floor (below 0.055)
        measured.append(100.0 * twice.sum() / max(shadow.sum(), 1))
        g16 = render(dataclasses.replace(s, depth_bits=16)).astype(float)[..., 2]
        twice16.append(100.0 * (shadow & (g16 <= 0.055 * lit)).sum() / max(shadow.sum(), 1))
        st = render(dataclasses.replace(s, shadow_stencil=True)).astype(float)[..., 2]
        fixed.append(100.0 * (shadow & (st <= 0.055 * lit)).sum() / max(shadow.sum(), 1))
        ratio.append(float(np.median(st[shadow] / lit[shadow])) if shadow.any() else None)
        if a == angles[0]:
            worst = {"value": a, "twice_pct": measured[-1], "stencil_ratio": ratio[-1]}
            pics = pictures(render(dataclasses.replace(s, shadow_stencil=True)), render(s))
    return Result(angles, measured, [100.0] * len(angles), worst, pics, fixed,
                  series={"stencil: shadowed / lit floor (x100)": [100 * r if r is not None else None for r in ratio],
                          "16-bit depth: blended twice (%)": twice16},
                  notes="Pictures: the stencil's single blend (truth column) against the double blend.")


# ---------------------------------------------------------------------- shadow-below-plane

@mode("shadow-below-plane", "An object crossing the plane still projects its lower part",
      "5 (shadow matrix)", parameter="floor height (sphere from -1 to 1)", metric="false shadow pixels",
      unit="% of the floor", threshold=0.0, fix="--shadow-clip: clip the caster at the plane (glClipPlane)")
def shadow_below_plane(ctx: Context) -> Result:
    """The shadow matrix projects every vertex onto the plane, those below it too: raise the floor
    into the sphere and its lower part, which no light above can see past the floor, adds a false
    shadow. The truth is the ray test from each floor point to the light (only what is above the
    plane can be met). Below the equator the lower part projects inside the sphere's own base,
    hidden by the sphere; above it the wider lower part projects past the cap's shadow. Predicted:
    none while the floor is below the sphere (height <= -1); the fix clips the caster at the
    plane first."""
    size = ctx.size
    heights = ctx.pick([-1.5, -1.0, -0.6, -0.3, 0.0, 0.4, 0.7], [-1.5, 0.0, 0.7])
    measured, predicted, fixed, worst, pics = [], [], [], {}, {}
    for h in heights:
        s = shadow_scene(size, floor_height=float(h), light_position=(2.5, 5.0, 1.5, 1.0))
        t, g = truth(s), render(s)
        region = floor_region(s)
        false = black(g) & ~black(t) & region
        measured.append(100.0 * false.sum() / max(region.sum(), 1))
        predicted.append(0.0 if h <= -s.sphere_radius else None)
        c = render(dataclasses.replace(s, shadow_clip=True))
        fixed.append(100.0 * (black(c) & ~black(t) & region).sum() / max(region.sum(), 1))
        if not worst or measured[-1] > worst["false_pct"]:
            worst = {"value": h, "false_pct": measured[-1]}
            pics = pictures(t, g, c)
    return Result(heights, measured, predicted, worst, pics, fixed)


# ---------------------------------------------------------------------- shadow-colour

@mode("shadow-colour", "The fake black shadow, and the grey light marker", "5.1.2, 5.1.1",
      parameter="what", metric="colour error against the physical one", unit="1/255", threshold=2.0,
      fix="draw the shadowed floor ambient-only (the floor again under the stencil, light off); "
          "draw the marker unlit (glDisable(GL_LIGHTING)) or emissive")
def shadow_colour(ctx: Context) -> Result:
    """A shadowed floor is not black: the light's diffuse is gone but the ambient stays, Ka (Ia_model
    + Ia) = (0, 0, 1) x 0.5 for the blue floor: predicted error 255 x 0.5 = 128 (rounded from 127.5).
    The marker puntos() draws around the light is lit by it from inside: every normal points away
    (N.L = -1), so it shows the ambient only, grey 0.5 (128) instead of the white the code asks for:
    predicted error 255 - 128 = 127. Measured on renders: the shadow's pixels against the same
    floor lit by ambient only, and the marker's pixels against white."""
    size = ctx.size
    s = shadow_scene(size)
    g = render(s)
    ambient_only = render(dataclasses.replace(s, light_diffuse=(0.0, 0.0, 0.0, 1.0), shadow=False))
    shadow = black(truth(s)) & floor_region(s) & black(g)
    err_shadow = float(np.median(steps(g, ambient_only)[shadow])) if shadow.any() else None
    m = scene("sphere", size, axes=False, light_position=(1.6, 1.4, 1.8, 1.0))
    with_marker, without = render(m), render(dataclasses.replace(m, marker=False))
    marker = np.any(with_marker != without, axis=-1)
    white = np.full_like(with_marker, 255)
    err_marker = float(np.median(steps(with_marker, white)[marker])) if marker.any() else None
    return Result(["shadow on the floor", "the light's marker"], [err_shadow, err_marker], [128.0, 127.0],
                  {"value": "shadow on the floor", "error": err_shadow, "marker_px": int(marker.sum())},
                  pictures(ambient_only, g))
