"""Speed of the optimizer's evaluator: trims per second, against a 30 s time-stepped run per candidate.

Usage::

    python bench/bench_optimize.py                        # 40 candidates per aero model
    python bench/bench_optimize.py --n 200
    python bench/bench_optimize.py --n 20 --against OTHER  # and against another checkout, A/B

Each candidate is drawn at random (seeded) inside the default bounds of the searched variables on
paper-sim with the bundled polars and evaluated by :class:`airfoil_tool.optimize.Evaluator` (one
trim, the constraint checks), for ``bemt`` with swirl (the default), ``bemt`` without swirl and
``paper``. The baseline, measured in the same run on the first few candidates, is what answering
the same question took before a trim existed: a 30 s ``simulate`` of the candidate's vehicle and
wing. With ``--against OTHER`` the same candidates are trimmed by the package of the checkout
``OTHER`` and by this one, in alternating fresh processes (``--rounds`` each, the median taken),
and the rows give both rates and their ratio. Figures are printed, never asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

#: (aero model, swirl) of the rows
MODELS = (("bemt", True), ("bemt", False), ("paper", False))


def candidates(spec, n: int, seed: int = 7) -> list[list[float]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        x = []
        for name in spec.free:
            b = spec.bound(name)
            x.append(float(rng.uniform(b.lo, b.hi)))
        out.append(x)
    return out


def label(aero: str, swirl: bool) -> str:
    return f"{aero}, {'swirl' if swirl else 'no swirl'}" if aero == "bemt" else aero


def trim_rates(n: int, sim: int = 0) -> dict:
    """label -> (s per trim evaluation, feasible candidates, median s of a 30 s simulate or None)."""
    from airfoil_tool.optimize import Evaluator, OptimizeSpec, rotor_of
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim.aero import WingModel
    from airfoil_tool.sim.run import simulate
    from airfoil_tool.sim.vehicle import load_vehicle, with_swirl

    ps = load_polar_set(None)
    out = {}
    for aero, swirl in MODELS:
        veh = with_swirl(load_vehicle("paper-sim"), swirl)
        spec = OptimizeSpec(aero=aero)
        ev = Evaluator(veh, ps, spec)
        xs = candidates(spec, n)
        ev(xs[0])                                    # sections built once, as in a search
        t0 = time.perf_counter()
        feasible = sum(ev.evaluate(ev.values(x)).feasible for x in xs)
        per_eval = (time.perf_counter() - t0) / len(xs)
        sims = []
        for x in xs[:sim]:
            v = ev.values(x)
            rot = rotor_of(v, spec)
            t1 = time.perf_counter()
            try:
                model = WingModel(rot, veh.air, ev.section(rot.foil), aero, swirl=veh.wings.swirl,
                                  paper_wind=veh.wings.paper_wind)
                simulate(ev.vehicle_for(v, rot), wing_model=model, duration_s=30.0)
            except Exception as e:               # an infeasible candidate may not fly: still timed
                print(f"  ({label(aero, swirl)}: a baseline run stopped: {type(e).__name__}: {e})",
                      file=sys.stderr)
            sims.append(time.perf_counter() - t1)
        out[label(aero, swirl)] = (per_eval, feasible, statistics.median(sims) if sims else None)
    return out


def _child(repo: Path, n: int) -> dict:
    """:func:`trim_rates` in a fresh process importing the package of checkout ``repo``."""
    env = dict(os.environ, PYTHONPATH=str(repo))
    p = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--n", str(n), "--json",
                        "--repo", str(repo)], env=env, capture_output=True, text=True, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="candidates per aero model")
    ap.add_argument("--sim", type=int, default=3, help="candidates flown for 30 s as the baseline")
    ap.add_argument("--against", type=Path, help="another checkout whose package is timed against this one")
    ap.add_argument("--rounds", type=int, default=3, help="alternating runs per checkout with --against")
    ap.add_argument("--repo", type=Path, default=REPO, help=argparse.SUPPRESS)
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    sys.path.insert(0, str(a.repo))
    if a.json:                                      # a child of --against: trims only
        print(json.dumps(trim_rates(a.n)))
        return
    rows = []
    if a.against is None:
        for name, (per_eval, feasible, per_sim) in trim_rates(a.n, a.sim).items():
            rows.append((f"trim evaluations per second ({name}, {a.n} candidates, {feasible} feasible)",
                         1.0 / per_eval, "1/s"))
            rows.append((f"  30 s simulate per candidate / one trim evaluation ({name}, {a.sim} runs)",
                         per_sim / per_eval, "x"))
    else:
        runs: dict[str, list] = {"base": [], "this": []}
        for _ in range(a.rounds):
            runs["base"].append(_child(a.against.resolve(), a.n))
            runs["this"].append(_child(REPO, a.n))
        for name in runs["this"][0]:
            base = statistics.median(r[name][0] for r in runs["base"])
            this = statistics.median(r[name][0] for r in runs["this"])
            feas = runs["this"][0][name][1], runs["base"][0][name][1]
            rows.append((f"trim evaluations per second ({name}, {a.n} candidates, {feas[0]} feasible)",
                         1.0 / this, "1/s"))
            rows.append((f"  the same with the other checkout ({feas[1]} feasible)", 1.0 / base, "1/s"))
            rows.append((f"  speed-up against the other checkout ({name}, median of {a.rounds} runs each)",
                         base / this, "x"))
    w = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"{name:<{w}}  {value:>10.2f}  {unit}")


if __name__ == "__main__":
    main()
