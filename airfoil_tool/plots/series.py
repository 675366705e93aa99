"""Long series thinned to what a figure can show.

A 30 s flight recorded at 100 Hz is 3001 points per line, more than the few hundred pixel columns
of a panel; drawing every one costs path work and shows nothing more. :func:`thin_line` keeps the
first and last point and, in each of ``max_points // 2`` equal runs of the points between, the
lowest and the highest (in their order along the line), so the drawn envelope, every spike and
both ends stay where they were. NaN points (breaks in a line) are kept too, so no gap is bridged.
Pure numpy: no matplotlib import.
"""

from __future__ import annotations

import numpy as np

#: at most about this many points per drawn line (two per bucket, plus the ends and any NaN breaks)
MAX_LINE_POINTS = 2000


def thin_indices(y, max_points: int = MAX_LINE_POINTS) -> np.ndarray:
    """Sorted indices of the points of ``y`` to draw: every index when ``y`` has at most
    ``max_points`` points, else the first and the last, the index of the minimum and of the
    maximum of each of ``(max_points - 2) // 2`` equal-length buckets of the points between
    (NaN ignored), and the first NaN of every run of NaNs."""
    y = np.asarray(y, float)
    n = y.size
    if n <= max(int(max_points), 4):
        return np.arange(n)
    body = y[1:n - 1]
    nb = max(1, (int(max_points) - 2) // 2)
    size = -(-body.size // nb)                      # bucket length; the last bucket may be shorter
    nb = -(-body.size // size)
    pad = np.full(nb * size, np.nan)
    pad[:body.size] = body
    rows = pad.reshape(nb, size)
    finite = np.isfinite(rows)
    has = finite.any(axis=1)
    lo = np.where(finite, rows, np.inf).argmin(axis=1)
    hi = np.where(finite, rows, -np.inf).argmax(axis=1)
    start = np.arange(nb) * size + 1                # index in y of each bucket's first point
    keep = [np.array([0, n - 1]), (start + lo)[has], (start + hi)[has]]
    bad = ~np.isfinite(y)
    if bad.any():
        keep.append(np.nonzero(bad & ~np.concatenate([[False], bad[:-1]]))[0])
    return np.unique(np.concatenate(keep))


def thin_line(x, y, max_points: int = MAX_LINE_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` thinned to at most about ``max_points`` points by :func:`thin_indices` of ``y``
    (for a line drawn against a monotonic ``x``, such as time)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    i = thin_indices(y, max_points)
    return x[i], y[i]
