"""Where the tessellation fails: the outline of a faceted sphere, and gluSphere's poles."""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import numpy as np

from shadelab.atlas.common import covered, erode, pictures, render, scene, share_beyond, steps, truth
from shadelab.atlas.modes import Context, Result, mode


def outline_error_px(s, angles=(0.0, 30.0, 60.0)) -> tuple[float, float]:
    """(mean, worst over the angles) outline error in pixels: the pixels covered by the faceted
    sphere or by the exact one but not both, over the outline's length 2 pi R (R the projected
    radius in pixels); that is the mean gap between the two outlines. Both are drawn unlit, in
    the material's colour, so that no dark pixel of the sphere passes for the background."""
    from shadelab.maths.tessellation import projected_radius_px

    R = projected_radius_px(s)
    errs = []
    for a in angles:
        si = dataclasses.replace(s, angle=float(a), lighting=False)
        xor = covered(render(si)) != exact_outline(si)
        errs.append(xor.sum() / (2 * math.pi * R))
    return float(np.mean(errs)), float(np.max(errs))


def exact_outline(s) -> np.ndarray:
    """(H, W) bool, read-only: the pixels the analytic ray-cast covers. It draws the exact
    sphere, whatever the tessellation, so one ray-cast serves every slices x stacks tried."""
    return _exact_outline(dataclasses.replace(s, slices=50, stacks=50, marker_slices=50, marker_stacks=50,
                                              floor_subdivisions=1))


@functools.lru_cache(maxsize=16)
def _exact_outline(s) -> np.ndarray:
    mask = covered(truth(s))
    mask.setflags(write=False)
    return mask


def mean_gap_bound_px(R: float, delta: float) -> float:
    """At most 2/3 of the sagitta R (1 - cos(delta / 2)) of a chord spanning delta: the mean gap
    under a parabola-shaped sliver (the outline's vertices, off its great circle, add no more than
    the chord's own curvature takes away at this scale)."""
    return 2.0 / 3.0 * R * (1 - math.cos(delta / 2))


@mode("outline-tessellation", "The faceted outline: along quad diagonals, not only edges", "5.3 (polygons)",
      parameter="image size (px)", metric="mean outline error of the chapter's 50 x 50", unit="px",
      threshold=1 / 3, fix="--tessellation auto (slices x stacks from the outline along diagonals)",
      log_x=True,
      lesson="The sphere's outline is a polygon, not a circle: at larger image sizes the chapter's 50 x 50 "
             "triangles show as flat steps along the edge (magenta: pixels covered by one outline and not the "
             "other).",
      formula=r"\text{mean gap} \le \frac{2}{3} R (1 - \cos(\delta / 2)), \quad \delta = "
              r"\sqrt{(2 \pi / \text{slices})^2 + (\pi / \text{stacks})^2} \quad (R: \text{radius in pixels})")
def outline_tessellation(ctx: Context) -> Result:
    """A gluSphere's outline is a polygon inscribed in the true circle. Where it runs along a
    quad's diagonal the chord spans the quad's diagonal angle, delta = hypot(2 pi / slices,
    pi / stacks) at the equator, not only 2 pi / slices: predicted, the mean error is at most 2/3
    of that chord's sagitta, (2/3) R (1 - cos(delta / 2)) with R the projected radius in pixels
    (series: the same for edges alone, which is what --tessellation auto assumed before). The
    fix: auto with the diagonal's chord; its figures and ms/frame against the chapter's 50 x 50,
    measured side by side."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame
    from shadelab.maths.tessellation import projected_radius_px
    from shadelab.request import tessellation

    sizes = ctx.pick([256, 512, 1024, 2048], [256, 512, 1024])
    measured, predicted, edges, fixed, auto_slices, ms50, msauto, worst, pics = [], [], [], [], [], [], [], {}, {}
    shown, said = None, ""
    old_rule = []
    gl = get_backend("gl")
    for size in sizes:
        s = scene("specular", size, axes=False, marker=False)
        R = projected_radius_px(s)
        mean, most = outline_error_px(s)
        measured.append(mean)
        predicted.append(mean_gap_bound_px(R, math.hypot(2 * math.pi / s.slices, math.pi / s.stacks)))
        edges.append(mean_gap_bound_px(R, 2 * math.pi / s.slices))
        auto = dataclasses.replace(s, **tessellation.choose(s))
        sl, st = auto.slices, auto.stacks
        fixed.append(outline_error_px(auto)[0])
        auto_slices.append(sl)
        old = max(8, math.ceil(2 * math.pi / (2 * math.acos(1 - 0.5 / R))))   # 2 pi / slices alone
        old += old % 2
        old_rule.append(outline_error_px(dataclasses.replace(s, slices=old, stacks=old // 2))[0])
        for scn, out in ((s, ms50), (auto, msauto)):
            f = build_frame(scn)
            gl.render(f)
            t0 = time.perf_counter()
            for _ in range(5):
                gl.render(f)
            out.append((time.perf_counter() - t0) * 200.0)
        if size == sizes[-1]:
            worst = {"value": size, "mean_px": mean, "worst_angle_px": most, "auto": f"{sl}x{st}",
                     "auto_mean_px": fixed[-1]}
            t_full = truth(s)
            rows, cols = np.nonzero(covered(t_full))
            top = int(rows.min())                                   # the outline's top, where it is level
            mid = int(np.median(cols[rows == top]))
            h = size // 16
            ry = slice(max(top - h, 0), max(top - h, 0) + 2 * h)
            rx = slice(max(mid - h, 0), max(mid - h, 0) + 2 * h)
            t_img, m_img, a_img = t_full[ry, rx], render(s)[ry, rx], render(auto)[ry, rx]
            pics = pictures(t_img, m_img, a_img, wrong=covered(t_img) != covered(m_img),
                            fixed_wrong=covered(t_img) != covered(a_img))
            shown = s
            said = (f"At {size} x {size} px the 50 x 50 sphere's outline is on average {mean:.2f} px from the true "
                    f"circle ({most:.2f} px at the worst angle; predicted at most {predicted[-1]:.2f} px); "
                    f"--tessellation auto picks {sl} x {st} and brings it to {fixed[-1]:.2f} px.")
    return Result(sizes, measured, predicted, worst, pics, fixed,
                  series={"predicted for edges only": edges, "auto: slices": auto_slices,
                          "the edges-only rule (auto before), measured": old_rule},
                  ms={"50x50": ms50, "auto": msauto}, units={"auto: slices": "slices"}, said=said, scene=shown,
                  notes="Pictures: a square of one eighth of the largest size around the top of the outline; the "
                        "command renders the whole image.")


@mode("sphere-poles", "gluSphere's poles: fans, and stacks > slices", "5.3 (vertex normals)",
      parameter="stacks (slices 16)", metric="pixels where real GLU and shadelab's gluSphere differ",
      unit="px", threshold=0.0,
      fix="keep stacks <= slices: beyond it, real GLU takes the bottom pole's normal from a table entry it never "
          "filled (quad.c: sinCache2a[stacks]), so what it draws there is not defined",
      lesson="The sphere seen from below, its pole facing the camera: shadelab's gluSphere and the system's real "
             "GLU draw the same pixels while stacks \u2264 slices; beyond that, GLU reads a value it never wrote "
             "and the pole's shading is whatever was in memory.")
def sphere_poles(ctx: Context) -> Result:
    """gluSphere's bottom fan takes its apex normal from sinCache2a[stacks] (quad.c), a
    off-by-one index that is defined only up to `slices`: with stacks > slices GLU reads an entry
    it never wrote. Measured with the bottom pole turned to the camera (angulo 180): the pixels
    where the fixed-function witness (real GLU) differs from gl (shadelab's gluSphere uses 0
    there); predicted 0 while stacks <= slices, and unpredictable beyond. Series: Gouraud's share
    over 2/255 against the truth on the cap around the pole and on a band at the equator: the
    fan's thin triangles are no worse than the quads."""
    size = ctx.size
    stacks = ctx.pick([4, 8, 12, 16, 20, 24, 32], [4, 8, 16, 24, 32])
    measured, predicted, cap, band, worst, pics, shown = [], [], [], [], {}, {}, None
    for st in stacks:
        s = scene("sphere", size, axes=False, marker=False, slices=16, stacks=st, angle=180.0,
                  light_position=(3.0, 2.5, 6.0, 1.0))
        g, w, t = render(s), render(s, "legacy"), truth(s)
        measured.append(int((steps(g, w) > 1).sum()))
        predicted.append(0 if st <= 16 else None)
        inner = erode(covered(t) & covered(g), 2)
        H, W = inner.shape
        yy, xx = np.mgrid[0:H, 0:W]
        c = np.argwhere(inner).mean(axis=0)
        r = np.hypot(yy - c[0], xx - c[1])
        rmax = r[inner].max()
        cap.append(100 * share_beyond(steps(g, t), 2.0, inner & (r < 0.35 * rmax)))
        band.append(100 * share_beyond(steps(g, t), 2.0, inner & (r > 0.6 * rmax)))
        if st == stacks[-1]:
            worst = {"value": st, "px": measured[-1]}
            pics = pictures(t, g, w, names={"method": "shadelab's gluSphere (gl)", "fixed": "real GLU (the witness)"})
            shown = s
    said = (f"With 16 slices and {stacks[-1]} stacks real GLU and shadelab's gluSphere differ in {measured[-1]} "
            f"pixels; with at most 16 stacks in {max(m for v, m in zip(stacks, measured) if v <= 16)}.")
    return Result(stacks, measured, predicted, worst, pics, said=said, scene=shown,
                  series={"Gouraud cap over 2/255 (%)": cap, "Gouraud rim over 2/255 (%)": band},
                  units={"Gouraud cap over 2/255 (%)": "% of the cap or rim",
                         "Gouraud rim over 2/255 (%)": "% of the cap or rim"},
                  notes="The third picture is the witness (real GLU); 'fixed' here means the other road.")
