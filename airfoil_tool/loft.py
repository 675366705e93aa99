"""Loft a wing table into a closed triangle mesh (STL / OBJ / PLY / GLB).

Frame (right-handed, the spin axis is +Z, up = thrust): the wing lies along +Y (radius r),
its chord along X with the leading edge towards -X, i.e. the direction of motion of a wing
at +Y on a vehicle spinning counter-clockwise seen from above (omega along +Z). At each
station the foil (unit chord, Selig order) is

1. resampled to a common point count: each surface (TE->LE upper, LE->TE lower) gets ``m``
   points at cosine-spaced fractions of its arc length, so point k of every section is the
   same place on the outline (and the LE is the same index), which makes blending two foils a
   point-wise linear interpolation (the "arc" blend of XFOIL ``INTE``);
2. scaled by the chord, its quarter chord put on the span axis (x from -c/4 to 3c/4);
3. rotated nose-up by the pitch about the quarter chord;
4. placed at Y = r.

Between two stations with different foils, ``blend_sections`` intermediate sections blend the
shapes linearly (with linearly interpolated chord and pitch) instead of jumping. A blunt
trailing edge is closed by the side-wall strip between the last and first outline points
(the outline is a closed ring); a sharp one shares one TE vertex. The root and tip caps are
ear-clipped polygons (no centroid fan, which folds on cambered sections such as S1223), every
cap triangle is checked to face outward along -Y / +Y.

A minimum trailing-edge thickness ``te_min_m`` (for printing) thickens every section near its
trailing edge by :func:`thicken_te`, which keeps the camber line. An optional winglet continues a
section through a quarter-circle bend up to ``winglet_m`` above the chord plane (+Z), its cap
faces +Z; the bend starts inboard of the tip so that the whole wing, winglet included, stays
inside ``r <= r_tip`` (the wing is cut there by a section interpolated between the stations).
``mirror=True`` gives the wing of the opposite spin direction (x -> -x: the leading edge towards
+X, for a vehicle spinning clockwise seen from above). ``rotor=True`` puts ``n_wings`` copies
around the Z axis (one file, separate bodies).

Files: STL (own binary writer, units in the header), OBJ/PLY (trimesh) in the mesh's units, 3MF
(own writer, millimetres, named objects) and GLB in metres (glTF lengths are metres).
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from airfoil_tool.errors import InputError

UNITS = {"mm": 1000.0, "m": 1.0}
MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".3mf")
MIN_TE_GAP = 5e-4  # chords: TE thickness given to a sharp foil lofted beside a blunt one
#: exponent of the trailing-edge thickening rule (:func:`thicken_te`)
TE_RULE_POWER = 4.0
#: chord fractions over which the thickening rule fades in (none ahead of the first)
TE_RULE_FADE = (0.3, 0.5)


# ---------------------------------------------------------------------------------------------
# section shapes
# ---------------------------------------------------------------------------------------------

def section_outline(coords: np.ndarray, m: int = 61) -> np.ndarray:
    """Resample a Selig-order outline (any chord/position) to ``2m - 1`` points.

    The outline is first brought to unit chord (LE = the point of minimum x after aligning the
    LE->TE-midpoint line with +x; LE (0, 0), TE midpoint (1, 0)). Then each surface is
    resampled at cosine-spaced fractions of its own arc length (``m`` points each, the LE shared).
    Returns ``(2m - 1, 2)``: TE upper -> LE -> TE lower.
    """
    xy = np.asarray(coords, dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 5:
        raise InputError("a foil outline needs at least 5 (x, y) points", field="coords")
    te = 0.5 * (xy[0] + xy[-1])
    d = np.hypot(*(xy - te).T)
    ile = int(np.argmax(d))
    le = xy[ile]
    v = te - le
    chord = float(np.hypot(*v))
    if chord <= 0:
        raise InputError("degenerate foil outline (zero chord)", field="coords")
    ang = math.atan2(v[1], v[0])
    ca, sa = math.cos(-ang), math.sin(-ang)
    p = (xy - le) / chord
    p = np.column_stack([p[:, 0] * ca - p[:, 1] * sa, p[:, 0] * sa + p[:, 1] * ca])
    ile = int(np.argmin(p[:, 0] + 1e-9 * np.abs(np.arange(len(p)) - ile)))
    up = p[: ile + 1]
    lo = p[ile:]
    u = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, m)))
    up_s = _resample(up[::-1], u)[::-1]   # LE->TE arc fractions, back to TE->LE
    lo_s = _resample(lo, u)
    return np.concatenate([up_s, lo_s[1:]])


def _resample(curve: np.ndarray, u: np.ndarray) -> np.ndarray:
    seg = np.hypot(*np.diff(curve, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    keep = np.concatenate([[True], seg > 0])
    s, c = s[keep], curve[keep]
    if s[-1] <= 0:
        raise InputError("degenerate foil surface", field="coords")
    t = u * s[-1]
    return np.column_stack([np.interp(t, s, c[:, 0]), np.interp(t, s, c[:, 1])])


def thicken_te(shape: np.ndarray, t_min_c: float) -> np.ndarray:
    """Thicken a unit-chord section (:func:`section_outline` order) so that it is at least
    ``t_min_c`` chords thick everywhere aft of mid-chord, keeping its camber line.

    At each chordwise position x the thickness ``t(x) = y_u(x) - y_l(x)`` and the camber
    ``y_c(x) = (y_u + y_l) / 2`` are taken between the two surfaces (each point's own x, the
    other surface interpolated there). The new thickness is the smooth maximum

        t'(x) = t + w(x) [ (t^p + t_min^p)^(1/p) - t ],   p = ``TE_RULE_POWER`` (4),

    with ``w`` a smoothstep from 0 at x = 0.3 to 1 at x = 0.5 (``TE_RULE_FADE``; ahead of it,
    where real sections are many times ``t_min`` thick, nothing moves). Each point keeps its x
    and moves to ``y_c(x) +- t'(x) / 2``: the camber line is unchanged, the trailing-edge gap
    becomes ``(gap^p + t_min^p)^(1/p) >= t_min`` and a section already thicker than ``t_min``
    moves by less than ``t (t_min / t)^p / p`` (0.8 mm on a 10 mm thick part: under 4e-5 mm).
    The same rule (with ``MIN_TE_GAP``) opens a sharp foil lofted beside a blunt one.
    """
    s = np.asarray(shape, dtype=float)
    tm = float(t_min_c)
    if not tm > 0:
        return s.copy()
    n = len(s)
    m = (n + 1) // 2
    up, lo = s[:m], s[m - 1:]
    ou, ol = np.argsort(up[:, 0], kind="stable"), np.argsort(lo[:, 0], kind="stable")

    def other(x, surf, order):
        return np.interp(x, surf[order, 0], surf[order, 1])

    p = TE_RULE_POWER
    a, b = TE_RULE_FADE
    out = s.copy()
    for idx, own, oth, oo, sign in ((np.arange(m), up, lo, ol, 1.0),
                                    (np.arange(m - 1, n), lo, up, ou, -1.0)):
        x, y = own[:, 0], own[:, 1]
        y2 = other(x, oth, oo)
        t = sign * (y - y2)
        yc = 0.5 * (y + y2)
        u = np.clip((x - a) / (b - a), 0.0, 1.0)
        w = u * u * (3.0 - 2.0 * u)
        tp = np.abs(t) ** p
        t_new = t + w * ((tp + tm ** p) ** (1.0 / p) - t)
        moved = w > 0                      # ahead of the fade-in every point stays exactly put
        out[idx[moved], 1] = (yc + sign * 0.5 * t_new)[moved]
    return out


def polygon_area(xy: np.ndarray) -> float:
    """Signed shoelace area of a closed ring (positive counter-clockwise)."""
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def triangulate_polygon(xy: np.ndarray) -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon ``(n, 2)``; ``(n - 2, 3)`` vertex indices,
    each triangle oriented like the ring (counter-clockwise for a counter-clockwise ring).

    An ear is a strictly convex vertex whose triangle holds no other vertex; among the valid
    ears the one with the largest smallest angle is cut first (avoids slivers).
    """
    pts = np.asarray(xy, dtype=float)
    n = len(pts)
    if n < 3:
        raise InputError("a polygon needs at least 3 points", field="xy")
    ccw = polygon_area(pts) > 0
    idx = list(range(n)) if ccw else list(range(n - 1, -1, -1))
    scale = float(np.ptp(pts, axis=0).max()) or 1.0
    eps = 1e-14 * scale * scale
    tris: list[tuple[int, int, int]] = []
    while len(idx) > 3:
        ia = np.asarray(idx)
        P = pts[ia]
        A = np.roll(P, 1, axis=0)
        C = np.roll(P, -1, axis=0)
        e1 = P - A
        e2 = C - P
        cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        convex = cross > eps
        reflex = ~convex
        cand = np.nonzero(convex)[0]
        Rp = P[reflex]
        ok = np.ones(cand.size, dtype=bool)
        if Rp.size:
            # point-in-triangle for every (candidate, reflex vertex) pair, vectorized
            a, b, c = A[cand][:, None, :], P[cand][:, None, :], C[cand][:, None, :]
            q = Rp[None, :, :]

            def side(u, v, w):
                return (v[..., 0] - u[..., 0]) * (w[..., 1] - u[..., 1]) - \
                       (v[..., 1] - u[..., 1]) * (w[..., 0] - u[..., 0])

            s1, s2, s3 = side(a, b, q), side(b, c, q), side(c, a, q)
            inside = (s1 >= -eps) & (s2 >= -eps) & (s3 >= -eps)
            # a reflex vertex that is a corner of the candidate triangle does not count
            ridx = np.nonzero(reflex)[0]
            m = len(ia)
            corner = (ridx[None, :] == ((cand - 1) % m)[:, None]) | (ridx[None, :] == ((cand + 1) % m)[:, None])
            ok = ~np.any(inside & ~corner, axis=1)
        good = cand[ok]
        if good.size == 0:  # only degenerate ears left (collinear runs): take the best one
            k = int(np.argmax(cross))
        else:
            # quality: smallest angle of the ear triangle
            ga, gb, gc = A[good], P[good], C[good]
            ang = np.minimum.reduce([_angle(ga, gb, gc), _angle(gb, gc, ga), _angle(gc, ga, gb)])
            k = int(good[int(np.argmax(ang))])
        m = len(idx)
        tris.append((idx[(k - 1) % m], idx[k], idx[(k + 1) % m]))
        del idx[k]
    tris.append((idx[0], idx[1], idx[2]))
    out = np.asarray(tris, dtype=np.int64)
    return out if ccw else out[:, ::-1].copy()  # same orientation as the ring


def _angle(a, b, c):
    u, v = b - a, c - a
    cos = np.sum(u * v, axis=1) / np.maximum(np.hypot(*u.T) * np.hypot(*v.T), 1e-300)
    return np.arccos(np.clip(cos, -1.0, 1.0))


# ---------------------------------------------------------------------------------------------
# the mesh
# ---------------------------------------------------------------------------------------------

@dataclass
class WingMesh:
    """A closed triangle mesh: ``vertices`` (V, 3) float in ``units``, ``faces`` (F, 3) int
    (counter-clockwise seen from outside). ``cap_faces``: face indices of the end caps with
    the outward unit normal each must have."""

    vertices: np.ndarray
    faces: np.ndarray
    units: str = "mm"
    cap_faces: list = field(default_factory=list)   # [(face_index_array, normal(3,))]
    info: dict = field(default_factory=dict)

    def to_trimesh(self):
        import trimesh

        return trimesh.Trimesh(vertices=self.vertices, faces=self.faces, process=False)

    def face_normals(self) -> np.ndarray:
        v = self.vertices[self.faces]
        n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
        return n / np.maximum(np.linalg.norm(n, axis=1), 1e-300)[:, None]

    def volume(self) -> float:
        v = self.vertices[self.faces]
        return float(np.sum(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2]))) / 6.0)

    def folded_cap_faces(self, tol_deg: float = 1.0) -> int:
        """Number of cap triangles whose normal is not the cap's outward normal (within tol)."""
        nrm = self.face_normals()
        bad = 0
        for fi, want in self.cap_faces:
            cos = nrm[fi] @ np.asarray(want, dtype=float)
            bad += int(np.sum(cos < math.cos(math.radians(tol_deg))))
        return bad


def _frame_points(sec2d: np.ndarray, chord: float, pitch_rad: float) -> np.ndarray:
    """Section outline (unit chord) -> (x, z) in the wing frame: quarter chord at 0, LE to -x,
    nose-up pitch (LE up)."""
    x = (sec2d[:, 0] - 0.25) * chord
    z = sec2d[:, 1] * chord
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    # nose-up: the LE (x < 0) goes up: x' = x c + z s, z' = -x s + z c
    return np.column_stack([x * c + z * s, -x * s + z * c])


def loft_sections(r_m: Sequence[float], chord_m: Sequence[float], pitch_deg: Sequence[float],
                  foils: Sequence[str], *, foil_coords: Callable[[str], np.ndarray] | None = None,
                  points_per_side: int = 61, blend_sections: int = 8, winglet_m: float | None = None,
                  winglet_sections: int = 10, units: str = "mm", rotor: bool = False,
                  n_wings: int = 4, te_min_m: float | None = None, mirror: bool = False) -> WingMesh:
    """Loft the stations into a closed mesh (see the module docstring).

    r_m, chord_m, pitch_deg, foils: per station (sorted by r, at least 2 stations).
    foil_coords: ``id -> (N, 2) coords`` (default: :func:`default_foil_coords`, the foil-id
        rule). points_per_side: outline points per surface (the ring has ``2m - 1`` points,
        ``2m - 2`` for a sharp TE). blend_sections: intermediate sections across a foil change.
        winglet_m: winglet height above the chord plane (m); the bend starts inboard so that the
        wing ends at the last station's radius. units: "mm" or "m" (any case).
        rotor: ``n_wings`` copies around +Z. te_min_m: minimum trailing-edge thickness (m),
        :func:`thicken_te` on every section. mirror: the wing of the opposite spin direction.

    ``info`` holds ``sections``, ``ring_points``, ``sharp_te``, ``te_min_m``, ``section_y``
    (the radius of every lofted section, in ``units``), ``section_chord_m``,
    ``section_pitch_deg``, ``mirror`` and ``winglet`` (``bend_start_m``, ``bend_radius_m``,
    ``bend_angle_deg``, ``path_m``, ``height_m``) or None.

    Every argument is checked before any foil is read; errors name the parameter (``field``).
    """
    units = str(units).strip().lower()
    if units not in UNITS:
        raise InputError(f"units must be mm or m, not '{units}'", field="units")
    r = np.asarray(r_m, dtype=float)
    c = np.asarray(chord_m, dtype=float)
    th = np.radians(np.asarray(pitch_deg, dtype=float))
    foils = [str(f) for f in foils]
    if r.size < 2:
        raise InputError("a loft needs at least 2 stations", field="r_m")
    if not (len(c) == len(th) == len(foils) == r.size):
        raise InputError("stations, chords, pitches and foils differ in length", field="r_m")
    if np.any(np.diff(r) <= 0):
        raise InputError("station radii must be strictly increasing", field="r_m")
    if np.any(~(c > 0)):
        raise InputError("chord must be > 0 at every station", field="chord_m")
    if winglet_m is not None and not (winglet_m > 0):
        raise InputError(f"winglet height {winglet_m} m must be > 0", field="winglet_m")
    if te_min_m is not None and not (math.isfinite(te_min_m) and te_min_m > 0):
        raise InputError(f"minimum trailing-edge thickness {te_min_m} m must be > 0", field="te_min_m")
    if te_min_m is not None and np.any(te_min_m > 0.2 * c):
        i = int(np.argmax(te_min_m > 0.2 * c))
        raise InputError(f"a {te_min_m * 1e3:g} mm trailing edge is more than 20 % of the "
                         f"{c[i] * 1e3:g} mm chord at station r = {r[i]:g} m", field="te_min_m")
    m = int(points_per_side)
    if m < 8:
        raise InputError("points_per_side must be >= 8", field="points_per_side")
    if rotor and int(n_wings) < 1:
        raise InputError(f"need at least 1 wing, got {n_wings}", field="n_wings")
    get = foil_coords or default_foil_coords
    shapes: dict[str, np.ndarray] = {}
    for f in dict.fromkeys(foils):
        shapes[f] = section_outline(get(f), m)

    # sharp or blunt trailing edge, decided for the whole loft: if any foil is blunt (or a
    # minimum TE thickness is asked for), a sharp one is opened to MIN_TE_GAP chords so that
    # every ring has the same points
    gaps = {f: float(np.hypot(*(s[0] - s[-1]))) for f, s in shapes.items()}
    sharp = max(gaps.values()) < 1e-9 and te_min_m is None
    if not sharp:
        for f, g in gaps.items():
            if g < MIN_TE_GAP:
                shapes[f] = thicken_te(shapes[f], MIN_TE_GAP)

    # the list of sections: (y, chord, pitch, shape)
    secs: list[tuple[float, float, float, np.ndarray]] = []
    for i in range(r.size):
        secs.append((r[i], c[i], th[i], shapes[foils[i]]))
        if i + 1 < r.size and foils[i] != foils[i + 1] and blend_sections > 0:
            a, b = shapes[foils[i]], shapes[foils[i + 1]]
            for k in range(1, blend_sections + 1):
                t = k / (blend_sections + 1)
                secs.append((r[i] + t * (r[i + 1] - r[i]), c[i] + t * (c[i + 1] - c[i]),
                             th[i] + t * (th[i + 1] - th[i]), (1 - t) * a + t * b))

    def ring(shape2d):
        return shape2d[:-1] if sharp else shape2d

    def finish(sec):
        y, ch, pt, shp = sec
        return (y, ch, pt, thicken_te(shp, te_min_m / ch)) if te_min_m else sec

    winglet_info = None
    wing_rings: list[np.ndarray] = []
    tip_normal = np.array([0.0, 1.0, 0.0])
    if winglet_m:
        # find the radius where the bend starts so that the winglet's outermost point is r_tip
        r_tip = float(r[-1])
        y_base = r_tip
        for _ in range(12):
            base = finish(_section_at(secs, y_base))
            wl = _winglet(base, ring(base[3]), float(winglet_m), winglet_sections)
            over = float(max(np.max(p[:, 1]) for p in wl[0])) - r_tip
            if abs(over) <= 1e-12 * r_tip:
                break
            y_base -= over
            if y_base <= float(r[0]) + 1e-9:
                raise InputError(f"a {winglet_m:g} m winglet needs a bend of {wl[2]['bend_radius_m']:.3g} m, "
                                 f"more than the {r_tip - float(r[0]):.3g} m span", field="winglet_m")
        secs = [s_ for s_ in secs if s_[0] < y_base - 1e-12] + [_section_at(secs, y_base)]
        wing_rings, tip_normal, winglet_info = wl
        winglet_info = dict(winglet_info, bend_start_m=y_base)
    secs = [finish(s_) for s_ in secs]

    # 3-D rings: (x, y, z) for each section, plus the outward normal directions of the caps
    rings = []
    for y, ch, pt, shp in secs:
        xz = _frame_points(ring(shp), ch, pt)
        rings.append(np.column_stack([xz[:, 0], np.full(len(xz), y), xz[:, 1]]))
    rings += wing_rings

    V, faces, nf_side, nf_root = loft_rings(rings, ring(secs[0][3]), ring(secs[-1][3]))
    V = V * UNITS[units]
    ns = len(rings)
    nr = len(rings[0])
    caps = [(np.arange(nf_side, nf_side + nf_root), np.array([0.0, -1.0, 0.0])),
            (np.arange(nf_side + nf_root, len(faces)), tip_normal)]
    mesh = WingMesh(V, faces, units, caps, {
        "sections": ns, "ring_points": nr, "sharp_te": bool(sharp), "winglet_m": winglet_m,
        "te_min_m": te_min_m, "foils": list(shapes), "blend_sections": int(blend_sections),
        "section_y": [float(s_[0]) * UNITS[units] for s_ in secs],
        "section_chord_m": [float(s_[1]) for s_ in secs],
        "section_pitch_deg": [math.degrees(s_[2]) for s_ in secs],
        "mirror": bool(mirror), "winglet": winglet_info})
    if mesh.volume() < 0:  # pitch/ring conventions guarantee this does not happen; stay safe
        mesh.faces = mesh.faces[:, ::-1].copy()
    if mirror:
        mesh = mirrored(mesh)
    if rotor:
        B = int(n_wings)
        vs, fs, cp = [], [], []
        for q in range(B):
            psi = 2 * math.pi * q / B
            R = np.array([[math.cos(psi), -math.sin(psi), 0.0], [math.sin(psi), math.cos(psi), 0.0],
                          [0.0, 0.0, 1.0]])
            vs.append(mesh.vertices @ R.T)
            fs.append(mesh.faces + q * len(mesh.vertices))
            for fi, nn in mesh.cap_faces:
                cp.append((fi + q * len(mesh.faces), R @ nn))
        mesh = WingMesh(np.concatenate(vs), np.concatenate(fs), units, cp, dict(mesh.info, rotor=B))
    return mesh


def loft_rings(rings: Sequence[np.ndarray], root_2d: np.ndarray | None = None,
               tip_2d: np.ndarray | None = None):
    """Close a list of 3-D rings ``(nr, 3)`` (same point count, each running counter-clockwise
    in its section plane seen from -Y, i.e. like :func:`section_outline`) into one triangle
    mesh: side walls between consecutive rings, ear-clipped end caps (outward: root along -Y,
    tip along the last ring's direction). ``root_2d`` / ``tip_2d``: the caps' 2-D outlines
    (default: the rings' (x, z)). Returns (vertices, faces, side face count, root face count)."""
    nr = len(rings[0])
    ns = len(rings)
    V = np.concatenate(rings)
    j = np.arange(ns - 1)[:, None]
    k = np.arange(nr)[None, :]
    a0 = j * nr + k
    a1 = j * nr + (k + 1) % nr
    b0 = a0 + nr
    b1 = a1 + nr
    # the 2-D ring runs counter-clockwise in (x, z), whose normal is -Y: walls (a0, b0, b1), (a0, b1, a1)
    side = np.concatenate([np.stack([a0, b0, b1], -1).reshape(-1, 3),
                           np.stack([a0, b1, a1], -1).reshape(-1, 3)])
    r2 = rings[0][:, [0, 2]] if root_2d is None else root_2d
    t2 = rings[-1][:, [0, 2]] if tip_2d is None else tip_2d
    tri_root = triangulate_polygon(r2)  # CCW in (x, z) -> normal -Y: outward at the root
    tri_tip = triangulate_polygon(t2)[:, ::-1] + (ns - 1) * nr
    faces = np.concatenate([side, tri_root, tri_tip]).astype(np.int64)
    return V, faces, len(side), len(tri_root)


def mirrored(mesh: WingMesh) -> WingMesh:
    """The mirror image x -> -x (the wing of the opposite spin direction), still outward-wound."""
    v = mesh.vertices.copy()
    v[:, 0] = -v[:, 0]
    flip = np.array([-1.0, 1.0, 1.0])
    caps = [(fi, np.asarray(nn, dtype=float) * flip) for fi, nn in mesh.cap_faces]
    return WingMesh(v, mesh.faces[:, ::-1].copy(), mesh.units, caps, dict(mesh.info, mirror=True))


def _section_at(secs, y: float):
    """The section at radius ``y`` interpolated linearly (chord, pitch, shape) between two
    neighbouring sections of ``secs`` (a list of (y, chord, pitch, shape))."""
    ys = np.array([s_[0] for s_ in secs])
    i = int(np.clip(np.searchsorted(ys, y) - 1, 0, len(secs) - 2))
    y0, c0, p0, s0 = secs[i]
    y1, c1, p1, s1 = secs[i + 1]
    t = (y - y0) / (y1 - y0)
    return (y, c0 + t * (c1 - c0), p0 + t * (p1 - p0), (1 - t) * s0 + t * s1)


def _winglet(base, rg: np.ndarray, h: float, sections: int):
    """Rings of a winglet bent up from the section ``base`` = (y, chord, pitch, shape), ``rg`` its
    ring. The bend is about the section's own (pitched) chord line, so its radius only has to
    clear the section's thickness; past a quarter circle the winglet runs straight on.
    Returns (rings in m, the outward normal of the end cap, info)."""
    y_tip, ch, pt, _ = base
    x0 = (rg[:, 0] - 0.25) * ch          # unpitched section coordinates
    z0 = rg[:, 1] * ch
    cp_, sp_ = math.cos(pt), math.sin(pt)
    e_c = np.array([cp_, 0.0, -sp_])     # chord direction (LE -> TE), pitched nose-up
    e_n = np.array([sp_, 0.0, cp_])      # section normal (suction side)
    e_s = np.array([0.0, 1.0, 0.0])
    origin = np.array([0.0, y_tip, 0.0])
    H = h / max(cp_, 1e-3)               # centre-line length along e_n for a height h (z)
    rb = max(0.3 * H, 1.25 * float(np.max(z0)) + 1e-3 * ch)
    th_end = 0.5 * math.pi if rb < H else math.acos(max(-1.0, 1.0 - H / rb))
    nb = max(2, int(sections))

    def section_at(a, extra=0.0):
        es = math.cos(a) * e_s + math.sin(a) * e_n
        en = -math.sin(a) * e_s + math.cos(a) * e_n
        p = origin + rb * (math.sin(a) * e_s + (1 - math.cos(a)) * e_n) + extra * es
        return p[None, :] + x0[:, None] * e_c[None, :] + z0[:, None] * en[None, :], es

    rings = []
    es = e_s
    for k in range(1, nb + 1):
        pts, es = section_at(th_end * k / nb)
        rings.append(pts)
    straight = max(0.0, H - rb) if rb < H else 0.0
    if straight > 0:
        for k in range(1, 3):
            pts, es = section_at(th_end, straight * k / 2)
            rings.append(pts)
    info = {"bend_radius_m": rb, "bend_angle_deg": math.degrees(th_end), "path_m": th_end * rb + straight,
            "height_m": h}
    return rings, es, info


def loft_table(table, **kw) -> WingMesh:
    """Loft a wing table (:class:`~airfoil_tool.columns.Columns`, or a pandas DataFrame, with
    ``r_m``, ``chord_m``, ``pitch_deg`` (else ``alpha_deg``), ``foil``); keyword arguments as
    :func:`loft_sections`."""
    from airfoil_tool.columns import Columns

    t = Columns.of(table)
    pcol = "pitch_deg" if "pitch_deg" in t.columns else "alpha_deg"
    t = t.sort_by("r_m")
    return loft_sections(np.asarray(t["r_m"], dtype=float), np.asarray(t["chord_m"], dtype=float),
                         np.asarray(t[pcol], dtype=float), [str(f) for f in t["foil"].tolist()], **kw)


def foil_coords_from(foils) -> Callable[[str], np.ndarray]:
    """A ``foil_coords`` lookup that answers from ``foils`` (id -> Airfoil, matched by the foil-id
    rule of :mod:`airfoil_tool.ids`) first, then as :func:`default_foil_coords`: for wings whose
    sections include foils that are not bundled (a design's blends, a blend grid)."""
    from airfoil_tool.ids import foil_key

    by_key = {foil_key(k): np.asarray(f.coords, dtype=float) for k, f in dict(foils).items()}

    def coords(fid: str) -> np.ndarray:
        hit = by_key.get(foil_key(fid))
        return hit if hit is not None else default_foil_coords(fid)

    return coords


def default_foil_coords(foil_id: str) -> np.ndarray:
    """Coordinates of a foil: a coordinate file, or a bundled foil by the one foil-id rule of
    :mod:`airfoil_tool.ids` (exact normalized key: ``'naca4412-modified'`` is not ``naca4412``).

    Raises :class:`InputError` naming the field ``foils`` when neither matches.
    """
    from airfoil_tool.geometry import load_foil

    try:
        return np.asarray(load_foil(foil_id).coords, dtype=float)
    except InputError as e:
        if e.path is not None:   # a coordinate file that is missing or bad: its own message
            raise
        raise InputError(f"no coordinates for foil '{foil_id}': {e.message}", field="foils") from None


# ---------------------------------------------------------------------------------------------
# export
# ---------------------------------------------------------------------------------------------

def stl_bytes(mesh: WingMesh, header: str | None = None) -> bytes:
    """Binary STL of the mesh; the 80-byte header states the units."""
    text = header or (f"airfoil wing loft; units: {mesh.units}; span +Y, LE -X, up +Z")
    hb = text.encode("ascii", "replace")[:80].ljust(80, b" ")
    v = mesh.vertices[mesh.faces].astype(np.float32)
    nrm = mesh.face_normals().astype(np.float32)
    rec = np.zeros(len(mesh.faces), dtype=np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")]))
    rec["n"] = nrm
    rec["v"] = v
    return hb + struct.pack("<I", len(mesh.faces)) + rec.tobytes()


def three_mf_bytes(objects: Sequence[tuple[str, np.ndarray, np.ndarray]],
                   offsets_mm: Sequence[Sequence[float]] | None = None) -> bytes:
    """A 3MF package (3MF core spec 1.2: ``3D/3dmodel.model`` with ``unit="millimeter"``) holding
    one named object per ``(name, vertices_mm (V, 3), faces (F, 3))`` and one build item each,
    translated by ``offsets_mm`` (default none). Deterministic: fixed zip timestamps."""
    import io
    import zipfile
    from xml.sax.saxutils import quoteattr

    ns = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
    parts = [f'<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xml:lang="en-US" xmlns="{ns}">',
             '<metadata name="Application">airfoil</metadata>', "<resources>"]
    items = []
    for i, (name, v, f) in enumerate(objects, start=1):
        v = np.asarray(v, dtype=float)
        f = np.asarray(f, dtype=np.int64)
        parts.append(f'<object id="{i}" name={quoteattr(str(name))} type="model"><mesh><vertices>')
        parts.append("".join(f'<vertex x="{x:.6f}" y="{y:.6f}" z="{z:.6f}"/>' for x, y, z in v))
        parts.append("</vertices><triangles>")
        parts.append("".join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in f))
        parts.append("</triangles></mesh></object>")
        off = offsets_mm[i - 1] if offsets_mm is not None else (0.0, 0.0, 0.0)
        items.append(f'<item objectid="{i}" transform="1 0 0 0 1 0 0 0 1 '
                     f'{off[0]:.6f} {off[1]:.6f} {off[2]:.6f}"/>')
    parts += ["</resources>", "<build>", *items, "</build>", "</model>"]
    model = "".join(parts).encode("utf-8")
    types = ('<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/'
             'package/2006/content-types"><Default Extension="rels" ContentType="application/'
             'vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" '
             'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
    rels = ('<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.openxmlformats.org/'
            'package/2006/relationships"><Relationship Target="/3D/3dmodel.model" Id="rel0" '
            'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>')
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in (("[Content_Types].xml", types.encode()), ("_rels/.rels", rels.encode()),
                           ("3D/3dmodel.model", model)):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return buf.getvalue()


def mesh_bytes(mesh: WingMesh, suffix: str, name: str = "wing") -> bytes:
    """The file contents of ``mesh`` for a suffix of :data:`MESH_SUFFIXES`: STL (binary, units in
    the header), OBJ/PLY in the mesh's units, 3MF in millimetres (one object ``name``), GLB in
    metres (glTF's unit)."""
    suf = suffix.lower()
    if suf == ".stl":
        return stl_bytes(mesh)
    if suf == ".3mf":
        return three_mf_bytes([(name, mesh.vertices * (1000.0 / UNITS[mesh.units]), mesh.faces)])
    import trimesh

    v = mesh.vertices / UNITS[mesh.units] if suf == ".glb" else mesh.vertices
    tm = trimesh.Trimesh(vertices=v, faces=mesh.faces, process=False)
    tm.units = "m" if suf == ".glb" else mesh.units
    tm.metadata["units"] = tm.units
    tm.metadata["name"] = name
    data = tm.export(file_type=suf[1:])
    return data if isinstance(data, bytes) else data.encode("utf-8")


def write_mesh(mesh: WingMesh, path, force: bool = False) -> Path:
    """Write ``mesh`` as :func:`mesh_bytes` of the path's suffix, atomically (nothing replaced
    without ``force``)."""
    from airfoil_tool.fileio import atomic_path

    p = Path(path)
    suf = p.suffix.lower()
    if suf not in MESH_SUFFIXES:
        raise InputError(f"'{p}' must end in {', '.join(MESH_SUFFIXES)}", field="path")
    with atomic_path(p, force) as tmp:
        tmp.write_bytes(mesh_bytes(mesh, suf))
    return p
