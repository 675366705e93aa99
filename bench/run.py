#!/usr/bin/env python3
"""One table of the performance figures of the toolkit, each the median of several runs.

Every figure is a whole process (``python -m airfoil_tool ...``), timed by wall clock, with its
peak resident memory and the CPU time of its whole process tree (user + system, of the process and
every process it waited for: figure workers, XFOIL) read from the child's own rusage
(``os.wait4``). On a shared or virtual machine whose speed drifts, the CPU time tells the work
done more steadily than the wall time. Run on demand:

    python bench/run.py            # all
    python bench/run.py --quick    # fewer repeats, skips the slow ones (polars with 2 workers, design)

Goals: CLI start-up < 0.3 s; scoring 12 Re x 10 foils < 1 s; planform + STL for 30
stations < 1 s; simulation >= 12 simulated s per wall s (30 s in < 2.5 s); the whole simulate
process with the compiled engine >= 1.5x the Python engine's; 100 designs through planform and a
30 s simulate in one batch < 15 s on 2 cores; whole design < 5 s (figures drawn in parallel
workers; ``--no-figures`` for batch runs). The in-process loop figures
(compiled against Python) are in ``bench/bench_sim.py``; the optimizer's evaluations per second
(against a 30 s simulate per candidate) in ``bench/bench_optimize.py``; the CPU time of each
figure of a design in ``bench/bench_figures.py``.
Figures are printed, never asserted.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
COORD = REPO / "data" / "coordinates"


def run_once(args: list[str], cwd: Path, env: dict | None = None,
             argv: list[str] | None = None) -> tuple[float, float, int, float]:
    """Run ``python -m airfoil_tool *args`` (or ``python *argv``) with ``env`` added to the
    environment; return (wall s, peak RSS MiB, exit status, CPU s of the process tree)."""
    env = dict(os.environ, PYTHONPATH=str(REPO), **(env or {}))
    cmd = [sys.executable, *argv] if argv is not None else [sys.executable, "-m", "airfoil_tool", *args]
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    err = p.stderr.read().decode(errors="replace") if p.stderr else ""
    if p.returncode not in (0, 1):
        print(f"  ! {' '.join(args)} exited {p.returncode}: {err.strip().splitlines()[-1:]}", file=sys.stderr)
    return wall, ru.ru_maxrss / 1024.0, p.returncode, ru.ru_utime + ru.ru_stime


def bench(name: str, args_fn, repeats: int, per: float = 1.0, unit: str = "s", invert: float | None = None,
          env: dict | None = None, argv_fn=None):
    walls, mems, cpus = [], [], []
    for i in range(repeats):
        with tempfile.TemporaryDirectory() as td:
            w, m, rc, c = run_once(args_fn(Path(td)) if args_fn else [], Path(td), env,
                                argv_fn(Path(td)) if argv_fn else None)
            walls.append(w)
            mems.append(m)
            cpus.append(c)
    med = statistics.median(walls)
    value = (invert / med) if invert else med / per
    return {"name": name, "value": value, "unit": unit, "median_wall_s": med, "runs": repeats,
            "peak_mib": max(mems), "median_cpu_s": statistics.median(cpus)}


def ratio(name: str, base: dict, new: dict, key: str = "median_wall") -> dict:
    """A row: the baseline's median wall time over the new one's (both measured in this run)."""
    b = base["value"] if key == "estimated_total" else base["median_wall_s"]
    return {"name": name, "value": b / new["median_wall_s"], "unit": "x", "median_wall_s": new["median_wall_s"],
            "runs": new["runs"], "peak_mib": new["peak_mib"], "median_cpu_s": new.get("median_cpu_s", float("nan"))}


def print_rows(rows: list[dict]) -> None:
    """The rows as one table: name, value, unit, median wall time, median CPU time of the process
    tree, runs, peak memory."""
    w = max(len(r["name"]) for r in rows)
    print(f"{'figure':<{w}}  {'value':>10}  {'unit':<4}  {'median wall s':>13}  {'median cpu s':>12}  {'runs':>4}  "
          f"{'peak MiB':>8}")
    print(f"{'-' * w}  {'-' * 10}  {'-' * 4}  {'-' * 13}  {'-' * 12}  {'-' * 4}  {'-' * 8}")
    for r in rows:
        print(f"{r['name']:<{w}}  {r['value']:>10.3f}  {r['unit']:<4}  {r['median_wall_s']:>13.3f}  "
              f"{r.get('median_cpu_s', float('nan')):>12.3f}  {r['runs']:>4}  {r['peak_mib']:>8.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats; skip the slowest figures")
    a = ap.parse_args()
    n = 3 if a.quick else 5
    s1223, sd7037 = str(COORD / "s1223.dat"), str(COORD / "sd7037.dat")
    rows = [
        bench("CLI start-up (airfoil --help)", lambda d: ["--help"], n + 2),
        bench("blend franky (whole process)",
              lambda d: ["blend", s1223, sd7037, "--ratio", "0.26", "--name", "franky", "-o", str(d / "f.dat")], n),
        bench("polar, 1 worker (s per polar, 49 alphas)",
              lambda d: ["polar", sd7037, "--re", "60000", "--alpha", "-4:20:0.5", "--workers", "1", "-o", str(d)],
              max(2, n - 2)),
    ]
    if not a.quick:
        rows.append(bench("polar, 2 workers (s per polar, 4 polars)",
                          lambda d: ["polar", sd7037, "--re", "40000,60000,80000,100000", "--alpha", "-4:20:0.5",
                                     "--workers", "2", "-o", str(d)], 3, per=4.0))
    rows += [
        bench("score 12 Re x 10 foils (bundled polars)",
              lambda d: ["score", "--re", "20000,30000,40000,50000,60000,70000,80000,90000,100000,130000,160000,200000",
                         "--json"], n),
        bench("planform + STL, 30 stations",
              lambda d: ["planform", "--omega", "9.27", "--n-stations", "30", "--export", "stl", "--export", "csv",
                         "--out", str(d / "wing")], n),
        bench("simulate paper-sim 30 s, bemt (sim s per wall s)",
              lambda d: ["simulate", "--vehicle", "paper-sim", "--duration", "30", "--json"], 3, unit="x",
              invert=30.0),
        bench("simulate paper-sim 30 s, paper aero (sim s per wall s)",
              lambda d: ["simulate", "--vehicle", "paper-sim", "--aero", "paper", "--duration", "30", "--json"], 3,
              unit="x", invert=30.0),
    ]
    sim30 = ["simulate", "--vehicle", "paper-sim", "--duration", "30", "--json"]
    engines = {e: bench(f"simulate paper-sim 30 s, bemt, {e} engine (whole process)", lambda d: sim30, 3,
                        env={"AIRFOIL_SIM_ENGINE": e}) for e in ("python", "compiled")}
    rows += list(engines.values())
    rows.append(ratio("  whole process: python engine / compiled engine", engines["python"],
                      engines["compiled"]))
    if not a.quick:
        n = 100
        batch = bench(f"{n} designs: planform + 30 s simulate, one batch, 2 workers",
                      None, 1, argv_fn=lambda d: [str(REPO / "bench" / "bench_sim.py"), "--batch-only", str(n),
                                                   "--workers", "2"])
        rows.append(batch)
        sys.path.insert(0, str(REPO / "bench"))
        from bench_sim import cli_loop

        cl = cli_loop(n, 6, 30.0)
        rows.append({"name": f"  the same as a CLI loop (planform, simulate; {cl['designs_run']} of {n} run, "
                             "scaled)", "value": cl["estimated_total_s"], "unit": "s",
                     "median_wall_s": cl["per_design_s"], "runs": cl["designs_run"], "peak_mib": float("nan")})
        rows.append(ratio("  CLI loop / one batch", rows[-1], batch, "estimated_total"))
    if not a.quick:
        serial = ("import airfoil_tool.plots.parallel as P; P.default_figure_workers = lambda n: 1; "
                  "P.start_drawing = lambda *a, **k: None; from airfoil_tool.cli import run; run()")
        one_by_one = bench("airfoil design, figures drawn one by one (the serial path)", None, 3,
                           argv_fn=lambda d: ["-c", serial, "design", "--out", str(d / "design")])
        design = bench("airfoil design (bundled data, all polars present)",
                       lambda d: ["design", "--out", str(d / "design")], 3)
        bare = bench("airfoil design --no-figures", lambda d: ["design", "--out", str(d / "design"),
                                                               "--no-figures"], 3)
        every = ("import airfoil_tool.design as D; D.flight_only_reason = lambda v: 'flown'; "
                 "from airfoil_tool.cli import run; run()")
        flown = bench("airfoil design --no-figures, every spin-matching pass flown (30 s each)", None, 3,
                      argv_fn=lambda d: ["-c", every, "design", "--out", str(d / "design"), "--no-figures"])
        pandas_first = bench("airfoil design with pandas imported first (what loading it costs)", None, 3,
                             argv_fn=lambda d: ["-c", "import pandas; from airfoil_tool.cli import run; run()",
                                                "design", "--out", str(d / "design")])
        rows += [one_by_one, design, ratio("  figures one by one / in parallel workers", one_by_one, design),
                 pandas_first, ratio("  pandas imported first / without pandas", pandas_first, design),
                 bare, ratio("  figures one by one / --no-figures", one_by_one, bare),
                 flown, ratio("  every pass flown / every pass trimmed (--no-figures)", flown, bare)]
    print_rows(rows)


if __name__ == "__main__":
    # time the processes as an installed toolkit runs them, with Python's bytecode cache (a
    # sandbox or CI that sets PYTHONDONTWRITEBYTECODE would time the compiler too)
    os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
    main()
