"""The paper's whole design chain (``airfoil design``): check, compute, write.

    DESIGN.toml --load_design--> DesignConfig                         (designcfg: form of the file)
      check                    -> vehicle, wing count, air, rotor geometry, score and polar settings
      blend parents            -> franky, franky-2 (geometry.blend)              [Sec. Custom Airfoil Generation]
      polars for every foil    -> reused by identity (bundled, store), the rest computed [Sec. Candidate Airfoils]
      screen by Cl/Cd          -> shortlist (scoring.screen)
      J-score per Re           -> alpha*, winner per Re (scoring.score)          [Sec. Re-Specific Optimization]
      planform at omega        -> wing table, pitch from induced inflow, loft    [Sec. Wing Planform Design]
      match spin               -> redesign at the spin rate the wing trims at  (``[planform] match_spin``)
      simulate                 -> the vehicle, both aero models                  [Sec. MuJoCo Simulation]
      design-point checks      -> flown spin, lift and alpha against the design  (``[checks]``)
    --> DesignResult --write_design--> report.md, report.html and every step's files

:func:`compute_design` runs the chain and returns a :class:`DesignResult`; it writes no file
(polars it computes are kept in the polar store, :mod:`airfoil_tool.polars.store`).
:func:`write_design` writes that result into a folder: it first works out every output path and
refuses (before writing anything) if one exists and ``force`` is false; the files are written into
a scratch folder inside the output folder and moved into place at the end, so a failure leaves the
folder as it was. :func:`run_design` is the two in a row.

The rotor comes from the vehicle: the wing count is the vehicle's ``[wings] count`` (a design that
sets ``[planform] wings`` to another value is refused), the air is the vehicle's ``[air]``, and a
vehicle that states its wing tip (``[wings] r_tip_m``) must agree with ``[planform] r_tip_m``.

Errors of a library stage name the field it checked; each stage runs inside
:func:`~airfoil_tool.errors.fields_named` with the map of :data:`KEYS`, so the message names the
design file and the key the value came from.
"""

from __future__ import annotations

import os
import shutil

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from airfoil_tool.designcfg import DesignConfig
from airfoil_tool.errors import InputError, SolverError, collect_warnings, fields_named, warn
from airfoil_tool.ids import foil_key

if TYPE_CHECKING:
    from airfoil_tool.columns import Columns
    from airfoil_tool.design_checks import DesignCheck, SpinMatch
    from airfoil_tool.geometry import Airfoil
    from airfoil_tool.loft import WingMesh
    from airfoil_tool.fabrication.job import PrintJob
    from airfoil_tool.optimize_report import SearchOutcome
    from airfoil_tool.planform import Planform
    from airfoil_tool.polars.model import PolarSet
    from airfoil_tool.polars.store import PolarProvenance
    from airfoil_tool.scoring import ScoreOptions, ScoreResult
    from airfoil_tool.sim.run import SimResult
    from airfoil_tool.sim.vehicle import Vehicle

Progress = Callable[[str, int, int], None]
Log = Callable[[str], None]

#: library field -> design-file key, per stage (what an error of that stage is renamed to)
KEYS: dict[str, dict[str, str]] = {
    "blend": {"ratio": "[blend] ratios", "method": "[blend] method", "name": "[blend] names"},
    "polars": {"re": "[polars] re", "alpha_deg": "[polars] alpha_deg", "alphas_deg": "[polars] alpha_deg",
               "ncrit": "[polars] ncrit",
               "backend": "[polars] backend", "workers": "[polars] workers",
               "paths": "[polars] paths"},
    "screen": {"re_range": "[screen] re_min, re_max", "alpha_range_deg": "[screen] alpha_min_deg, alpha_max_deg",
               "min_cl": "[screen] min_cl", "k": "[screen] keep", "foils": "[candidates] foils",
               "always_keep": "[screen] always_keep"},
    "score": {"weights": "[score] weights", "norm": "[score] norm", "cpmin": "[score] cpmin",
              "re": "[score] re_start, re_stop, re_step", "res": "[score] re_start, re_stop, re_step",
              "foils": "[screen] always_keep"},
    "planform": {"omega_rad_s": "[planform] omega_rad_s", "chord_law": "[planform] chord_r_m, chord_m",
                 "chord_m": "[planform] chord_m", "r_root_m": "[planform] r_root_m",
                 "r_tip_m": "[planform] r_tip_m", "n_stations": "[planform] n_stations",
                 "stations_m": "[planform] n_stations", "n_wings": "[planform] wings",
                 "twist_limit_F": "[planform] twist_limit_F", "foils": "[screen] always_keep",
                 "weights": "[score] weights", "norm": "[score] norm", "cpmin": "[score] cpmin"},
    "loft": {"units": "[planform] units", "winglet_m": "[planform] winglet_height_m"},
    "fabrication": {"bed_m": "[fabrication] bed_mm", "te_min_m": "[fabrication] te_min_mm",
                    "spar_diameter_m": "[fabrication] spar_mm", "spar_x_c": "[fabrication] spar_at",
                    "wall_m": "[fabrication] wall_mm", "mount": "[fabrication] mount",
                    "mirror": "[fabrication] mirror", "winglet_m": "[planform] winglet_height_m"},
    "simulate": {"duration_s": "[simulate] duration_s", "dt_s": "[simulate] dt_s",
                 "aero": "[simulate] aero", "vehicle": "[simulate] vehicle"},
}


@dataclass(frozen=True)
class DesignResult:
    """Everything :func:`compute_design` produced (no file written yet).

    foils: display id -> Airfoil of every foil of the study (candidates and blends);
    parents, blends: the two parent foils and the blends built from them;
    polarset: the PolarSet every stage used; polar_runs: the backend runs of this computation;
    polar_provenance: where each (foil, Re) polar came from (bundled, user, store, computed...;
    the computed ones are copied under ``polars/`` by :func:`write_design`);
    screen: the table of :func:`airfoil_tool.scoring.screen` (Columns); shortlist: the foils scored;
    scores / scores_other: ScoreResult per Re under the configured Cp,min sense and the other;
    n_wings: the wing count (the vehicle's); rho_kg_m3, mu_Pa_s: the vehicle's air;
    planform: the designed wing; mesh: its loft; sims: run label -> SimResult;
    spin_match: the spin-matching loop (:class:`~airfoil_tool.design_checks.SpinMatch`; None when
    ``[planform] match_spin`` is false); design_checks: the design-point checks of the flown
    design (:mod:`airfoil_tool.design_checks`); flown_label: the run they judge;
    timings_s: wall time per stage [s]; optimized: the vehicle-level search of ``[optimize]``
    beside the chain (:class:`~airfoil_tool.optimize_report.SearchOutcome`; None unless asked for);
    print_job: the print-ready pieces of ``[fabrication]`` (:class:`~airfoil_tool.fabrication.job.PrintJob`;
    None unless ``[fabrication] print``); print_slicing: PrusaSlicer's estimate for those pieces
    (:func:`airfoil_tool.fabrication.slicer.slice_job`; None unless ``[fabrication] slice``);
    flown_vehicle: the vehicle flying the designed wing (:func:`flying_vehicle`), the same as
    ``vehicle`` unless the vehicle file states ``mass_without_wings_kg``.
    """

    config: DesignConfig
    vehicle: "Vehicle"
    n_wings: int
    rho_kg_m3: float
    mu_Pa_s: float
    parents: tuple["Airfoil", "Airfoil"]
    blends: dict[str, "Airfoil"]
    foils: dict[str, "Airfoil"]
    polarset: "PolarSet"
    polar_runs: tuple
    polar_provenance: tuple["PolarProvenance", ...]
    screen: "Columns"
    shortlist: tuple[str, ...]
    score_options: "ScoreOptions"
    scores: tuple["ScoreResult", ...]
    scores_other: tuple["ScoreResult", ...]
    planform: "Planform"
    mesh: "WingMesh"
    sims: dict[str, "SimResult"]
    spin_match: "SpinMatch | None" = None
    design_checks: tuple["DesignCheck", ...] = ()
    flown_label: str = ""
    timings_s: dict[str, float] = field(default_factory=dict)
    optimized: "SearchOutcome | None" = None
    print_job: "PrintJob | None" = None
    print_slicing: dict | None = None
    flown_vehicle: "Vehicle | None" = None

    @property
    def design_vehicle(self) -> "Vehicle":
        """The vehicle the design wing's runs fly: :attr:`flown_vehicle` (the airframe plus the designed
        wings' mass, :func:`flying_vehicle`), or :attr:`vehicle` when that is unknown."""
        return self.flown_vehicle if self.flown_vehicle is not None else self.vehicle

    @property
    def computed_polars(self) -> list["PolarProvenance"]:
        """The provenance of the polars computed by this run."""
        return [p for p in self.polar_provenance if p.origin == "computed"]

    @property
    def spin_history(self) -> tuple[tuple[float, float], ...]:
        """(design omega, reached omega) [rad/s] of every spin-matching pass."""
        if self.spin_match is None:
            return ()
        return tuple((p.design_omega_rad_s, p.reached_omega_rad_s) for p in self.spin_match.passes)

    @property
    def failed_checks(self) -> list[str]:
        """``"<run>: <check>"`` of every failed check of the design wing's runs, then
        ``"design point: <check>"`` of every failed design-point check."""
        out = []
        for label, r in self.sims.items():
            if label.startswith("design"):
                out += [f"{label}: {c['name']}" for c in r.checks if not c["ok"]]
        out += [f"design point: {c.name}" for c in self.design_checks if not c.ok]
        return out + (self.optimized.failed_checks if self.optimized is not None else [])


# --------------------------------------------------------------------------------- check

def design_vehicle(cfg: DesignConfig) -> "Vehicle":
    """The vehicle of ``[simulate] vehicle`` (a preset name, or a TOML file beside the design)."""
    from airfoil_tool.sim.vehicle import load_vehicle

    name = cfg["simulate"]["vehicle"]
    p = cfg.base_dir / name
    try:
        return load_vehicle(str(p) if p.suffix == ".toml" and p.is_file() else name)
    except InputError as e:
        if e.path is not None:   # an error inside the vehicle file names that file and its key
            raise
        raise InputError(f"[simulate] vehicle: {e.message}", path=cfg.source) from None


def _wing_count(cfg: DesignConfig, vehicle: "Vehicle") -> int:
    """The vehicle's ``[wings] count``; refused when the design file sets another value."""
    own = cfg["planform"]["wings"]
    n = vehicle.wings.count
    who = f"vehicle '{cfg['simulate']['vehicle']}' ([wings] count = {n})"
    if own is not None and own != n:
        raise InputError(f"[planform] wings = {own} does not match {who}; leave [planform] wings out "
                         "to take the vehicle's count", path=cfg.source)
    if n < 1:
        raise InputError(f"[simulate] vehicle: {who} has no wings to design", path=cfg.source)
    return n


def _rotor(cfg: DesignConfig, n_wings: int):
    """The rotor geometry of ``[planform]`` (radii, stations, chord law) with ``n_wings`` wings."""
    from airfoil_tool.rotor import ChordLaw, Rotor

    p = cfg["planform"]
    with fields_named(KEYS["planform"], as_keys=True, path=cfg.source):
        law = ChordLaw(tuple(p["chord_r_m"]), tuple(p["chord_m"]))
        return Rotor.from_chord_law(n_wings, p["r_root_m"], p["r_tip_m"], law, n_stations=p["n_stations"])


def _air(vehicle: "Vehicle"):
    from airfoil_tool.rotor import Air

    return Air(vehicle.density_kg_m3, vehicle.viscosity_Pa_s)


def _check(cfg: DesignConfig, vehicle: "Vehicle") -> int:
    """Everything that can be checked before any computation; returns the wing count."""
    n_wings = _wing_count(cfg, vehicle)
    p = cfg["planform"]
    tip = vehicle.wings.r_tip_m
    if tip is not None and abs(tip - p["r_tip_m"]) > 1e-9:
        raise InputError(f"[planform] r_tip_m = {p['r_tip_m']:g} m does not match vehicle "
                         f"'{cfg['simulate']['vehicle']}' ([wings] r_tip_m = {tip:g} m)", path=cfg.source)
    from airfoil_tool.geometry import check_blend_args

    b = cfg["blend"]
    with fields_named(KEYS["blend"], as_keys=True, path=cfg.source):
        for r in b["ratios"]:
            check_blend_args(r, b["method"])
    _rotor(cfg, n_wings)
    _air(vehicle)
    _score_options(cfg)
    polar_settings(cfg)
    return n_wings


def _score_options(cfg: DesignConfig) -> "ScoreOptions":
    from airfoil_tool.scoring import ScoreOptions

    s = cfg["score"]
    with fields_named(KEYS["score"], as_keys=True, path=cfg.source):
        return ScoreOptions(weights=tuple(s["weights"]), norm=s["norm"], cpmin=s["cpmin"]).validate()


# ------------------------------------------------------------------------------- stages

def _foils(cfg: DesignConfig):
    """Parents, blends and every foil of the study by id (blends built from their parents)."""
    from airfoil_tool.geometry import blend, load_foil

    b = cfg["blend"]

    def load(fid: str, key: str):
        try:
            return load_foil(fid)
        except InputError as e:
            if e.path is not None:
                raise
            raise e.renamed(key=key, path=cfg.source) from None

    a, bb = load(b["parent_a"], "[blend] parent_a"), load(b["parent_b"], "[blend] parent_b")
    with fields_named(KEYS["blend"], as_keys=True, path=cfg.source):
        blends = {n: blend(a, bb, r, method=b["method"], name=n) for n, r in zip(b["names"], b["ratios"])}
    foils = {}
    for fid in cfg["candidates"]["foils"]:
        hit = [n for n in blends if foil_key(n) == foil_key(fid)]
        foils[fid] = blends[hit[0]] if hit else load(fid, "[candidates] foils")
    for n, f in blends.items():  # blends are part of the study even when not listed
        if not any(foil_key(n) == foil_key(k) for k in foils):
            foils[n] = f
    return (a, bb), blends, foils


def polar_settings(cfg: DesignConfig):
    """The polar request of ``[polars]``: alpha grid, Ncrit, backend."""
    from airfoil_tool.polars.identity import PolarSettings

    pc = cfg["polars"]
    a0, a1, da = pc["alpha_deg"]
    from airfoil_tool.polars.identity import alpha_grid

    with fields_named(KEYS["polars"], as_keys=True, path=cfg.source):
        alphas = alpha_grid(a0, a1, da)
        return PolarSettings(alphas_deg=alphas, ncrit=pc["ncrit"], backend=pc["backend"])


def _polar_set(cfg: DesignConfig, foils: dict, progress: Callable[[int, int], None] | None):
    """One polar per (foil, Re of ``[polars] re``) at the design's settings.

    A polar is reused only when its identity (foil geometry, Re, Ncrit, alpha grid, backend...)
    equals the request: from the bundled polars, the folders of ``[polars] paths`` (whose polars
    without a sidecar are also taken when their foil, Re, Ncrit and Mach agree), or the polar
    store; the rest is computed and kept in the store
    (:func:`airfoil_tool.polars.store.gather_polars`). Returns (PolarSet, runs, provenance per
    (foil, Re)). Nothing is written in the design's output folder.
    """
    from airfoil_tool.polars.store import PolarSource, bundled_source, gather_polars

    pc = cfg["polars"]
    settings = polar_settings(cfg)
    sources = [bundled_source()] if bundled_source().path.exists() else []
    for extra in pc["paths"]:
        sources.append(PolarSource(cfg.base_dir / extra, "user", trust_unknown=True))
    done = []

    def on_done(run):
        done.append(run)
        if progress is not None:
            progress(len(done), 0)

    with fields_named(KEYS["polars"], as_keys=True, path=cfg.source):
        g = gather_polars(foils, pc["re"], settings, sources=sources, workers=pc["workers"] or None,
                          on_done=on_done)
    if done and progress is not None:
        progress(len(done), len(done))
    made = g.computed
    if made:
        warn(f"computed {len(made)} missing polars with {settings.backend} "
             f"({', '.join(sorted({p.foil for p in made}))})")
    for p in g.failed:
        warn(f"polar of {p.foil} at Re {p.re:g} failed: {p.error}")
    have = {foil_key(f) for f in g.polars.foils}
    for fid in foils:
        lost = [p for p in g.failed if foil_key(p.foil) == foil_key(fid)]
        if lost and foil_key(fid) not in have:
            key = "[blend] names" if fid in cfg["blend"]["names"] else "[candidates] foils"
            why = "; ".join(f"Re {p.re:g}: {p.error}" for p in lost[:3])
            more = f" and {len(lost) - 3} more" if len(lost) > 3 else ""
            raise SolverError(f"{key}: no polar of '{fid}' could be computed with {settings.backend} "
                              f"({why}{more})", path=cfg.source)
    return g.polars, g.runs, g.provenance


def _build_planform(cfg: DesignConfig, ps, vehicle: "Vehicle", omega_rad_s: float, foils,
                    score_options, n_wings: int) -> "Planform":
    """The wing of ``cfg`` at ``omega_rad_s`` on ``vehicle`` (its wing count and air); the one
    call of :func:`airfoil_tool.planform.design_planform`."""
    from airfoil_tool.planform import design_planform

    rotor = _rotor(cfg, n_wings)
    with fields_named(KEYS["planform"], as_keys=True, path=cfg.source):
        return design_planform(ps, omega_rad_s, rotor, air=_air(vehicle), foils=list(foils),
                               score_options=score_options,
                               twist_limit_F=cfg["planform"]["twist_limit_F"] or None,
                               swirl=bool(vehicle.wings.swirl) and _flown_aero(cfg) == "bemt")


#: :attr:`~airfoil_tool.sim.vehicle.Vehicle.wings_mass_basis` of the designed wing flown with ``[fabrication]``
PRINTED_WING_BASIS = "the mass model of the printed wing ([fabrication], airfoil_tool.mass)"


def flying_vehicle(vehicle: "Vehicle", table, foils: dict, job=None) -> "Vehicle":
    """``vehicle`` flying the designed wing ``table`` (its own blends ``foils`` as sections).

    A vehicle that states its airframe (``mass_without_wings_kg``) flies the airframe plus
    ``n_wings`` x one printed wing of ``job`` (the :class:`~airfoil_tool.fabrication.job.PrintJob` of
    ``[fabrication]``: ``job.mass.total_kg``, the pieces and the spar as those options print them), or
    without a job the mass model of the table (:func:`airfoil_tool.sim.vehicle.with_wing_table`, printed
    as the vehicle's ``[wings] print_*``). A vehicle with only ``mass_kg`` is returned unchanged.
    """
    from airfoil_tool.loft import foil_coords_from
    from airfoil_tool.mass import material_text
    from airfoil_tool.sim.vehicle import with_wing_table, with_wings_mass

    if vehicle.mass_without_wings_kg is None:
        return vehicle
    if job is not None:
        return with_wings_mass(vehicle, vehicle.wings.count * float(job.mass.total_kg), PRINTED_WING_BASIS)
    return with_wing_table(vehicle, table, foil_coords_from(foils),
                           f"the mass model of the designed wing, {material_text(vehicle.wings.material)}")


def _trim(cfg: DesignConfig, vehicle, wing, ps, aero: str):
    """The trim (:func:`airfoil_tool.trim.trim`) of ``vehicle`` with the wing table ``wing``: the wing
    model the flight of :func:`_simulate` builds (:func:`airfoil_tool.sim.run.build_wing_model`, the
    same rotor, air, sections and ``aero`` model) and its spinning equilibrium."""
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.trim import trim

    with fields_named(KEYS["simulate"], as_keys=True, path=cfg.source):
        return trim(vehicle, build_wing_model(vehicle, wing, ps, aero))


def _simulate(cfg: DesignConfig, vehicle, wing, ps, aero: str, progress=None):
    from airfoil_tool.sim.run import simulate

    sim = cfg["simulate"]
    with fields_named(KEYS["simulate"], as_keys=True, path=cfg.source):
        return simulate(vehicle, wing=wing, polars=ps, aero=aero, duration_s=sim["duration_s"],
                        dt_s=sim["dt_s"], progress=progress)


@dataclass(frozen=True)
class Reached:
    """The spin rate a wing reaches on the vehicle [rad/s] and how it was found (``method``:
    ``trim`` or ``flight``, :data:`~airfoil_tool.design_checks.SPIN_METHODS`); ``reason``: why it
    was flown rather than trimmed; ``sim``: the flight's SimResult (None for a trim)."""

    omega_rad_s: float
    method: str
    reason: str = ""
    sim: "SimResult | None" = None


def flight_only_reason(vehicle: "Vehicle") -> str:
    """Why the trim (:func:`airfoil_tool.trim.trim`) cannot stand in for the flight of ``vehicle``
    (its equilibrium is not the flight's steady state), or ``""`` when it can.

    The trim solves the torque balance of the level, still hover; the time-stepped flight
    (:func:`airfoil_tool.sim.run.simulate`) settles there unless the vehicle's ``[[events]]`` change
    the flight (a lost motor, an altitude step, a gust: its steady state is the one after them) or
    its ``[drag] prop_drag_s_m`` adds a torque that the trim balances and the flight leaves out.
    """
    if vehicle.events:
        return "the vehicle's [[events]] change its flight, so its steady state is not the trim's hover"
    if vehicle.drag.prop_drag_s_m:
        return ("the flight leaves out the propellers' in-plane drag ([drag] prop_drag_s_m) that the "
                "trim balances")
    return ""


def reach_spin(cfg: DesignConfig, vehicle: "Vehicle", table, ps, aero: str, fly) -> Reached:
    """The spin rate the wing ``table`` reaches on ``vehicle`` (the vehicle flying it) with the
    ``aero`` model: its trim (the flight's own wing model, :func:`_trim`), or, where the trim does
    not stand in for the flight (:func:`flight_only_reason`) or finds no equilibrium (a motor past
    its thrust limit, no torque balance, a jump of the wing loads), its flight ``fly(vehicle, table)``
    -> SimResult: the time-stepped run then shows where the vehicle really goes."""
    why = flight_only_reason(vehicle)
    if not why:
        t = _trim(cfg, vehicle, table, ps, aero)
        if t.ok:
            return Reached(t.omega_rad_s, "trim")
        why = f"no trim: {t.reason}"
    sim = fly(vehicle, table)
    return Reached(float(sim.steady["yaw_rate_rad_s"]), "flight", why, sim)


def _match_spin(build, omega0: float, reach, say, *, relax: float = 0.5, tol_rad_s: float = 0.01,
                max_passes: int = 8):
    """Redesign the wing at the spin rate it reaches until the two agree.

    The wing designed at omega_k reaches omega_r on the vehicle, where the motor yaw torque
    balances the wing drag torque (``reach(table)`` -> :class:`Reached`: the trim of the designed
    wing, or its flight where the trim does not stand in for it; the ``bemt`` model holds the built
    pitch); g(omega_k) = omega_r - omega_k. Until g changes sign the next design rate is
    omega_k + relax*g (relaxed: the foil chosen per station changes in steps, so omega_r jumps
    with omega_k, and neither the plain iteration nor a secant step is safe). Once two designs
    bracket the root (g > 0 at one, g < 0 at the other), the next rate is the false-position point
    of the bracket, kept inside its middle half, so the bracket shrinks on every pass. The loop
    stops when

    * a pass reaches within ``tol_rad_s`` of its design rate (``converged``);
    * the bracket is narrower than ``tol_rad_s`` while both ends still miss: g jumps across zero
      there (a foil change), no design reaches its own rate and the plain loop would alternate
      between the two; the one with the smaller |g| is kept (``cycle``); a design rate met twice
      is the same cycle;
    * after ``max_passes`` passes (``not converged``; the pass with the smallest |g| is kept).

    The warnings of each pass (of ``build`` and ``reach``: twist-limited stations, gaps in the
    polars) are held back; those of the kept pass are emitted once the loop ends, so a user reads
    about the wing kept, not about every wing tried.

    Returns (planform, SimResult of its flight or None when the kept pass was trimmed,
    :class:`~airfoil_tool.design_checks.SpinMatch`); the planform is the design of the kept pass.
    """
    from airfoil_tool.design_checks import SpinMatch, SpinPass

    om = float(omega0)
    passes: list[SpinPass] = []
    made: list[tuple] = []
    pos = neg = None          # passes with g > 0 and g < 0 nearest to the root seen so far

    def done(status, kept, partner=None):
        for note in made[kept][2]:
            warn(note)
        m = SpinMatch(tuple(passes), kept, status, tol_rad_s, max_passes, partner)
        if status == "not converged":
            warn(f"match spin: {m.describe()}")
        else:
            say(f"match spin: {m.describe()}")
        return made[kept][0], made[kept][1], m

    def closest(cands):
        return min(cands, key=lambda i: abs(passes[i].residual_rad_s))

    for k in range(max_passes):
        with collect_warnings() as noted:
            pf = build(om)
            got = reach(pf.table)
        w = float(got.omega_rad_s)
        passes.append(SpinPass(om, w, got.method, got.reason))
        made.append((pf, got.sim, noted))
        say(f"match spin: pass {k + 1}: designed at {om:.3f} rad/s, {passes[-1].verb} {w:.3f} rad/s"
            + (f" ({got.reason})" if got.reason else ""))
        g = w - om
        if abs(g) <= tol_rad_s:
            return done("converged", k)
        if g > 0 and (pos is None or om > passes[pos].design_omega_rad_s):
            pos = k
        if g < 0 and (neg is None or om < passes[neg].design_omega_rad_s):
            neg = k
        if pos is not None and neg is not None:
            a, b = passes[pos], passes[neg]
            lo, hi = sorted((a.design_omega_rad_s, b.design_omega_rad_s))
            if hi - lo <= tol_rad_s:
                best = closest([pos, neg])
                return done("cycle", best, neg if best == pos else pos)
            ga, gb = a.residual_rad_s, b.residual_rad_s
            x = a.design_omega_rad_s - ga * (b.design_omega_rad_s - a.design_omega_rad_s) / (gb - ga)
            nxt = min(max(x, lo + 0.25 * (hi - lo)), hi - 0.25 * (hi - lo))
        else:
            nxt = om + relax * g
        seen = [i for i, p in enumerate(passes) if abs(p.design_omega_rad_s - nxt) <= 1e-9 * max(1.0, nxt)]
        if seen:
            best = closest([seen[0], k])
            return done("cycle", best, k if best == seen[0] else seen[0])
        om = nxt
    return done("not converged", closest(range(len(passes))))


def _other_sense(opts):
    return replace(opts, cpmin="penalize" if opts.cpmin == "reward" else "reward")


def _flown_aero(cfg: DesignConfig) -> str:
    """The aero model that flies the design wing for the spin match and the design-point checks:
    ``bemt`` (it flies the built pitch) when the design runs it, else its first model."""
    aero = cfg["simulate"]["aero"]
    return "bemt" if "bemt" in aero else aero[0]


def flown_label(cfg: DesignConfig) -> str:
    """The label of the simulation run the design-point checks judge (see :func:`sim_runs`)."""
    return f"design wing, {_flown_aero(cfg)} aero"


def sim_runs(cfg: DesignConfig) -> list[tuple[str, str, bool]]:
    """The simulation runs of a design: (label, aero model, flies the design wing)."""
    runs = [(f"design wing, {a} aero", a, True) for a in cfg["simulate"]["aero"]]
    runs.append(("paper wing, paper aero", "paper", False))   # the paper's own table: the reproduction
    return runs


def _tag(label: str) -> str:
    return label.replace(",", "").replace(" ", "_")


# ------------------------------------------------------------------------------ compute

def compute_design(cfg: DesignConfig, vehicle: "Vehicle | None" = None, *, optimize: bool = False,
                   progress: Progress | None = None, log: Log | None = None,
                   scored: Callable[[Scored], None] | None = None,
                   built: Callable[["Planform", "WingMesh"], None] | None = None) -> DesignResult:
    """Run the design chain of ``cfg`` and return every result; no file is written.

    ``vehicle`` defaults to the one of ``[simulate] vehicle``. Checks come first (the vehicle,
    the wing count against it, the rotor geometry, the score options), so a bad value fails before
    any polar is computed. ``progress(stage, done, total)`` reports long steps (polar generation,
    simulation; ``total`` is 0 while unknown); ``log(line)`` receives one line per finished
    stage. No file is written in any output folder; polars it has to compute are kept in the
    polar store (:mod:`airfoil_tool.polars.store`), so a later design does not compute them again.
    ``scored(Scored)`` is called once the foils are scored, before the wing is designed (what is
    known by then: :class:`Scored`). ``built(planform, mesh)`` is called once the wing is final
    (after the spin matching and the loft), before it is flown.
    With ``optimize`` the vehicle-level search of ``[optimize]`` runs last on the same vehicle and
    polars (:func:`airfoil_tool.optimize_report.run_search`), with the chain's wing in its comparison.
    """
    from airfoil_tool import scoring
    from airfoil_tool.ids import resolve_foil

    if vehicle is None:
        vehicle = design_vehicle(cfg)
    n_wings = _check(cfg, vehicle)
    opts = _score_options(cfg)
    fab_opts = fabrication_options(cfg)
    spec = grid = None
    if optimize:
        from airfoil_tool.optimize import spec_from_design

        spec = spec_from_design(cfg)
    say = log or (lambda s: None)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()

    def lap(name):
        nonlocal t0
        t = time.perf_counter()
        timings[name] = t - t0
        t0 = t

    # 1. blends
    parents, blends, foils = _foils(cfg)
    lap("blend")
    say("blend: " + ", ".join(f"{n} ({100 * f.max_thickness[0]:.1f}% thick, {100 * f.max_camber[0]:.1f}% camber)"
                              for n, f in blends.items()))

    # 2. polars
    ps, runs, provenance = _polar_set(cfg, foils, (lambda d, n: progress("polars", d, n)) if progress else None)
    with fields_named(KEYS["screen"], as_keys=True, path=cfg.source):
        study = [resolve_foil(fid, ps.foils, field="foils") for fid in foils]
    if spec is not None:
        from airfoil_tool.optimize import OPTIMIZE_KEYS

        with fields_named(OPTIMIZE_KEYS, as_keys=True, path=cfg.source):
            for f in spec.foils:
                ps.resolve(f, field="foils")
        from airfoil_tool.blend_grid import grid_of_design

        made: list = []

        def grid_done(run):
            made.append(run)
            if progress is not None:
                progress("blend grid", len(made), 0)

        grid = grid_of_design(cfg, polar_settings(cfg), on_done=grid_done)
        if grid is not None:
            say(f"blend grid: {len(grid.ratios)} blends of {grid.parents[0]} and {grid.parents[1]}, "
                f"{grid.computed} polars computed in {grid.wall_s:.1f} s"
                + (f", {len(grid.failed)} failed" if grid.failed else ""))
    lap("polars")
    say(f"polars: {len(ps.polars)} polars for {len(study)} foils "
        f"({sum(p.origin == 'computed' for p in provenance)} computed now)")

    # 3. screening
    sc = cfg["screen"]
    with fields_named(KEYS["screen"], as_keys=True, path=cfg.source):
        scr = scoring.screen(ps, (sc["re_min"], sc["re_max"]), (sc["alpha_min_deg"], sc["alpha_max_deg"]),
                             min_cl=sc["min_cl"] or None, k=sc["keep"], foils=study)
        shortlist = scoring.kept_foils(scr)
        for extra in sc["always_keep"]:
            name = resolve_foil(extra, ps.foils, field="always_keep")
            if name not in shortlist:
                shortlist.append(name)
    lap("screen")
    say(f"screen: kept {', '.join(shortlist)}")

    # 4. J-score per Re
    s = cfg["score"]
    res_list = list(np.round(np.arange(s["re_start"], s["re_stop"] + 0.5 * s["re_step"], s["re_step"]), 6))
    with fields_named(KEYS["score"], as_keys=True, path=cfg.source):
        scores = scoring.score(ps, res_list, foils=shortlist, options=opts)
        scores_other = scoring.score(ps, res_list, foils=shortlist, options=_other_sense(opts))
    lap("score")
    say("score: " + ", ".join(f"{r.re / 1e3:g}k {r.winner}" for r in scores))
    if scored is not None:
        scored(Scored(config=cfg, parents=parents, blends=blends, polarset=ps, shortlist=tuple(shortlist),
                      score_options=opts, scores=tuple(scores), scores_other=tuple(scores_other)))

    # 5. planform and loft
    p = cfg["planform"]

    def build(omega):
        return _build_planform(cfg, ps, vehicle, omega, shortlist, opts, n_wings)

    n_steps = int(round(cfg["simulate"]["duration_s"] / cfg["simulate"]["dt_s"]))
    passes_run: list[int] = []

    # a vehicle that states its airframe flies the designed wing's own mass: with [fabrication] the printed
    # wing's (each flown table is made print-ready once), else the mass model of the table
    printed: list = []      # (table, PrintJob) of the last table made print-ready

    def job_of(table):
        if fab_opts is None:
            return None
        if not printed or printed[-1][0] is not table:
            printed[:] = [(table, _fabricate_table(cfg, table, foils, fab_opts))]
        return printed[-1][1]

    def flying(table):
        if vehicle.mass_without_wings_kg is None:
            return vehicle
        return flying_vehicle(vehicle, table, foils, job_of(table))

    flown_aero = _flown_aero(cfg)

    def fly(veh, table):
        stage = f"match spin: pass {passes_run[-1]}"
        cb = (lambda k: progress(stage, k, n_steps)) if progress else None
        return _simulate(cfg, veh, table, ps, flown_aero, cb)

    def reach(table):
        passes_run.append(len(passes_run) + 1)
        return reach_spin(cfg, flying(table), table, ps, flown_aero, fly)

    spin_match = flown = None
    from airfoil_tool.sim.run import load_engine

    load_engine("auto", n_steps)      # the flights need it; the spin match's BEM solves gain from it
    if p["match_spin"]:
        pf, flown, spin_match = _match_spin(build, p["omega_rad_s"], reach, say)
    else:
        pf = build(p["omega_rad_s"])
    mesh = _loft(cfg, pf, foils)
    if built is not None:
        built(pf, mesh)
    job = job_of(pf.table)
    flown_vehicle = flying(pf.table)
    lap("planform")
    slicing = None
    if job is not None and cfg["fabrication"]["slice"]:
        slicing = _slice(job)
        lap("slice")
        say(f"slice: {slicing['print_time']} of printing, {slicing['filament_g']:.0f} g of filament per wing "
            f"({100 * slicing['support_fraction']:.1f} % support)")
    say(f"planform: {pf.totals['thrust_N']:.2f} N from {n_wings} wings at {pf.totals['omega_rad_s']:.4g} rad/s")

    # 6. simulation (a kept spin-matching pass that was flown is that run already)
    sims = {}
    for label, aero, design_wing in sim_runs(cfg):
        if design_wing and aero == flown_aero and flown is not None:
            r = flown
        else:
            cb = (lambda k, _l=label: progress(f"simulate ({_l})", k, n_steps)) if progress else None
            r = _simulate(cfg, flown_vehicle if design_wing else vehicle, pf.table if design_wing else None,
                          ps, aero, cb)
        sims[label] = r
        st = r.steady
        say(f"simulate ({label}): {st['yaw_rate_rad_s']:.2f} rad/s, wing lift {st['wing_lift_N']:.2f} N "
            f"({100 * st['wing_lift_fraction']:.1f}%), power {st['power']['total_W']:.1f} W")
    lap("simulate")

    # 7. the design point against the flown design
    from airfoil_tool.design_checks import Tolerances, design_point_checks

    label = flown_label(cfg)
    if spin_match is not None:     # the kept design's flight: the second measure of a trimmed pass
        w_flown = float(sims[label].steady["yaw_rate_rad_s"])
        spin_match = replace(spin_match, flown_omega_rad_s=w_flown)
        k = spin_match.kept_pass
        if k.method == "trim":
            say(f"match spin: the kept design flies at {w_flown:.3f} rad/s, "
                f"{w_flown - k.reached_omega_rad_s:+.4f} rad/s from its trim")
    checks = design_point_checks(
        pf, sims[label].steady, Tolerances.from_config(cfg["checks"]), spin_match, flown_label=label,
        open_chain_hint=" ([planform] match_spin = false, the paper's open chain; with match_spin = true "
                        "the wing is redesigned at the spin rate it reaches)")
    for c in checks:
        if not c.ok:
            say(f"design point: {c.name} failed: {c.text}")
    lap("checks")

    # 8. the search at the vehicle level, beside the chain
    searched = None
    if spec is not None:
        from airfoil_tool.optimize import OPTIMIZE_KEYS
        from airfoil_tool.optimize_report import run_search

        cb = (lambda g, _s: progress("optimize", g, spec.maxiter)) if progress else None
        with fields_named(OPTIMIZE_KEYS, as_keys=True, path=cfg.source):
            searched = run_search(vehicle, ps, spec, workers=cfg["optimize"]["workers"], progress=cb,
                                  design_table=pf.table, grid=grid, foils=foils)
        lap("optimize")
        b, own = searched.result.best, searched.design_wing
        say(f"optimize ({spec.aero}, {spec.objective}): {searched.result.n_evaluations} trims; "
            + (f"winner {100 * b.reduction:.1f} % power reduction at {b.omega_rad_s:.3f} rad/s"
               if b.feasible else "no feasible design")
            + (f"; the design wing {100 * own.reduction:.1f} %" if own is not None and own.feasible else ""))

    return DesignResult(config=cfg, vehicle=vehicle, n_wings=n_wings, rho_kg_m3=vehicle.density_kg_m3,
                        mu_Pa_s=vehicle.viscosity_Pa_s, parents=parents, blends=blends, foils=foils,
                        polarset=ps, polar_runs=tuple(runs), polar_provenance=tuple(provenance), screen=scr,
                        shortlist=tuple(shortlist), score_options=opts, scores=tuple(scores),
                        scores_other=tuple(scores_other), planform=pf, mesh=mesh, sims=sims,
                        spin_match=spin_match, design_checks=checks, flown_label=label,
                        timings_s=timings, optimized=searched, print_job=job, print_slicing=slicing,
                        flown_vehicle=flown_vehicle)


def fabrication_options(cfg: DesignConfig):
    """The :class:`~airfoil_tool.fabrication.options.FabricationOptions` of ``[fabrication]`` (mm at the
    file's edge, metres inside), or None when ``[fabrication] print`` is false. Errors name the key."""
    f = cfg["fabrication"]
    if not f["print"]:
        return None
    from airfoil_tool.fabrication import boolean
    from airfoil_tool.fabrication.options import FabricationOptions

    boolean.require_backend()          # a missing mesh-boolean library fails before any work
    if f["slice"]:
        from airfoil_tool.errors import EnvironmentProblem
        from airfoil_tool.fabrication.slicer import INSTALL_HINT, find_slicer

        if find_slicer() is None:
            raise EnvironmentProblem(f"[fabrication] slice = true: {INSTALL_HINT}", path=cfg.source)
    with fields_named(KEYS["fabrication"], as_keys=True, path=cfg.source):
        return FabricationOptions(bed_m=tuple(v * 1e-3 for v in f["bed_mm"]), te_min_m=f["te_min_mm"] * 1e-3,
                                  spar_diameter_m=f["spar_mm"] * 1e-3 if f["spar_mm"] else None,
                                  spar_x_c=f["spar_at"], wall_m=f["wall_mm"] * 1e-3 if f["wall_mm"] else None,
                                  mount=f["mount"], mirror=f["mirror"])


def _fabricate_table(cfg: DesignConfig, table, foils: dict, opts):
    """The print-ready pieces of the wing table ``table`` (None without ``opts``)."""
    if opts is None:
        return None
    from airfoil_tool.fabrication.job import fabricate
    from airfoil_tool.loft import foil_coords_from

    with fields_named(KEYS["fabrication"], as_keys=True, path=cfg.source):
        return fabricate(table, opts, winglet_m=cfg["planform"]["winglet_height_m"] or None,
                         foil_coords=foil_coords_from(foils))


def _slice(job) -> dict:
    """PrusaSlicer's estimate for every piece of ``job`` (the shipped profile, the job's bed), sliced from
    STL files in a private temporary folder that is removed afterwards."""
    import tempfile

    from airfoil_tool.fabrication.job import job_paths, write_print_job
    from airfoil_tool.fabrication.slicer import slice_job

    with tempfile.TemporaryDirectory(prefix="airfoil-slice-") as tmp:
        paths = job_paths(job, Path(tmp) / "design", ("stl",))
        write_print_job(job, Path(tmp) / "design", formats=("stl",))
        return slice_job(job, {p.name: paths[f"{p.name}.stl"] for p in job.pieces}, tmp)


#: where the print-ready pieces go in the output folder (``print/design-wing-1.stl``, ``print/design.3mf``, ...)
PRINT_PREFIX = Path("print") / "design"


def _loft(cfg: DesignConfig, pf, foils: dict):
    """The loft of the wing table, with the design's own blends as sections."""
    from airfoil_tool.loft import foil_coords_from, loft_table

    p = cfg["planform"]
    coords = foil_coords_from(foils)
    with fields_named(KEYS["loft"], as_keys=True, path=cfg.source):
        return loft_table(pf.table, units=p["units"], winglet_m=p["winglet_height_m"] or None,
                          foil_coords=coords)


# -------------------------------------------------------------------------------- write

#: the keys of the figures a design draws (left out with ``figures=False``)
FIGURE_KEYS = ("blend_shapes", "score_plot", "score_plot_other", "polar_comparison", "wing_png",
               "wing_render", "sim_compare")


def design_outputs(cfg: DesignConfig, computed_polars: Sequence["PolarProvenance"] = (), *,
                   figures: bool = True, optimized: bool = False, print_job=None) -> dict[str, Path]:
    """Every file :func:`write_design` writes for ``cfg``: key -> path relative to the output
    folder. ``computed_polars``: the provenance of the polars computed in the run; each is copied
    with its sidecar to ``polars/<foil>/`` (keys ``polar_<foil>_<Re>`` and ``..._sidecar``).
    Without ``figures`` the PNG figures (:data:`FIGURE_KEYS`) are left out. With ``optimized`` the
    search's files go to ``optimized/`` (keys ``optimized_<file>``). With ``[fabrication] print`` the
    print-ready pieces go to ``print/`` (keys ``print_<file>``): every file of ``print_job`` once it is
    computed, else the two whose names do not depend on the pieces (the 3MF and the report)."""
    from airfoil_tool.polars.identity import sidecar_path
    from airfoil_tool.polars.store import polar_filename

    out: dict[str, Path] = {}
    for n in cfg["blend"]["names"]:
        out[f"foil_{n}"] = Path("foils") / f"{n}.dat"
    for prov in computed_polars:
        key = f"polar_{foil_key(prov.foil)}_{prov.re:g}"
        out[key] = Path("polars") / foil_key(prov.foil) / polar_filename(prov.identity)
        out[key + "_sidecar"] = sidecar_path(out[key])
    out.update({
        "blend_shapes": Path("blend_shapes.png"), "screen": Path("screen.csv"),
        "score_json": Path("score.json"), "score_csv": Path("score.csv"),
        "score_plot": Path("score_vs_re.png"), "score_plot_other": Path("score_vs_re_other.png"),
        "polar_comparison": Path("polar_comparison.png"),
        "wing_csv": Path("wing.csv"), "wing_json": Path("wing.json"), "wing_png": Path("wing.png"),
        "wing_stl": Path("wing.stl"), "wing_render": Path("wing_render.png"),
    })
    for label, _, _ in sim_runs(cfg):
        tag = _tag(label)
        out[f"sim_{tag}_json"] = Path(f"sim_{tag}.json")
        out[f"sim_{tag}_csv"] = Path(f"sim_{tag}.csv")
    out["sim_compare"] = Path("sim_compare.png")
    out["report_md"] = Path("report.md")
    out["report_html"] = Path("report.html")
    if cfg["fabrication"]["print"]:
        if print_job is not None:
            from airfoil_tool.fabrication.job import job_paths

            for label, rel in job_paths(print_job, PRINT_PREFIX).items():
                out["print_" + label.replace(".", "_")] = rel
        else:
            out["print_3mf"] = Path(f"{PRINT_PREFIX}.3mf")
            out["print_report"] = Path(f"{PRINT_PREFIX}-print.json")
    if optimized:
        from airfoil_tool.optimize_report import FIGURES, OUTPUTS

        for name in OUTPUTS:
            if figures or name not in FIGURES:
                out[_optimized_key(name)] = Path("optimized") / name
    if not figures:
        out = {k: v for k, v in out.items() if k not in FIGURE_KEYS}
    return out


def _optimized_key(name: str) -> str:
    return "optimized_" + name.replace(".", "_")


def check_outputs(out_dir: str | Path, outputs: Mapping[str, Path], force: bool = False) -> Path:
    """Refuse ``out_dir`` when it is not a folder, or when one of ``outputs`` (relative paths)
    exists in it and ``force`` is false (or is a folder). Returns ``out_dir`` as a Path."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", path=out)
    if out.is_symlink() and not force:
        raise InputError("is a link to another folder; give the folder itself (or --force)", path=out)
    if not out.is_dir():
        return out
    for rel in outputs.values():             # nothing written through a link out of the folder
        sub = out
        for part in Path(rel).parts[:-1]:
            sub = sub / part
            if sub.is_symlink() and not force:
                raise InputError(f"{sub.relative_to(out).as_posix()} is a link out of the folder; the design "
                                 "writes only inside the folder it is given (or --force)", path=out)
    there = [rel for rel in outputs.values() if (out / rel).exists()]
    dirs = [rel for rel in there if (out / rel).is_dir()]
    if dirs:
        raise InputError(f"{dirs[0].as_posix()} is a folder where the design writes a file", path=out)
    if there and not force:
        more = f" and {len(there) - 1} more" if len(there) > 1 else ""
        raise InputError(f"already holds {there[0].as_posix()}{more} of this design's output files; "
                         "use --force to overwrite them", path=out)
    return out


#: name prefix of the scratch folder a design run stages its files in (inside the output folder)
SCRATCH_PREFIX = ".design-"


def write_design(result: DesignResult, out_dir: str | Path, *, force: bool = False,
                 figures: bool = True, drawing: "DesignFigures | None" = None) -> dict[str, Path]:
    """Write every file of ``result`` and the report into ``out_dir``; return key -> path.

    The figures are drawn in parallel worker processes (:func:`airfoil_tool.plots.parallel.draw_figures`)
    while this process writes the data files and lays out the report; without ``figures`` none is
    drawn and the report has tables only. ``drawing``: the process that drew figures already while
    the result was computed (:class:`DesignFigures`); it is handed the rest, and its figures are
    copied instead of drawn here.

    Every output path is checked first (:func:`check_outputs`): an existing one is refused unless
    ``force``, and then nothing is written. The files are written into a scratch folder inside
    ``out_dir`` and moved into place at the end; if anything fails, the files of this run are
    removed and files it replaced are put back (a folder this call created is removed).
    """
    found = result.optimized
    plan = design_outputs(result.config, result.computed_polars, figures=figures,
                          optimized=found is not None and found.result.best.feasible, print_job=result.print_job)
    out = check_outputs(out_dir, plan, force)
    made = None   # the outermost folder this call creates
    if not out.exists():
        made = out
        while not made.parent.exists():
            made = made.parent
    from airfoil_tool.fileio import clean_stale_owned_dirs, make_owned_dir

    scratch = None
    try:       # an interrupt at any point, even before the scratch folder exists, leaves nothing
        out.mkdir(parents=True, exist_ok=True)
        clean_stale_owned_dirs(out, SCRATCH_PREFIX)    # left by a run killed with SIGKILL
        scratch = make_owned_dir(SCRATCH_PREFIX, out)
        staged = _write_files(result, scratch, plan, drawing)
        files = _move_into_place(scratch, out, staged)
    except BaseException:
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)
        if made is not None:
            shutil.rmtree(made, ignore_errors=True)
        raise
    shutil.rmtree(scratch, ignore_errors=True)
    return files


#: the figures drawn from the blends, polars and scores alone, in two batches of about equal drawing
#: time: :func:`run_design` has them drawn side by side, beside the computation of the wing and its
#: flights (:class:`DesignFigures`)
EARLY_BATCHES = (("polar_comparison", "blend_shapes"), ("score_plot_other", "score_plot"))
EARLY_FIGURES = tuple(k for batch in EARLY_BATCHES for k in batch)


@dataclass(frozen=True)
class Scored:
    """What the design chain knows once it has scored the foils (handed to ``compute_design``'s
    ``scored`` callback): the attributes of a :class:`DesignResult` that the
    :data:`EARLY_FIGURES` draw."""

    config: DesignConfig
    parents: tuple["Airfoil", "Airfoil"]
    blends: dict[str, "Airfoil"]
    polarset: "PolarSet"
    shortlist: tuple[str, ...]
    score_options: "ScoreOptions"
    scores: tuple["ScoreResult", ...]
    scores_other: tuple["ScoreResult", ...]


def _figure_jobs(res, P: Mapping[str, Path], keys: Sequence[str]) -> dict[str, Callable[[], object]]:
    """Figure key -> the job that draws it from ``res`` into ``P[key]``, for the ``keys`` asked for,
    in the order of :data:`FIGURES` (slowest first: a pool hands them out in this order). ``res``
    is a :class:`DesignResult`, or what the figures asked for need of it: a :class:`Scored` for the
    :data:`EARLY_FIGURES`, a :class:`WingAndRuns` for the others."""
    from airfoil_tool.plots.geometry import plot_outlines
    from airfoil_tool.plots.planform import plot_planform, render_mesh
    from airfoil_tool.plots.polars import plot_polars
    from airfoil_tool.plots.scoring import plot_sweep
    from airfoil_tool.plots.sim import plot_runs

    def mid():
        return min(res.scores, key=lambda r: abs(r.re - 60000.0))

    def polar_comparison():
        m, opts = mid(), res.score_options
        stars = {str(f): float(a) for f, a in zip(m.best["foil"].tolist(), m.best["alpha_deg"].tolist())}
        return plot_polars(res.polarset, m.re, P["polar_comparison"], foils=list(res.shortlist), marks=stars,
                           title=f"Shortlisted foils at Re = {m.re:.0f} (star: alpha*, Cp,min {opts.cpmin})")

    def blend_shapes():
        b = res.config["blend"]
        return plot_outlines([*res.parents, *res.blends.values()], P["blend_shapes"],
                             labels=[b["parent_a"], b["parent_b"], *res.blends], title="Parents and blends")

    jobs = {
        "sim_compare": lambda: plot_runs(res.sims, res.vehicle, P["sim_compare"],
                                         design_omega_rad_s=res.planform.totals["omega_rad_s"]),
        "blend_shapes": blend_shapes,
        "score_plot": lambda: plot_sweep(list(res.scores), P["score_plot"],
                                         title=f"J* vs Re ({res.score_options.header()})"),
        "score_plot_other": lambda: plot_sweep(list(res.scores_other), P["score_plot_other"],
                                               title=f"J* vs Re ({_other_sense(res.score_options).header()})"),
        "polar_comparison": polar_comparison,
        "wing_png": lambda: plot_planform(res.planform, P["wing_png"]),
        "wing_render": lambda: render_mesh(res.mesh, P["wing_render"]),
    }
    return {k: jobs[k] for k in FIGURES if k in keys}


#: every figure of a design, slowest first
FIGURES = ("sim_compare", "polar_comparison", "wing_png", "wing_render", "score_plot_other", "score_plot",
           "blend_shapes")
#: the figures of the wing alone: drawn from the moment it is final, beside its flights
WING_FIGURES = ("wing_png", "wing_render")
#: the figures drawn while the design computes run this many steps lower in priority (``os.nice``):
#: the computation, which the last figures wait for, keeps its core
BESIDE_NICE = 5


@dataclass(frozen=True)
class WingAndRuns:
    """What the figures after the :data:`EARLY_FIGURES` draw (the attributes of a
    :class:`DesignResult` they read): the wing, its mesh and, once flown, the runs and their vehicle.
    It is sent to the drawing process (pickled)."""

    planform: "Planform"
    mesh: "WingMesh | None"
    sims: Mapping[str, "SimResult"] = field(default_factory=dict)
    vehicle: "Vehicle | None" = None


def _jobs_of(payload: tuple) -> list[Callable[[], object]]:
    """The jobs of a batch sent to the drawing process: ``(Scored or WingAndRuns, paths, keys)``."""
    data, P, keys = payload
    return list(_figure_jobs(data, P, keys).values())


#: name prefix of the temporary folder a design's drawing process draws into
FIGURES_PREFIX = "airfoil-figures-"


class DesignFigures:
    """The figures of a design drawn by a forked drawing process while the design goes on computing
    (:func:`airfoil_tool.plots.parallel.start_drawing`), into a private temporary folder.

    :meth:`open` forks the drawing process before the computation starts; it imports matplotlib
    while this process blends the foils, so it is ready when they are scored. :meth:`start`
    (``compute_design``'s ``scored`` callback) hands it the :data:`EARLY_FIGURES`;
    :meth:`wing` (the ``built`` callback) has the :data:`WING_FIGURES` drawn beside the flights;
    :func:`write_design` hands it the rest (:meth:`rest`), writes the data files meanwhile and then
    waits for every figure and copies it into its scratch folder (:meth:`collect`). Every batch is
    sent to the process pickled (the scored foils and polars: about 1.2 MB, 20 ms) and drawn in a
    process of its own. :meth:`close` stops the process and removes the folder. Where nothing
    could be started, :func:`write_design` draws every figure itself.
    """

    def __init__(self):
        self.folder: Path | None = None
        self.drawing = None
        self.keys: tuple[str, ...] = ()
        self.paths: dict[str, Path] = {}

    def open(self, cfg: DesignConfig) -> None:
        """Fork the drawing process for the design of ``cfg``.

        The batches it is sent hold numpy arrays and :class:`~airfoil_tool.columns.Columns` tables,
        so neither process imports pandas. The figures go into a folder of the temporary directory
        marked as this process's (:func:`~airfoil_tool.fileio.make_owned_dir`); such folders left by
        killed runs are removed first, once stale."""
        import tempfile

        from airfoil_tool.fileio import clean_stale_owned_dirs, make_owned_dir
        from airfoil_tool.plots.parallel import start_drawing

        tmp = tempfile.gettempdir()
        clean_stale_owned_dirs(tmp, FIGURES_PREFIX)
        self.folder = make_owned_dir(FIGURES_PREFIX, tmp)
        plan = design_outputs(cfg)
        self.paths = {k: self.folder / plan[k].name for k in FIGURES if k in plan}
        self.drawing = start_drawing([])

    def start(self, scored: Scored) -> None:
        """Have the :data:`EARLY_FIGURES` drawn (one process per batch of :data:`EARLY_BATCHES`)."""
        for batch in EARLY_BATCHES:
            self._submit(scored, batch, BESIDE_NICE)

    def _submit(self, data: "Scored | WingAndRuns", keys: Sequence[str], nice: int) -> None:
        keys = tuple(k for k in FIGURES if k in keys and k in self.paths and k not in self.keys)
        if self.drawing is None or not keys:
            return
        self.drawing.submit(_jobs_of, (data, {k: self.paths[k] for k in keys}, keys), nice=nice)
        self.keys += keys

    def wing(self, planform: "Planform", mesh: "WingMesh") -> None:
        """Have the :data:`WING_FIGURES` of the final wing drawn."""
        self._submit(WingAndRuns(planform, mesh), WING_FIGURES, BESIDE_NICE)

    def rest(self, res: DesignResult) -> None:
        """Have every figure not handed over yet drawn from the finished ``res``."""
        self._submit(WingAndRuns(res.planform, res.mesh, dict(res.sims), res.vehicle), FIGURES, 0)

    def collect(self, P: Mapping[str, Path]) -> None:
        """Wait for the figures and copy those ``P`` names to ``P[key]`` (the first drawing error is
        raised)."""
        if self.drawing is None:
            return
        self.drawing.wait()
        self.drawing = None
        for k in self.keys:
            if k in P:
                shutil.copyfile(self.paths[k], P[k])

    def close(self) -> None:
        if self.drawing is not None:
            self.drawing.stop()
            self.drawing = None
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None


def _write_files(res: DesignResult, root: Path, plan: dict[str, Path],
                 drawing: "DesignFigures | None" = None) -> dict[str, Path]:
    """Write every planned file under ``root``; returns key -> relative path of the files written."""
    from airfoil_tool import scoring
    from airfoil_tool.design_report import build_sections
    from airfoil_tool.fileio import write_bytes, write_text
    from airfoil_tool.geometry import write_selig
    from airfoil_tool.jsonio import dumps_json
    from airfoil_tool.loft import write_mesh
    from airfoil_tool.plots.parallel import draw_figures
    from airfoil_tool.polars.identity import sidecar_path
    from airfoil_tool.report import write_report
    from airfoil_tool.wingtable import write_wing_table

    cfg = res.config
    P = {k: root / rel for k, rel in plan.items()}
    for k in plan:
        P[k].parent.mkdir(parents=True, exist_ok=True)

    pf = res.planform
    rel = dict(plan)

    def data():
        """The data files and the report's sections: written while the figures are drawn."""
        for n, f in res.blends.items():
            write_selig(f, P[f"foil_{n}"])
        for prov in res.computed_polars:   # the store's files as they are (the sidecar names the text)
            key = f"polar_{foil_key(prov.foil)}_{prov.re:g}"
            write_bytes(P[key + "_sidecar"], sidecar_path(prov.source).read_bytes())
            write_bytes(P[key], Path(prov.source).read_bytes())
        write_text(P["screen"], res.screen.to_csv())
        write_text(P["score_json"], dumps_json([r.to_dict() for r in res.scores]) + "\n")
        write_text(P["score_csv"], scoring.sweep_table(list(res.scores)).to_csv())
        write_wing_table(pf.table, P["wing_csv"])
        write_text(P["wing_json"], dumps_json(pf.to_dict()) + "\n")
        write_mesh(res.mesh, P["wing_stl"])
        for label, r in res.sims.items():
            tag = _tag(label)
            write_text(P[f"sim_{tag}_json"], dumps_json(r.to_json()) + "\n")
            write_text(P[f"sim_{tag}_csv"], r.records.to_csv())
        return build_sections(res, {k: root / v for k, v in rel.items()})

    ready: tuple[str, ...] = ()
    if drawing is not None:
        drawing.rest(res)
        ready = drawing.keys
    here = [k for k in FIGURES if k in plan and k not in ready]
    sections = draw_figures(list(_figure_jobs(res, P, here).values()), meanwhile=data)
    if drawing is not None:
        drawing.collect(P)
    if res.print_job is not None:
        from airfoil_tool.fabrication.job import write_print_job

        write_print_job(res.print_job, root / PRINT_PREFIX)
    found = res.optimized
    if found is not None and found.result.best.feasible:
        from airfoil_tool.optimize_report import write_optimize

        write_optimize(found.result, res.vehicle, res.polarset, root / "optimized",
                       verification=found.verification, design_wing=found.design_wing,
                       figures="optimized_pareto_png" in plan,
                       foils={**res.foils, **(found.grid.foils if found.grid is not None else {})})
    write_report(root, f"airfoil design: {cfg['design']['name']}", sections, force=False)
    missing = [v.as_posix() for v in rel.values() if not (root / v).is_file()]
    if missing:  # pragma: no cover - a writer that did not write its planned file is a bug
        raise AssertionError(f"planned output files not written: {', '.join(missing)}")
    return rel


def _move_into_place(scratch: Path, out: Path, staged: dict[str, Path]) -> dict[str, Path]:
    """Move the staged files (relative paths) from ``scratch`` to ``out``, all or none."""
    moved: list[tuple[Path, Path | None]] = []
    made: list[Path] = []
    backup = scratch / ".replaced"
    try:
        for rel in staged.values():
            dst = out / rel
            for d in reversed(dst.parents):
                if d != out and out in d.parents and not d.exists():
                    d.mkdir()
                    made.append(d)
            old = None
            if dst.exists():
                old = backup / rel
                old.parent.mkdir(parents=True, exist_ok=True)
                os.replace(dst, old)
            os.replace(scratch / rel, dst)
            moved.append((dst, old))
    except BaseException:
        for dst, old in reversed(moved):
            dst.unlink(missing_ok=True)
            if old is not None:
                os.replace(old, dst)
        for d in reversed(made):
            try:
                d.rmdir()
            except OSError:
                pass
        raise
    return {k: out / rel for k, rel in staged.items()}


def run_design(cfg: DesignConfig, out_dir: str | Path, *, force: bool = False, figures: bool = True,
               optimize: bool = False,
               progress: Progress | None = None, log: Log | None = None) -> tuple[DesignResult, dict[str, Path]]:
    """Check, compute and write the design of ``cfg`` into ``out_dir``; returns the result and
    key -> path of every file written.

    The output files known from ``cfg`` alone are checked before the computation starts, so an
    existing one is refused at once. Without ``figures`` no PNG is drawn (batch runs); with them
    the :data:`EARLY_FIGURES` are drawn in a forked process from the moment the foils are scored,
    beside the design of the wing and its flights, and the others as their data comes
    (:class:`DesignFigures`).
    """
    vehicle = design_vehicle(cfg)
    check_outputs(out_dir, design_outputs(cfg, figures=figures, optimized=optimize), force)
    drawing = DesignFigures() if figures else None
    try:
        if drawing is not None:
            drawing.open(cfg)
        result = compute_design(cfg, vehicle, optimize=optimize, progress=progress, log=log,
                                scored=drawing.start if drawing is not None else None,
                                built=drawing.wing if drawing is not None else None)
        return result, write_design(result, out_dir, force=force, figures=figures, drawing=drawing)
    finally:
        if drawing is not None:
            drawing.close()
