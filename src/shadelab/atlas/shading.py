"""Where the lighting model and its interpolation fail: 5.2 (the highlight), 5.3 (Gouraud),
5.4 (Phong shading), 5.1.3 (the distance factor)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from shadelab.atlas.common import covered, erode, interior, pictures, render, scene, share_beyond, steps, truth
from shadelab.atlas.modes import Context, Result, mode


def half_diagonal(slices: int, stacks: int) -> float:
    """Half the angular diagonal of a gluSphere quad at the equator (radians): the farthest a
    point of the sphere can be from the nearest vertex."""
    return 0.5 * math.hypot(2 * math.pi / slices, math.pi / stacks)


# ---------------------------------------------------------------------- gouraud-highlight

@mode("gouraud-highlight", "Gouraud loses and flickers the highlight between vertices", "5.3, 5.2",
      parameter="slices = stacks", metric="peak loss of the highlight, worst angle (n = 64)",
      unit="1/255", threshold=2.0, fix="--shading phong (5.4), or --tessellation auto", log_x=True,
      lesson="A shiny sphere made of few, large triangles: Gouraud shading colours each corner and blends between "
             "them, so a highlight that falls between corners comes out dimmer than it is, and it brightens and "
             "dims as the sphere turns.",
      formula=r"\text{peak loss} \le 255 (1 - \cos^{64} \alpha), \quad \alpha = \frac{1}{2} "
              r"\sqrt{(2 \pi / \text{slices})^2 + (\pi / \text{stacks})^2}")
def gouraud_highlight(ctx: Context) -> Result:
    """The specular demo with axes and marker off: the true picture is the same at every angulo
    (the sphere turns about its centre, the light stays), so whatever changes with the angle is
    error. The highlight alone is the green channel (the sphere is red; Ks = Is = 1): truth
    (N.H)^n. Gouraud shows no more than its brightest vertex, and the highlight's centre can
    sit up to half a quad's diagonal alpha from every vertex, so predicted: peak loss at most
    255 (1 - cos^n alpha). Flicker: the peak's range over the angles."""
    size = ctx.size
    tess = ctx.pick([8, 16, 32, 64, 128, 256], [8, 16, 32, 64, 128])
    shin = ctx.pick([16, 64, 128], [16, 64])
    angles = np.linspace(0.0, 30.0, ctx.pick([12], [5])[0], endpoint=False)
    base = scene("specular", size, axes=False, marker=False)
    t_peak = float(truth(base)[..., 1].max())
    measured, predicted, series, worst, pics, shown = [], [], {}, {}, {}, None
    flicker = {n: [] for n in shin}
    loss = {n: [] for n in shin}
    for t in tess:
        for n in shin:
            peaks = []
            for a in angles:
                img = render(dataclasses.replace(base, slices=t, stacks=t, shininess=float(n), angle=float(a)))
                peaks.append(float(img[..., 1].max()))
            if n == 64 and t == tess[0]:
                s = dataclasses.replace(base, slices=t, stacks=t, angle=float(angles[int(np.argmin(peaks))]))
                pics = pictures(truth(base), render(s), render(dataclasses.replace(s, shading="phong")))
                shown = s
            loss[n].append(t_peak - min(peaks))
            flicker[n].append(max(peaks) - min(peaks))
        a = half_diagonal(t, t)
        predicted.append(255.0 * (1 - math.cos(a) ** 64))
    measured = loss[64]
    for n in shin:
        if n != 64:
            series[f"peak loss n = {n}"] = loss[n]
        series[f"flicker n = {n}"] = flicker[n]
    k = int(np.argmax(measured))
    worst = {"value": tess[k], "peak_loss": measured[k], "flicker": flicker[64][k], "truth_peak": t_peak}
    said = (f"At {tess[k]} x {tess[k]} slices and stacks the highlight's peak is {measured[k]:.0f}/255 below the "
            f"truth's {t_peak:.0f}/255 at the worst angle, and it moves by {flicker[64][k]:.0f}/255 as the sphere "
            f"turns (shininess n = 64; predicted loss at most {predicted[k]:.0f}/255).")
    return Result(tess, measured, predicted, worst, pics, series=series, said=said, scene=shown,
                  notes="Pictures: the sphere at the coarsest tessellation, at the angle where the peak is lowest. "
                        "Phong shading keeps the peak at any tessellation the outline allows.")


# ---------------------------------------------------------------------- mach-bands

@mode("mach-bands", "Gouraud's slope jumps at edges: the Mach bands", "5.3",
      parameter="slices = stacks", metric="largest slope jump at an edge (float render)",
      unit="1/255 per pixel", threshold=1.0, fix="--shading phong (5.4), or more slices", log_x=True,
      lesson="A dimly lit sphere of few triangles under Gouraud shading: inside each triangle the brightness changes "
             "at a constant rate, and that rate jumps at every edge, which the eye sees as light and dark bands "
             "along the edges (Mach bands).",
      formula=r"\text{slope jump} \approx |I''| \, h, \quad h = \frac{2 \pi R}{\text{slices}} "
              r"\quad (R: \text{the sphere's radius in pixels})")
def mach_bands(ctx: Context) -> Result:
    """Gouraud's intensity is linear inside each triangle, so its slope jumps at every edge where
    the truth's bends smoothly: the eye sees the jumps as bands (Mach bands). Along each row of a
    float render, the second difference I[x+1] - 2 I[x] + I[x-1] is the slope jump where an edge
    passes, 0 elsewhere. Predicted: a piecewise-linear interpolant of I sampled every h pixels
    jumps by about |I''| h at its vertices, with I'' the truth's largest second difference and h
    the quads' width in pixels. The light is dimmed (diffuse 0.5) so that no clamp bends the truth."""
    size = ctx.size
    tess = ctx.pick([8, 12, 16, 24, 32, 50, 64, 128], [8, 16, 32, 64])
    base = scene("sphere", size, axes=False, marker=False, light_diffuse=(0.5, 0.5, 0.5, 1.0))
    exact = truth(base, float_target=True)[..., 0] * 255.0
    cov = covered(truth(base))
    inner = cov & (exact > 0.5 * 255 + 3)                         # lit, off the ambient plateau
    for _ in range(3):                                             # and 3 pixels in from its edges
        inner[1:-1, 1:-1] &= inner[:-2, 1:-1] & inner[2:, 1:-1] & inner[1:-1, :-2] & inner[1:-1, 2:]
    d2_truth = np.abs(exact[:, 2:] - 2 * exact[:, 1:-1] + exact[:, :-2])[inner[:, 1:-1]]
    curvature = float(np.percentile(d2_truth, 99))
    from shadelab.maths.tessellation import projected_radius_px
    R = projected_radius_px(base)
    measured, predicted, worst, pics, shown = [], [], {}, {}, None
    for t in tess:
        s = dataclasses.replace(base, slices=t, stacks=t)
        g = render(s, float_target=True)[..., 0] * 255.0
        mine = inner & erode(covered(render(s)), 3)              # inside this faceted outline too
        d2 = np.abs(g[:, 2:] - 2 * g[:, 1:-1] + g[:, :-2])[mine[:, 1:-1]]
        measured.append(float(np.percentile(d2, 99.5)))
        predicted.append(curvature * R * 2 * math.pi / t)
        if t == tess[0]:
            worst = {"value": t, "slope_jump": measured[-1], "truth_curvature": curvature}
            pics = pictures(truth(base), render(s), render(dataclasses.replace(s, shading="phong")))
            shown = s
    said = (f"At {tess[0]} x {tess[0]} the brightness's slope jumps by {measured[0]:.2f}/255 per pixel where an "
            f"edge passes (predicted {predicted[0]:.2f}); the truth bends by {curvature:.3f}/255 per pixel per pixel.")
    return Result(tess, measured, predicted, worst, pics, said=said, scene=shown,
                  notes="Figures are the 99.5th percentile of the jumps over the lit interior (the very "
                        "largest sit where a row grazes a vertex).")


# ---------------------------------------------------------------------- phong-vs-blinn

@mode("phong-vs-blinn", "Phong's (R.V)^n against Blinn's (N.H)^(k n): where 4n holds", "5.2",
      parameter="angle between L and V (degrees)", metric="fitted k (Blinn exponent / Phong exponent)",
      unit="k", threshold=None, fix="--specular-model phong, or fit the Blinn exponent to the angle",
      lesson="The same highlight by Phong's rule and by Blinn's with four times the exponent: alike when the light "
             "is near the eye, different in size and shape as the light moves away from it.",
      formula=r"\cos^n(2 \theta) \approx e^{-2 n \theta^2}, \quad \cos^m(\theta) \approx e^{-m \theta^2 / 2} "
              r"\quad \text{so} \quad m = 4 n")
def phong_vs_blinn(ctx: Context) -> Result:
    """The chapter derives N.H = (R.V)/2 in angle: for N in the plane of L and V the angle to R is
    twice the angle to H, so near the peak cos^n(2 t) ~ exp(-2 n t^2) and cos^m(t) ~ exp(-m t^2 / 2)
    match for m = 4 n. Away from that plane the lobes differ in shape, more so as the angle
    between L and V grows. Measured: the k minimising the RMS difference between the two
    highlights (the green channel of the exact sphere, float) over k in [0.5, 8]; predicted: 4.
    The green channel at n = 1 is the cosine itself (Ks = Is = 1, the sphere is red), so one
    render per model gives every exponent: cos^m."""
    size = ctx.size
    gammas = ctx.pick([10, 30, 60, 90, 120, 150, 170], [10, 60, 120, 170])
    n = 16.0
    ks = np.arange(0.5, 8.0001, 0.05)
    measured, series_local, rms4, worst, pics, shown, said = [], [], [], {}, {}, None, ""
    for g in gammas:
        fits = {}
        for viewer in ("infinite", "local"):
            s = _lit_from(scene("specular", size, axes=False, marker=False, viewer=viewer, shininess=1.0), g)
            cos_r = truth(dataclasses.replace(s, specular_model="phong"), float_target=True)[..., 1].astype(float)
            cos_h = truth(dataclasses.replace(s, specular_model="blinn"), float_target=True)[..., 1].astype(float)
            ph = cos_r ** n
            cov = ph > 1e-3
            best, best_err, err4 = None, np.inf, None
            for k in ks:
                bl = cos_h ** (k * n)
                err = float(np.sqrt(np.mean((bl[cov] - ph[cov]) ** 2)) * 255) if cov.any() else 0.0
                if abs(k - 4.0) < 1e-9:
                    err4 = err
                if err < best_err:
                    best, best_err = float(k), err
            fits[viewer] = (best if cov.sum() > 20 else None, best_err, err4)
        measured.append(fits["infinite"][0])
        series_local.append(fits["local"][0])
        rms4.append(fits["infinite"][2])
        if g == SHOWN_GAMMA:          # the highlight faces the eye, and 4n no longer fits
            s = _lit_from(scene("specular", size, axes=False, marker=False, shininess=n), g)
            shown = dataclasses.replace(s, specular_model="blinn", shininess=4 * n)
            pics = pictures(truth(dataclasses.replace(s, specular_model="phong")), truth(shown),
                            names={"truth": "Phong, n = 16", "method": "Blinn, 4n = 64"})
            worst = {"value": g, "k": measured[-1], "rms_at_4n": rms4[-1]}
            said = (f"With the light {g}\u00b0 from the eye, the Blinn exponent that best matches Phong's n = 16 is "
                    f"{measured[-1]:.2f} n (predicted: 4 n); at 4 n the two highlights differ by {rms4[-1]:.1f}/255 "
                    "(root mean square over the highlight).")
    return Result(gammas, measured, [4.0] * len(gammas), worst, pics, said=said, scene=shown, backend="analytic",
                  series={"fitted k, local viewer": series_local, "RMS difference at k = 4": rms4},
                  units={"RMS difference at k = 4": "1/255"},
                  notes=f"Pictures: Phong n = 16 (truth column) against Blinn 4n, the light {SHOWN_GAMMA}\u00b0 from "
                        "the eye, both exact (analytic).")


SHOWN_GAMMA = 120     # degrees between L and V for phong-vs-blinn's pictures (in both sweeps)


def _lit_from(s, gamma_deg: float):
    """s with a directional light at gamma degrees from the view direction (eye space, in the
    plane of the eye's y and z), given in world coordinates as glLightfv takes it."""
    from shadelab.maths import glmath
    g = math.radians(gamma_deg)
    eye_dir = np.array([0.0, math.sin(g), math.cos(g)])
    view = glmath.look_at(s.eye, s.center, s.up).astype(np.float64)
    world = view[:3, :3].T @ eye_dir
    return dataclasses.replace(s, light_position=(*map(float, world), 0.0))


# ---------------------------------------------------------------------- shininess-zero

@mode("shininess-zero", "Shininess 0: the 0^0 conventions and Mesa's (N.L)^(N.L)", "5.2",
      parameter="n, distance factor", metric="fixed-function GL against the chapter's rule (Gouraud)",
      unit="1/255", threshold=2.0, fix="n > 0, or no attenuation with n = 0 (or --shading phong)",
      lesson="Shininess 0 with an attenuated light: the highlight factor should be 1 on the whole lit side, but "
             "real OpenGL (Mesa) computes (N\u00b7L) to the power N\u00b7L there, so parts of the lit side come "
             "out darker than the chapter's rule says.",
      formula=r"(N \cdot L)^{N \cdot L} \ge e^{-1/e}, \quad \text{loss} \le 255 \, d_{\max} (1 - e^{-1/e})")
def shininess_zero(ctx: Context) -> Result:
    """(N.H)^n at n = 0 is 0^0 where N.H <= 0: GL takes the factor as 1 wherever N.L > 0. Mesa's
    fixed-function program, with an attenuated positional light, runs LIT with N.L in every lane
    and gives (N.L)^(N.L) instead (ffvertex_prog.c): as low as e^(-1/e) = 0.69 at N.L = 1/e.
    Measured: the gl backend's exact profile (what equals fixed-function GL) against its plain
    profile (the chapter's rule as written), both Gouraud on the same sphere, so the only
    difference is the convention; predicted: the quirk's largest loss, 255 d (1 - e^(-1/e)) with d
    the largest distance factor on the sphere, for n = 0 with attenuation, 0 otherwise. Series:
    Gouraud against the analytic truth away from the terminator (the convention plus Gouraud's
    own error), legacy against gl, and NaN pixels of the numpy float render (none ever)."""
    from shadelab.atlas.common import plain_gl

    size = ctx.size
    att = (1.0, 0.0, 0.02)
    cases = [(0.0, None), (0.0, att), (1e-3, None), (1e-3, att), (0.5, None), (0.5, att), (1.0, None), (1.0, att)]
    if ctx.quick:
        cases = cases[:4]
    base = scene("specular", size, axes=False, marker=False)
    values, measured, predicted, vs_truth, legacy, nans, worst, pics = [], [], [], [], [], [], {}, {}
    shown = None
    for n, k in cases:
        s = dataclasses.replace(base, shininess=n, **({"attenuation": k} if k else {}))
        g, plain, t = render(s), plain_gl(s), truth(s)
        values.append(f"n={n:g}" + (" att" if k else ""))
        measured.append(float(steps(g, plain)[interior(g, plain)].max()))
        away = interior(g, t) & (n_dot_l(s) >= 0.1)                   # off the terminator's band
        vs_truth.append(float(steps(g, t)[away].max()))
        legacy.append(float(steps(g, render(s, "legacy")).max()))
        nans.append(int(np.isnan(render(s, "numpy", float_target=True)).sum()))
        if k and n == 0.0:
            predicted.append(255.0 * max_distance_factor(s) * (1 - math.exp(-1 / math.e)))
            worst = {"value": values[-1], "max_steps": measured[-1]}
            pics = pictures(plain, g, names={"truth": "the chapter's rule (factor 1)",
                                             "method": "fixed-function GL (Mesa)"})
            shown = s
        else:
            predicted.append(0.0)
    k = values.index("n=0 att")
    others = max(m for v, m in zip(values, measured) if v != "n=0 att")
    said = (f"With n = 0 and attenuation fixed-function GL's picture is up to {measured[k]:.0f}/255 off the chapter's "
            f"rule (predicted at most {predicted[k]:.0f}/255); in every other case the two differ by at most "
            f"{others:.0f}/255.")
    return Result(values, measured, predicted, worst, pics, said=said, scene=shown,
                  series={"Gouraud vs the truth, N.L >= 0.1 (1/255)": vs_truth, "legacy vs gl (1/255)": legacy,
                          "NaN pixels, numpy float": nans}, units={"NaN pixels, numpy float": "px"},
                  notes="Pictures: the chapter's rule (plain profile, truth column) against fixed-function GL's "
                        "(N.L)^(N.L). At n = 0 the factor is 1 on the whole lit side: a step of Ks Is at "
                        "N.L = 0 that Gouraud smears across a triangle.")


def max_distance_factor(s) -> float:
    """The largest 1/(kc + kl d + kq d^2) over the sphere's surface (nearest point to the light)."""
    L = np.asarray(s.light_position[:3], float)
    dist = max(np.linalg.norm(L) - s.sphere_radius, 0.0)
    kc, kl, kq = s.attenuation
    return 1.0 / (kc + kl * dist + kq * dist * dist)


# ---------------------------------------------------------------------- dark-side-highlight

@mode("dark-side-highlight", "A light behind: the highlight cut where the lit side ends (the terminator)", "5.2",
      parameter="shininess n", metric="highlight just inside the terminator (Phong shading)",
      unit="1/255", threshold=2.0, fix="none in GL's model (f = 0 where N.L <= 0); a larger n hides it",
      log_x=True,
      lesson="A light behind the sphere: the highlight stops with a sharp edge where the lit side ends, because the "
             "model switches the highlight off wherever N\u00b7L \u2264 0 although N\u00b7H is not 0 there.",
      formula=r"\text{step} = 255 \sin^n(\gamma / 2) \quad (\gamma: \text{the angle between } L "
              r"\text{ and } V)")
def dark_side_highlight(ctx: Context) -> Result:
    """GL's f (5.2, OpenGL 2.1 eq. 2.1) switches the highlight off where N.L <= 0, but (N.H)^n is
    not 0 there when the light is behind: H lies between L and V. At the terminator N is
    perpendicular to L, so N.H is at most sin(gamma / 2) (gamma: the angle between L and V), and
    predicted: the picture steps from 255 sin(gamma / 2)^n to 0 there. Measured on Phong shading
    (256 slices): the largest highlight (green channel) on a lit pixel next to the dark side,
    where the dark side shows none; it exceeds the prediction by the highlight's rise over one
    pixel. Series: the same for Gouraud (50 x 50), which spreads the step over a triangle."""
    size = 2 * ctx.size
    gamma = 150.0
    ns = ctx.pick([1, 2, 4, 8, 16, 32, 64, 128], [1, 4, 16, 64])
    measured, predicted, gouraud, worst, pics = [], [], [], {}, {}
    for n in ns:
        s = _lit_from(scene("specular", size, axes=False, marker=False, shininess=float(n)), gamma)
        t = truth(s)
        inner = interior(t, pixels=3)
        dark = inner & (n_dot_l(s) <= 0.0)
        rim = inner & ~dark & next_to(dark)
        ph = render(dataclasses.replace(s, shading="phong", slices=256, stacks=256))
        measured.append(float(ph[..., 1][rim].max()) if rim.any() else 0.0)
        gouraud.append(float(render(s)[..., 1][rim].max()) if rim.any() else 0.0)
        predicted.append(255.0 * math.sin(math.radians(gamma) / 2) ** n)
        if n == ns[0]:
            worst = {"value": n, "step": measured[-1], "gamma_deg": gamma}
            pics = pictures(t, ph)
            shown = dataclasses.replace(s, shading="phong", slices=256, stacks=256)
    said = (f"With the light {gamma:.0f}\u00b0 from the eye and n = {ns[0]}, the picture steps from "
            f"{measured[0]:.0f}/255 to 0 at the edge of the lit side (predicted {predicted[0]:.0f}/255).")
    return Result(ns, measured, predicted, worst, pics, series={"Gouraud 50x50": gouraud}, said=said, scene=shown,
                  notes="The truth steps too: this is the lighting model's own cut, which no shading removes.")


def n_dot_l(s, float_target: bool = True) -> np.ndarray:
    """N.L of the exact sphere at each pixel (clamped at 0 from below), from two truth renders
    without the highlight: diffuse only in red, against ambient only."""
    plain = dataclasses.replace(s, specular=False)
    lit = truth(dataclasses.replace(plain, light_diffuse=(0.5, 0.0, 0.0, 1.0)), float_target=True)[..., 0]
    ambient = truth(dataclasses.replace(plain, light_diffuse=(0.0, 0.0, 0.0, 1.0)), float_target=True)[..., 0]
    return (lit.astype(np.float64) - ambient) / 0.5


def next_to(mask: np.ndarray) -> np.ndarray:
    """Pixels with a 4-neighbour in mask."""
    m = np.zeros_like(mask)
    m[1:] |= mask[:-1]
    m[:-1] |= mask[1:]
    m[:, 1:] |= mask[:, :-1]
    m[:, :-1] |= mask[:, 1:]
    return m


# ---------------------------------------------------------------------- unnormalised-normals

@mode("unnormalised-normals", "Phong shading without renormalising the interpolated normal", "5.4",
      parameter="slices = stacks", metric="largest loss against renormalised Phong (n = 64)", unit="1/255",
      threshold=2.0, fix="normalize(N) per fragment (phong.frag does)", log_x=True,
      lesson="Phong shading that forgets to make the interpolated normal unit again: between the vertices the "
             "normal is shorter than 1, so the highlight dims in a pattern that follows the triangles.",
      formula=r"|N| \approx \cos \alpha, \quad \text{loss} \approx 255 (1 - \cos^{n} \alpha)")
def unnormalised_normals(ctx: Context) -> Result:
    """Between vertices the interpolated normal is shorter than 1: at a quad's centre its length
    is about cos(alpha), alpha the half diagonal, and the highlight (N.H)^n shrinks by |N|^n.
    Predicted: 255 (1 - cos^n alpha) for n = 64 (the diffuse loss, 0.7 * 255 (1 - cos alpha), is
    smaller). Measured with the `phong_unnormalised` program (a debug switch:
    phong.frag without its normalize, glsl/phong_unnormalised.frag), against the same frame with
    normalize, on the gl backend."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    size = ctx.size
    tess = ctx.pick([8, 16, 32, 64, 128], [8, 16, 32])
    gl = get_backend("gl")
    measured, predicted, series, worst, pics = [], [], {"n = 16": []}, {}, {}
    for t in tess:
        for n in (64.0, 16.0):
            s = scene("specular", size, axes=False, marker=False, shading="phong", slices=t, stacks=t, shininess=n)
            f = build_frame(s)
            raw = dataclasses.replace(f, draws=tuple(dataclasses.replace(d, program="phong_unnormalised")
                                                     if d.program == "phong" else d for d in f.draws))
            good, bad = gl.render(f).to_uint8()[..., :3], gl.render(raw).to_uint8()[..., :3]
            loss = float((good.astype(int) - bad.astype(int)).max())
            if n == 64.0:
                measured.append(loss)
                a = half_diagonal(t, t)
                predicted.append(255.0 * max(1 - math.cos(a) ** n, 0.7 * (1 - math.cos(a))))
                if t == tess[0]:
                    worst = {"value": t, "loss": loss}
                    pics = pictures(good, bad, names={"truth": "renormalised", "method": "not renormalised"})
            else:
                series["n = 16"].append(loss)
    said = (f"At {tess[0]} x {tess[0]} the highlight (n = 64) loses up to {measured[0]:.0f}/255 without the "
            f"normalisation (predicted {predicted[0]:.0f}/255).")
    play = scene("specular", size, axes=False, marker=False, shading="phong", slices=tess[0], stacks=tess[0],
                 shininess=64.0)
    return Result(tess, measured, predicted, worst, pics, series=series, said=said, play=play,
                  play_note="in the editor, take the normalize() off the interpolated normal in the Phong shading "
                            "chunk",
                  notes="Pictures: renormalised Phong (truth column) against the unnormalised one, which only a "
                        "debug program (glsl/phong_unnormalised.frag) draws: no render flag makes it.")


# ---------------------------------------------------------------------- screen-linear-interpolation

@mode("screen-linear-interpolation", "The chapter's scanline form against perspective-correct", "5.3",
      parameter="camera distance (x the shadow demo's)", metric="largest difference on the floor",
      unit="1/255", threshold=2.0, fix="perspective-correct interpolation (GL smooth)", log_x=True,
      lesson="The floor seen from close by, shaded by the chapter's scanline rule (interpolating across the screen) "
             "against OpenGL's perspective-correct interpolation: the colours slide towards the far side.",
      formula=r"|\Delta I| \le |I_1 - I_2| \frac{\sqrt{\rho} - 1}{\sqrt{\rho} + 1}, \quad \rho = "
              r"\frac{w_2}{w_1} \quad (w: \text{the vertices' depths})")
def screen_linear(ctx: Context) -> Result:
    """5.3 interpolates I linearly in screen space along edges and spans; GL interpolates I/w and
    1/w. Along an edge whose ends have w1 and w2 (rho = w2 / w1 >= 1) the two differ by at most
    |I1 - I2| (sqrt(rho) - 1) / (sqrt(rho) + 1). Predicted: that bound's largest value over the
    floor's triangles (its two, drawn as GL_QUADS splits them), plus one step of 8-bit rounding.
    Measured with the numpy rasterizer, --interpolation scanline against perspective, Gouraud, on
    the floor's pixels."""
    from shadelab.frame import build_frame
    from shadelab.rasterizer.programs import lit_vertices, transform_vertices

    size = ctx.size
    scales = ctx.pick([0.45, 0.6, 0.8, 1.0, 1.5, 2.5], [0.45, 0.8, 1.5])
    measured, predicted, sphere_series, worst, pics, shown, said = [], [], [], {}, {}, None, ""
    for k in scales:
        s = scene("shadow", size, axes=False, marker=False, shadow=False, eye=tuple(k * e for e in (2.0, 6.0, 12.0)))
        persp = render(s, "numpy")
        scan = render(dataclasses.replace(s, interpolation="scanline"), "numpy")
        floor = (persp[..., 2] > persp[..., 0]) & (scan[..., 2] > scan[..., 0])
        sphere = persp[..., 0] > persp[..., 2]
        d = steps(persp, scan)
        measured.append(float(d[floor].max()) if floor.any() else 0.0)
        sphere_series.append(float(d[sphere].max()) if sphere.any() else 0.0)
        f = build_frame(s)
        fl = next(dr for dr in f.draws if dr.name == "floor")
        I = lit_vertices(f, fl)[:, :3] * 255.0
        w = transform_vertices(fl.mvp, fl.mesh.positions)[:, 3].astype(float)
        bound = 0.0
        for tri in fl.mesh.indices:
            for i, j in ((0, 1), (1, 2), (2, 0)):
                a, b = tri[i], tri[j]
                rho = max(w[a], w[b]) / min(w[a], w[b])
                bound = max(bound, float(np.abs(I[a] - I[b]).max()) * (math.sqrt(rho) - 1) / (math.sqrt(rho) + 1))
        predicted.append(bound + 1.0)          # + one step: both renders round to 8 bits
        if not worst or measured[-1] > worst["max_steps"]:
            worst = {"value": k, "max_steps": measured[-1]}
            pics = pictures(persp, scan, names={"truth": "perspective-correct (GL)",
                                                "method": "the chapter's scanline form"})
            shown, said = dataclasses.replace(s, interpolation="scanline"), (
                f"At {k:g} times the demo's camera distance the two differ by up to {measured[-1]:.0f}/255 on the "
                f"floor (predicted at most {predicted[-1]:.0f}/255); on the sphere by at most "
                f"{sphere_series[-1]:.0f}/255.")
    return Result(scales, measured, predicted, worst, pics, series={"on the sphere (50x50)": sphere_series},
                  said=said, scene=shown, backend="numpy",
                  notes="Pictures: perspective-correct (truth column) against the scanline form. Near the "
                        "camera the floor's far and near corners differ most in w.")


# ---------------------------------------------------------------------- distance-factor

@mode("distance-factor", "The distance factor as d -> 0: a light on and inside the sphere", "5.1.3",
      parameter="light's distance from the sphere's centre (radii)", metric="Gouraud pixels over 2/255",
      unit="% of the sphere", threshold=1.0, fix="--shading phong near the light; kc > 0 bounds the factor",
      lesson="A light coming very close to the sphere, dimming with the square of the distance: the brightness "
             "changes so fast across each triangle that Gouraud's blend of the corners is far off, while Phong "
             "shading follows it.")
def distance_factor(ctx: Context) -> Result:
    """GL's attenuation 1 / d, d = kc + kl dist + kq dist^2, with kc = 0 (pure inverse square),
    grows without bound as the light nears the surface, and varies far faster between vertices than a linear
    interpolation can follow. Measured: Gouraud's share of sphere pixels over 2/255 against the
    truth (away from the outline) as the light comes in along (1, 1, 1) (inside the sphere only
    the ambient terms remain, attenuated too); series: Phong shading, and NaN pixels of the numpy
    float render with the light exactly on a vertex (the factor is inf there: GL gives NaN,
    shadelab clamps; none reach a pixel).
    No closed form: the truth is the figure."""
    size = ctx.size
    dists = ctx.pick([4.0, 2.0, 1.5, 1.2, 1.05, 0.5], [4.0, 1.5, 1.05, 0.5])
    base = scene("sphere", size, axes=False, marker=False, attenuation=(0.0, 0.0, 1.0))
    measured, phong, nans, worst, pics, shown, said = [], [], [], {}, {}, None, ""
    u = np.ones(3) / math.sqrt(3)
    for r in dists:
        s = dataclasses.replace(base, light_position=(*map(float, u * r * base.sphere_radius), 1.0))
        t, g = truth(s), render(s)
        inner = interior(t, g)
        measured.append(100 * share_beyond(steps(g, t), 2.0, inner))
        phong.append(100 * share_beyond(steps(render(dataclasses.replace(s, shading="phong")), t), 2.0, inner))
        if not worst or measured[-1] > worst["share_pct"]:
            worst = {"value": r, "share_pct": measured[-1]}
            pics = pictures(t, g, render(dataclasses.replace(s, shading="phong")))
            shown, said = s, (f"With the light {r:g} radii from the sphere's centre, {measured[-1]:.1f}% of the sphere "
                              f"is off by more than 2/255 under Gouraud shading; under Phong shading "
                              f"{phong[-1]:.1f}%.")
    from shadelab.frame import sphere_mesh
    v = sphere_mesh(base.sphere_radius, base.slices, base.stacks).positions[137]
    on_vertex = dataclasses.replace(base, light_position=(*map(float, v), 1.0))
    nans = [int(np.isnan(render(on_vertex, "numpy", float_target=True)).sum())]
    return Result(dists, measured, None, worst, pics, series={"Phong shading": phong}, said=said, scene=shown,
                  notes=f"Light exactly on a vertex: {nans[0]} NaN pixels in the numpy float render.")
