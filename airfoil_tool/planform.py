"""Radial section table of a spinning wing: foil, alpha*, inflow angle, pitch, totals.

Paper: Sec. "Problem Premise" (V(r) = omega*r, Re = rho*V*c/mu) and Sec. "Wing Planform
Design for Spinning Hover" (Table "wing_radial_sections"; chord law; the inner transition
region 0.40-0.45 m "not intended to contribute significantly to thrust").

Per station r (SI units):

* ``V = omega*r``; ``Re = rho*V*c/mu`` with the chord c of the :class:`~airfoil_tool.rotor.Rotor`;
* foil and alpha* = argmax J at that Re among the candidate foils (or the one fixed foil), every
  station's Re group scored at once by :func:`airfoil_tool.scoring.score_groups` (each group
  the one :func:`~airfoil_tool.scoring.score_at_re` scores); Cl, Cd at (Re, alpha*) from the section evaluator
  (:class:`~airfoil_tool.polars.section.SectionPolars`, equal to the polar set there);
* section lift and drag per unit span ``0.5*rho*V^2*c*Cl`` and ``...*Cd`` (no inflow);
* induced inflow from the hover BEM (:func:`airfoil_tool.bem.solve_hover`) with alpha held at
  alpha* and Re from omega*r (``re_speed="omega_r"``, so the BEM uses exactly the table's Cl
  and Cd), then ``pitch = alpha* + phi`` with phi from the one :func:`twist_rule`
  (:func:`pitch_for_alpha`);
* the wing as built: a pitch-held BEM at the same omega gives the angle of attack, Cl and thrust
  each station really meets (``alpha_built_deg``, ``cl_built``, ``lift_built_N_per_m``); they
  equal the design values except at twist-limited stations.

Totals (all annulus sums, see :mod:`airfoil_tool.bem`): the paper-style lift per wing
``sum(lift_N_per_m*dr)`` (no inflow, no loss), the BEM thrust per wing and of all wings, the
drag torque of all wings, the aerodynamic power ``torque*omega``, the annulus-area weighted
mean induced velocity.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from airfoil_tool.columns import Columns
from airfoil_tool.errors import InputError, collect_warnings, warn
from airfoil_tool.rotor import Air, ChordLaw, Rotor

#: the paper's transition region (r_m), drawn shaded
TRANSITION_REGION_M = (0.40, 0.45)
#: default of the twist rule: stations whose Prandtl F is below this fraction of the span maximum
TWIST_LIMIT_F = 0.5

EXTRA_COLUMNS = ["F", "v_i_m_s", "W_m_s", "bem_thrust_N_per_m", "bem_torque_Nm_per_m", "dr_m", "J",
                 "twist_limited", "alpha_built_deg", "cl_built", "lift_built_N_per_m"]


def twist_rule(phi_rad: np.ndarray, F: np.ndarray, F_min: float | None):
    """The one twist rule: the inflow angle [rad] to build the pitch from, and the mask of
    twist-limited stations.

    Holding alpha* where Prandtl's factor F -> 0 (tip, root) asks for an inflow angle that grows
    without bound (momentum carried by a vanishing F), i.e. a section twisted to 50-70 deg that
    stalls as soon as the inflow differs a little. Stations with ``F < F_min * max(F)`` (a
    fraction of the span's largest loss factor) take the inflow angle of the nearest station
    above it (linear between two such stations); they then fly below alpha*. ``F_min = None``
    (or 0) turns the limit off: pitch = alpha* + phi everywhere.
    """
    phi = np.asarray(phi_rad, dtype=float)
    limited = np.zeros(phi.shape, dtype=bool)
    if not F_min or phi.size < 2:
        return phi.copy(), limited
    if not 0.0 < F_min < 1.0:
        raise InputError(f"{F_min:g} must be in [0, 1) (0 = off)", field="twist_limit_F")
    ok = F >= F_min * np.max(F)
    if not ok.any() or ok.all():
        return phi.copy(), limited
    idx = np.arange(phi.size)
    return np.interp(idx, idx[ok], phi[ok]), ~ok


def pitch_for_alpha(rotor: Rotor, air: Air, section, omega_rad_s: float, alpha_rad, *,
                    twist_limit_F: float | None = TWIST_LIMIT_F, tip_loss: bool = True,
                    root_loss: bool = True, swirl: bool = False):
    """Build the pitch that makes each station meet ``alpha_rad`` at ``omega_rad_s`` in hover.

    A hover BEM (:func:`airfoil_tool.bem.solve_hover`) with the angle of attack held and Re from
    ``omega r`` gives the inflow angle phi; the pitch is ``alpha + phi`` with phi from
    :func:`twist_rule`. Returns ``(rotor with pitch_rad, BemResult of the alpha-held solve,
    twist-limited mask)``. The planform and the simulator's pitch derivation both use this.
    ``swirl``: the BEM's tangential induction; in hover it leaves phi (so the pitch) as it is and
    lowers the relative wind, so only the loads of the returned solve change.
    """
    from airfoil_tool.bem import solve_hover

    alpha = np.broadcast_to(np.asarray(alpha_rad, dtype=float), rotor.r_m.shape)
    bem = solve_hover(rotor, air, section, omega_rad_s, alpha_rad=alpha, re_speed="omega_r",
                      tip_loss=tip_loss, root_loss=root_loss, swirl=swirl)
    phi_build, limited = twist_rule(bem.phi_rad, bem.F, twist_limit_F)
    return rotor.with_pitch(alpha + phi_build), bem, limited


@dataclass
class Planform:
    """Result of :func:`design_planform`.

    table: a :class:`~airfoil_tool.columns.Columns` table of :data:`airfoil_tool.wingtable.WING_COLUMNS`
        then :data:`EXTRA_COLUMNS` (``F`` loss factor, ``v_i_m_s`` induced velocity, ``W_m_s`` relative wind,
        ``bem_thrust_N_per_m`` / ``bem_torque_Nm_per_m`` per wing from the BEM, ``dr_m`` the
        annulus width, ``J`` the score of the chosen foil, ``twist_limited`` bools);
        ``table.to_frame()`` is it as a pandas DataFrame.
    totals: dict of floats (see :func:`design_planform`).
    inputs: every input, JSON-ready.
    warnings: warnings raised while designing (Re clamping, score flags...).
    bem: the :class:`airfoil_tool.bem.BemResult` of the alpha-held design solve.
    rotor: the designed :class:`~airfoil_tool.rotor.Rotor` (foils and built pitch); air: its air.
    """

    table: Columns
    totals: dict
    inputs: dict
    warnings: list = field(default_factory=list)
    bem: object = None
    rotor: Rotor | None = None
    air: Air | None = None

    def to_dict(self) -> dict:
        return {"inputs": self.inputs, "totals": self.totals, "table": self.table.records(),
                "warnings": list(self.warnings)}



def _fmt_list(rs) -> str:
    return ", ".join(f"{x:g}" for x in rs)


def _as_built(rotor: Rotor, air: Air, section, omega: float, tip_loss: bool, root_loss: bool,
              swirl: bool = False):
    """The built wing (pitch held, alpha from the inflow it meets) at ``omega``: a pitch-held BEM
    through the section evaluator (polars extended past their converged range by its post-stall
    policy). None, with a warning, when it has no solution."""
    from airfoil_tool.bem import solve_hover
    from airfoil_tool.errors import AirfoilError

    try:
        return solve_hover(rotor, air, section, omega, re_speed="omega_r", tip_loss=tip_loss,
                           root_loss=root_loss, swirl=swirl)
    except AirfoilError as e:
        warn(f"no as-built solution of the twist-limited wing: {e}")
        return None


def design_planform(ps, omega_rad_s: float, rotor: Rotor | None = None, *, air: Air | None = None,
                    foils: Sequence[str] | None = None, foil: str | None = None, score_options=None,
                    tip_loss: bool = True, root_loss: bool = True,
                    twist_limit_F: float | None = TWIST_LIMIT_F, swirl: bool = False) -> Planform:
    """Design the sections of ``rotor`` for ``omega_rad_s`` (see the module docstring).

    ps: :class:`airfoil_tool.polars.model.PolarSet`. omega_rad_s: spin rate (> 0), rad/s.
    rotor: the geometry (wing count, radii, stations, chords; foils and pitch are designed here);
        default the paper's: 4 wings, 0.40..0.65 m every 0.05 m, the paper's chord law
        (:meth:`Rotor.from_chord_law`). air: :class:`Air` (default sea level).
    foils: candidate foils (default every foil of ``ps``); foil: one fixed foil (alpha* still from
        J at each Re). score_options: :class:`airfoil_tool.scoring.ScoreOptions`.
    twist_limit_F: the :func:`twist_rule` threshold (None or 0: off). swirl: the BEM's tangential
        induction in the design and as-built solves (the pitch does not change with it in hover; the
        thrust, torque and as-built loads do), as the ``bemt`` model that flies the wing has it.

    totals keys: ``lift_paper_N_per_wing`` (sum of 0.5 rho V^2 c Cl dr), ``lift_paper_N``
    (x B), ``thrust_N_per_wing`` and ``thrust_N`` (BEM, with inflow and loss), ``drag_torque_Nm``
    (BEM, all wings), ``power_W`` (= torque*omega), ``mean_v_i_m_s``, ``wing_area_m2`` (one
    wing, sum c dr), ``n_wings``, ``omega_rad_s``, ``as_built`` (the pitch-held totals).
    """
    import math

    from airfoil_tool import scoring
    from airfoil_tool.polars.section import SectionPolars
    from airfoil_tool.wingtable import WING_COLUMNS

    try:
        omega = float(omega_rad_s)
    except (TypeError, ValueError):
        raise InputError(f"{omega_rad_s!r} is not a spin rate in rad/s", field="omega_rad_s") from None
    if not (math.isfinite(omega) and omega > 0):
        raise InputError(f"omega {omega_rad_s} rad/s must be > 0", field="omega_rad_s")
    rotor = rotor if rotor is not None else Rotor.from_chord_law(4, 0.40, 0.65, ChordLaw.default())
    air = air if air is not None else Air()
    if foil is not None and foils is not None:
        raise InputError("give one fixed foil or a list of candidates, not both", field="foil")
    opts = score_options if score_options is not None else scoring.ScoreOptions()
    if foil is not None:
        cand = [_resolve(ps, foil, "foil")]
    elif foils is not None:
        cand = [_resolve(ps, f, "foils") for f in foils]
        if not cand:
            raise InputError("is empty", field="foils")
    else:
        cand = list(ps.foils)
        if not cand:
            raise InputError("the polar set has no foil", field="polars")

    r, c = rotor.r_m, rotor.chord_m
    V = omega * r
    re = air.reynolds(V, c)
    n = r.size
    # Re coverage: the stations affected, listed once per foil below instead of a warning per Re
    span = {f: ps.re_range(f) for f in cand}
    clamped: dict[str, list[float]] = {}
    for ri, rei in zip(r.tolist(), re.tolist()):
        for f in cand:
            lo, hi = span[f]
            if rei < lo * (1 - 1e-9) or rei > hi * (1 + 1e-9):
                clamped.setdefault(f, []).append(ri)
    with collect_warnings() as caught:
        with collect_warnings():  # handed on station by station below
            groups = scoring.score_groups(ps, re, foils=cand, options=opts)
        top = np.argmax(groups.j_star(), axis=1)  # the best J* (first foil on a tie)
        pick = groups.star[np.arange(n), top]
        chosen = [groups.foils[i] for i in top.tolist()]
        a_star, J = groups.alpha_deg[pick], groups.J[pick]
        for i in range(n):
            for m in groups.warnings[i]:  # Re clamping is reported once below, with the stations
                if "polar range" not in m:
                    warn(m)
            flags = [fl for fl in groups.flags[i][top[i]] if fl != "re-clamped"]
            if flags:
                warn(f"station r = {r[i]:g} m (Re {re[i]:.4g}): {chosen[i]} alpha* "
                     f"{a_star[i]:g} deg flagged {', '.join(flags)}")
        for f, rs in clamped.items():
            lo, hi = ps.re_range(f)
            warn(f"Re outside the polar coverage of {f} ({lo:.4g}..{hi:.4g}) at station(s) r = "
                 f"{_fmt_list(rs)} m; its polars were clamped there")
        rotor = rotor.with_foils(chosen)
        section = SectionPolars(ps, chosen)
        alpha = np.radians(a_star)
        cl, cd = section(re, alpha)
        if np.any(~np.isfinite(cl)) or np.any(~np.isfinite(cd)):
            raise InputError("the polar set gave no Cl/Cd at alpha* for some station", field="polars")
        bad_cd = cd <= 0
        if np.any(bad_cd):
            raise InputError(f"Cd <= 0 at station(s) {_fmt_list(r[bad_cd])} m; the polars are not usable",
                             field="polars")
        built, bem, limited = pitch_for_alpha(rotor, air, section, omega, alpha,
                                              twist_limit_F=twist_limit_F, tip_loss=tip_loss,
                                              root_loss=root_loss, swirl=swirl)
        as_built = bem if not limited.any() else _as_built(built, air, section, omega, tip_loss, root_loss,
                                                           swirl)
    if limited.any():
        warn(f"twist limited at r = {_fmt_list(np.round(r[limited], 4))} m: the Prandtl factor there is "
             f"below {twist_limit_F:g} x its span maximum, where holding alpha* would twist the section up to "
             f"{np.degrees(np.max(alpha[limited] + bem.phi_rad[limited])):.0f} deg; pitch uses the inflow angle "
             "of the nearest station with F >= that, so these stations fly below alpha*")
    q = 0.5 * air.rho_kg_m3 * V ** 2 * c
    nan = np.full(n, np.nan)
    cols = {
        "r_m": r, "V_m_s": V, "Re": re, "foil": chosen, "alpha_deg": a_star,
        "phi_deg": np.degrees(bem.phi_rad), "pitch_deg": np.degrees(built.pitch_rad),
        "chord_m": c, "cl": cl, "cd": cd, "cl_cd": cl / cd,
        "lift_N_per_m": q * cl, "drag_N_per_m": q * cd,
        "F": bem.F, "v_i_m_s": bem.v_i_m_s, "W_m_s": bem.W_m_s,
        "bem_thrust_N_per_m": bem.dT_dr_N_per_m, "bem_torque_Nm_per_m": bem.dQ_dr_Nm_per_m,
        "dr_m": rotor.dr_m, "J": J, "twist_limited": limited,
        "alpha_built_deg": np.degrees(as_built.alpha_rad) if as_built is not None else nan,
        "cl_built": as_built.cl if as_built is not None else nan,
        "lift_built_N_per_m": as_built.dT_dr_N_per_m if as_built is not None else nan,
    }
    table = Columns({k: cols[k] for k in WING_COLUMNS + EXTRA_COLUMNS})
    B = rotor.n_wings
    lift_w = float(np.sum(table["lift_N_per_m"] * rotor.dr_m))
    totals = {
        "n_wings": B, "omega_rad_s": omega,
        "lift_paper_N_per_wing": lift_w, "lift_paper_N": B * lift_w,
        "thrust_N_per_wing": bem.thrust_N / B, "thrust_N": bem.thrust_N,
        "drag_torque_Nm": bem.torque_Nm, "power_W": bem.power_W,
        "mean_v_i_m_s": bem.mean_v_i_m_s,
        "wing_area_m2": rotor.wing_area_m2,
        "foils_used": sorted(set(chosen)),
        "as_built": None if as_built is None else {
            "thrust_N": float(as_built.thrust_N), "drag_torque_Nm": float(as_built.torque_Nm),
            "power_W": float(as_built.power_W), "mean_v_i_m_s": float(as_built.mean_v_i_m_s),
            "alpha_deg": [float(x) for x in np.degrees(as_built.alpha_rad)]},
    }
    inputs = {
        "omega_rad_s": omega, "r_root_m": rotor.r_root_m, "r_tip_m": rotor.r_tip_m,
        "stations_m": [float(x) for x in r], "chord_m": [float(x) for x in c],
        "chord_law": rotor.chord_law.to_dict() if rotor.chord_law is not None else
        {"r_m": [float(x) for x in r], "chord_m": [float(x) for x in c]},
        "candidate_foils": cand, "fixed_foil": cand[0] if foil is not None else None,
        "n_wings": B, "rho_kg_m3": air.rho_kg_m3, "mu_Pa_s": air.mu_Pa_s,
        "score_options": {"weights": list(opts.weights), "norm": opts.norm, "cpmin": opts.cpmin,
                          "alpha_range_deg": list(opts.alpha_range_deg) if opts.alpha_range_deg else None},
        "tip_loss": bool(tip_loss), "root_loss": bool(root_loss), "swirl": bool(swirl),
        "twist_limit_F": float(twist_limit_F) if twist_limit_F else None,
        "re_definition": "Re = rho*omega*r*c/mu (V = omega*r)",
    }
    for m in caught:  # pass them on through the one channel (the CLI shows them)
        warn(m)
    return Planform(table=table, totals=totals, inputs=inputs, warnings=list(caught), bem=bem,
                    rotor=built, air=air)


def _resolve(ps, name: str, field_name: str) -> str:
    try:
        return ps.resolve(name)
    except InputError as e:
        raise InputError(e.message, field=field_name) from None
