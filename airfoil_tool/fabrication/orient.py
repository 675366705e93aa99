"""Placing a piece on the printer bed.

Print frame (millimetres): origin at the bed's front-left corner, +X along the bed's width, +Y
along its depth, +Z up from the bed. A piece printed ``"auto"`` stands on its wider end face
(the section with the larger chord, so every layer rests on a larger one below: the
trailing-edge overhang of a chord that grows along the span becomes a wall leaning inward),
``"root-down"`` on its root-side face, ``"flight"`` keeps the wing frame. It is then turned
about the vertical to the angle (1 deg steps, then 0.1 deg) at which its footprint (the convex
hull of every vertex seen from above) leaves the most room inside the bed less its margin, and
centred on the bed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Placement:
    """Where a piece goes: ``transform`` (4 x 4, wing frame mm -> print frame mm), the face it
    stands on (``stands_on``, ``stands_on_r_m``), the turn about the vertical ``turn_deg``, its
    ``footprint_mm`` (width, depth) and ``height_mm``, the room left (``slack_mm``: the smaller
    of the two, negative when it does not fit), ``fits``; ``overhang_area_mm2``: the area of
    faces facing down more than 45 deg from the vertical, off the bed."""

    transform: np.ndarray
    stands_on: str
    stands_on_r_m: float | None
    turn_deg: float
    footprint_mm: tuple
    height_mm: float
    slack_mm: float
    fits: bool
    overhang_area_mm2: float

    def to_dict(self) -> dict:
        return {"transform_wing_to_print": [[float(x) for x in row] for row in self.transform],
                "stands_on": self.stands_on, "stands_on_r_m": self.stands_on_r_m,
                "turn_deg": self.turn_deg, "footprint_mm": [float(x) for x in self.footprint_mm],
                "height_mm": self.height_mm, "slack_mm": self.slack_mm, "fits": self.fits,
                "overhang_area_mm2": self.overhang_area_mm2}


def _rot_z(deg: float) -> np.ndarray:
    a = math.radians(deg)
    R = np.eye(4)
    R[:2, :2] = [[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]
    return R


def stand_transform(mode: str, y0_mm: float, y1_mm: float, wide_at_y1: bool) -> tuple[np.ndarray, str, float | None]:
    """The rotation that stands a piece spanning ``y0..y1`` (mm) on a face: (4 x 4, face name,
    its radius in m)."""
    T = np.eye(4)
    if mode == "flight":
        return T, "flight frame", None
    down_at_y1 = mode == "auto" and wide_at_y1
    if down_at_y1:   # (x, y, z) -> (x, z, y1 - y): the outboard face on the bed
        T[:3, :3] = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]
        T[2, 3] = y1_mm
        return T, "outboard face", y1_mm / 1000
    T[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]   # (x, y, z) -> (x, -z, y - y0)
    T[2, 3] = -y0_mm
    return T, "inboard face", y0_mm / 1000


def _hull(xy: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull

    return xy[ConvexHull(xy).vertices]


def place(vertices_mm: np.ndarray, faces: np.ndarray, mode: str, y0_mm: float, y1_mm: float,
          wide_at_y1: bool, bed_mm: tuple, margin_mm: float) -> Placement:
    """The :class:`Placement` of one piece (vertices in the wing frame, mm)."""
    T0, face, face_r = stand_transform(mode, y0_mm, y1_mm, wide_at_y1)
    v = vertices_mm @ T0[:3, :3].T + T0[:3, 3]
    hull = _hull(v[:, :2])
    W, D = bed_mm[0] - 2 * margin_mm, bed_mm[1] - 2 * margin_mm

    def slack(deg):
        a = math.radians(deg)
        c, s = math.cos(a), math.sin(a)
        x = hull[:, 0] * c - hull[:, 1] * s
        y = hull[:, 0] * s + hull[:, 1] * c
        w, d = float(np.ptp(x)), float(np.ptp(y))
        return min(W - w, D - d), (w, d)

    if mode == "flight":
        best = 0.0
    else:
        coarse = np.arange(0.0, 180.0, 1.0)
        vals = [slack(a)[0] for a in coarse]
        b0 = float(coarse[int(np.argmax(vals))])
        fine = np.arange(b0 - 1.0, b0 + 1.0001, 0.1)
        best = float(fine[int(np.argmax([slack(a)[0] for a in fine]))]) % 180.0
    sl, (w, d) = slack(best)
    T = _rot_z(best) @ T0
    v = vertices_mm @ T[:3, :3].T + T[:3, 3]
    lo, hi = v.min(axis=0), v.max(axis=0)
    shift = np.array([bed_mm[0] / 2 - (lo[0] + hi[0]) / 2, bed_mm[1] / 2 - (lo[1] + hi[1]) / 2, -lo[2]])
    T[:3, 3] += shift
    v = v + shift
    height = float(hi[2] - lo[2])
    fits = sl >= 0 and height <= bed_mm[2] + 1e-9
    tri = v[faces]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    area2 = np.linalg.norm(nrm, axis=1)
    nz = nrm[:, 2] / np.maximum(area2, 1e-300)
    on_bed = tri[:, :, 2].max(axis=1) < 1e-3
    over = (nz < -math.sin(math.radians(45.0))) & ~on_bed
    return Placement(T, face, face_r, round(best, 3), (round(w, 3), round(d, 3)), round(height, 3),
                     round(float(min(sl, bed_mm[2] - height)), 3), bool(fits), round(float(0.5 * area2[over].sum()), 1))
