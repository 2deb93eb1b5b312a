"""What the atlas's modes share: requests by name and overrides, renders through any backend,
the analytic truth, and the figures and pictures made from them."""

from __future__ import annotations

import dataclasses

import numpy as np

from shadelab.numbers import STEP
from shadelab.qa.pixeldiff import covered, diff16, diff_scaled, share_beyond, steps
from shadelab.scene import Scene, load_scene, with_overrides


def scene(name: str, size: int, **overrides: object) -> Scene:
    """A chapter scene (or a .toml path) at size x size with the overrides applied."""
    return with_overrides(load_scene(name), width=size, height=size, **overrides)


def render(s: Scene, backend: str = "gl", float_target: bool = False) -> np.ndarray:
    """(H, W, 3): uint8 from the 8-bit framebuffer, or float32 from a float target."""
    from shadelab.backends import get_backend
    from shadelab.frame import build_frame

    img = get_backend(backend).render(build_frame(s), float_target=float_target)
    return np.ascontiguousarray(img.rgba[..., :3] if float_target else img.to_uint8()[..., :3])


_plain: list = []


def plain_gl(s: Scene) -> np.ndarray:
    """The gl backend with the plain profile (the chapter's equations as written, without Mesa's
    exactness, glsl/chunks/ only): uint8 (H, W, 3)."""
    from shadelab.backends.gl import GLBackend
    from shadelab.frame import build_frame

    if not _plain:
        _plain.append(GLBackend("egl", profile="plain"))
    return np.ascontiguousarray(_plain[0].render(build_frame(s)).to_uint8()[..., :3])


def truth(s: Scene, float_target: bool = False) -> np.ndarray:
    """The analytic ray-cast of the same scene: no axes (they have no exact form), and the exact
    shadow whatever the shadow pass's fixes (its shadow is cast once, on the floor, clipped)."""
    exact = dataclasses.replace(s, axes=False, shadow_stencil=False, shadow_blend=False,
                                polygon_offset=(0.0, 0.0), depth_bits=24)
    return render(exact, "analytic", float_target)


def to8(img: np.ndarray) -> np.ndarray:
    return img if img.dtype == np.uint8 else np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)


def erode(mask: np.ndarray, pixels: int = 2) -> np.ndarray:
    """The mask shrunk by `pixels` (4-neighbour): away from its edges."""
    m = mask.copy()
    for _ in range(pixels):
        m[1:-1, 1:-1] &= m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]
        m[0, :] = m[-1, :] = False
        m[:, 0] = m[:, -1] = False
    return m


def interior(*images: np.ndarray, clear=(0.0, 0.0, 0.0), pixels: int = 2) -> np.ndarray:
    """Pixels covered in every image and `pixels` away from every outline: where shading, not the
    silhouette, decides the difference."""
    m = np.ones(images[0].shape[:2], bool)
    for img in images:
        m &= covered(to8(img), clear)
    return erode(m, pixels)


class Pictures(dict):
    """{label: (H, W, 3) uint8} with a caption per label (what the page writes under each)."""

    def __init__(self, *args, **kw):
        super().__init__(*args, **kw)
        self.captions: dict[str, str] = {}


def gain_for(a: np.ndarray, b: np.ndarray) -> int:
    """The power of two (1..64) that brings the largest difference of a and b near full scale:
    the part that is wrong stands out however small it is."""
    largest = float(steps(a, b).max())
    if largest <= 0:
        return 1
    return int(min(64, max(1, 2 ** int(np.floor(np.log2(255.0 / largest))))))


FEW = 200          # fewer wrong pixels than this are marked 3x3, so that each one shows on the page


def marked(base: np.ndarray, wrong: np.ndarray) -> np.ndarray:
    """`base` dimmed to a third, with the pixels of `wrong` in magenta: where a count of wrong
    pixels comes from (each a 3x3 mark when there are few)."""
    out = (to8(base).astype(np.float64) / 3).astype(np.uint8)
    mark = wrong.copy()
    if 0 < wrong.sum() < FEW:
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                mark |= np.roll(np.roll(wrong, dy, axis=0), dx, axis=1)
    out[mark] = (255, 0, 255)
    return out


def pictures(truth_img: np.ndarray, method_img: np.ndarray, fixed_img: np.ndarray | None = None,
             wrong: np.ndarray | None = None, fixed_wrong: np.ndarray | None = None,
             names: dict | None = None) -> Pictures:
    """truth | method | where they differ (| fixed | where the fix differs). The difference is
    |truth - method| scaled by gain_for (the scale in its caption), or, where a mode counts
    wrong pixels (`wrong`, a mask), those pixels marked on the dimmed truth. `names`: captions
    for truth, method or fixed where they are not the analytic truth, the chapter's method and
    its fix."""
    out = Pictures(truth=to8(truth_img), method=to8(method_img))
    out.captions.update(truth="truth", method="the chapter's method")
    if wrong is not None:
        out["diff"] = marked(truth_img, wrong)
        few = ", each marked 3x3" if 0 < wrong.sum() < FEW else ""
        out.captions["diff"] = f"wrong pixels ({int(wrong.sum())}) in magenta{few}"
    else:
        g = gain_for(truth_img, method_img)
        out["diff"] = diff_scaled(truth_img, method_img, g)
        out.captions["diff"] = f"|difference| x{g}"
    if fixed_img is not None:
        out["fixed"] = to8(fixed_img)
        out.captions["fixed"] = "fixed"
        if fixed_wrong is not None:
            out["fixed_diff"] = marked(truth_img, fixed_wrong)
            out.captions["fixed_diff"] = f"fixed: wrong pixels ({int(fixed_wrong.sum())}) in magenta"
        else:
            g = gain_for(truth_img, method_img)        # the method's scale, so the two compare
            out["fixed_diff"] = diff_scaled(truth_img, fixed_img, g)
            out.captions["fixed_diff"] = f"fixed: |difference| x{g}"
    out.captions.update(names or {})
    return out


__all__ = ["STEP", "Pictures", "covered", "diff16", "erode", "gain_for", "interior", "marked", "pictures", "render",
           "scene", "share_beyond", "steps", "to8", "truth"]
