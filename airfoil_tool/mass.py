"""The one wing-mass model: a printed shell and infill from the part's volume and surface, plus
the spar rod.

A fused-filament part is printed as a shell (``perimeters`` extrusion lines around every
surface, and as many solid layers on top and bottom) around a sparse infill. With the part's
volume V and surface area A (every surface, the inside of a channel or cavity included):

    V_shell  = min(V, A * t_shell),            t_shell = perimeters * extrusion_width_m
    V_infill = infill * (V - V_shell)
    m_print  = rho_print * (V_shell + V_infill)
    m_spar   = rho_spar * pi / 4 * (d_out^2 - d_in^2) * L
    m_wing   = m_print + m_spar

so a part thinner than two shells (a trailing edge, a hollow wall) counts as solid. The defaults
are those of the shipped slicer profile (``data/slicer``): PLA at 1240 kg/m^3, two 0.45 mm
perimeters, 15 % infill. All inputs and results in SI units (m, m^2, m^3, kg).

The wings of a rotor (blade elements of chord ``c`` and width ``dr``, foils of section area ratio
``a_f = A_section / c^2`` and perimeter ratio ``p_f = P_section / c``) have, per wing,

    V = sum(a_f c^2 dr),        A = sum(p_f c dr) + 2 a_f(root) c_root^2

(the skin plus the two end faces), and :func:`wings_mass_kg` is ``n_wings`` times :func:`wing_mass`
of these, printed as :data:`FLIGHT_WING_MATERIAL` unless told otherwise: the one "mass of a rotor's
wings" of the vehicle file (``mass_without_wings_kg``), the simulator and the optimizer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from airfoil_tool.errors import InputError


@dataclass(frozen=True)
class PrintMaterial:
    """Printed material and how the slicer lays it: ``density_kg_m3``, ``infill`` (0..1),
    ``perimeters`` and ``extrusion_width_m`` (the shell thickness is their product)."""

    name: str = "PLA"
    density_kg_m3: float = 1240.0
    infill: float = 0.15
    perimeters: int = 2
    extrusion_width_m: float = 0.00045

    def __post_init__(self):
        if not (math.isfinite(self.density_kg_m3) and self.density_kg_m3 > 0):
            raise InputError(f"must be > 0, not {self.density_kg_m3:g} kg/m^3", field="density_kg_m3")
        if not (0.0 <= self.infill <= 1.0):
            raise InputError(f"{self.infill:g} must be in [0, 1]", field="infill")
        if int(self.perimeters) < 1:
            raise InputError(f"need at least 1 perimeter, not {self.perimeters}", field="perimeters")
        if not (math.isfinite(self.extrusion_width_m) and self.extrusion_width_m > 0):
            raise InputError("must be > 0", field="extrusion_width_m")

    @property
    def shell_m(self) -> float:
        return int(self.perimeters) * self.extrusion_width_m


@dataclass(frozen=True)
class SparRod:
    """A round rod (or tube with ``inner_diameter_m``) of ``length_m`` and ``density_kg_m3``
    (pultruded carbon: about 1550-1600 kg/m^3)."""

    diameter_m: float
    length_m: float
    density_kg_m3: float = 1600.0
    inner_diameter_m: float = 0.0

    def __post_init__(self):
        for f in ("diameter_m", "length_m", "density_kg_m3"):
            v = getattr(self, f)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"must be > 0, not {v:g}", field=f)
        if not 0.0 <= self.inner_diameter_m < self.diameter_m:
            raise InputError("must be in [0, diameter_m)", field="inner_diameter_m")

    @property
    def mass_kg(self) -> float:
        return self.density_kg_m3 * math.pi / 4.0 * (self.diameter_m ** 2 - self.inner_diameter_m ** 2) * self.length_m


@dataclass(frozen=True)
class WingMass:
    """Mass of one wing [kg] and its parts: ``shell_kg + infill_kg = print_kg``, ``spar_kg``,
    ``total_kg``; with the volume [m^3] and area [m^2] it was computed from."""

    total_kg: float
    print_kg: float
    shell_kg: float
    infill_kg: float
    spar_kg: float
    volume_m3: float
    area_m2: float
    material: str
    infill: float

    def to_dict(self) -> dict:
        return {k: (float(v) if isinstance(v, (int, float)) else v) for k, v in self.__dict__.items()}


def wing_mass(volume_m3: float, area_m2: float, material: PrintMaterial | None = None,
              spar: Optional[SparRod] = None) -> WingMass:
    """The mass of a printed part of volume ``volume_m3`` and surface ``area_m2`` with its spar
    (see the module docstring for the equations)."""
    mat = material or PrintMaterial()
    V, A = float(volume_m3), float(area_m2)
    if not (math.isfinite(V) and V > 0):
        raise InputError(f"part volume {V:g} m^3 must be > 0", field="volume_m3")
    if not (math.isfinite(A) and A > 0):
        raise InputError(f"part surface {A:g} m^2 must be > 0", field="area_m2")
    v_shell = min(V, A * mat.shell_m)
    v_infill = mat.infill * (V - v_shell)
    shell = mat.density_kg_m3 * v_shell
    infill = mat.density_kg_m3 * v_infill
    spar_kg = spar.mass_kg if spar is not None else 0.0
    return WingMass(total_kg=shell + infill + spar_kg, print_kg=shell + infill, shell_kg=shell,
                    infill_kg=infill, spar_kg=spar_kg, volume_m3=V, area_m2=A, material=mat.name,
                    infill=mat.infill)


def mesh_mass(meshes, units: str = "mm", material: PrintMaterial | None = None,
              spar: Optional[SparRod] = None) -> WingMass:
    """:func:`wing_mass` of one part made of the closed meshes ``meshes`` (trimesh or
    :class:`~airfoil_tool.loft.WingMesh`; vertices in ``units``, "mm" or "m")."""
    scale = {"mm": 1e-3, "m": 1.0}.get(str(units).lower())
    if scale is None:
        raise InputError(f"units must be mm or m, not '{units}'", field="units")
    vol = area = 0.0
    for m in meshes:
        tm = m.to_trimesh() if hasattr(m, "to_trimesh") else m
        vol += float(tm.volume)
        area += float(tm.area)
    return wing_mass(vol * scale ** 3, area * scale ** 2, material, spar)


#: how flying wings are printed unless a material is stated: a single-wall shell (vase mode), no infill
FLIGHT_WING_MATERIAL = dict(infill=0.0, perimeters=1)

_SECTION_SHAPE: dict[str, tuple[float, float]] = {}


def material_text(material: PrintMaterial) -> str:
    """How ``material`` prints, in words: ``single-wall shell`` (vase mode) or ``2 perimeters, 15 % infill``
    (with the material's name and density when they are not the default PLA's)."""
    m = material
    txt = ("single-wall shell" if int(m.perimeters) == 1 and m.infill == 0 else
           f"{int(m.perimeters)} perimeter{'s' if int(m.perimeters) != 1 else ''}, {100 * m.infill:g} % infill")
    if m.density_kg_m3 != PrintMaterial.density_kg_m3:
        txt += f", {m.density_kg_m3:g} kg/m^3"
    return txt


def section_shape(foil_id: str, coords: Callable[[str], np.ndarray] | None = None) -> tuple[float, float]:
    """(area / chord^2, perimeter / chord) of a foil's outline (shoelace area, polygon perimeter):
    a bundled foil's (cached), or the outline ``coords(foil_id)`` gives
    (:func:`airfoil_tool.loft.foil_coords_from`)."""
    hit = _SECTION_SHAPE.get(foil_id) if coords is None else None
    if hit is None:
        from airfoil_tool.loft import default_foil_coords

        xy = np.asarray((coords or default_foil_coords)(foil_id), float)
        closed = np.vstack([xy, xy[:1]])
        seg = np.hypot(*np.diff(closed, axis=0).T)
        x, y = closed[:, 0], closed[:, 1]
        area = 0.5 * abs(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))
        chord = float(xy[:, 0].max() - xy[:, 0].min())
        hit = (area / chord ** 2, float(seg.sum()) / chord)
        if coords is None:
            _SECTION_SHAPE[foil_id] = hit
    return hit


def rotor_wing_mass(rotor, coords: Callable[[str], np.ndarray] | None = None,
                    material: PrintMaterial | None = None) -> WingMass:
    """:func:`wing_mass` of ONE wing of ``rotor`` (:class:`~airfoil_tool.rotor.Rotor`: its blade
    elements' chords ``chord_m``, widths ``dr_m`` and foils), from the volume and surface of the
    module docstring; ``material`` default :data:`FLIGHT_WING_MATERIAL` (vase mode)."""
    shapes = np.array([section_shape(f, coords) for f in rotor.foil])
    c, dr = np.asarray(rotor.chord_m, float), np.asarray(rotor.dr_m, float)
    volume = float(np.sum(shapes[:, 0] * c * c * dr))
    area = float(np.sum(shapes[:, 1] * c * dr)) + 2.0 * shapes[0, 0] * c[0] ** 2
    return wing_mass(volume, area, material or PrintMaterial(**FLIGHT_WING_MATERIAL))


def wings_mass_kg(rotor, coords: Callable[[str], np.ndarray] | None = None,
                  material: PrintMaterial | None = None) -> float:
    """Mass of all the rotor's wings [kg]: ``n_wings`` x :func:`rotor_wing_mass`."""
    return rotor.n_wings * rotor_wing_mass(rotor, coords, material).total_kg
