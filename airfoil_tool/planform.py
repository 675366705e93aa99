"""Radial section table of a spinning wing: foil, alpha*, inflow angle, pitch, totals.

Paper: Sec. "Problem Premise" (V(r) = omega*r, Re = rho*V*c/mu) and Sec. "Wing Planform
Design for Spinning Hover" (Table "wing_radial_sections"; chord law; the inner transition
region 0.40-0.45 m "not intended to contribute significantly to thrust").

Per station r (SI units):

* ``V = omega*r``; ``Re = rho*V*c/mu`` with the chord c from the chord law;
* foil and alpha* = argmax J of :func:`airfoil_tool.scoring.score_at_re` at that Re among the
  candidate foils (or the one fixed foil); Cl, Cd at (Re, alpha*) from the polar set;
* section lift and drag per unit span ``0.5*rho*V^2*c*Cl`` and ``...*Cd`` (no inflow);
* induced inflow from the hover BEM (:func:`airfoil_tool.bem.solve_hover`) with alpha held at
  alpha* and Re from omega*r (``re_speed="omega_r"``, so the BEM uses exactly the table's Cl
  and Cd), then ``pitch = alpha* + phi``.

Totals (all annulus sums, see :mod:`airfoil_tool.bem`): the paper-style lift per wing
``sum(lift_N_per_m*dr)`` (no inflow, no loss), the BEM thrust per wing and of all wings, the
drag torque of all wings, the aerodynamic power ``torque*omega``, the annulus-area weighted
mean induced velocity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from airfoil_tool.errors import InputError, collect_warnings, warn

#: the paper's chord law: (r_m, chord_m) nodes, linear in between
DEFAULT_CHORD_LAW = ((0.40, 0.10), (0.45, 0.19), (0.50, 0.285), (0.65, 0.24))
#: the paper's transition region (r_m), drawn shaded
TRANSITION_REGION_M = (0.40, 0.45)
DEFAULT_STATION_STEP_M = 0.05

EXTRA_COLUMNS = ["F", "v_i_m_s", "W_m_s", "bem_thrust_N_per_m", "bem_torque_Nm_per_m", "dr_m", "J",
                 "twist_limited"]


def _as_built(ps, table, omega, n_wings, r_root_m, r_tip_m, rho, mu, tip_loss, root_loss, same=None):
    """Totals of the wing as built (pitch held, alpha from the inflow it meets) at ``omega``.

    Equal to the design totals where no station is twist-limited (``same`` is then that BEM
    result); otherwise a second, pitch-held BEM solve with the polars extended past their
    converged range by the simulator's post-stall model. Keys: thrust_N, drag_torque_Nm,
    power_W, min/max alpha_deg over the stations, and ``alpha_deg`` per station.
    """
    from airfoil_tool.bem import solve_hover
    from airfoil_tool.errors import AirfoilError

    res = same
    if res is None:
        try:
            from airfoil_tool.sim.aero import CoeffTable

            coeffs = CoeffTable(ps, list(table["foil"]))
            res = solve_hover(table["r_m"].to_numpy(), table["chord_m"].to_numpy(), omega, n_wings,
                              r_root_m, r_tip_m, coeffs, pitch_rad=np.radians(table["pitch_deg"].to_numpy()),
                              rho=rho, mu=mu, re_speed="omega_r", tip_loss=tip_loss, root_loss=root_loss)
        except AirfoilError as e:
            warn(f"no as-built solution of the twist-limited wing: {e}")
            return None
    a = np.degrees(res.alpha_rad)
    return {"thrust_N": float(res.thrust_N), "drag_torque_Nm": float(res.torque_Nm),
            "power_W": float(res.power_W), "mean_v_i_m_s": float(res.mean_v_i_m_s),
            "alpha_deg": [float(x) for x in a]}


def _twist_limit(phi_deg: np.ndarray, F: np.ndarray, F_min: float | None):
    """Inflow angle [deg] to build the pitch from, and the mask of twist-limited stations.

    Holding alpha* where Prandtl's factor F -> 0 (tip, root) asks for an inflow angle that grows
    without bound (momentum carried by a vanishing F), i.e. a section twisted to 50-70 deg that
    stalls as soon as the inflow differs a little. Stations with ``F < F_min * max(F)`` (a
    fraction of the span's largest loss factor) take the inflow angle of the nearest station
    above it (linear between two such stations); they then fly below alpha*. ``F_min = None``
    turns the limit off (pitch = alpha* + phi everywhere).
    """
    limited = np.zeros(phi_deg.shape, dtype=bool)
    if F_min is None or phi_deg.size < 2:
        return phi_deg, limited
    ok = F >= F_min * np.max(F)
    if not ok.any() or ok.all():
        return phi_deg, limited
    idx = np.arange(phi_deg.size)
    return np.interp(idx, idx[ok], phi_deg[ok]), ~ok


@dataclass(frozen=True)
class ChordLaw:
    """Piecewise-linear chord c(r) through nodes (r_m strictly increasing, chord_m > 0)."""

    r_m: tuple[float, ...]
    chord_m: tuple[float, ...]

    def __post_init__(self):
        r, c = self.r_m, self.chord_m
        if len(r) != len(c) or len(r) < 1:
            raise InputError("chord law needs R:C pairs", option="--chord")
        for x in (*r, *c):
            if not math.isfinite(x):
                raise InputError("chord law values must be finite", option="--chord")
        if any(b <= a for a, b in zip(r, r[1:])):
            raise InputError("chord law radii must be strictly increasing", option="--chord")
        for ri, ci in zip(r, c):
            if ci <= 0:
                raise InputError(f"chord {ci:g} m at r = {ri:g} m must be > 0", option="--chord")
        if r[0] < 0:
            raise InputError(f"chord law radius {r[0]:g} m < 0", option="--chord")

    @classmethod
    def default(cls) -> "ChordLaw":
        return cls(tuple(p[0] for p in DEFAULT_CHORD_LAW), tuple(p[1] for p in DEFAULT_CHORD_LAW))

    @classmethod
    def parse(cls, text: str, option: str = "--chord") -> "ChordLaw":
        """``"R:C,R:C,..."`` in metres (e.g. ``0.40:0.10,0.65:0.24``)."""
        pairs = []
        for part in str(text).split(","):
            part = part.strip()
            if not part:
                continue
            bits = part.split(":")
            if len(bits) != 2:
                raise InputError(f"'{part}' is not R:C (radius m : chord m)", option=option)
            try:
                pairs.append((float(bits[0]), float(bits[1])))
            except ValueError:
                raise InputError(f"'{part}' is not two numbers R:C", option=option) from None
        if not pairs:
            raise InputError("is empty", option=option)
        pairs.sort()
        return cls(tuple(p[0] for p in pairs), tuple(p[1] for p in pairs))

    @property
    def span(self) -> tuple[float, float]:
        return self.r_m[0], self.r_m[-1]

    def __call__(self, r) -> np.ndarray:
        """Chord at ``r`` (m); InputError for a radius outside the law's range."""
        r = np.asarray(r, dtype=float)
        lo, hi = self.span
        tol = 1e-9
        bad = (r < lo - tol) | (r > hi + tol)
        if np.any(bad):
            x = float(np.atleast_1d(r)[np.atleast_1d(bad)][0])
            raise InputError(f"station r = {x:g} m is outside the chord law ({lo:g}..{hi:g} m)",
                             option="--chord")
        if len(self.r_m) == 1:
            return np.full_like(r, self.chord_m[0])
        return np.interp(r, self.r_m, self.chord_m)

    def to_dict(self) -> dict:
        return {"r_m": list(self.r_m), "chord_m": list(self.chord_m)}


@dataclass
class Planform:
    """Result of :func:`design_planform`.

    table: DataFrame with :data:`airfoil_tool.wingtable.WING_COLUMNS` then :data:`EXTRA_COLUMNS`
        (``F`` loss factor, ``v_i_m_s`` induced velocity, ``W_m_s`` relative wind,
        ``bem_thrust_N_per_m`` / ``bem_torque_Nm_per_m`` per wing from the BEM, ``dr_m`` the
        annulus width, ``J`` the score of the chosen foil).
    totals: dict of floats (see :func:`design_planform`).
    inputs: every input, JSON-ready.
    warnings: warnings raised while designing (Re clamping, score flags...).
    bem: the :class:`airfoil_tool.bem.BemResult`.
    """

    table: "pd.DataFrame"  # noqa: F821
    totals: dict
    inputs: dict
    warnings: list = field(default_factory=list)
    bem: object = None

    def to_dict(self) -> dict:
        rows = []
        for rec in self.table.to_dict(orient="records"):
            rows.append({k: (v.item() if hasattr(v, "item") else v) for k, v in rec.items()})
        return {"inputs": self.inputs, "totals": self.totals, "table": rows, "warnings": list(self.warnings)}


def default_stations(r_root_m: float, r_tip_m: float, n_stations: int | None = None) -> np.ndarray:
    """Stations from root to tip, both included: ``n_stations`` evenly spaced, or (default) every
    0.05 m as in the paper's table (at least 2)."""
    if n_stations is None:
        n = max(2, int(round((r_tip_m - r_root_m) / DEFAULT_STATION_STEP_M)) + 1)
    else:
        n = int(n_stations)
        if n < 1:
            raise InputError(f"need at least 1 station, got {n_stations}", option="--n-stations")
    if n == 1:
        return np.array([0.5 * (r_root_m + r_tip_m)])
    return np.round(np.linspace(r_root_m, r_tip_m, n), 12)


def _fmt_list(rs) -> str:
    return ", ".join(f"{x:g}" for x in rs)


def design_planform(ps, omega_rad_s: float, r_root_m: float = 0.40, r_tip_m: float = 0.65,
                    stations_m: Sequence[float] | None = None, n_stations: int | None = None,
                    chord_law: ChordLaw | Sequence | None = None, foils: Sequence[str] | None = None,
                    foil: str | None = None, n_wings: int = 4, score_options=None,
                    rho: float = 1.225, mu: float = 1.81e-5, tip_loss: bool = True,
                    root_loss: bool = True, twist_limit_F: float | None = 0.5) -> Planform:
    """Design the radial section table of one wing (see the module docstring).

    ps: :class:`airfoil_tool.polars.model.PolarSet`.
    omega_rad_s: spin rate (> 0), rad/s. r_root_m < r_tip_m: wing root and tip radii, m.
    stations_m / n_stations: the stations (within root..tip) or their number (default every
        0.05 m, root and tip included). chord_law: :class:`ChordLaw` or (r, c) pairs
        (default the paper's). foils: candidate foils (default every foil of ``ps``);
        foil: one fixed foil (alpha* still from J at each Re). n_wings: B. score_options:
        :class:`airfoil_tool.scoring.ScoreOptions`. rho [kg/m^3], mu [Pa s].

    totals keys: ``lift_paper_N_per_wing`` (sum of 0.5 rho V^2 c Cl dr), ``lift_paper_N``
    (x B), ``thrust_N_per_wing`` and ``thrust_N`` (BEM, with inflow and loss), ``drag_torque_Nm``
    (BEM, all wings), ``power_W`` (= torque*omega), ``mean_v_i_m_s``, ``wing_area_m2`` (one
    wing, sum c dr), ``n_wings``, ``omega_rad_s``.
    """
    import pandas as pd

    from airfoil_tool import scoring
    from airfoil_tool.bem import solve_hover
    from airfoil_tool.wingtable import WING_COLUMNS

    omega = float(omega_rad_s)
    if not (math.isfinite(omega) and omega > 0):
        raise InputError(f"omega {omega_rad_s} rad/s must be > 0", option="--omega")
    if not (math.isfinite(r_root_m) and r_root_m >= 0):
        raise InputError(f"r_root {r_root_m} m must be >= 0", option="--r-root")
    if not (math.isfinite(r_tip_m) and r_tip_m > r_root_m):
        raise InputError(f"r_tip {r_tip_m:g} m must be greater than r_root {r_root_m:g} m", option="--r-tip")
    if int(n_wings) < 1:
        raise InputError(f"need at least 1 wing, got {n_wings}", option="--wings")
    for name, v in (("--rho", rho), ("--mu", mu)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{v} must be > 0", option=name)
    if foil is not None and foils is not None:
        raise InputError("give --foil or --foils, not both", option="--foil")
    if chord_law is None:
        law = ChordLaw.default()
    elif isinstance(chord_law, ChordLaw):
        law = chord_law
    else:
        pairs = sorted((float(a), float(b)) for a, b in chord_law)
        law = ChordLaw(tuple(p[0] for p in pairs), tuple(p[1] for p in pairs))
    if stations_m is not None and n_stations is not None:
        raise InputError("give --stations or --n-stations, not both", option="--stations")
    if stations_m is not None:
        r = np.asarray(sorted(float(x) for x in stations_m), dtype=float)
        if r.size == 0:
            raise InputError("no stations", option="--stations")
        if np.any(np.diff(r) <= 0):
            raise InputError("stations repeat", option="--stations")
        out = r[(r < r_root_m - 1e-12) | (r > r_tip_m + 1e-12)]
        if out.size:
            raise InputError(f"station(s) {_fmt_list(out)} m outside the wing {r_root_m:g}..{r_tip_m:g} m",
                             option="--stations")
    else:
        r = default_stations(r_root_m, r_tip_m, n_stations)
    c = law(r)
    if np.any(~(c > 0)):
        raise InputError("chord must be > 0 at every station", option="--chord")
    opts = score_options if score_options is not None else scoring.ScoreOptions()

    if foil is not None:
        cand = [ps.resolve(foil, option="--foil")]
    elif foils is not None:
        cand = [ps.resolve(f, option="--foils") for f in foils]
        if not cand:
            raise InputError("is empty", option="--foils")
    else:
        cand = list(ps.foils)
        if not cand:
            raise InputError("the polar set has no foil", option="--polars")

    V = omega * r
    re = rho * V * c / mu
    n = r.size
    chosen, a_star, cl, cd, J = [], np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    clamped: dict[str, list[float]] = {}
    with collect_warnings() as caught:
        for i in range(n):
            # Re coverage: list affected stations once per foil instead of a warning per call
            for f in cand:
                lo, hi = ps.re_range(f)
                if re[i] < lo * (1 - 1e-9) or re[i] > hi * (1 + 1e-9):
                    clamped.setdefault(f, []).append(float(r[i]))
            with collect_warnings() as inner:
                res = scoring.score_at_re(ps, float(re[i]), foils=cand, options=opts)
            for m in inner:  # Re clamping is reported once below, with the stations affected
                if "polar range" not in m:
                    warn(m)
            best = res.best.iloc[0]
            chosen.append(str(best["foil"]))
            a_star[i] = float(best["alpha_deg"])
            cl[i] = float(best["cl"])
            cd[i] = float(best["cd"])
            J[i] = float(best["J"])
            flags = [fl for fl in best["flags"] if fl != "re-clamped"]
            if flags:
                warn(f"station r = {r[i]:g} m (Re {re[i]:.4g}): {best['foil']} alpha* "
                     f"{a_star[i]:g} deg flagged {', '.join(flags)}")
        for f, rs in clamped.items():
            lo, hi = ps.re_range(f)
            warn(f"Re outside the polar coverage of {f} ({lo:.4g}..{hi:.4g}) at station(s) r = "
                 f"{_fmt_list(rs)} m; its polars were clamped there")
        if np.any(~np.isfinite(cl)) or np.any(~np.isfinite(cd)):
            raise InputError("the polar set gave no Cl/Cd at alpha* for some station")
        bad_cd = cd <= 0
        if np.any(bad_cd):
            raise InputError(f"Cd <= 0 at station(s) {_fmt_list(r[bad_cd])} m; the polars are not usable")
        alpha = np.radians(a_star)
        bem = solve_hover(r, c, omega, int(n_wings), r_root_m, r_tip_m, lambda _re, _a: (cl, cd),
                          alpha_rad=alpha, rho=rho, mu=mu, re_speed="omega_r",
                          tip_loss=tip_loss, root_loss=root_loss)
    phi_deg = np.degrees(bem.phi_rad)
    phi_pitch, limited = _twist_limit(phi_deg, bem.F, twist_limit_F)
    if limited.any():
        warn(f"twist limited at r = {_fmt_list(np.round(r[limited], 4))} m: the Prandtl factor there is "
             f"below {twist_limit_F:g} x its span maximum, where holding alpha* would twist the section up to "
             f"{np.max(a_star[limited] + phi_deg[limited]):.0f} deg; pitch uses the inflow angle of the "
             "nearest station with F >= that, so these stations fly below alpha*")
    q = 0.5 * rho * V ** 2 * c
    table = pd.DataFrame({
        "r_m": r, "V_m_s": V, "Re": re, "foil": chosen, "alpha_deg": a_star,
        "phi_deg": phi_deg, "pitch_deg": a_star + phi_pitch,
        "chord_m": c, "cl": cl, "cd": cd, "cl_cd": cl / cd,
        "lift_N_per_m": q * cl, "drag_N_per_m": q * cd,
        "F": bem.F, "v_i_m_s": bem.v_i_m_s, "W_m_s": bem.W_m_s,
        "bem_thrust_N_per_m": bem.dT_dr_N_per_m, "bem_torque_Nm_per_m": bem.dQ_dr_Nm_per_m,
        "dr_m": bem.dr_m, "J": J, "twist_limited": limited,
    })[WING_COLUMNS + EXTRA_COLUMNS]
    B = int(n_wings)
    lift_w = float(np.sum(table["lift_N_per_m"].to_numpy() * bem.dr_m))
    totals = {
        "n_wings": B, "omega_rad_s": omega,
        "lift_paper_N_per_wing": lift_w, "lift_paper_N": B * lift_w,
        "thrust_N_per_wing": bem.thrust_N / B, "thrust_N": bem.thrust_N,
        "drag_torque_Nm": bem.torque_Nm, "power_W": bem.power_W,
        "mean_v_i_m_s": bem.mean_v_i_m_s,
        "wing_area_m2": float(np.sum(c * bem.dr_m)),
        "foils_used": sorted(set(chosen)),
    }
    totals["as_built"] = _as_built(ps, table, omega, B, r_root_m, r_tip_m, rho, mu, tip_loss, root_loss,
                                   bem if not limited.any() else None)
    inputs = {
        "omega_rad_s": omega, "r_root_m": float(r_root_m), "r_tip_m": float(r_tip_m),
        "stations_m": [float(x) for x in r], "chord_law": law.to_dict(),
        "candidate_foils": cand, "fixed_foil": cand[0] if foil is not None else None,
        "n_wings": B, "rho_kg_m3": float(rho), "mu_Pa_s": float(mu),
        "score_options": {"weights": list(opts.weights), "norm": opts.norm, "cpmin": opts.cpmin,
                          "alpha_range_deg": list(opts.alpha_range_deg) if opts.alpha_range_deg else None},
        "tip_loss": bool(tip_loss), "root_loss": bool(root_loss),
        "re_definition": "Re = rho*omega*r*c/mu (V = omega*r)",
    }
    for m in caught:  # pass them on through the one channel (the CLI shows them)
        warn(m)
    return Planform(table=table, totals=totals, inputs=inputs, warnings=list(caught), bem=bem)
