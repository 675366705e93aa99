"""Speed of the optimizer's evaluator: trims per second, against a 30 s time-stepped run per candidate.

Usage::

    python bench/bench_optimize.py               # 40 candidates per aero model
    python bench/bench_optimize.py --n 200

Each candidate is drawn at random (seeded) inside the default bounds of the searched variables on
paper-sim with the bundled polars and evaluated by :class:`airfoil_tool.optimize.Evaluator` (one
trim, the constraint checks). The baseline, measured in the same run on the first few candidates,
is what answering the same question took before a trim existed: a 30 s ``simulate`` of the
candidate's vehicle and wing. Figures are printed, never asserted.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=40, help="candidates per aero model")
    ap.add_argument("--sim", type=int, default=3, help="candidates flown for 30 s as the baseline")
    a = ap.parse_args()
    from airfoil_tool.optimize import Evaluator, OptimizeSpec, rotor_of
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim.aero import WingModel
    from airfoil_tool.sim.run import simulate
    from airfoil_tool.sim.vehicle import load_vehicle

    ps = load_polar_set(None)
    veh = load_vehicle("paper-sim")
    rows = []
    for aero in ("bemt", "paper"):
        spec = OptimizeSpec(aero=aero)
        ev = Evaluator(veh, ps, spec)
        xs = candidates(spec, a.n)
        ev(xs[0])                                    # sections built once, as in a search
        t0 = time.perf_counter()
        feasible = sum(ev.evaluate(ev.values(x)).feasible for x in xs)
        per_eval = (time.perf_counter() - t0) / len(xs)
        sims = []
        for x in xs[: a.sim]:
            v = ev.values(x)
            rot = rotor_of(v, spec)
            t1 = time.perf_counter()
            try:
                model = WingModel(rot, veh.air, ev.section(rot.foil), aero, swirl=veh.wings.swirl,
                                  paper_wind=veh.wings.paper_wind)
                simulate(ev.vehicle_for(v, rot), wing_model=model, duration_s=30.0)
            except Exception as e:               # an infeasible candidate may not fly: still timed
                print(f"  ({aero}: a baseline run stopped: {type(e).__name__}: {e})", file=sys.stderr)
            sims.append(time.perf_counter() - t1)
        per_sim = statistics.median(sims)
        rows.append((f"trim evaluations per second ({aero}, {a.n} candidates, {feasible} feasible)",
                     1.0 / per_eval, "1/s"))
        rows.append((f"  30 s simulate per candidate / one trim evaluation ({aero}, {a.sim} runs)",
                     per_sim / per_eval, "x"))
    w = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"{name:<{w}}  {value:>10.2f}  {unit}")


if __name__ == "__main__":
    main()
