"""Speed of `simulate`: the loop (compiled against the Python reference, measured side by side),
the whole process, and a batch of designs through planform + simulate.

Usage::

    python bench/bench_sim.py                 # loop rows (30 s, both aero models), the BEM solve
    python bench/bench_sim.py --startup       # what a whole `airfoil simulate` process spends
    python bench/bench_sim.py --batch 100     # 100 designs: planform + 30 s simulate, one batch,
                                              # against a CLI loop over a subset (--cli-subset)
    python bench/bench_sim.py --batch-only 100 --workers 2   # just the batch, JSON (bench/run.py)

Every figure is the median of ``--repeats`` runs; each ratio is of two figures measured in the
same run. The authors' MuJoCo + Python BEMT simulation needs about 0.8 s of wall time per
simulated second (24 s for 30 s) on this kind of machine.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

REFERENCE_S_PER_S = 0.8
#: the designs of the batch row: spin rates of the planform, rad/s
OMEGA_RANGE = (7.5, 11.5)


def bundled_polars():
    from airfoil_tool.polars.formats import load_polar_set

    return load_polar_set(None)


def loop_rows(duration: float, repeats: int) -> list[dict]:
    """simulate() in this process, compiled and Python engines alternately, per aero model."""
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.fastloop import warm
    from airfoil_tool.sim.run import simulate

    ps = bundled_polars()
    v = load_vehicle("paper-sim")
    warm()
    rows = []
    for aero in ("paper", "bemt"):
        got = {"compiled": [], "python": []}
        for _ in range(repeats):
            for engine in ("compiled", "python"):
                t0 = time.perf_counter()
                r = simulate(v, None, ps, aero=aero, duration_s=duration, engine=engine)
                got[engine].append((time.perf_counter() - t0, r.info["loop_s"], r.info["table_fill_s"],
                                    r.info["table_solves"], r.info["table_nodes"]))
        med = {e: [statistics.median(x[i] for x in got[e]) for i in range(5)] for e in got}
        c, p = med["compiled"], med["python"]
        rows.append({"aero": aero, "duration_s": duration,
                     "loop_compiled_s": c[1], "loop_python_s": p[1], "loop_ratio": p[1] / c[1],
                     "simulate_compiled_s": c[0], "simulate_python_s": p[0],
                     "simulate_ratio": p[0] / c[0],
                     "fill_compiled_s": c[2], "fill_python_s": p[2],
                     "solves_compiled": c[3], "solves_python": p[3],
                     "nodes_compiled": c[4], "nodes_python": p[4],
                     "sim_s_per_wall_s_compiled_loop": duration / c[1],
                     "sim_s_per_wall_s_python_loop": duration / p[1],
                     "vs_reference_simulate": REFERENCE_S_PER_S * duration / c[0]})
    return rows


def bem_rows(repeats: int, batch: int = 3) -> dict:
    """The nodes of a 30 s ``bemt`` simulate's load table, solved again in batches of ``batch`` (as
    the look-ahead fills them): the numpy solve against the compiled one, taking turns."""
    import numpy as np

    from airfoil_tool.bem import solve_hover
    from airfoil_tool.bemscan import warm as warm_bem
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.aero import WingLoadTable
    from airfoil_tool.sim.fastloop import warm
    from airfoil_tool.sim.run import build_wing_model, simulate

    ps = bundled_polars()
    v = load_vehicle("paper-sim")
    warm()
    warm_bem()
    model = build_wing_model(v, None, ps, "bemt")
    table = WingLoadTable(model)
    simulate(v, None, ps, aero="bemt", duration_s=30.0, table=table)
    i, j = np.nonzero(table.node_solved)
    om, va = i * table.dw, (j - table.jv_max) * table.dv
    got: dict = {"numpy": [], "compiled": []}
    for _ in range(repeats):
        for scan in got:
            t0 = time.perf_counter()
            for k in range(0, om.size, batch):
                solve_hover(model.rotor, model.air, model.section, om[k:k + batch], v_axial_m_s=va[k:k + batch],
                            tol=1e-8, swirl=model.swirl, scan=scan)
            got[scan].append(time.perf_counter() - t0)
    med = {k: statistics.median(x) for k, x in got.items()}
    return {"nodes": int(om.size), "batch": batch, "numpy_s": med["numpy"], "compiled_s": med["compiled"],
            "ratio": med["numpy"] / med["compiled"]}


def _timed(cmd: list[str], env: dict | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


_PHASES = r"""
import time, sys
t0 = time.perf_counter()
import airfoil_tool.cli
t1 = time.perf_counter()
from airfoil_tool.polars.formats import load_polar_set
from airfoil_tool.sim import load_vehicle
from airfoil_tool.sim.run import build_wing_model, simulate, resolve_engine
v = load_vehicle("paper-sim"); ps = load_polar_set(None)
t2 = time.perf_counter()
if resolve_engine("auto") == "compiled":
    from airfoil_tool.sim.fastloop import warm
    warm()
t3 = time.perf_counter()
r = simulate(v, None, ps, aero="bemt", duration_s=30.0)
t4 = time.perf_counter()
print(t1 - t0, t2 - t1, t3 - t2, r.info["table_fill_s"], r.info["loop_s"], t4 - t3 - r.info["table_fill_s"] - r.info["loop_s"])
"""


def startup_rows(repeats: int) -> dict:
    """Whole `airfoil simulate --duration 30 --json` processes per engine, and the phases of one."""
    py = sys.executable
    cli = [py, "-m", "airfoil_tool", "simulate", "--vehicle", "paper-sim", "--duration", "30", "--json"]
    bare = [py, "-c", "pass"]
    out = {"python_start_s": statistics.median(_timed(bare) for _ in range(repeats))}
    for aero in ("bemt", "paper"):
        walls = {"compiled": [], "python": []}
        for _ in range(repeats):
            for engine in walls:
                env = dict(os.environ, AIRFOIL_SIM_ENGINE=engine, PYTHONPATH=str(REPO))
                walls[engine].append(_timed(cli + ["--aero", aero], env))
        c, p = statistics.median(walls["compiled"]), statistics.median(walls["python"])
        out[aero] = {"whole_compiled_s": c, "whole_python_s": p, "ratio": p / c}
    names = ("imports (CLI, numpy, typer, rich)", "polars + vehicle load",
             "numba import + kernel load from the JIT cache", "wing-load table fill (batched BEM)",
             "loop", "model build, steady state, checks")
    for engine in ("compiled", "python"):
        env = dict(os.environ, AIRFOIL_SIM_ENGINE=engine, PYTHONPATH=str(REPO))
        runs = []
        for _ in range(repeats):
            res = subprocess.run([py, "-c", _PHASES], cwd=REPO, env=env, capture_output=True, text=True,
                                 check=True)
            runs.append([float(x) for x in res.stdout.split()])
        out[f"phases_{engine}"] = {n: statistics.median(r[i] for r in runs) for i, n in enumerate(names)}
    return out


# -- the batch of designs ------------------------------------------------------------------------
def design_wing(omega: float, ps=None):
    """One design: the planform's wing table for spin rate ``omega``."""
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.planform import design_planform

    with collect_warnings():
        return design_planform(ps, omega).table


def omegas(n: int) -> list[float]:
    lo, hi = OMEGA_RANGE
    return [lo + (hi - lo) * k / max(n - 1, 1) for k in range(n)]


def batch_run(n: int, workers: int, duration: float) -> dict:
    """n designs through planform and a ``duration`` s bemt simulate, one batch on ``workers``."""
    import functools

    t0 = time.perf_counter()
    from airfoil_tool.executor import LocalExecutor, map_values
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.batch import simulate_many

    ps = bundled_polars()
    v = load_vehicle("paper-sim")
    ex = LocalExecutor(workers)
    t1 = time.perf_counter()
    tables = map_values(ex, functools.partial(design_wing, ps=ps), omegas(n))
    t2 = time.perf_counter()
    outs = simulate_many([(v, t) for t in tables], polars=ps, aero="bemt", duration_s=duration,
                         executor=ex)
    t3 = time.perf_counter()
    ok = [o for o in outs if o.ok]
    return {"designs": n, "workers": workers, "ok": len(ok), "setup_s": t1 - t0, "planform_s": t2 - t1,
            "simulate_s": t3 - t2, "total_s": t3 - t0,
            "member_wall_s_median": statistics.median(o.wall_s for o in outs),
            "spin_rpm_range": [min(o.value.steady["yaw_rate_rpm"] for o in ok),
                               max(o.value.steady["yaw_rate_rpm"] for o in ok)] if ok else None}


def cli_loop(n_total: int, subset: int, duration: float) -> dict:
    """The same designs as a loop of CLI processes (planform, then simulate), over every
    ``n_total / subset``-th design; the per-design median times ``n_total``."""
    py = sys.executable
    env = dict(os.environ, PYTHONPATH=str(REPO))
    picks = omegas(n_total)[:: max(1, n_total // subset)][:subset]
    per = []
    with tempfile.TemporaryDirectory() as td:
        for k, w in enumerate(picks):
            prefix = Path(td) / f"w{k}"
            t0 = time.perf_counter()
            subprocess.run([py, "-m", "airfoil_tool", "planform", "--omega", f"{w:.6g}", "--export", "csv",
                            "-o", str(prefix)], cwd=td, env=env, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, check=True)
            subprocess.run([py, "-m", "airfoil_tool", "simulate", "--vehicle", "paper-sim", "--wing",
                            f"{prefix}.csv", "--duration", f"{duration:g}", "--json"], cwd=td, env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
            per.append(time.perf_counter() - t0)
    return {"designs_run": len(picks), "per_design_s": statistics.median(per),
            "estimated_total_s": statistics.median(per) * n_total}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--startup", action="store_true")
    ap.add_argument("--batch", type=int, default=0, help="designs in the batch row (0: skip)")
    ap.add_argument("--batch-only", type=int, default=0, help="run only the batch, print JSON")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--cli-subset", type=int, default=6)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if a.batch_only:
        print(json.dumps(batch_run(a.batch_only, a.workers, a.duration)))
        return
    report: dict = {"loop": loop_rows(a.duration, a.repeats), "bem": bem_rows(a.repeats)}
    if a.startup:
        report["startup"] = startup_rows(a.repeats)
    if a.batch:
        py = sys.executable
        res = subprocess.run([py, __file__, "--batch-only", str(a.batch), "--workers", str(a.workers),
                              "--duration", str(a.duration)], capture_output=True, text=True, check=True)
        b = json.loads(res.stdout.strip().splitlines()[-1])
        t0 = time.perf_counter()
        subprocess.run([py, __file__, "--batch-only", str(a.batch), "--workers", str(a.workers),
                        "--duration", str(a.duration)], capture_output=True, check=True)
        b["whole_process_s"] = time.perf_counter() - t0
        cl = cli_loop(a.batch, a.cli_subset, a.duration)
        report["batch"] = {**b, "cli_loop": cl, "ratio": cl["estimated_total_s"] / b["whole_process_s"]}
    if a.json:
        print(json.dumps(report, indent=1))
        return
    for r in report["loop"]:
        print(f"simulate {r['duration_s']:g} s, {r['aero']:5s}: loop {r['loop_compiled_s'] * 1e3:.1f} ms compiled "
              f"vs {r['loop_python_s'] * 1e3:.0f} ms python = {r['loop_ratio']:.1f}x "
              f"({r['sim_s_per_wall_s_compiled_loop']:.0f} vs {r['sim_s_per_wall_s_python_loop']:.0f} sim s per wall s); "
              f"simulate() {r['simulate_compiled_s']:.3f} s vs {r['simulate_python_s']:.3f} s = "
              f"{r['simulate_ratio']:.1f}x; table fill {r['fill_compiled_s']:.3f} s in {r['solves_compiled']:.0f} "
              f"solves ({r['nodes_compiled']:.0f} nodes) vs {r['fill_python_s']:.3f} s in {r['solves_python']:.0f} "
              f"({r['nodes_python']:.0f} nodes); {r['vs_reference_simulate']:.0f}x the MuJoCo reference")
    b = report["bem"]
    print(f"bemt load table of a 30 s simulate, {b['nodes']} nodes in batches of {b['batch']}: numpy solve "
          f"{b['numpy_s'] * 1e3:.0f} ms vs compiled {b['compiled_s'] * 1e3:.0f} ms = {b['ratio']:.1f}x "
          f"({b['compiled_s'] / b['nodes'] * 1e3:.2f} ms per node compiled)")
    if "startup" in report:
        s = report["startup"]
        print(f"python start-up alone: {s['python_start_s']:.3f} s")
        for aero in ("bemt", "paper"):
            print(f"whole `airfoil simulate --duration 30 --aero {aero}`: {s[aero]['whole_compiled_s']:.3f} s "
                  f"compiled vs {s[aero]['whole_python_s']:.3f} s python = {s[aero]['ratio']:.2f}x")
        for engine in ("compiled", "python"):
            print(f"phases ({engine}): " + "; ".join(f"{k} {v:.3f} s" for k, v in s[f"phases_{engine}"].items()))
    if "batch" in report:
        b = report["batch"]
        print(f"{b['designs']} designs, planform + {a.duration:g} s simulate, one batch on {b['workers']} workers: "
              f"{b['whole_process_s']:.1f} s whole process (planform {b['planform_s']:.1f} s, simulate "
              f"{b['simulate_s']:.1f} s, {b['ok']} ok); CLI loop {b['cli_loop']['per_design_s']:.2f} s per design "
              f"({b['cli_loop']['designs_run']} run) -> {b['cli_loop']['estimated_total_s']:.0f} s; "
              f"ratio {b['ratio']:.1f}x; goal < 15 s: {'met' if b['whole_process_s'] < 15 else 'MISSED'}")


if __name__ == "__main__":
    # time the processes as an installed toolkit runs them, with Python's bytecode cache (a
    # sandbox or CI that sets PYTHONDONTWRITEBYTECODE would time the compiler too)
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    main()
