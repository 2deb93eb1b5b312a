"""How two pictures of the same request differ, pixel by pixel, in 1/255 steps: one
implementation of each figure that check, the atlas, the reference set, the report and bench
give (shadelab.qa.compare keeps OpenImageIO's ImageBufAlgo.compare, absdiff and FLIP for files).

An 8-bit picture's steps are whole numbers; a float picture's (0..1) are scaled by 255.
A per-pixel difference is the largest over the channels given (callers pass RGB).
"""

from __future__ import annotations

import numpy as np

DIFF_SCALE = 16.0    # a difference picture shows |a - b| x 16, as idiff -scale and Blender's test report


def channel_steps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| per channel, (H, W, C), in 1/255 steps: int16 for two 8-bit pictures, float64 otherwise."""
    if a.dtype == np.uint8 and b.dtype == np.uint8:
        return np.abs(a.astype(np.int16) - b.astype(np.int16))
    return np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64)) * 255.0


def largest_channel(x: np.ndarray) -> np.ndarray:
    """(H, W): the largest of an (H, W, C) array's channels. The same values as x.max(axis=-1),
    which NumPy reduces a pixel at a time over so short an axis: this is a channel at a time."""
    out = x[..., 0].copy()
    for c in range(1, x.shape[-1]):
        np.maximum(out, x[..., c], out=out)
    return out


def steps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The per-pixel difference, (H, W): the largest channel's |a - b| in 1/255 steps."""
    return largest_channel(channel_steps(a, b))


def histogram(d: np.ndarray) -> dict:
    """{"k": pixels that differ by exactly k steps} of an 8-bit per-pixel difference, k present only."""
    return {str(k): int(v) for k, v in enumerate(np.bincount(d.ravel(), minlength=256)) if v}


def _share(mask: np.ndarray, where: np.ndarray | None) -> float:
    if where is None:
        return float(mask.mean())
    return float(mask[where].mean()) if where.any() else 0.0


def share_within(d: np.ndarray, k: float, where: np.ndarray | None = None) -> float:
    """The share of pixels (of `where`, or all) that differ by at most k steps."""
    return _share(d <= k, where)


def share_beyond(d: np.ndarray, k: float, where: np.ndarray | None = None) -> float:
    """The share of pixels (of `where`, or all; 0 when `where` is empty) that differ by more than k steps."""
    return _share(d > k, where)


def largest(d: np.ndarray) -> tuple[int, tuple[int, int]]:
    """The largest per-pixel difference of an 8-bit pair and its pixel (x from the left, y from the top)."""
    y, x = np.unravel_index(int(np.argmax(d)), d.shape)
    return int(d.max()), (int(x), int(y))


def covered(img: np.ndarray, clear=(0.0, 0.0, 0.0)) -> np.ndarray:
    """(H, W) bool: the pixels of an 8-bit picture that are not the clear colour (RGB, 0..1)."""
    c = np.clip(np.rint(np.asarray(clear[:3]) * 255), 0, 255).astype(np.int16)
    return np.any(img.astype(np.int16) != c, axis=-1)


def coverage_difference(cover_a: np.ndarray, cover_b: np.ndarray) -> int:
    """The pixels covered in one picture and not in the other."""
    return int(np.count_nonzero(cover_a != cover_b))


def diff_scaled(a: np.ndarray, b: np.ndarray, gain: float = DIFF_SCALE) -> np.ndarray:
    """|a - b| x gain as an 8-bit picture (what a person can see of a small difference)."""
    if a.dtype == b.dtype == np.uint8 and float(gain).is_integer():     # the same values, in integers
        return np.minimum(np.abs(a.astype(np.int16) - b) * int(gain), 255).astype(np.uint8)
    a = a.astype(np.float64) / (255.0 if a.dtype == np.uint8 else 1.0)
    b = b.astype(np.float64) / (255.0 if b.dtype == np.uint8 else 1.0)
    return np.clip(np.rint(np.abs(a - b) * gain * 255), 0, 255).astype(np.uint8)


def diff16(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| x 16 as an 8-bit picture."""
    return diff_scaled(a, b, DIFF_SCALE)


def psnr(a: np.ndarray, b: np.ndarray) -> float | None:
    """The peak signal-to-noise ratio of two 8-bit pictures in dB; None where they are equal."""
    d = a.astype(np.int32) - b.astype(np.int32)
    mse = float(np.mean(d * d))
    return None if mse == 0 else 10.0 * np.log10(255.0 ** 2 / mse)
