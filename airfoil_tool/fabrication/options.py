"""The options of a print-ready wing (:class:`FabricationOptions`), checked when made.

Lengths are in metres (the field names say so); messages quote them in millimetres, the unit a
maker types. Every check raises a one-line :class:`~airfoil_tool.errors.InputError` naming the
field; checks that need the wing's geometry (a spar thicker than a section, a bed smaller than a
piece) are made by :func:`airfoil_tool.fabrication.fabricate` and name the station too.
"""

from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, fields
from typing import Optional

from airfoil_tool.errors import InputError

ORIENTATIONS = ("auto", "root-down", "flight")
MOUNTS = ("none", "bolts", "tab")


def parse_bed(text: str) -> tuple[float, float, float]:
    """``"250x210x210"`` (mm, width x depth x height) -> (0.25, 0.21, 0.21) m (field ``bed_m``)."""
    parts = re.split(r"\s*[xX*,]\s*", str(text).strip())
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(math.isfinite(v) and v > 0 for v in vals):
        raise InputError(f"'{text}' is not a bed size WIDTHxDEPTHxHEIGHT in mm (e.g. 250x210x210)",
                         field="bed_m")
    return tuple(v / 1000.0 for v in vals)  # type: ignore[return-value]


def _mm(x: float) -> str:
    return f"{x * 1000:g} mm"


@dataclass(frozen=True)
class FabricationOptions:
    """How to make a printable wing (all lengths in metres, fractions of the local chord).

    te_min_m: minimum trailing-edge thickness (the loft's :func:`~airfoil_tool.loft.thicken_te`
        rule, camber line kept); at least ``nozzle_m``.
    nozzle_m: nozzle diameter: the thinnest wall the printer lays down.
    bed_m: printer bed (width, depth, height); bed_margin_m: kept free at the bed's edges (brim).
    orientation: ``"auto"`` (each piece stands on its wider end face, turned about the vertical
        to fit the bed), ``"root-down"`` (stands on its root-side face), ``"flight"`` (the wing
        frame as designed, moved onto the bed).
    split_r_m: radii [m] where the wing is cut into pieces; None = automatic (at the largest
        chord, then into equal parts wherever a piece is taller than the bed); () = one piece.
    pin_diameter_m, pin_depth_m, pin_clearance_m, pin_x_c: alignment pins at each joint: a blind
        hole of ``pin_diameter + 2 clearance`` reaching ``pin_depth`` into both pieces, on the
        camber line at each chord fraction of ``pin_x_c``.
    spar_diameter_m: carbon rod of a spar channel along the span (None: no channel);
        spar_x_c: its chordwise position, a fraction of the root chord (the height across the
        thickness is chosen to leave the most material around it over its length);
        spar_clearance_m: radial clearance of the channel; spar_length_m: from the root face
        (None: 80 % of the span); spar_density_kg_m3: the rod's material (mass model).
    min_wall_m: least material left around a channel or hole (default two nozzle widths).
    wall_m: hollow shell of this wall thickness (None: solid, the slicer's infill inside).
    mount: ``"none"``, ``"bolts"`` (holes through the wing root, normal to the root chord) or
        ``"tab"`` (a tab along -Y from the root face, in the root chord plane, with the holes);
        bolt_diameter_m, bolt_x_c (chord fractions of the holes), bolt_inset_m (from the root
        face, or from the tab's end); tab_length_m, tab_width_m, tab_thickness_m, tab_x_c.
    mirror: the wing of the opposite spin direction (leading edge towards +X).
    name: object name stem of the pieces (``wing-1``, ``wing-2``, ...).
    """

    te_min_m: float = 0.0008
    nozzle_m: float = 0.0004
    bed_m: tuple = (0.25, 0.21, 0.21)
    bed_margin_m: float = 0.005
    orientation: str = "auto"
    split_r_m: Optional[tuple] = None
    pin_diameter_m: float = 0.00175
    pin_depth_m: float = 0.008
    pin_clearance_m: float = 0.0001
    pin_x_c: tuple = (0.12, 0.6)
    spar_diameter_m: Optional[float] = None
    spar_x_c: float = 0.3
    spar_clearance_m: float = 0.0001
    spar_length_m: Optional[float] = None
    spar_density_kg_m3: float = 1600.0
    min_wall_m: float = 0.0008
    wall_m: Optional[float] = None
    mount: str = "none"
    bolt_diameter_m: float = 0.0032
    bolt_x_c: tuple = (0.15, 0.45)
    bolt_inset_m: float = 0.010
    tab_length_m: float = 0.030
    tab_width_m: float = 0.030
    tab_thickness_m: float = 0.004
    tab_x_c: float = 0.2
    mirror: bool = False
    name: str = "wing"

    def __post_init__(self):
        def num(name, v, *, positive=True, allow_none=False, lo=None, hi=None):
            if v is None and allow_none:
                return
            try:
                x = float(v)
            except (TypeError, ValueError):
                raise InputError(f"{v!r} is not a number", field=name) from None
            if not math.isfinite(x):
                raise InputError(f"{v!r} is not a finite number", field=name)
            if positive and not x > 0:
                raise InputError(f"must be > 0, not {x * 1000:g} mm" if name.endswith("_m") else
                                 f"must be > 0, not {x:g}", field=name)
            if lo is not None and not (lo <= x <= hi):
                raise InputError(f"{x:g} must be in [{lo:g}, {hi:g}]", field=name)

        for f in ("te_min_m", "nozzle_m", "pin_diameter_m", "pin_depth_m", "spar_density_kg_m3",
                  "min_wall_m", "bolt_diameter_m", "bolt_inset_m", "tab_length_m", "tab_width_m",
                  "tab_thickness_m"):
            num(f, getattr(self, f))
        num("bed_margin_m", self.bed_margin_m, positive=False)
        if self.bed_margin_m < 0:
            raise InputError(f"must be >= 0, not {_mm(self.bed_margin_m)}", field="bed_margin_m")
        for f in ("pin_clearance_m", "spar_clearance_m"):
            num(f, getattr(self, f), positive=False)
            if getattr(self, f) < 0:
                raise InputError(f"must be >= 0, not {_mm(getattr(self, f))}", field=f)
        num("spar_diameter_m", self.spar_diameter_m, allow_none=True)
        num("spar_length_m", self.spar_length_m, allow_none=True)
        num("wall_m", self.wall_m, allow_none=True)
        num("spar_x_c", self.spar_x_c, positive=False, lo=0.02, hi=0.9)
        num("tab_x_c", self.tab_x_c, positive=False, lo=0.02, hi=0.9)
        if self.te_min_m < self.nozzle_m:
            raise InputError(f"a {_mm(self.te_min_m)} trailing edge is thinner than the "
                             f"{_mm(self.nozzle_m)} nozzle", field="te_min_m")
        if self.wall_m is not None and self.wall_m < self.nozzle_m:
            raise InputError(f"a {_mm(self.wall_m)} wall is thinner than the {_mm(self.nozzle_m)} nozzle",
                             field="wall_m")
        bed = tuple(self.bed_m) if not isinstance(self.bed_m, str) else parse_bed(self.bed_m)
        if len(bed) != 3:
            raise InputError("needs width, depth and height", field="bed_m")
        for v in bed:
            num("bed_m", v)
        if min(bed[0], bed[1]) <= 2 * self.bed_margin_m:
            raise InputError(f"a {bed[0] * 1000:g} x {bed[1] * 1000:g} mm bed leaves nothing inside its "
                             f"{_mm(self.bed_margin_m)} margin", field="bed_m")
        object.__setattr__(self, "bed_m", tuple(float(v) for v in bed))
        if self.orientation not in ORIENTATIONS:
            raise InputError(f"'{self.orientation}' is not one of {', '.join(ORIENTATIONS)}",
                             field="orientation")
        if self.mount not in MOUNTS:
            raise InputError(f"'{self.mount}' is not one of {', '.join(MOUNTS)}", field="mount")
        if self.split_r_m is not None:
            sp = tuple(float(v) for v in self.split_r_m)
            if any(not math.isfinite(v) for v in sp) or any(b <= a for a, b in zip(sp, sp[1:])):
                raise InputError("split radii must be finite and strictly increasing", field="split_r_m")
            object.__setattr__(self, "split_r_m", sp)
        for f in ("pin_x_c", "bolt_x_c"):
            v = tuple(float(x) for x in getattr(self, f))
            if any(not (0.02 <= x <= 0.9) for x in v):
                raise InputError(f"chord fractions must be in [0.02, 0.9], not {list(v)}", field=f)
            object.__setattr__(self, f, v)
        if not str(self.name).strip() or re.search(r"[^\w.-]", str(self.name)):
            raise InputError(f"'{self.name}' is not a name of letters, digits, '-', '_' or '.'", field="name")
        if self.mount == "tab" and self.tab_thickness_m < 2 * self.min_wall_m:
            raise InputError(f"a {_mm(self.tab_thickness_m)} tab is thinner than two walls",
                             field="tab_thickness_m")

    def to_dict(self) -> dict:
        """JSON-ready (lengths in metres, as the fields)."""
        return asdict(self)

    @classmethod
    def field_names(cls) -> list[str]:
        return [f.name for f in fields(cls)]
