"""The features cut into (or added to) the lofted wing, each placed and checked against the
sections it passes through: the spar channel, the alignment pins of each joint, the root mount
(bolt holes or a tab) and the hollow shell's cavity. Lengths in mm (the loft's), options in m.

Every check that fails raises one :class:`~airfoil_tool.errors.InputError` naming the option
field and the station (radius in m) where it fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airfoil_tool.errors import InputError
from airfoil_tool.fabrication.geometry import (Section, clearance, cylinder, dense_sections, oriented_box,
                                               section_at)


def _pct(u: float) -> str:
    return f"{u * 100:g} %"


@dataclass(frozen=True)
class Spar:
    """The spar channel: axis parallel to Y through (x_mm, z_mm) of the frame, from ``y0_mm``
    (open, at the root face or the tab's end) to ``y1_mm`` (closed); ``hole_radius_mm`` =
    rod radius + clearance; ``margin_mm``: the least material left around the hole."""

    x_mm: float
    z_mm: float
    y0_mm: float
    y1_mm: float
    rod_diameter_mm: float
    hole_radius_mm: float
    margin_mm: float
    worst_r_m: float

    def solid(self):
        return cylinder([self.x_mm, self.y0_mm - 1.0, self.z_mm], [self.x_mm, self.y1_mm, self.z_mm],
                        self.hole_radius_mm)

    def rod(self, diameter_mm: float | None = None):
        """The rod itself (for checks): ``diameter_mm`` (default the rod's) along the channel."""
        d = self.rod_diameter_mm if diameter_mm is None else diameter_mm
        return cylinder([self.x_mm, self.y0_mm, self.z_mm], [self.x_mm, self.y1_mm - 0.05, self.z_mm], d / 2)

    def to_dict(self) -> dict:
        return {"axis_x_mm": self.x_mm, "axis_z_mm": self.z_mm, "from_r_m": self.y0_mm / 1000,
                "to_r_m": self.y1_mm / 1000, "rod_diameter_mm": self.rod_diameter_mm,
                "hole_diameter_mm": 2 * self.hole_radius_mm, "least_material_mm": self.margin_mm,
                "least_material_at_r_m": self.worst_r_m}


def place_spar(sections: list[Section], opts, y_start_mm: float) -> Spar | None:
    """The spar channel of ``opts`` (None when ``spar_diameter_m`` is None).

    Its chordwise position is ``spar_x_c`` of the root chord; across the thickness it sits where
    the least material left around it, over every section it passes (interpolated rings
    included), is largest. Refused (field ``spar_diameter_m``) when a section along it is too
    thin for the rod, its clearance and ``min_wall_m`` on every side.
    """
    if opts.spar_diameter_m is None:
        return None
    d = opts.spar_diameter_m * 1000.0
    rh = d / 2 + opts.spar_clearance_m * 1000.0
    need = rh + opts.min_wall_m * 1000.0
    y_root, y_tip = sections[0].y_mm, sections[-1].y_mm
    span = y_tip - y_root
    length = opts.spar_length_m * 1000.0 if opts.spar_length_m is not None else 0.8 * span
    y1 = y_root + length
    if y1 > y_tip - need:
        raise InputError(f"a {length:g} mm spar does not end inside the {span:g} mm span "
                         f"(r = {y_root / 1000:g}..{y_tip / 1000:g} m)", field="spar_length_m")
    root = sections[0]
    x, zl, zu = root.at_fraction(opts.spar_x_c)
    zs = np.linspace(zl, zu, 121)
    X, Z = root.to_frame(np.full_like(zs, x), zs)
    pts = np.column_stack([X, Z])
    along = dense_sections(sections, y_root, y1)
    cl = np.array([clearance(s.xz, pts) for s in along])       # (sections, candidates)
    worst = cl.min(axis=0)
    k = int(np.argmax(worst))
    j = int(np.argmin(cl[:, k]))
    if worst[k] < need:
        fits = 2 * (worst[k] - opts.spar_clearance_m * 1000.0 - opts.min_wall_m * 1000.0)
        raise InputError(
            f"a {d:g} mm spar at {_pct(opts.spar_x_c)} of the root chord (+{opts.spar_clearance_m * 1e3:g} mm "
            f"clearance, {opts.min_wall_m * 1e3:g} mm wall) does not fit at station r = {along[j].r_m:.3f} m: "
            f"a straight rod through the root there stays at most {worst[k]:.2f} mm inside the surface "
            f"(needs {need:.2f} mm); at most a {max(fits, 0):.1f} mm rod fits",
            field="spar_diameter_m")
    return Spar(float(X[k]), float(Z[k]), y_start_mm, y1, d, rh, float(worst[k] - rh), along[j].r_m)


@dataclass(frozen=True)
class Pin:
    """One alignment-pin hole across the joint at ``y_mm``: axis parallel to Y through (x_mm,
    z_mm), ``radius_mm`` (pin radius + clearance), ``depth_mm`` into each piece."""

    y_mm: float
    x_mm: float
    z_mm: float
    radius_mm: float
    depth_mm: float
    x_c: float

    def solid(self):
        return cylinder([self.x_mm, self.y_mm - self.depth_mm, self.z_mm],
                        [self.x_mm, self.y_mm + self.depth_mm, self.z_mm], self.radius_mm, sections=24)

    def to_dict(self) -> dict:
        return {"joint_r_m": self.y_mm / 1000, "x_mm": self.x_mm, "z_mm": self.z_mm, "chord_fraction": self.x_c,
                "hole_diameter_mm": 2 * self.radius_mm, "depth_each_side_mm": self.depth_mm}


def place_pins(sections: list[Section], opts, joints_mm, spar: Spar | None) -> list[Pin]:
    """The pin holes of every joint: on the joint section's camber line at each ``pin_x_c``.
    Refused (``pin_diameter_m``) where a section within the pin's depth is too thin, and
    (``pin_x_c``) where a pin hole comes closer than ``min_wall_m`` to the spar channel."""
    out = []
    r = opts.pin_diameter_m * 500.0 + opts.pin_clearance_m * 1000.0
    depth = opts.pin_depth_m * 1000.0
    wall = opts.min_wall_m * 1000.0
    for yj in joints_mm:
        s = section_at(sections, yj)
        for u in opts.pin_x_c:
            x, zl, zu = s.at_fraction(u)
            X, Z = s.to_frame(x, 0.5 * (zl + zu))
            p = np.array([[float(X), float(Z)]])
            worst, at = np.inf, s
            for q in dense_sections(sections, yj - depth, yj + depth, per_gap=1):
                c = float(clearance(q.xz, p)[0])
                if c < worst:
                    worst, at = c, q
            if worst < r + wall:
                raise InputError(
                    f"a {opts.pin_diameter_m * 1e3:g} mm pin at {_pct(u)} chord of the joint at r = {yj / 1000:.3f} m "
                    f"does not fit at station r = {at.r_m:.3f} m (section {zu - zl:.1f} mm thick at the joint); "
                    f"at most {max(2 * (worst - wall - opts.pin_clearance_m * 1000.0), 0):.1f} mm fits",
                    field="pin_diameter_m")
            if spar is not None and spar.y0_mm < yj < spar.y1_mm:
                gap = math.hypot(float(X) - spar.x_mm, float(Z) - spar.z_mm) - r - spar.hole_radius_mm
                if gap < wall:
                    raise InputError(f"the pin at {_pct(u)} chord of the joint at r = {yj / 1000:.3f} m is "
                                     f"{gap:.1f} mm from the spar channel (needs {wall:g} mm)", field="pin_x_c")
            out.append(Pin(float(yj), float(X), float(Z), r, depth, float(u)))
    return out


@dataclass(frozen=True)
class Mount:
    """The root mount: ``kind`` ("bolts" or "tab"), the solids to add (the tab) and to cut (the
    holes), and a JSON-ready description."""

    kind: str
    add: tuple
    cut: tuple
    info: dict
    y_min_mm: float


def place_mount(sections: list[Section], opts, spar: Spar | None) -> Mount | None:
    """Bolt holes through the wing root (normal to the root chord, on its camber line at each
    ``bolt_x_c``, ``bolt_inset_m`` from the root face), or a tab from the root face along -Y
    (``tab_length_m`` x ``tab_width_m`` x ``tab_thickness_m`` in the root chord plane, centred on
    the camber line at ``tab_x_c``) with two bolt holes along its centre line."""
    if opts.mount == "none":
        return None
    root = sections[0]
    rb = opts.bolt_diameter_m * 500.0
    wall = opts.min_wall_m * 1000.0
    n = root.normal()
    ch = root.chord_mm
    if opts.mount == "bolts":
        yb = root.y_mm + opts.bolt_inset_m * 1000.0
        s = section_at(sections, yb)
        cuts, holes = [], []
        for u in opts.bolt_x_c:
            x, zl, zu = s.at_fraction(u)
            X, Z = s.to_frame(x, 0.5 * (zl + zu))
            if spar is not None:
                gap = math.hypot(float(X) - spar.x_mm, float(Z) - spar.z_mm) - rb - spar.hole_radius_mm
                if gap < wall:
                    raise InputError(f"the bolt hole at {_pct(u)} chord, r = {yb / 1000:.3f} m, is {gap:.1f} mm "
                                     f"from the spar channel (needs {wall:g} mm)", field="bolt_x_c")
            if not (opts.bolt_inset_m * 1000.0 >= rb + wall):
                raise InputError(f"a {opts.bolt_inset_m * 1e3:g} mm inset leaves less than {wall:g} mm "
                                 "between the bolt hole and the root face", field="bolt_inset_m")
            c = np.array([float(X), yb, float(Z)])
            cuts.append(cylinder(c - 0.6 * ch * n, c + 0.6 * ch * n, rb, sections=24))
            holes.append({"chord_fraction": u, "r_m": yb / 1000, "center_mm": c.tolist()})
        return Mount("bolts", (), tuple(cuts), {"kind": "bolts", "bolt_diameter_mm": 2 * rb,
                                                "axis": n.tolist(), "holes": holes}, root.y_mm)
    # tab
    L = opts.tab_length_m * 1000.0
    W = opts.tab_width_m * 1000.0
    T = opts.tab_thickness_m * 1000.0
    u0 = opts.tab_x_c
    x, zl, zu = root.at_fraction(u0)
    zc = 0.5 * (zl + zu)
    corners_local = [(x + sx * W / 2, zc + sz * T / 2) for sx in (-1, 1) for sz in (-1, 1)]
    X, Z = root.to_frame(np.array([p[0] for p in corners_local]), np.array([p[1] for p in corners_local]))
    cl = clearance(root.xz, np.column_stack([X, Z]))
    if np.any(cl < 0.5 * opts.nozzle_m * 1000.0):
        x1, zl1, zu1 = root.at_fraction(min(0.9, u0 + W / 2 / ch))
        x2, zl2, zu2 = root.at_fraction(max(0.02, u0 - W / 2 / ch))
        thin = min(zu1 - zl1, zu2 - zl2, zu - zl)
        raise InputError(f"a {W:g} x {T:g} mm tab at {_pct(u0)} chord does not fit inside the root section at "
                         f"r = {root.r_m:.3f} m (it is {thin:.1f} mm thick at the tab's edge)",
                         field="tab_thickness_m")
    if spar is not None:
        sx, sz = spar.x_mm, spar.z_mm
        lx = sx * math.cos(root.pitch_rad) - sz * math.sin(root.pitch_rad)
        if abs(lx - x) < W / 2 + spar.hole_radius_mm:
            raise InputError(f"the tab at {_pct(u0)} chord covers the spar channel's entry at {_pct(opts.spar_x_c)}; "
                             "move the tab (tab_x_c) or the spar (spar_x_c)", field="tab_x_c")
    if L < 2 * (2 * rb + wall):
        raise InputError(f"a {L:g} mm tab has no room for two {2 * rb:g} mm bolt holes", field="tab_length_m")
    if W < 2 * rb + 2 * wall:
        raise InputError(f"a {W:g} mm wide tab has no room for a {2 * rb:g} mm bolt hole", field="tab_width_m")
    cX, cZ = root.to_frame(x, zc)
    e_c = np.array([math.cos(root.pitch_rad), 0.0, -math.sin(root.pitch_rad)])
    overlap = 2.0
    center = np.array([float(cX), root.y_mm - (L - overlap) / 2, float(cZ)])
    box = oriented_box(center, [e_c, [0.0, 1.0, 0.0], n], [W / 2, (L + overlap) / 2, T / 2])
    inset = max(opts.bolt_inset_m * 1000.0, rb + wall)
    cuts, holes = [], []
    for yb in (root.y_mm - L + inset, root.y_mm - inset):
        c = np.array([float(cX), yb, float(cZ)])
        cuts.append(cylinder(c - 2 * T * n, c + 2 * T * n, rb, sections=24))
        holes.append({"r_m": yb / 1000, "center_mm": c.tolist()})
    return Mount("tab", (box,), tuple(cuts), {"kind": "tab", "length_mm": L, "width_mm": W, "thickness_mm": T,
                                              "chord_fraction": u0, "bolt_diameter_mm": 2 * rb,
                                              "axis": n.tolist(), "holes": holes}, root.y_mm - L)


def cavity_ring(s: Section, wall_mm: float, gap_mm: float, n: int = 40,
                limit: tuple | None = None) -> np.ndarray | None:
    """The inside of the shell at section ``s`` in local chord coordinates ((2n, 2),
    counter-clockwise; point k of the upper half and point 2n-1-k of the lower half share their
    x): each surface offset inward by ``wall_mm`` along its normal, kept over the longest chordwise run where at least ``gap_mm`` is left between them; None if
    there is none."""
    up, lo = s.surfaces()
    x0, x1 = float(lo[0, 0]), float(max(up[-1, 0], lo[-1, 0]))
    xs = np.linspace(x0, x1, 600)
    ou, ol = np.argsort(up[:, 0]), np.argsort(lo[:, 0])
    yu = np.interp(xs, up[ou, 0], up[ou, 1])
    yl = np.interp(xs, lo[ol, 0], lo[ol, 1])
    iu = _offset(xs, yu, -wall_mm)
    il = _offset(xs, yl, wall_mm)
    ok = (iu - il >= gap_mm) & (xs >= x0 + wall_mm) & (xs <= x1 - wall_mm)
    if limit is not None:
        ok &= (xs >= limit[0]) & (xs <= limit[1])
    best, cur, start, bs = 0, 0, 0, 0
    for i, v in enumerate(ok):           # the longest run of chordwise positions with room
        cur = cur + 1 if v else 0
        if cur == 1:
            start = i
        if cur > best:
            best, bs = cur, start
    if best < 4:
        return None
    a, b = xs[bs], xs[bs + best - 1]
    t = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    xx = a + (b - a) * t
    zu = np.interp(xx, xs, iu)
    zl = np.interp(xx, xs, il)
    return np.concatenate([np.column_stack([xx[::-1], zu[::-1]]), np.column_stack([xx, zl])])


def _offset(xs: np.ndarray, ys: np.ndarray, d: float) -> np.ndarray:
    """The curve ``y(x)`` moved by ``d`` along its normal (``d < 0``: downward), as a function of
    the same ``xs``: the offset points ``(x - d s, y + d) / sqrt(1 + s^2)``-style, resampled."""
    s = np.gradient(ys, xs)
    k = 1.0 / np.sqrt(1.0 + s * s)
    xo = xs - d * s * k
    yo = ys + d * k
    o = np.argsort(xo, kind="stable")
    return np.interp(xs, xo[o], yo[o])


def _squeeze(loc: np.ndarray, f: float) -> np.ndarray:
    """A cavity ring squeezed across its thickness to the fraction ``f`` about its mid-line."""
    n = len(loc) // 2
    up, lo = loc[:n], loc[n:][::-1]          # the same x, point by point
    mid = 0.5 * (up[:, 1] + lo[:, 1])
    out = loc.copy()
    out[:n, 1] = mid + f * (up[:, 1] - mid)
    out[n:, 1] = (mid + f * (lo[:, 1] - mid))[::-1]
    return out


def cavity(sections: list[Section], y0_mm: float, y1_mm: float, wall_mm: float, gap_mm: float,
           up_toward_y1: bool = True, max_overhang_deg: float = 40.0):
    """The closed cavity mesh of a hollow shell between ``y0_mm`` and ``y1_mm`` (trimesh), or an
    InputError (field ``wall_m``) naming the first section too thin to be hollowed.

    The cavity must print without support inside it (none could be taken out): seen in print
    order (up the span when ``up_toward_y1``, else down it), a lower ring's chordwise extent may
    reach past the ring above it by at most ``tan(max_overhang_deg)`` times their distance, so
    where the wing grows fast towards the bed (the chord of the inboard piece standing on its
    wide face) the wall there is left thicker instead. Both ends close as a wedge: over 0.75 x
    the cavity's largest thickness its rings are squeezed across the thickness to ``gap_mm``
    (a ceiling about 34 deg from the vertical)."""
    import trimesh

    from airfoil_tool.loft import loft_rings

    along = dense_sections(sections, y0_mm, y1_mm, per_gap=3)
    locs = []
    for s in along:
        loc = cavity_ring(s, wall_mm, gap_mm)
        if loc is None:
            x, zl, zu = s.at_fraction(0.3)
            raise InputError(f"a {wall_mm:g} mm wall leaves no cavity at station r = {s.r_m:.3f} m "
                             f"(section {zu - zl:.1f} mm thick at 30 % chord)", field="wall_m")
        locs.append(loc)
    thick = max(float(np.max(loc[: len(loc) // 2, 1] - loc[len(loc) // 2:][::-1, 1])) for loc in locs)
    taper = min(0.75 * thick, 0.45 * (y1_mm - y0_mm))
    f_min = min(1.0, gap_mm / thick)
    ys = sorted({*[s.y_mm for s in along],
                 *[y0_mm + taper * k / 4 for k in range(1, 5)], *[y1_mm - taper * k / 4 for k in range(1, 5)]})
    order = ys[::-1] if up_toward_y1 else ys          # from the top of the print down
    slope = math.tan(math.radians(max_overhang_deg))
    rings: dict[float, np.ndarray] = {}
    prev = None
    for y in order:
        s = section_at(sections, y)
        limit = None if prev is None else (prev[0] - slope * abs(y - prev[2]), prev[1] + slope * abs(y - prev[2]))
        loc = cavity_ring(s, wall_mm, gap_mm, limit=limit)
        if loc is None:
            raise InputError(f"a {wall_mm:g} mm wall leaves no cavity at station r = {s.r_m:.3f} m", field="wall_m")
        prev = (float(loc[:, 0].min()), float(loc[:, 0].max()), y)
        d = min(y - y0_mm, y1_mm - y)
        if d < taper:
            loc = _squeeze(loc, f_min + (1 - f_min) * d / taper)
        X, Z = s.to_frame(loc[:, 0], loc[:, 1])
        rings[y] = np.column_stack([X, np.full(len(X), y), Z])
    V, F, _, _ = loft_rings([rings[y] for y in ys])
    tm = trimesh.Trimesh(V, F, process=False)
    if tm.volume < 0:
        tm.invert()
    return tm
