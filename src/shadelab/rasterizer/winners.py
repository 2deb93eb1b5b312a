"""The winners-only pass: an optimisation of the spine's forward loop for frames whose only
per-fragment test is GL_LEQUAL (no stencil test, no blending), with the same bytes.

A pixel's colour is then its nearest fragment's (the last of equal depths in draw order),
whatever order its fragments come in. So the depth test runs first, for the whole frame, on
packed depth keys (depth.depth_keys: one minimum per pixel), and only the winners are
interpolated and shaded, once each. The spine's render_winners drives it; this module holds the
keys. The minimum does not depend on the order either, so the triangles facing the camera go
first and those facing away that cannot pass any more are dropped whole (early_z.py).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer import early_z, fragment_ops
from shadelab.rasterizer.depth import EMPTY, ORDER_MASK, depth_keys

if TYPE_CHECKING:
    from shadelab.frame import Frame
    from shadelab.rasterizer.setup import Setup


def order_free(frame: Frame) -> bool:
    """Is GL_LEQUAL the only per-fragment test of every draw (so that fragment order does not
    matter and the winners-only pass gives the forward loop's bytes)?"""
    return not fragment_ops.in_draw_order(frame)


def cleared_keys(frame: Frame) -> np.ndarray:
    """(H W,) int64 the depth keys of a cleared frame, EMPTY everywhere (flat index py W + px)."""
    return np.full(frame.height * frame.width, EMPTY, np.int64)


def front_then_back(keys: np.ndarray, setup: Setup, width: int, depth_bits: int) -> Iterator[np.ndarray | None]:
    """The raster triangles of `setup` to rasterise into `keys`, in parts: all at once (None), or
    where early_z.worth_it those facing the camera, then those facing away that the keys kept by
    then do not hide. The second part is chosen when it is asked for, after the first's
    fragments are in the keys. (A line's two triangles have no area in setup.window: they never
    face away.)"""
    away = early_z.facing_away(setup)
    back = np.flatnonzero(away)
    if not early_z.worth_it(setup, back):
        yield None
        return
    yield np.flatnonzero(~away)
    yield back[~early_z.hidden(keys, setup, back, width, depth_bits)]


def keep_nearest(keys: np.ndarray, pix: np.ndarray, z: np.ndarray, t: np.ndarray, first: int) -> None:
    """GL_LEQUAL for fragments at flat pixels `pix` with buffer depths z, of raster triangles t
    of a batch whose first raster triangle is the frame's first-th: each pixel keeps its
    smallest key."""
    np.minimum.at(keys, pix, depth_keys(z, t, first))


def visible_fragments(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The winners of the depth test: flat pixel index py W + px and the winner's draw order."""
    pix = np.flatnonzero(keys != EMPTY)
    return pix, ORDER_MASK - (keys[pix] & ORDER_MASK)


def winners_by_batch(keys: np.ndarray, first: list[int]) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """(batch i, flat pixels, raster triangle within the batch's setup) of the winners, for each
    batch that won a pixel; first[i] is the draw order of batch i's first raster triangle."""
    pix, order = visible_fragments(keys)
    owner = np.searchsorted(first, order, side="right") - 1
    for i, start in enumerate(first):
        mine = owner == i
        p = np.compress(mine, pix)
        if p.size:
            yield i, p, np.compress(mine, order) - start
