"""Thinning a long series for drawing keeps what the figure shows: both ends, the lowest and the
highest point of every bucket (so every spike), and the breaks of a line."""

from __future__ import annotations

import numpy as np

from airfoil_tool.plots.series import thin_indices, thin_line


def test_golden_thinning_keeps_the_ends_and_each_buckets_min_and_max():
    # 21 points, at most 8: 3 buckets over the 19 inner points, 7 + 7 + 5 long
    # (indices 1-7, 8-14, 15-19); in each, the lowest and the highest placed by hand
    y = np.full(21, 5.0)
    y[0], y[20] = 4.5, 5.5               # the ends: neither an extreme of any bucket
    y[3], y[6] = 1.0, 9.0                # bucket 1: min at 3, max at 6
    y[13], y[9] = 0.0, 7.0               # bucket 2: max before min
    y[15], y[19] = 2.0, 8.0              # bucket 3 (the short one)
    assert list(thin_indices(y, max_points=8)) == [0, 3, 6, 9, 13, 15, 19, 20]
    x = np.arange(21) * 0.1
    tx, ty = thin_line(x, y, max_points=8)
    assert list(ty) == [4.5, 1.0, 9.0, 7.0, 0.0, 2.0, 8.0, 5.5]
    assert np.allclose(tx, [0.0, 0.3, 0.6, 0.9, 1.3, 1.5, 1.9, 2.0])


def test_invariant_a_series_within_the_limit_is_drawn_whole():
    y = np.sin(np.arange(50.0))
    assert list(thin_indices(y, max_points=50)) == list(range(50))
    x, t = thin_line(np.arange(50.0), y, max_points=2000)
    assert np.array_equal(t, y) and np.array_equal(x, np.arange(50.0))


def test_invariant_a_long_series_keeps_its_spike_and_envelope_within_the_budget():
    rng = np.random.default_rng(3)
    n = 30001                                   # 30 s at 1 kHz
    y = np.sin(np.linspace(0.0, 20.0, n)) + 0.01 * rng.standard_normal(n)
    y[12345] = 40.0                             # one spike up, one down
    y[23456] = -40.0
    i = thin_indices(y, max_points=2000)
    assert 12345 in i and 23456 in i
    assert i.size <= 2000 and np.all(np.diff(i) > 0)          # in order, no repeats
    assert i[0] == 0 and i[-1] == n - 1
    assert y[i].max() == y.max() and y[i].min() == y.min()
    # the drawn envelope: every point lies between the lowest and the highest point kept within
    # two bucket lengths (n / 999 points) of it, so no excursion of the line is lost
    reach = 2 * -(-n // 999)
    for j in range(0, n, 7):
        near = y[i[(i >= j - reach) & (i <= j + reach)]]
        assert near.min() <= y[j] <= near.max()


def test_invariant_a_break_in_the_line_stays_a_break():
    y = np.linspace(0.0, 1.0, 5001)
    y[2000:2500] = np.nan                       # a gap (points not recorded)
    x, t = thin_line(np.arange(5001.0), y, max_points=200)
    gap = np.nonzero(np.isnan(t))[0]
    assert gap.size >= 1
    assert np.all((x[gap] >= 2000) & (x[gap] < 2500))
    # on each side of the gap the line reaches into it no further than the data do
    before, after = x[:gap[0]], x[gap[-1] + 1:]
    assert before.max() < 2000 and after.min() >= 2500
