"""Section geometry of a lofted wing for fabrication: the lofted rings, their local chord
coordinates, surfaces at a chord fraction, the clearance of a point inside a section, and the
cylinders and boxes cut from (or added to) the part.

Frame (that of :mod:`airfoil_tool.loft`, millimetres): span +Y, leading edge towards -X, up +Z.
A section's *local* coordinates undo its pitch: ``x`` along the chord (leading edge at
``-c/4``), ``z`` normal to it (suction side +z), both in mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """One lofted ring: radius ``y_mm``, chord ``chord_mm``, pitch ``pitch_rad``, the ring in the
    frame ``xz`` (n, 2) and in local chord coordinates ``local`` (n, 2), TE-upper -> LE ->
    TE-lower (counter-clockwise)."""

    y_mm: float
    chord_mm: float
    pitch_rad: float
    xz: np.ndarray
    local: np.ndarray

    @property
    def r_m(self) -> float:
        return self.y_mm / 1000.0

    def surfaces(self):
        """(upper, lower) as (n, 2) arrays of local (x, z) from the leading to the trailing edge."""
        n = len(self.local)
        m = (n + 1) // 2
        return self.local[:m][::-1], self.local[m - 1:]

    def at_fraction(self, u: float):
        """Local (x, z_lower, z_upper) at chord fraction ``u`` (0 = LE, 1 = TE)."""
        up, lo = self.surfaces()
        x = (u - 0.25) * self.chord_mm
        zu = float(np.interp(x, *_sorted(up)))
        zl = float(np.interp(x, *_sorted(lo)))
        return x, zl, zu

    def to_frame(self, x, z):
        """Local (x, z) -> frame (X, Z) of this section (nose-up pitch about the quarter chord)."""
        c, s = math.cos(self.pitch_rad), math.sin(self.pitch_rad)
        x, z = np.asarray(x, float), np.asarray(z, float)
        return x * c + z * s, -x * s + z * c

    def normal(self) -> np.ndarray:
        """The section's unit normal (local +z) in the frame, (X, Y, Z)."""
        return np.array([math.sin(self.pitch_rad), 0.0, math.cos(self.pitch_rad)])


def _sorted(curve):
    o = np.argsort(curve[:, 0], kind="stable")
    return curve[o, 0], curve[o, 1]


def to_local(xz: np.ndarray, pitch_rad: float) -> np.ndarray:
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    X, Z = xz[:, 0], xz[:, 1]
    return np.column_stack([X * c - Z * s, X * s + Z * c])


def lofted_sections(mesh) -> list[Section]:
    """The straight-wing rings of a :class:`~airfoil_tool.loft.WingMesh` lofted in mm (the
    winglet's rings left out), from its ``info``."""
    ys = mesh.info["section_y"]
    nr = int(mesh.info["ring_points"])
    out = []
    for j, y in enumerate(ys):
        ring = mesh.vertices[j * nr:(j + 1) * nr]
        xz = ring[:, [0, 2]].copy()
        th = math.radians(mesh.info["section_pitch_deg"][j])
        out.append(Section(float(y), mesh.info["section_chord_m"][j] * 1000.0, th, xz, to_local(xz, th)))
    return out


def section_at(sections: list[Section], y_mm: float) -> Section:
    """The ring at radius ``y_mm``: the loft is linear between two rings, point by point."""
    ys = np.array([s.y_mm for s in sections])
    i = int(np.clip(np.searchsorted(ys, y_mm) - 1, 0, len(sections) - 2))
    a, b = sections[i], sections[i + 1]
    t = (y_mm - a.y_mm) / (b.y_mm - a.y_mm)
    xz = (1 - t) * a.xz + t * b.xz
    th = (1 - t) * a.pitch_rad + t * b.pitch_rad
    return Section(float(y_mm), (1 - t) * a.chord_mm + t * b.chord_mm, th, xz, to_local(xz, th))


def dense_sections(sections: list[Section], y0: float, y1: float, per_gap: int = 2) -> list[Section]:
    """The rings between ``y0`` and ``y1`` (mm), with ``per_gap`` interpolated rings in every gap,
    for checks that must hold along the whole span."""
    ys = sorted({y0, y1, *[s.y_mm for s in sections if y0 < s.y_mm < y1]})
    out = []
    for a, b in zip(ys, ys[1:]):
        for k in range(per_gap + 1):
            out.append(section_at(sections, a + (b - a) * k / (per_gap + 1)))
    out.append(section_at(sections, ys[-1]))
    return out


def clearance(xz: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Signed distance (mm) of ``points`` (k, 2) to the closed ring ``xz`` (n, 2): positive
    inside, negative outside (even-odd rule)."""
    a = xz
    b = np.roll(xz, -1, axis=0)
    p = np.asarray(points, float)[:, None, :]
    ab = (b - a)[None]
    t = np.clip(np.sum((p - a[None]) * ab, axis=2) / np.maximum(np.sum(ab * ab, axis=2), 1e-300), 0, 1)
    d = np.min(np.linalg.norm(p - (a[None] + t[..., None] * ab), axis=2), axis=1)
    y = p[..., 1]
    cond = (a[None, :, 1] > y) != (b[None, :, 1] > y)
    xint = a[None, :, 0] + (y - a[None, :, 1]) * (b[None, :, 0] - a[None, :, 0]) / np.where(
        b[None, :, 1] - a[None, :, 1] == 0, 1e-300, b[None, :, 1] - a[None, :, 1])
    inside = (np.sum(cond & (p[..., 0] < xint), axis=1) % 2) == 1
    return np.where(inside, d, -d)


# ------------------------------------------------------------------------ solids (trimesh)

def cylinder(p0, p1, radius: float, sections: int = 48):
    """A closed cylinder from ``p0`` to ``p1`` (mm) whose polygon *contains* the circle of
    ``radius`` (circumscribed: a rod of that radius fits)."""
    import trimesh

    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    r = radius / math.cos(math.pi / sections)
    return trimesh.creation.cylinder(radius=r, segment=np.stack([p0, p1]), sections=sections)


def oriented_box(center, axes, half):
    """A box centred at ``center`` with unit ``axes`` (3 x 3, rows) and half extents ``half``."""
    import trimesh

    T = np.eye(4)
    T[:3, :3] = np.asarray(axes, float).T
    T[:3, 3] = center
    return trimesh.creation.box(extents=2 * np.asarray(half, float), transform=T)


def slab(y0: float, y1: float, size: float):
    """A box spanning ``y0..y1`` (mm) and ``size`` around the span axis in x and z."""
    import trimesh

    T = np.eye(4)
    T[1, 3] = 0.5 * (y0 + y1)
    return trimesh.creation.box(extents=[size, y1 - y0, size], transform=T)
