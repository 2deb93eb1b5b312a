"""The per-pixel figures of two pictures (shadelab.qa.pixeldiff), on pictures whose figures are known."""

from __future__ import annotations

import numpy as np

from shadelab.qa import pixeldiff as D


def _pair():
    a = np.zeros((4, 5, 3), np.uint8)
    b = a.copy()
    b[1, 2] = (0, 3, 1)          # 3 steps at x=2, y=1 (the largest channel)
    b[3, 0] = (1, 0, 0)          # 1 step
    b[0, 4] = (0, 0, 2)          # 2 steps
    return a, b


def test_steps_histogram_and_largest():
    a, b = _pair()
    d = D.steps(a, b)
    assert d.shape == (4, 5) and d.sum() == 6 and np.array_equal(d, D.steps(b, a))
    assert D.histogram(d) == {"0": 17, "1": 1, "2": 1, "3": 1}
    assert D.largest(d) == (3, (2, 1))                   # x from the left, y from the top
    assert D.channel_steps(a, b)[1, 2].tolist() == [0, 3, 1]


def test_float_pictures_are_in_steps_too():
    a, b = _pair()
    assert np.allclose(D.steps(a / 255.0, b / 255.0), D.steps(a, b))


def test_within_and_beyond_are_complements_and_where_selects():
    a, b = _pair()
    d = D.steps(a, b)
    assert D.share_within(d, 1) == 18 / 20 and D.share_within(d, 2) == 19 / 20
    assert D.share_beyond(d, 1) == 2 / 20 and D.share_beyond(d, 3) == 0.0
    top = np.zeros(d.shape, bool)
    top[:2] = True
    assert D.share_beyond(d, 1, top) == 2 / 10          # both the 2- and the 3-step pixels are in the top rows
    assert D.share_beyond(d, 1, np.zeros(d.shape, bool)) == 0.0


def test_coverage_and_diff16():
    a, b = _pair()
    assert D.coverage_difference(D.covered(a), D.covered(b)) == 3
    assert not D.covered(np.full((1, 1, 3), 255, np.uint8), (1.0, 1.0, 1.0)).any()
    pic = D.diff16(a, b)
    assert pic.dtype == np.uint8 and pic[1, 2].tolist() == [0, 48, 16] and pic.max() == 48
    assert np.array_equal(D.diff16(a / 255.0, b / 255.0), pic)
    big = b.copy()
    big[0, 0] = 200
    assert D.diff16(a, big)[0, 0].tolist() == [255, 255, 255]       # clamped


def test_largest_channel_is_the_max_over_channels():
    rng = np.random.default_rng(3)
    for x in (rng.random((7, 9, 3)).astype(np.float32), rng.integers(-300, 300, (7, 9, 4)).astype(np.int16),
              rng.random((2, 3, 1))):
        assert np.array_equal(D.largest_channel(x), x.max(axis=-1)) and D.largest_channel(x).dtype == x.dtype
    x = rng.random((3, 3, 3))
    x[1, 1, 2] = np.nan                                  # NaN wins, as in max
    assert np.array_equal(D.largest_channel(x), x.max(axis=-1), equal_nan=True)
