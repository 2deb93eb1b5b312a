"""Batching and chunking: what is in flight at once, so that memory stays bounded at any size
and tessellation. The geometry goes through the spine in batches of primitives (a draw of up to
MAX_PRIMITIVES is one batch), the rows and fragments of rasterisation in chunks, and the
winners-only pass shades in chunks and keeps the setups of small frames.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from shadelab.frame import beyond_one_clip_plane

if TYPE_CHECKING:
    from shadelab.frame import Draw, Frame

MAX_PRIMITIVES = 1 << 16         # primitives of one batch through the geometry stages (1-6)
MAX_ROWS = 1 << 16               # triangle rows spanned at once (stage 7)
MAX_FRAGMENTS = 1 << 19          # fragments rasterised at once (stage 7)
MAX_SHADED = 1 << 18             # visible fragments shaded at once (winners.py: stages 8-10)
MAX_KEPT = 1 << 17               # raster triangles whose setup the winners-only pass keeps, not makes again


@dataclass(frozen=True)
class Batch:
    """Primitives lo..hi-1 of draw d: the geometry in flight at once (MAX_PRIMITIVES at most)."""
    d: int
    lo: int
    hi: int


def batches(frame: Frame) -> list[Batch]:
    """The frame's primitives in draw order, in batches, skipping draws that cannot reach the
    screen: a draw of up to MAX_PRIMITIVES primitives is one batch, a larger one several."""
    out = []
    for d, draw in enumerate(frame.draws):
        n = len(draw.mesh.indices)
        if n and not beyond_one_clip_plane(draw):
            out += [Batch(d, lo, min(lo + MAX_PRIMITIVES, n)) for lo in range(0, n, MAX_PRIMITIVES)]
    return out


def batch_draw(frame: Frame, batch: Batch) -> Draw:
    """The draw itself, or for part of a large draw the same draw of that part: its primitives
    and the vertices they use (each vertex's results do not depend on its neighbours)."""
    draw = frame.draws[batch.d]
    indices = draw.mesh.indices
    if batch.lo == 0 and batch.hi == len(indices):
        return draw
    used, local = np.unique(indices[batch.lo:batch.hi], return_inverse=True)
    m = draw.mesh
    part = replace(m, positions=m.positions[used], normals=None if m.normals is None else m.normals[used],
                   indices=local.reshape(-1, indices.shape[1]).astype(indices.dtype))
    return replace(draw, mesh=part)


def chunks(sizes: np.ndarray, limit: int) -> list[slice]:
    """Consecutive runs of items whose sizes add up to about `limit` (one item may pass it)."""
    starts = np.cumsum(sizes) - sizes
    cuts = (np.flatnonzero(np.diff(starts // limit)) + 1).tolist()
    edges = [0, *cuts, len(sizes)]
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]

