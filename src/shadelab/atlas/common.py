"""What the atlas's modes share: requests by name and overrides, renders through any backend,
the analytic truth, and the figures and pictures made from them."""

from __future__ import annotations

import numpy as np

from shadelab.atlas import STEP
from shadelab.qa.pixeldiff import covered, diff16, share_beyond, steps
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
    import dataclasses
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


def pictures(truth_img: np.ndarray, method_img: np.ndarray, fixed_img: np.ndarray | None = None) -> dict:
    out = {"truth": to8(truth_img), "method": to8(method_img), "diff": diff16(truth_img, method_img)}
    if fixed_img is not None:
        out["fixed"] = to8(fixed_img)
        out["fixed_diff"] = diff16(truth_img, fixed_img)
    return out


__all__ = ["STEP", "covered", "diff16", "erode", "interior", "pictures", "render", "scene", "share_beyond",
           "steps", "to8", "truth"]
