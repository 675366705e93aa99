"""The optimizer's outputs: the winner as a wing table, vehicle and design file, its STL, the Pareto
front, the convergence history, the comparison with the paper's wing, and the check of the winner by a
30 s time-stepped simulation. :func:`verify` computes; :func:`write_optimize` writes (nothing before
every file has been checked)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airfoil_tool.errors import InputError

OUTPUTS = ("wing.csv", "vehicle.toml", "optimized.toml", "wing.stl", "pareto.csv", "pareto.png",
           "history.csv", "convergence.png", "compare.csv", "summary.json")


def winner_vehicle(result, vehicle, polars):
    """The vehicle flying the winner (its cant, wings and their mass), as the search flew it."""
    from airfoil_tool.optimize import Evaluator, rotor_of

    ev = Evaluator(vehicle, polars, result.spec, result.foils)
    return ev.vehicle_for(result.best.values, rotor_of(result.best.values, result.spec))


def wing_table(values: dict, spec, n_rows: int = 31):
    """The winner's wing table at ``n_rows`` stations from root to tip (pitch-held; alpha_deg = pitch
    for the ``paper`` model, which flies the table's alpha), a :class:`~airfoil_tool.columns.Columns`
    table."""
    from airfoil_tool.columns import Columns
    from airfoil_tool.optimize import rotor_of

    rows = dataclasses.replace(spec, elements=n_rows)
    r0, r1 = float(values["r_root_m"]), float(values["r_tip_m"])
    r = np.linspace(r0, r1, n_rows)
    rot = rotor_of(values, rows)
    x = (r - r0) / (r1 - r0)
    xm = float(np.clip(values["r_chord_max"], 0.01, 0.99))
    chord = np.interp(x, [0.0, xm, 1.0], [values["chord_root_m"], values["chord_max_m"], values["chord_tip_m"]])
    pitch = values["pitch_root_deg"] + values["twist_deg"] * x + values["twist_quadratic_deg"] * x * x
    foil = [spec.foils[int(round(values["foil_inner"]))] if xi < xm else spec.foils[int(round(values["foil_outer"]))]
            for xi in x]
    del rot
    return Columns({"r_m": r, "chord_m": chord, "foil": foil, "alpha_deg": pitch, "pitch_deg": pitch})


@dataclass(frozen=True)
class Verification:
    """The winner flown for ``duration_s`` against its trim."""

    trim_omega_rad_s: float
    sim_omega_rad_s: float
    trim_lift_N: float
    sim_lift_N: float
    trim_total_W: float
    sim_total_W: float
    settled: bool

    @property
    def worst_relative_difference(self) -> float:
        return max(abs(self.sim_omega_rad_s / self.trim_omega_rad_s - 1), abs(self.sim_lift_N / self.trim_lift_N - 1),
                   abs(self.sim_total_W / self.trim_total_W - 1))


def verify(result, vehicle, polars, duration_s: float = 30.0) -> Verification:
    """Fly the winner (its own rotor model) for ``duration_s`` and compare with its trim."""
    from airfoil_tool.optimize import Evaluator, rotor_of
    from airfoil_tool.sim.aero import WingModel
    from airfoil_tool.sim.run import simulate
    from airfoil_tool.trim import trim

    ev = Evaluator(vehicle, polars, result.spec, result.foils)
    rot = rotor_of(result.best.values, result.spec)
    v = ev.vehicle_for(result.best.values, rot)
    model = WingModel(rot, vehicle.air, ev.section(rot.foil), result.spec.aero, swirl=vehicle.wings.swirl,
                      paper_wind=vehicle.wings.paper_wind)
    t = trim(v, model)
    s = simulate(v, polars=polars, aero=result.spec.aero, duration_s=duration_s, wing_model=model).steady
    return Verification(t.omega_rad_s, s["yaw_rate_rad_s"], t.wing_lift_N, s["wing_lift_N"],
                        t.power["total_W"], s["power"]["total_W"], bool(s["settled"]))


@dataclass(frozen=True)
class SearchOutcome:
    """A search with its checks: the result, the winner's 30 s flight (None when no candidate was
    feasible) and, when given, the design chain's own wing evaluated by the same trim and checks."""

    result: object
    verification: Verification | None
    design_wing: object | None = None
    grid: object | None = None          # the BlendGrid added to the candidate foils, if any

    @property
    def failed_checks(self) -> list[str]:
        """``"optimize: ..."`` for a search without a feasible winner, or a winner whose 30 s flight
        differs from its trim by more than :data:`VERIFY_TOLERANCE`."""
        b = self.result.best
        if not b.feasible:
            worst = max(b.violations.items(), key=lambda kv: kv[1])[0] if b.violations else b.reason
            return [f"optimize: no feasible design (least-violated constraint: {worst})"]
        v = self.verification
        if v is not None and v.worst_relative_difference > VERIFY_TOLERANCE:
            return [f"optimize: the winner's 30 s flight differs from its trim by "
                    f"{100 * v.worst_relative_difference:.2f} %"]
        return []


#: the largest relative difference between the winner's trim and its 30 s flight [-]
VERIFY_TOLERANCE = 0.01


def run_search(vehicle, polars, spec, *, workers: int = 1, executor=None, progress=None,
               design_table=None, grid=None, foils=None) -> SearchOutcome:
    """Search (:func:`airfoil_tool.optimize.optimize`, on ``executor`` or ``workers`` local processes),
    fly the winner for 30 s (:func:`verify`) and, with ``design_table`` (a wing table), evaluate that
    wing on the same vehicle, model and checks. ``grid``: a :class:`~airfoil_tool.blend_grid.BlendGrid`
    whose blends join the candidate foils (and their polars the polar set), so the search picks the
    blend ratio of each span segment. ``foils``: id -> Airfoil of further sections that are not
    bundled (a design's own blends in ``design_table``)."""
    from airfoil_tool.optimize import Evaluator, optimize

    if grid is not None:
        import dataclasses as _dc

        from airfoil_tool.polars.model import PolarSet

        known = set(spec.foils)
        spec = _dc.replace(spec, foils=tuple(spec.foils) + tuple(f for f in grid.ids if f not in known))
        polars = PolarSet(list(polars.polars) + list(grid.polars.polars))

    foils = {**(foils or {}), **(grid.foils if grid is not None else {})}
    res = optimize(vehicle, polars, spec, workers=workers, executor=executor, foils=foils, progress=progress)
    ver = verify(res, vehicle, polars) if res.best.feasible else None
    own = None
    if design_table is not None:
        own = Evaluator(vehicle, polars, spec, foils).evaluate_table(design_table)
    return SearchOutcome(res, ver, own, grid)


def compare_rows(result, design_wing=None) -> list[dict]:
    """The winner beside the reference (the paper's wing on the same vehicle, same model, same checks),
    the further wings of the search (the built wing) and ``design_wing`` (an Evaluation) when given."""
    out = []
    extra = (("design wing", design_wing),) if design_wing is not None else ()
    for label, e in (("paper wing", result.reference), *result.others.items(), *extra, ("optimized", result.best)):
        out.append({"design": label, "feasible": e.feasible, "mass_kg": e.mass_kg, "omega_rad_s": e.omega_rad_s,
                    "wing_lift_fraction": e.wing_lift_fraction, "total_W": e.total_W, "reduction": e.reduction,
                    "violations": ";".join(sorted(e.violations)),
                    **{k: e.values[k] for k in ("cant_deg", "n_wings", "pitch_root_deg", "twist_deg",
                                                "chord_root_m", "chord_max_m", "chord_tip_m", "r_root_m",
                                                "r_tip_m")}})
    return out


def _toml(values: dict, spec, vehicle_name: str) -> str:
    fi, fo = spec.foils[int(round(values["foil_inner"]))], spec.foils[int(round(values["foil_outer"]))]
    lines = ["# The wing and cant found by airfoil optimize (objective: "
             f"{spec.objective}, {spec.aero} model) for vehicle '{vehicle_name}'.",
             "[optimized]"]
    for k, v in values.items():
        lines.append(f"{k} = {repr(float(v)) if not isinstance(v, int) else v}")
    lines.append(f'foil_inner_id = "{fi}"')
    lines.append(f'foil_outer_id = "{fo}"')
    return "\n".join(lines) + "\n"


def _vehicle_toml(vehicle, values: dict, wing_file: str, mass_kg: float) -> str:
    """The vehicle file of the winner: the source vehicle's file with the cant, wing count, tip and
    wing table replaced."""
    import re

    src = Path(vehicle.source).read_text(encoding="utf-8") if vehicle.source else ""
    if not src:
        raise InputError("the vehicle has no source file to derive the optimized vehicle from", field="vehicle")
    n = int(round(values["n_wings"]))
    src = re.sub(r"(?m)^(\s*cant_deg\s*=\s*)([0-9.eE+-]+)",
                 lambda m: m.group(1) + (f"{values['cant_deg']:.6g}" if float(m.group(2)) != 0 else m.group(2)), src)
    src = re.sub(r"(?m)^(\s*count\s*=\s*)\d+", lambda m: f"{m.group(1)}{n}", src)
    src = re.sub(r"(?m)^\s*azimuth_deg\s*=.*$", f"azimuth_deg = {[round(360.0 * k / n, 6) for k in range(n)]}", src)
    src = re.sub(r'(?m)^(\s*table\s*=\s*)"[^"]*".*$', lambda m: f'{m.group(1)}"{wing_file}"', src)
    src = re.sub(r"(?m)^(\s*r_tip_m\s*=\s*)([0-9.eE+-]+)", lambda m: f"{m.group(1)}{values['r_tip_m']:.6g}", src)
    swirl = "true" if vehicle.wings.swirl else "false"     # the model the search flew, whatever the file said
    if re.search(r"(?m)^\s*swirl\s*=", src):
        src = re.sub(r"(?m)^(\s*swirl\s*=\s*)\S+", lambda m: m.group(1) + swirl, src)
    else:
        src = re.sub(r"(?m)^\[wings\]\s*$", f"[wings]\nswirl = {swirl}", src, count=1)
    src = re.sub(r'(?m)^name\s*=\s*"([^"]*)"', lambda m: f'name = "{m.group(1)}-optimized"', src)
    src = re.sub(r"(?m)^mass_kg\s*=\s*[0-9.eE+-]+.*$", f"mass_kg = {mass_kg:.6g}   # with the optimized wings", src)
    # an airframe file becomes the total the search flew (its wings' mass modelled on the search's
    # elements, and blend-grid sections that a reload could not find)
    src = re.sub(r"(?m)^mass_without_wings_kg\s*=\s*([0-9.eE+-]+).*$",
                 lambda m: f"mass_kg = {mass_kg:.6g}   # the airframe's {float(m.group(1)):.6g} kg "
                           "with the optimized wings", src)
    return "# The vehicle with the cant and wings found by airfoil optimize.\n" + src


#: the figures among :data:`OUTPUTS` (left out with ``figures=False``)
FIGURES = ("pareto.png", "convergence.png")


def write_optimize(result, vehicle, polars, out_dir, *, force: bool = False,
                   verification: Verification | None = None, design_wing=None,
                   figures: bool = True, foils=None) -> dict[str, Path]:
    """Write every output into ``out_dir`` (refusing existing files without ``force``); without
    ``figures`` the two PNG figures (:data:`FIGURES`) are not drawn. ``design_wing``: an Evaluation
    added to the comparison; ``foils``: id -> Airfoil of sections that are not bundled (a blend grid)
    for the loft."""
    from airfoil_tool.columns import Columns
    from airfoil_tool.fileio import check_writable, write_text
    from airfoil_tool.jsonio import dumps_json
    from airfoil_tool.optimize import describe

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", path=out)
    paths = {name: out / name for name in OUTPUTS if figures or name not in FIGURES}
    for p in paths.values():
        check_writable(p, force) if out.is_dir() else None
    out.mkdir(parents=True, exist_ok=True)
    b = result.best
    table = wing_table(b.values, result.spec)
    from airfoil_tool.wingtable import write_wing_table

    write_wing_table(table, paths["wing.csv"], force=force)
    write_text(paths["vehicle.toml"], _vehicle_toml(vehicle, b.values, "wing.csv",
                                                     winner_vehicle(result, vehicle, polars).mass_kg), force=force)
    write_text(paths["optimized.toml"], _toml(b.values, result.spec, vehicle.name), force=force)
    from airfoil_tool.loft import foil_coords_from, loft_table, write_mesh

    write_mesh(loft_table(table, foil_coords=foil_coords_from(foils or {})), paths["wing.stl"], force=force)
    front = result.pareto()
    pareto = Columns.from_rows([(e.wing_lift_fraction, e.total_W, e.reduction, e.omega_rad_s) for e in front],
                               ["wing_lift_fraction", "total_W", "reduction", "omega_rad_s"])
    write_text(paths["pareto.csv"], pareto.to_csv(), force=force)
    history = Columns.from_rows(result.history, ["generation", "best_score", "best_objective"])
    write_text(paths["history.csv"], history.to_csv(), force=force)
    rows = compare_rows(result, design_wing)
    write_text(paths["compare.csv"], Columns.from_rows([tuple(r.values()) for r in rows], list(rows[0])).to_csv(),
               force=force)
    if figures:
        from airfoil_tool.plots.optimize import plot_convergence, plot_pareto

        plot_pareto(result, paths["pareto.png"], force=force)
        plot_convergence(result, paths["convergence.png"], force=force)
    summary = {"objective": result.spec.objective, "aero": result.spec.aero, "best": describe(b),
               "reference": describe(result.reference), "evaluations": result.n_evaluations,
               "wall_s": result.wall_s, "free": list(result.spec.free), "seed": result.spec.seed,
               "verification": dataclasses.asdict(verification) if verification else None,
               "verification_worst_relative_difference":
                   verification.worst_relative_difference if verification else None}
    write_text(paths["summary.json"], dumps_json(summary) + "\n", force=force)
    return paths
