"""Where the planar projected shadow fails (Kilgard's shadow matrix, the chapter's
myShadowMatrix): the light's height, the finite floor, depth ties, blending, geometry below the
plane, and the colour of a "shadow"."""

from __future__ import annotations

import dataclasses

import numpy as np

from shadelab.atlas.common import covered, pictures, render, scene, steps, truth
from shadelab.atlas.modes import Context, Result, mode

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
      unit="% of the image", threshold=0.5, fix=None,
      lesson="The light lowered to the sphere's top and below it: the shadow matrix assumes the light is above "
             "everything it shadows and throws the points above the light through infinity, but OpenGL clips them "
             "where w' = 0, so the shadow stays right but for a few pixels along its outline (magenta).",
      formula=r"P' = M_{\text{shadow}} P, \quad w' \le 0 \text{ where } P "
              r"\text{ is at or above the light}")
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
    measured, predicted, numpy_vs_gl, worst, pics, shown, said = [], [], [], {}, {}, None, ""
    for y in heights:
        s = shadow_scene(size, light_position=(1.2, float(y), 0.8, 1.0))
        t, g = truth(s), render(s)
        wrong = black(t) != black(g)
        measured.append(100.0 * wrong.mean())
        predicted.append(0.5 if y > s.sphere_radius else None)
        numpy_vs_gl.append(float((steps(render(s, "numpy"), g) > 1).sum()))
        if y <= s.sphere_radius and (not worst or measured[-1] > worst["wrong_pct"]):
            worst = {"value": y, "wrong_pct": measured[-1]}
            pics = pictures(t, g, wrong=wrong)
            shown, said = s, (f"With the light at height {y:g} (the sphere's top is at 1) the shadow is wrong in "
                              f"{measured[-1]:.3f}% of the image ({int(wrong.sum())} pixels, on its outline); "
                              f"numpy and gl differ in {numpy_vs_gl[-1]:.0f} pixels.")
    return Result(heights, measured, predicted, worst, pics, series={"numpy vs gl, px over 1/255": numpy_vs_gl},
                  units={"numpy vs gl, px over 1/255": "px"}, said=said, scene=shown,
                  notes="No render option fixes it: the projection assumes the light above everything it "
                        "shadows. `shadelab render` warns (shadow-light-height).")


# ---------------------------------------------------------------------- shadow-off-floor

@mode("shadow-off-floor", "The shadow drawn beyond the finite floor", "5 (shadow matrix)",
      parameter="light height y", metric="shadow pixels off the floor", unit="px", threshold=0.0,
      fix="--shadow-stencil: the floor writes the stencil, the shadow draws only on it",
      lesson="A low light throws the shadow past the edge of the floor: on the chapter's black background it "
             "hides, on this grey one it shows (magenta); the stencil keeps it on the floor.",
      formula=r"N_{\text{off}} = N_{\text{shadow on the whole plane}} - N_{\text{shadow on the floor}}")
def shadow_off_floor(ctx: Context) -> Result:
    """The shadow matrix flattens the sphere onto the whole plane, not onto the floor quad: a
    low light throws the shadow past the floor's edge, where the chapter's black background hides
    it. On grey it shows. Predicted: the truth's shadow on an unbounded floor outside the finite
    floor's pixels; the fix, the stencil, leaves none."""
    size = ctx.size
    heights = ctx.pick([10.0, 6.0, 4.0, 3.0, 2.5, 2.0], [8.0, 4.0, 2.5, 2.0])
    measured, predicted, fixed, worst, pics, shown, said = [], [], [], {}, {}, None, ""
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
            pics = pictures(truth(s), g, render(st), wrong=black(g) & ~region, fixed_wrong=black(render(st)) & ~region)
            shown, said = s, (f"With the light at height {y:g} the shadow covers {measured[-1]} pixels off the floor "
                              f"(predicted {predicted[-1]}); with --shadow-stencil, {fixed[-1]}.")
    return Result(heights, measured, predicted, worst, pics, fixed, said=said, scene=shown)


# ---------------------------------------------------------------------- shadow-z-fighting

@mode("shadow-z-fighting", "The shadow's lift over the floor against the depth buffer", "5 (shadow matrix)",
      parameter="lift of the shadow's plane", metric="shadow pixels the floor wins (24-bit depth)",
      unit="% of the shadow", threshold=0.0, fix="--polygon-offset -1,-1 on the shadow pass (or the stencil)",
      log_x=True,
      lesson="The shadow lifted ever less above the floor: once the gap is below one step of the depth buffer the "
             "floor wins some of the shadow's pixels (magenta) and the shadow breaks into speckle.",
      formula=r"\text{at risk where } z_{\text{floor}} - z_{\text{shadow}} < \frac{1}{2^{24} - 1}")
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
    measured, predicted, d16, fixed, worst, pics, shown, said = [], [], [], [], {}, {}, None, ""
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
            pics = pictures(truth(dataclasses.replace(s, shadow_lift=0.01)), g24, off, wrong=shadow & ~black(g24),
                            fixed_wrong=shadow & ~black(off))
            shown, said = s, (f"With the shadow lifted {lift:g} above the floor the floor wins {measured[-1]:.1f}% of "
                              f"the shadow's pixels at 24 bits (predicted at most {predicted[-1]:.1f}%), "
                              f"{d16[-1]:.1f}% at 16 bits, and {fixed[-1]:.1f}% with --polygon-offset -1,-1.")
    return Result([max(v, 1e-7) for v in lifts], measured, predicted, worst, pics, fixed,
                  series={"16-bit depth": d16}, said=said, scene=shown,
                  notes="Lift 0 is drawn at 1e-7 on the log axis. The chapter's 0.01 loses no pixel at 16 or "
                        "24 bits.")


# ---------------------------------------------------------------------- shadow-double-blend

@mode("shadow-double-blend", "Blending the alpha-0.9 shadow: both layers land", "5 (shadow matrix)",
      parameter="angulo (degrees)", metric="shadow pixels blended twice (0.01 of the floor left)",
      unit="% of the shadow", threshold=0.0,
      fix="--shadow-stencil with --shadow-blend: each pixel once, 0.1 of the lit floor",
      lesson="With blending on, the shadow should leave 0.1 of the floor's light; but the flattened sphere's front "
             "and back both land on the floor, so much of the shadow is blended twice and leaves 0.01 (magenta).",
      formula=r"(1 - 0.9)(1 - 0.9) = 0.01 \quad \text{instead of} \quad 1 - 0.9 = 0.1")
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
    measured, fixed, ratio, twice16, worst, pics, shown, said = [], [], [], [], {}, {}, None, ""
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
            pics = pictures(render(dataclasses.replace(s, shadow_stencil=True)), render(s), wrong=twice,
                            names={"truth": "with the stencil: once", "method": "blended twice"})
            shown, said = s, (f"At angulo {a:g} {measured[-1]:.0f}% of the shadow is blended twice (16-bit depth: "
                              f"{twice16[-1]:.0f}%); with the stencil none is, and a shadowed pixel keeps "
                              f"{100 * ratio[-1]:.0f}% of the lit floor.")
    return Result(angles, measured, [100.0] * len(angles), worst, pics, fixed,
                  series={"stencil: shadowed / lit floor (x100)": [100 * r if r is not None else None for r in ratio],
                          "16-bit depth: blended twice (%)": twice16}, said=said, scene=shown,
                  units={"stencil: shadowed / lit floor (x100)": "% of the lit floor"},
                  notes="Pictures: the stencil's single blend (truth column) against the double blend.")


# ---------------------------------------------------------------------- shadow-below-plane

@mode("shadow-below-plane", "An object crossing the plane still projects its lower part",
      "5 (shadow matrix)", parameter="floor height (sphere from -1 to 1)", metric="false shadow pixels",
      unit="% of the floor", threshold=0.0, fix="--shadow-clip: clip the caster at the plane (glClipPlane)",
      lesson="The floor raised into the sphere: the shadow matrix still projects the part below the floor, which "
             "no light above can shadow with, and adds a false shadow (magenta); clipping the sphere at the plane "
             "first removes it.",
      formula=r"\text{predicted: } 0 \text{ while the floor is below the sphere } (h \le -1)")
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
    measured, predicted, fixed, worst, pics, shown, said = [], [], [], {}, {}, None, ""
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
            pics = pictures(t, g, c, wrong=false, fixed_wrong=black(c) & ~black(t) & region)
            shown, said = s, (f"With the floor at height {h:g} a false shadow covers {measured[-1]:.1f}% of the floor "
                              f"({int(false.sum())} pixels); with --shadow-clip, {fixed[-1]:.2f}%.")
    return Result(heights, measured, predicted, worst, pics, fixed, said=said, scene=shown)


# ---------------------------------------------------------------------- shadow-colour

@mode("shadow-colour", "The fake black shadow, and the grey light marker", "5.1.2, 5.1.1",
      parameter="what", metric="colour error against the physical one", unit="1/255", threshold=2.0,
      fix="draw the shadowed floor ambient-only (the floor again under the stencil, light off); "
          "draw the marker unlit (glDisable(GL_LIGHTING)) or emissive",
      lesson="A real shadow keeps the ambient light: the floor under the sphere should be dark blue, not black "
             "(magenta: the shadow's pixels); and the light's marker, lit from inside, shows grey instead of white.",
      formula=r"K_a (I_{a,\text{model}} + I_a) = (0, 0, 1) \times 0.5 \to 128/255 \text{ of blue}")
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
    said = (f"The black shadow is {err_shadow:.0f}/255 darker than the floor lit by ambient light only (predicted "
            f"128/255); the marker is {err_marker:.0f}/255 short of white (predicted 127/255).")
    return Result(["shadow on the floor", "the light's marker"], [err_shadow, err_marker], [128.0, 127.0],
                  {"value": "shadow on the floor", "error": err_shadow, "marker_px": int(marker.sum())},
                  pictures(ambient_only, g, wrong=shadow, names={"truth": "the floor lit by ambient only",
                                                                 "method": "the chapter's black shadow"}),
                  said=said, scene=s,
                  notes="Pictures: the floor lit by ambient light only (truth column) against the chapter's black "
                        "shadow.")
