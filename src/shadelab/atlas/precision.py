"""Where the numbers themselves decide the picture: 8-bit rounding ties and depth precision."""

from __future__ import annotations

import dataclasses

import numpy as np

from shadelab.atlas.common import covered, pictures, render, scene, truth
from shadelab.atlas.modes import Context, Result, mode


@mode("rounding-ties", "The dark side sits exactly halfway between two 8-bit levels: the smallest change flips it",
      "5.1.2", parameter="light ambient Ia, in float32 steps (ulps) from 0.3", metric="sphere pixels that change",
      unit="% of the sphere", threshold=None,
      fix="none needed, but an image test must allow one step of 1/255 (the exact mode's thresholds do)",
      lesson="On the sphere's dark side only ambient light is left, 0.2 + 0.3 = 0.5, exactly halfway between the "
             "8-bit levels 127 and 128; moving the light's ambient by the smallest step a 32-bit float can take "
             "(an ulp, a unit in the last place) moves that whole region by 1/255 (magenta).",
      formula=r"K_a (I_{a,\text{model}} + I_a) = 0.2 + 0.3 = 0.5 = \frac{127.5}{255} \to 128 \quad "
              r"(\text{a tie, rounded to even})")
def rounding_ties(ctx: Context) -> Result:
    """On the dark side (N.L <= 0) the red sphere shows ambient only: Ka Ia_model + Ka Ia =
    0.2 + 0.3 = 0.5, i.e. 127.5/255, which llvmpipe rounds half to even (128). Predicted: the
    plateau pixels (those whose float render is exactly 0.5, 0, 0) flip exactly when the float32
    sum fl(fl(Ia) + fl(0.2)) * 255 rounds to another integer: not at one ulp below 0.3 (the sum
    is then a tie, and rounds to even: 0.5), at two; never above. Everything else changes by less
    than an ulp and flips only where it sits on a rounding boundary itself."""
    size = ctx.size
    base = scene("sphere", size, axes=False, marker=False)
    ulps = ctx.pick([-4, -3, -2, -1, 0, 1, 2, 4], [-2, -1, 0, 1, 2])
    ref = render(base)
    sphere = covered(ref)
    exact = render(base, float_target=True)
    plateau = sphere & (exact[..., 0] == np.float32(0.5)) & (exact[..., 1] == 0.0)
    measured, predicted, worst, pics, shown, said = [], [], {}, {}, None, ""
    for k in ulps:
        Ia = np.float32(0.3)
        for _ in range(abs(k)):
            Ia = np.nextafter(Ia, np.float32(np.sign(k)))
        img = render(dataclasses.replace(base, light_ambient=(float(Ia),) * 3 + (1.0,)))
        changed = np.any(img != ref, axis=-1) & sphere
        measured.append(100.0 * changed.sum() / sphere.sum())
        level = np.rint((Ia + np.float32(0.2)) * np.float32(255.0))       # float32 throughout
        predicted.append(100.0 * plateau.sum() / sphere.sum() if level != 128 else 0.0)
        if not worst or (measured[-1] > worst["changed_pct"]):
            worst = {"value": k, "changed_pct": measured[-1], "changed_px": int(changed.sum()),
                     "plateau_px": int(plateau.sum())}
            pics = pictures(ref, img, wrong=changed, names={"truth": "Ia = 0.3", "method": f"Ia {k:+d} float32 steps"})
            shown = dataclasses.replace(base, light_ambient=(float(Ia),) * 3 + (1.0,))
            said = (f"Moving the light's ambient {k:+d} float32 steps from 0.3 changes {measured[-1]:.1f}% of the "
                    f"sphere ({int(changed.sum())} pixels) by 1/255; the dark side's plateau holds "
                    f"{int(plateau.sum())} pixels. One step below 0.3 changes nothing: the sum is then a tie too.")
    return Result(ulps, measured, predicted, worst, pics, said=said, scene=shown,
                  notes="One float32 step of one input moves a whole region by 1/255: bit-exact references "
                        "are exact about rounding too, so an image test must excuse 1/255 there.")


@mode("depth-precision", "Depth resolution against the near/far ratio", "5.3 (hidden surfaces)",
      parameter="far/near", metric="visible-surface pixels wrong against the truth", unit="% of pixels",
      threshold=0.0, fix="keep far/near small (move the near plane out); --depth-bits 24", log_x=True,
      lesson="The shadow scene with the near plane pulled ever closer to the eye: far away the depth buffer's steps "
             "grow until the floor, the shadow and the sphere can no longer be told apart, and the wrong surface "
             "shows (magenta).",
      formula=r"\Delta z_{\text{eye}} \ge \frac{(f - n) z^2}{f n 2^{24}} \quad (n, f: \text{the near and far planes})")
def depth_precision(ctx: Context) -> Result:
    """The shadow scene with the near plane pulled in (far 100). A 24-bit window depth
    z_w = f (z - n) / (z (f - n)) resolves eye-space gaps no finer than (f - n) z^2 / (f n 2^24);
    predicted: the share of pixels where the gap between the visible surface and the one right
    behind it (the 0.01 lift of the shadow, the floor under the sphere) is below one depth step,
    an upper bound for the pixels that can show the wrong surface. Measured: pixels whose surface
    (sphere red, floor blue, shadow black) differs from the truth's, away from the truth's edges."""
    size = ctx.size
    nears = ctx.pick([0.1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6], [0.1, 1e-3, 1e-5])
    measured, predicted, worst, pics, shown, said = [], [], {}, {}, None, ""
    for near in nears:
        s = scene("shadow", size, axes=False, marker=False, near=near, clear_color=GREY)
        t = truth(s)
        g = render(s)
        kinds_t, kinds_g = surface_kind(t), surface_kind(g)
        inner = interior(kinds_t)
        wrong = (kinds_t != kinds_g) & inner
        measured.append(100.0 * wrong.sum() / inner.sum())
        predicted.append(100.0 * (at_risk(s) & inner).sum() / inner.sum())
        if not worst or measured[-1] > worst["wrong_pct"]:
            worst = {"value": s.far / near, "near": near, "wrong_pct": measured[-1], "wrong_px": int(wrong.sum())}
            pics = pictures(t, g, wrong=wrong)
            shown = s
            said = (f"With the near plane at {near:g} (far/near = {s.far / near:.0e}) {measured[-1]:.2f}% of the "
                    f"pixels show the wrong surface ({int(wrong.sum())} pixels; predicted at most "
                    f"{predicted[-1]:.2f}%).")
    return Result([100.0 / n for n in nears], measured, predicted, worst, pics, said=said, scene=shown)


GREY = (0.5, 0.5, 0.5, 1.0)    # a clear colour the shadow's black can be told from


def surface_kind(img: np.ndarray) -> np.ndarray:
    """On a GREY background: 0 background, 1 sphere (red over blue), 2 floor (blue over red),
    3 shadow (black)."""
    r, g, b = (img[..., k].astype(int) for k in range(3))
    kind = np.zeros(img.shape[:2], np.int8)
    kind[r > b] = 1
    kind[b > r] = 2
    kind[(r == 0) & (g == 0) & (b == 0)] = 3
    return kind


def interior(kind: np.ndarray) -> np.ndarray:
    """Pixels whose 3x3 neighbourhood is one surface (and not the background)."""
    k = np.pad(kind, 1, mode="edge")
    same = np.ones(kind.shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            same &= k[1 + dy:k.shape[0] - 1 + dy, 1 + dx:k.shape[1] - 1 + dx] == kind
    return same & (kind > 0)


def at_risk(s) -> np.ndarray:
    """Pixels where the visible surface and the next one behind it are closer than one 24-bit
    depth step (ray-cast through the exact sphere, shadow region and floor)."""
    return at_risk_bits(s, 24)


def at_risk_bits(s, bits: int) -> np.ndarray:
    """at_risk for a depth buffer of `bits` bits."""
    from shadelab.backends.analytic import eye_rays, in_shadow, ray_plane_y, ray_sphere, to_object, window_depth
    from shadelab.frame import build_frame

    f = build_frame(s)
    W, H = f.width, f.height
    i, j = np.meshgrid(np.arange(W), np.arange(H))
    D = eye_rays(np.linalg.inv(f.projection.astype(np.float64)), (i.ravel() + 0.5) * 2 / W - 1,
                 (j.ravel() + 0.5) * 2 / H - 1)
    O, Dobj = to_object(f.draws[0].modelview, D)
    hits = [ray_sphere(O, Dobj, s.sphere_radius), ray_plane_y(O, Dobj, s.floor_height)]
    Q = O + np.where(np.isfinite(hits[1]), hits[1], 0)[:, None] * Dobj
    hits[1] = np.where((np.abs(Q[:, 0]) <= s.floor_size) & (np.abs(Q[:, 2]) <= s.floor_size), hits[1], np.inf)
    lifted = ray_plane_y(O, Dobj, s.floor_height + s.shadow_lift)
    Q = O + np.where(np.isfinite(lifted), lifted, 0)[:, None] * Dobj
    hits.append(np.where(np.isfinite(lifted) & in_shadow(Q, s.light_position, s.sphere_radius), lifted, np.inf))
    t = np.sort(np.stack(hits, 1), axis=1)
    both = np.isfinite(t[:, 1])
    z = np.full((len(D), 2), np.inf)
    z[both] = np.stack([window_depth(f.projection, t[both, k][:, None] * D[both]) for k in (0, 1)], 1)
    gap = np.where(both, z[:, 1] - np.where(both, z[:, 0], 0.0), np.inf)
    risk = gap * ((1 << bits) - 1) < 1.0
    return risk.reshape(H, W)[::-1]
