"""Early depth rejection of whole triangles: a side path of the winners-only pass
(winners.py, the spine's stage 7) that changes no pixel, only the work.

The winners-only pass resolves visibility on packed keys with a minimum, which does not depend on the
order the fragments come in. So the triangles facing the camera go first; then a triangle
facing away is dropped whole when even its nearest fragment is farther than every depth
already kept under its bounding box. That is exact, not a guess:

- a fragment's depth fma(dz/dy, y, fma(dz/dx, x, a0)), rounded to float32 at each step and
  converted to the buffer's integer, is monotone in x for a fixed y and in y for a fixed x, so
  over the bounding box it is smallest at one of the four corner pixels (evaluated exactly as
  the fragments will be: depth.coefficient_depth; finite at the corners, it is finite
  everywhere between them);
- the keys only ever decrease, so a depth strictly greater than the largest kept depth under
  the box (a max pyramid over blocks of 4 x 4 pixels and up, an empty pixel counting as
  farther than anything) can never win, whichever fragments come later.

Hidden back faces of a closed mesh (half the sphere's fragments) are never spanned or depth
tested. A triangle whose depth is not finite at a corner (a line's, a sliver's) always goes
through.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from shadelab.rasterizer.depth import ORDER_BITS, coefficient_depth, depth_to_unorm

if TYPE_CHECKING:
    from shadelab.rasterizer.setup import Setup

BLOCK = 2                 # the pyramid's finest blocks: 2^2 = 4 pixels on a side
TOP = 4                   # the pyramid's coarsest blocks: 2^(2 + 4) = 64 pixels on a side
MIN_TRIANGLES = 256       # fewer triangles facing away, or boxes covering fewer pixels:
MIN_PIXELS = 1 << 16      # not worth a pyramid


def worth_it(setup: Setup, tri: np.ndarray) -> bool:
    """Are triangles `tri` many (MIN_TRIANGLES) and small, their boxes together covering
    MIN_PIXELS pixels or more? (A few large ones gain little from blocks.)"""
    if len(tri) < MIN_TRIANGLES:
        return False
    b = setup.bbox[tri]
    return int((np.maximum(b[:, 1] - b[:, 0] + 1, 0) * np.maximum(b[:, 3] - b[:, 2] + 1, 0)).sum()) >= MIN_PIXELS


def facing_away(setup: Setup) -> np.ndarray:
    """(T,) bool: clockwise in the window (a back face, GL's front face being GL_CCW)."""
    x, y = setup.window[:, :, 0].astype(np.float64), setup.window[:, :, 1].astype(np.float64)
    return (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0]) < 0


def halve(m: np.ndarray) -> np.ndarray:
    """The largest of each 2 x 2 block of m (an odd last row or column padded with 0: no box
    reaches past the image)."""
    if m.shape[0] % 2 or m.shape[1] % 2:
        m = np.pad(m, ((0, m.shape[0] % 2), (0, m.shape[1] % 2)))
    return np.maximum(np.maximum(m[0::2, 0::2], m[1::2, 0::2]), np.maximum(m[0::2, 1::2], m[1::2, 1::2]))


def depth_pyramid(best: np.ndarray, width: int, window: tuple[int, int, int, int], top: int) -> list[np.ndarray]:
    """The largest kept depth (key >> 38; EMPTY's is above any depth) per block of 2^BLOCK,
    2^(BLOCK + 1), ... 2^(BLOCK + top) pixels on a side over the pixels x0..x1, y0..y1 of
    `window` (x0 and y0 multiples of 2^BLOCK), finest first."""
    x0, x1, y0, y1 = window
    depth = (best.reshape(-1, width)[y0:y1 + 1, x0:x1 + 1] >> ORDER_BITS).astype(np.int32)
    for _ in range(BLOCK):
        depth = halve(depth)
    levels = [depth]
    while len(levels) <= top:
        levels.append(halve(levels[-1]))
    return levels


def pyramid_level(bbox: np.ndarray) -> np.ndarray:
    """(T,) the level whose blocks are as large as each box, so that it spans 2 x 2 at most."""
    size = np.maximum(bbox[:, 1] - bbox[:, 0], bbox[:, 3] - bbox[:, 2]) + 1
    return np.maximum(np.ceil(np.log2(size)).astype(np.int64) - BLOCK, 0)


def farthest_kept(levels: list[np.ndarray], bbox: np.ndarray, level: np.ndarray) -> np.ndarray:
    """(T,) an upper bound of the kept depths under each bounding box (x0, x1, y0, y1, relative
    to the pyramid's window): the largest of the (at most) 2 x 2 blocks of its level."""
    flat = np.concatenate([m.ravel() for m in levels])
    offset = np.cumsum([0] + [m.size for m in levels])[level]
    cols = np.array([m.shape[1] for m in levels])[level]
    shift = level + BLOCK
    bx0, bx1, by0, by1 = (bbox[:, k] >> shift for k in range(4))
    return np.maximum(np.maximum(flat[offset + by0 * cols + bx0], flat[offset + by0 * cols + bx1]),
                      np.maximum(flat[offset + by1 * cols + bx0], flat[offset + by1 * cols + bx1]))


def nearest_depth(setup: Setup, tri: np.ndarray, depth_bits: int) -> tuple[np.ndarray, np.ndarray]:
    """(T,) the smallest depth any fragment of triangles `tri` can have (the buffer's integer),
    from its four bounding-box corners, and whether all four were finite."""
    b = setup.bbox[tri]
    with np.errstate(invalid="ignore", over="ignore"):
        corners = [coefficient_depth(setup, tri, b[:, i], b[:, j]) for i in (0, 1) for j in (2, 3)]
    finite = np.logical_and.reduce([np.isfinite(z) for z in corners])
    z = np.minimum.reduce(corners)
    if setup.z_offset.any():
        z = z + setup.z_offset[tri]
    return depth_to_unorm(np.where(finite, z, 0), depth_bits), finite


def hidden(best: np.ndarray, setup: Setup, tri: np.ndarray, width: int, depth_bits: int) -> np.ndarray:
    """(len(tri),) bool: triangles none of whose fragments can pass the depth test against the
    keys kept in `best` so far (nor against any kept later); a box with no pixel has none."""
    box = setup.bbox[tri]
    out = (box[:, 1] < box[:, 0]) | (box[:, 3] < box[:, 2])
    some = np.flatnonzero(~out)
    if some.size == 0:
        return out
    tri, box = tri[some], box[some]
    x0, y0 = (int(box[:, k].min()) >> BLOCK << BLOCK for k in (0, 2))
    level = pyramid_level(box)
    top = min(int(level.max()), TOP)                        # a larger box goes through untested
    levels = depth_pyramid(best, width, (x0, int(box[:, 1].max()), y0, int(box[:, 3].max())), top)
    near, finite = nearest_depth(setup, tri, depth_bits)
    far = farthest_kept(levels, box - np.array([x0, x0, y0, y0]), np.minimum(level, top))
    out[some] = finite & (level <= top) & (near > far)
    return out
