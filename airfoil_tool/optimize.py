"""Design the wing for the vehicle, not for the section (``airfoil optimize``).

The steady spin does not reward section Cl/Cd: at the trim (:mod:`airfoil_tool.trim`) the wings carry
``L/W = rho_LQ g_arm / (1 + rho_LQ g_arm)`` of the weight, with ``rho_LQ = L/Q`` the rotor's
lift-to-torque ratio, and ``rho_LQ`` falls as pitch and Cl rise. The optimizer therefore searches the
rotor and the cant directly for the power the vehicle needs at its trim.

Variables (each with bounds, each switchable; :data:`VARIABLES`): the chord law (root, maximum and tip
chord, radius of the maximum as a fraction of the span), the pitch law (root pitch and a linear and a
quadratic twist over the span), the span (root and tip radius), the cant of the canted motors, the
wing count and the foil (an index into the candidate list, one foil per wing or one per span segment).

Objective (:data:`OBJECTIVES`): ``power_reduction`` (default, maximized), ``lift_share`` (maximized) or
``power_total`` (minimized), at the trim, under the chosen aero model.

Constraints (a candidate that breaks one is infeasible; the search minimizes the objective plus a
penalty on the summed violations, so it is driven back inside): a trim exists; the trimmed spin rate
is at most ``max_spin_rate_rad_s`` (the vehicle's check, or the attitude loop's spin limit when it is
lower); every blade element's angle of attack lies inside its polar's converged range with
``alpha_margin_deg`` to spare on both sides and its Re inside the polar coverage; every motor's thrust
stays inside its limits with ``thrust_margin`` of the range to spare; the tip radius within the arm
limit; the vehicle's mass with the candidate's wings (:func:`wings_mass_kg`, the one wing-mass model of
:mod:`airfoil_tool.mass` on the sections' volume and surface) at most ``max_mass_kg``: the airframe plus
the candidate's wings when the vehicle file states ``mass_without_wings_kg``, else its ``mass_kg`` less
the modelled mass of its own wings plus the candidate's. The heavier or lighter wing changes the weight
the trim carries.

Search: scipy's differential evolution (seeded; integer variables by its ``integrality``), evaluated
through the :func:`evaluate` function a pool of worker processes shares, then a local polish of the
continuous variables (Nelder-Mead) from the best feasible point.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from airfoil_tool.errors import InputError
# the one wing-mass model of a rotor, and how flying wings are printed (re-exported for callers)
from airfoil_tool.mass import FLIGHT_WING_MATERIAL, section_shape, wings_mass_kg  # noqa: F401

OBJECTIVES = ("power_reduction", "lift_share", "power_total")

#: name -> (unit, default lower bound, default upper bound, integer)
VARIABLES = {
    "chord_root_m": ("m", 0.05, 0.30, False),
    "chord_max_m": ("m", 0.10, 0.32, False),
    "chord_tip_m": ("m", 0.05, 0.30, False),
    "r_chord_max": ("-", 0.05, 0.95, False),
    "pitch_root_deg": ("deg", -2.0, 30.0, False),
    "twist_deg": ("deg", -15.0, 15.0, False),
    "twist_quadratic_deg": ("deg", -10.0, 10.0, False),
    "r_root_m": ("m", 0.30, 0.45, False),
    "r_tip_m": ("m", 0.55, 0.65, False),
    "cant_deg": ("deg", 5.0, 70.0, False),
    "n_wings": ("-", 2, 4, True),
    "foil_inner": ("index", 0, 0, True),
    "foil_outer": ("index", 0, 0, True),
}
#: variables searched by default (the others are held at the reference design's value)
DEFAULT_FREE = ("chord_root_m", "chord_max_m", "chord_tip_m", "r_chord_max", "pitch_root_deg", "twist_deg",
                "twist_quadratic_deg", "r_root_m", "cant_deg", "foil_inner", "foil_outer")
PENALTY = 10.0


@dataclass(frozen=True)
class Bounds:
    lo: float
    hi: float

    def __post_init__(self):
        if not (math.isfinite(self.lo) and math.isfinite(self.hi)):
            raise InputError("bounds must be finite numbers", field="bounds")
        if self.hi < self.lo:
            raise InputError(f"bounds reversed ({self.lo:g} > {self.hi:g})", field="bounds")


@dataclass(frozen=True)
class OptimizeSpec:
    """What to optimize (validated once; errors name the field)."""

    objective: str = "power_reduction"
    aero: str = "bemt"
    free: tuple[str, ...] = DEFAULT_FREE
    bounds: dict = field(default_factory=dict)      # name -> Bounds (defaults from VARIABLES)
    fixed: dict = field(default_factory=dict)       # name -> value for variables not searched
    foils: tuple[str, ...] = ("sd7037", "franky", "franky-2", "s1223", "rg15", "sd7062")
    elements: int = 16
    alpha_margin_deg: float = 1.0
    thrust_margin: float = 0.10
    max_spin_rate_rad_s: float | None = None
    seed: int = 1
    popsize: int = 10
    maxiter: int = 30
    polish: bool = True

    def __post_init__(self):
        if self.objective not in OBJECTIVES:
            raise InputError(f"unknown objective '{self.objective}' (known: {', '.join(OBJECTIVES)})",
                             field="objective")
        if self.aero not in ("bemt", "paper"):
            raise InputError(f"unknown aero model '{self.aero}' (known: bemt, paper)", field="aero")
        for n in (*self.free, *self.fixed):
            if n not in VARIABLES:
                raise InputError(f"unknown variable '{n}' (known: {', '.join(VARIABLES)})", field="variables")
        for n in self.bounds:
            if n not in VARIABLES:
                raise InputError(f"unknown variable '{n}' (known: {', '.join(VARIABLES)})", field="bounds")
        if not self.free:
            raise InputError("no variable to search", field="variables")
        for n, b in self.bounds.items():
            if not isinstance(b, Bounds):
                try:
                    b = Bounds(*b)
                except InputError as e:
                    raise InputError(f"{n}: {e.message}", field="bounds") from None
                object.__setattr__(self, "bounds", {**self.bounds, n: b})
        if not self.foils:
            raise InputError("the candidate foil list is empty", field="foils")
        for f, lo, hi in (("elements", 4, 200), ("popsize", 4, 200), ("maxiter", 1, 2000)):
            v = getattr(self, f)
            if not (isinstance(v, int) and lo <= v <= hi):
                raise InputError(f"{v!r} must be a whole number {lo}..{hi}", field=f)
        for f in ("alpha_margin_deg", "thrust_margin"):
            v = getattr(self, f)
            if not (math.isfinite(v) and 0 <= v < (10 if f == "alpha_margin_deg" else 0.5)):
                raise InputError(f"{v!r} is out of range", field=f)

    def bound(self, name: str) -> Bounds:
        if name in self.bounds:
            return self.bounds[name]
        _, lo, hi, integer = VARIABLES[name]
        if name.startswith("foil_"):
            return Bounds(0, len(self.foils) - 1)
        return Bounds(lo, hi)


@dataclass(frozen=True)
class Evaluation:
    """One candidate at its trim."""

    values: dict
    objective: float                 # the objective's value (reduction and share as fractions, power in W)
    score: float                     # what the search minimizes: -objective (or power) + penalty
    feasible: bool
    violations: dict
    omega_rad_s: float
    wing_lift_fraction: float
    total_W: float
    reduction: float
    reason: str = ""
    mass_kg: float = float("nan")


def reference_values(spec: OptimizeSpec, vehicle) -> dict:
    """The paper's wing approximated in the optimizer's variables (chord law nodes, about its pitch at
    9.27 rad/s, the vehicle's cant and wing count): the values of the variables that are not searched.
    The comparison itself flies the vehicle's own wing table (:meth:`Evaluator.evaluate_table`)."""
    canted = [m.cant_deg for m in vehicle.motors if m.cant_deg] or [0.0]
    ref = {"chord_root_m": 0.10, "chord_max_m": 0.285, "chord_tip_m": 0.24, "r_chord_max": 0.4,
           "pitch_root_deg": 33.5, "twist_deg": 2.0, "twist_quadratic_deg": 0.0, "r_root_m": 0.40,
           "r_tip_m": 0.65, "cant_deg": canted[0], "n_wings": max(vehicle.wings.count, 1),
           "foil_inner": spec.foils.index("franky") if "franky" in spec.foils else 0,
           "foil_outer": spec.foils.index("franky") if "franky" in spec.foils else 0}
    ref.update(spec.fixed)
    return ref


def rotor_of(values: dict, spec: OptimizeSpec):
    """The :class:`~airfoil_tool.rotor.Rotor` of a candidate (blade elements of equal strips)."""
    from airfoil_tool.rotor import Rotor

    r0, r1 = float(values["r_root_m"]), float(values["r_tip_m"])
    n = spec.elements
    edges = np.linspace(r0, r1, n + 1)
    r = 0.5 * (edges[1:] + edges[:-1])
    x = (r - r0) / (r1 - r0)
    xm = float(np.clip(values["r_chord_max"], 0.01, 0.99))
    chord = np.interp(x, [0.0, xm, 1.0], [values["chord_root_m"], values["chord_max_m"], values["chord_tip_m"]])
    pitch = np.radians(values["pitch_root_deg"] + values["twist_deg"] * x + values["twist_quadratic_deg"] * x * x)
    fi, fo = int(round(values["foil_inner"])), int(round(values["foil_outer"]))
    foil = tuple(spec.foils[fi] if xi < xm else spec.foils[fo] for xi in x)
    return Rotor(int(round(values["n_wings"])), r0, r1, r, chord, foil=foil, pitch_rad=pitch,
                 alpha_design_rad=pitch)


@functools.cache
def _load_compiled_bem() -> None:
    """Load the compiled BEM solve (:mod:`airfoil_tool.bemscan`) once per process when numba is
    installed: a search makes hundreds of trims, each a few BEM solves, which it halves; every
    process that evaluates (serial, pool or cluster worker) then solves the same way."""
    from airfoil_tool.sim.run import compiled_available

    if compiled_available():
        from airfoil_tool.bemscan import warm

        warm()


class Evaluator:
    """Evaluates candidates of one spec on one vehicle (picklable: rebuilt in each worker)."""

    def __init__(self, vehicle, polars, spec: OptimizeSpec, foils=None):
        from airfoil_tool.loft import foil_coords_from
        from airfoil_tool.stability import AttitudeLoop, spin_limit

        self.vehicle, self.polars, self.spec = vehicle, polars, spec
        self.foils = dict(foils or {})          # id -> Airfoil of candidates that are not bundled
        self.coords = foil_coords_from(self.foils) if self.foils else None
        self.ref = reference_values(spec, vehicle)
        self.own_rotor = self.table_rotor(None)
        # the wings' part of a vehicle that states only its flying mass (mass_kg): the mass model of its own
        # wings, swapped for each candidate's; with mass_without_wings_kg nothing is guessed
        self.ref_wing_mass_kg = (wings_mass_kg(self.own_rotor, None, vehicle.wings.material)
                                 if self.own_rotor is not None and vehicle.mass_without_wings_kg is None else 0.0)
        lim = vehicle.checks.max_spin_rate_rad_s
        loop = AttitudeLoop.of(vehicle)
        if loop.tau_m_s > 0 or loop.delay_s > 0:
            lim = min(lim, spin_limit(loop))
        self.max_spin = spec.max_spin_rate_rad_s if spec.max_spin_rate_rad_s is not None else lim
        self._sections: dict = {}

    def values(self, x: Sequence[float]) -> dict:
        v = dict(self.ref)
        for name, xi in zip(self.spec.free, x):
            v[name] = round(float(xi)) if VARIABLES[name][3] else float(xi)
        return v

    def table_rotor(self, table):
        """The rotor of a wing table (default the vehicle's own) on the search's blade elements."""
        from airfoil_tool.rotor import Rotor
        from airfoil_tool.wingtable import read_wing_columns

        veh = self.vehicle
        if table is None:
            if not veh.wings.count or not veh.wings.table:
                return None
            table = read_wing_columns(veh.wings.table)
        rot = Rotor.from_wing_table(table, max(veh.wings.count, 1), elements=self.spec.elements,
                                    r_tip_m=veh.wings.r_tip_m)
        if rot.alpha_design_rad is None:      # a pitch-held wing: it meets the air at its chord line
            rot = dataclasses.replace(rot, alpha_design_rad=rot.pitch_rad)
        return rot

    def evaluate_table(self, table=None) -> Evaluation:
        """A wing table (default the vehicle's own wing) on the vehicle as it is, under the same checks."""
        rot = self.table_rotor(table)
        canted = [m.cant_deg for m in self.vehicle.motors if m.cant_deg] or [0.0]
        values = {**{k: float("nan") for k in self.ref}, "cant_deg": canted[0], "n_wings": rot.n_wings,
                  "r_root_m": rot.r_root_m, "r_tip_m": rot.r_tip_m}   # a table has no chord or pitch law
        return self._evaluate(values, lambda: rot)

    def vehicle_for(self, values: dict, rotor):
        """The vehicle flying a candidate: its cant, its wings (count, tip) and their mass: the airframe
        (``mass_without_wings_kg``) plus the candidate's wings, or, when the vehicle states only its flying
        mass, that mass with the modelled mass of its own wings swapped for the candidate's."""
        from airfoil_tool.mass import material_text
        from airfoil_tool.sim.vehicle import with_wings_mass
        from airfoil_tool.trim import with_cant

        veh = self.vehicle
        cand = wings_mass_kg(rotor, self.coords, veh.wings.material)
        n = rotor.n_wings
        wings = dataclasses.replace(veh.wings, count=n, azimuth_deg=tuple(360.0 * k / n for k in range(n)),
                                    r_tip_m=rotor.r_tip_m)
        v = dataclasses.replace(with_cant(veh, values["cant_deg"]), wings=wings)
        if veh.mass_without_wings_kg is not None:
            return with_wings_mass(v, cand, f"the mass model of the candidate's wings, "
                                            f"{material_text(veh.wings.material)}")
        return dataclasses.replace(v, mass_kg=veh.mass_kg - self.ref_wing_mass_kg + cand)

    def section(self, foils):
        from airfoil_tool.polars.section import SectionPolars

        sp = self._sections.get(foils)
        if sp is None:
            sp = self._sections[foils] = SectionPolars(self.polars, foils)
        return sp

    def __call__(self, x) -> float:
        return self.evaluate(self.values(x)).score

    def evaluate(self, values: dict) -> Evaluation:
        """A candidate given by the search's variables."""
        return self._evaluate(values, lambda: rotor_of(values, self.spec))

    def _evaluate(self, values: dict, make_rotor) -> Evaluation:
        # a candidate far from feasible can make the loads non-finite; it is scored as invalid or not
        # trimmed, so numpy's floating-point warnings carry nothing for the user
        with np.errstate(all="ignore"):
            return self._evaluate_quietly(values, make_rotor)

    def _evaluate_quietly(self, values: dict, make_rotor) -> Evaluation:
        from airfoil_tool.errors import AirfoilError
        from airfoil_tool.sim.aero import WingModel
        from airfoil_tool.trim import trim

        spec, veh = self.spec, self.vehicle
        if spec.aero == "bemt":
            _load_compiled_bem()
        viol: dict[str, float] = {}
        try:
            rotor = make_rotor()
            model = WingModel(rotor, veh.air, self.section(rotor.foil), spec.aero, swirl=veh.wings.swirl,
                              paper_wind=veh.wings.paper_wind)
            # the checks below read the loads at the trimmed spin, which the trim has solved already
            model.solve = functools.lru_cache(maxsize=4)(model.solve)
            v = self.vehicle_for(values, rotor)
            mass = v.mass_kg
            t = trim(v, model, xtol_rad_s=1e-4)
        except (AirfoilError, ValueError, ZeroDivisionError, FloatingPointError) as e:
            return Evaluation(values, float("nan"), 1e3, False, {"invalid": 1.0}, float("nan"), float("nan"),
                              float("nan"), float("nan"), str(e))
        if not t.ok:
            return Evaluation(values, float("nan"), 1e2 + (10.0 if not math.isfinite(t.omega_rad_s) else 0.0),
                              False, {"trim": 1.0}, t.omega_rad_s, float("nan"), float("nan"), float("nan"),
                              t.reason)
        if t.omega_rad_s > self.max_spin:
            viol["spin_rate"] = (t.omega_rad_s - self.max_spin) / self.max_spin
        e = model.solve(t.omega_rad_s, 0.0)
        m = math.radians(spec.alpha_margin_deg)
        lo = model.section.evaluate(e.re, e.alpha_rad - m)
        hi = model.section.evaluate(e.re, e.alpha_rad + m)
        bad_a = ~(lo.alpha_ok & hi.alpha_ok)
        if bad_a.any():
            viol["alpha_range"] = float(bad_a.mean())
        if not lo.re_ok.all():
            viol["re_range"] = float((~lo.re_ok).mean())
        for i, (f, mo) in enumerate(zip(t.thrust_per_motor_N, v.motors)):
            span = mo.thrust_max_N - mo.thrust_min_N
            over = max(0.0, f - (mo.thrust_max_N - spec.thrust_margin * span),
                       (mo.thrust_min_N + spec.thrust_margin * span) - f)
            if over > 0:
                viol[f"thrust_motor_{i + 1}"] = over / span
        if rotor.r_tip_m > veh.checks.max_arm_m + 1e-9:
            viol["arm"] = rotor.r_tip_m - veh.checks.max_arm_m
        if mass > veh.checks.max_mass_kg:
            viol["mass"] = (mass - veh.checks.max_mass_kg) / veh.checks.max_mass_kg
        p = t.power
        obj = {"power_reduction": p["reduction"], "lift_share": t.wing_lift_fraction,
               "power_total": p["total_W"]}[spec.objective]
        base = p["total_W"] / p["baseline_W"] if spec.objective == "power_total" else -obj
        score = base + PENALTY * sum(viol.values())
        return Evaluation(values, obj, score, not viol, viol, t.omega_rad_s, t.wing_lift_fraction,
                          p["total_W"], p["reduction"], mass_kg=mass)


@dataclass
class OptimizeResult:
    """The search and its winner."""

    spec: OptimizeSpec
    best: Evaluation
    reference: Evaluation
    history: list = field(default_factory=list)        # (generation, best score, best feasible objective)
    evaluations: list = field(default_factory=list)    # the sampled, final-population and cant-swept
    #                                                     designs, kept for the Pareto front
    n_evaluations: int = 0
    wall_s: float = 0.0
    message: str = ""
    others: dict = field(default_factory=dict)         # label -> Evaluation of further wings (the built wing)
    foils: dict = field(default_factory=dict)          # id -> Airfoil of candidates that are not bundled

    def pareto(self) -> list[Evaluation]:
        """Feasible evaluations not dominated in (lift share up, total power down)."""
        pts = sorted((e for e in self.evaluations if e.feasible), key=lambda e: (e.total_W, -e.wing_lift_fraction))
        front, best_share = [], -1.0
        for e in pts:
            if e.wing_lift_fraction > best_share:
                front.append(e)
                best_share = e.wing_lift_fraction
        return front


def optimize(vehicle, polars, spec: OptimizeSpec, *, workers: int = 1, executor=None, foils=None,
             progress: Callable[[int, float], None] | None = None) -> OptimizeResult:
    """Run the search (see the module docstring); ``progress(generation, best_score)``.

    Each generation's candidates are trimmed through ``executor`` (:mod:`airfoil_tool.executor`;
    default :func:`~airfoil_tool.executor_dask.executor_from` of ``workers``: local processes, or
    the Dask cluster of ``$AIRFOIL_SCHEDULER``). The evaluator goes to each worker once per
    generation; the answer does not depend on the executor (the population is updated once per
    generation, in order). ``foils``: id -> Airfoil of candidate foils that are not bundled (a blend
    grid), for their section shapes."""
    from scipy.optimize import differential_evolution, minimize

    t0 = time.perf_counter()
    ev = Evaluator(vehicle, polars, spec, foils)
    from airfoil_tool.errors import AirfoilError

    for f in spec.foils:     # each candidate foil's polars resampled once, here, before workers start
        try:
            ev.section((f,))
        except AirfoilError:
            pass             # (a candidate with that foil is then scored as invalid)
    ref = ev.evaluate_table() if ev.own_rotor is not None else ev.evaluate(ev.ref)
    others = {}
    from airfoil_tool.paths import designs_dir

    built = designs_dir() / "hardware-wing.csv"
    if built.is_file():
        from airfoil_tool.wingtable import read_wing_columns

        others["built wing"] = ev.evaluate_table(read_wing_columns(built))
    bounds = [(ev.spec.bound(n).lo, ev.spec.bound(n).hi) for n in spec.free]
    integrality = [VARIABLES[n][3] for n in spec.free]
    history: list = []
    if executor is None:
        from airfoil_tool.executor_dask import executor_from

        executor = executor_from(workers)
    from airfoil_tool.executor import map_values

    def mapper(fn, xs):
        return map_values(executor, ev, list(xs))

    def callback(intermediate_result=None, *a, **k):
        x = getattr(intermediate_result, "x", intermediate_result)
        e = ev.evaluate(ev.values(x))
        history.append((len(history) + 1, e.score, e.objective if e.feasible else float("nan")))
        if progress is not None:
            progress(len(history), e.score)

    res = differential_evolution(ev, bounds, seed=spec.seed, popsize=spec.popsize, maxiter=spec.maxiter,
                                 integrality=integrality, polish=False, tol=1e-6, mutation=(0.5, 1.0),
                                 recombination=0.8, init="sobol", updating="deferred",
                                 workers=mapper, callback=callback)
    best = ev.evaluate(ev.values(res.x))
    n_eval = int(res.nfev)
    if spec.polish and best.feasible:
        cont = [i for i, n in enumerate(spec.free) if not VARIABLES[n][3]]
        if cont:
            x_int = np.array(res.x, float)

            def f(y):
                x = x_int.copy()
                x[cont] = np.clip(y, [bounds[i][0] for i in cont], [bounds[i][1] for i in cont])
                return ev(x)

            loc = minimize(f, x_int[cont], method="Nelder-Mead",
                           options={"maxfev": 200, "xatol": 1e-4, "fatol": 1e-6})
            n_eval += int(loc.nfev)
            x = x_int.copy()
            x[cont] = np.clip(loc.x, [bounds[i][0] for i in cont], [bounds[i][1] for i in cont])
            cand = ev.evaluate(ev.values(x))
            if cand.feasible and cand.score < best.score:
                best = cand
    pop = [ev.evaluate(ev.values(np.where(integrality, np.round(x), x))) for x in getattr(res, "population", [])]
    cants = [ev.evaluate({**best.values, "cant_deg": c})
             for c in np.linspace(ev.spec.bound("cant_deg").lo, ev.spec.bound("cant_deg").hi, 14)]
    samples = _samples(ev, spec, bounds, integrality)
    return OptimizeResult(spec, best, ref, history, samples + pop + cants + [best, ref],
                          n_eval + len(pop) + len(cants) + len(samples), time.perf_counter() - t0, str(res.message),
                          others, dict(foils or {}))


def _samples(ev: Evaluator, spec, bounds, integrality, n: int = 64) -> list[Evaluation]:
    """A seeded Latin-hypercube sample of the design space, for the Pareto front."""
    from scipy.stats import qmc

    u = qmc.LatinHypercube(d=len(bounds), seed=spec.seed).random(n)
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])
    out = []
    for row in lo + u * (hi - lo):
        row = np.where(integrality, np.round(row), row)
        out.append(ev.evaluate(ev.values(row)))
    return out


def describe(e: Evaluation) -> dict:
    """A flat, JSON-ready description of a candidate."""
    d = dataclasses.asdict(e)
    d["values"] = {k: (float(v) if not isinstance(v, int) else v) for k, v in e.values.items()}
    return d


#: fields of :class:`OptimizeSpec` -> the keys of a design file's ``[optimize]`` section
OPTIMIZE_KEYS = {"objective": "[optimize] objective", "aero": "[optimize] aero", "variables": "[optimize] free",
                 "bounds": "[optimize] bounds", "foils": "[optimize] foils",
                 "alpha_margin_deg": "[optimize] alpha_margin_deg", "popsize": "[optimize] popsize",
                 "maxiter": "[optimize] maxiter", "seed": "[optimize] seed"}


def spec_from_design(cfg) -> OptimizeSpec:
    """The :class:`OptimizeSpec` of a design file's ``[optimize]`` section (errors name its keys)."""
    from airfoil_tool.errors import fields_named

    o = cfg["optimize"]
    kw = {}
    if o["free"]:
        kw["free"] = tuple(o["free"])
    if o["foils"]:
        kw["foils"] = tuple(o["foils"])
    with fields_named(OPTIMIZE_KEYS, as_keys=True, path=cfg.label if hasattr(cfg, "label") else cfg.source):
        return OptimizeSpec(objective=o["objective"], aero=o["aero"], bounds=dict(o["bounds"]),
                            alpha_margin_deg=o["alpha_margin_deg"], popsize=o["popsize"], maxiter=o["maxiter"],
                            seed=o["seed"], **kw)
