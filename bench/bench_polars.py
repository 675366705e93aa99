"""Benchmark of the XFOIL backend: time per polar with 1 and 2 workers, one Xvfb vs xvfb-run.

    python bench/bench_polars.py [--foil sd7037] [--repeats 3] [--re 40k,60k,100k,200k]
    python bench/bench_polars.py --neural     # NeuralFoil vs the bundled XFOIL polars

Each configuration computes the same batch of polars (alpha -4..20 step 0.5, Ncrit 9) and is
repeated; the table gives the median wall time per polar of the batch (batch wall / polars,
the throughput figure), the median XFOIL process time per polar, and the speed-up over one
worker. The last rows compare one shared ``Xvfb`` server with ``xvfb-run -a`` per polar
(1 worker). Timings depend on what else runs on the machine: the load average is printed.
Needs xfoil and Xvfb. Prints only; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from airfoil_tool.cli.common import parse_number_list, print_table  # noqa: E402
from airfoil_tool.geometry import load_foil  # noqa: E402
from airfoil_tool.polars import xfoil as X  # noqa: E402


def compare_neural(foils=("sd7037", "s1223"), res=(60000.0, 100000.0)) -> None:
    """NeuralFoil (xlarge) against the bundled XFOIL polars in data/polars (Markdown table)."""
    from airfoil_tool.paths import polars_dir
    from airfoil_tool.polars.formats import load_polars
    from airfoil_tool.polars.neural import run_neuralfoil_polar

    rows = []
    for fid in foils:
        ps, _ = load_polars(polars_dir() / fid)
        name = ps.foils[0]
        for re in res:
            xp = min(ps.polars_for(name), key=lambda p: abs(p.re - re))
            xd = xp.data
            t0 = time.monotonic()
            npol = run_neuralfoil_polar(load_foil(fid), re, xd.alpha_deg.to_numpy())
            dt = time.monotonic() - t0
            nd = npol.polar.data
            att = (xd.alpha_deg >= -2) & (xd.alpha_deg <= 10)
            dcl = np.abs(nd.cl.to_numpy() - xd.cl.to_numpy())[att.to_numpy()]
            dcd = (np.abs(nd.cd.to_numpy() - xd.cd.to_numpy()) / xd.cd.to_numpy())[att.to_numpy()]

            def best(d):
                r = d.cl / d.cd
                i = int(np.argmax(r.to_numpy()))
                return r.iloc[i], d.alpha_deg.iloc[i], d.cl.max()

            xr, xa, xcl = best(xd)
            nr, na, ncl = best(nd)
            rows.append([fid, re, len(xd), xcl, ncl, xr, xa, nr, na, float(np.mean(dcl)),
                         100 * float(np.mean(dcd)), npol.mean_confidence, npol.n_cpmin_unreliable, dt])
    print_table(rows, ["foil", "Re", "pts", "Clmax XF", "Clmax NF", "(Cl/Cd)max XF", "at deg",
                       "(Cl/Cd)max NF", "at deg", "mean|dCl| -2..10", "mean|dCd|% -2..10",
                       "NF conf", "NF Cpmin@1st", "NF s"],
                title="NeuralFoil 0.3.3 xlarge vs XFOIL 6.99 (data/polars), at XFOIL's converged alphas")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--foil", default="sd7037")
    ap.add_argument("--re", default="40k,60k,100k,200k")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--neural", action="store_true", help="compare NeuralFoil with data/polars")
    a = ap.parse_args(argv)
    if a.neural:
        compare_neural()
        return
    foil = load_foil(a.foil)
    res = parse_number_list(a.re, "--re")
    alphas = tuple(np.round(np.arange(-4, 20.001, 0.5), 3))
    jobs = [X.PolarJob(foil, r, alphas) for r in res]
    rows = []
    base = None
    load0 = os.getloadavg()[0]
    for w in [int(x) for x in a.workers.split(",")]:
        walls, procs, conv = [], [], 0
        for _ in range(a.repeats):
            t0 = time.monotonic()
            runs = X.run_xfoil_batch(jobs, workers=w)
            walls.append((time.monotonic() - t0) / len(jobs))
            procs.append(statistics.median(r.elapsed_s for r in runs))
            conv = sum(r.n_converged for r in runs)
        med = statistics.median(walls)
        base = base or med
        rows.append([f"Xvfb, {w} worker(s)", len(jobs), conv, med, statistics.median(procs), base / med])
    for mode in ("Xvfb", "xvfb-run"):
        walls = []
        for _ in range(a.repeats):
            t0 = time.monotonic()
            with X.XServer(mode) as xs:
                runs = [X.run_xfoil_polar(j.foil, j.re, j.alphas_deg, xserver=xs) for j in jobs]
            walls.append((time.monotonic() - t0) / len(jobs))
        med = statistics.median(walls)
        rows.append([f"{mode} (sequential)", len(jobs), sum(r.n_converged for r in runs), med,
                     statistics.median(r.elapsed_s for r in runs), base / med])
    print_table(rows, ["configuration", "polars", "converged pts", "wall_s/polar",
                       "xfoil_s/polar (median)", "speed-up"],
                title=f"XFOIL polars of {foil.name}, Re {', '.join(f'{r:g}' for r in res)}, "
                      f"49 alphas, median of {a.repeats}; load avg at start {load0:.2f}, "
                      f"{X.default_workers()} cores")


if __name__ == "__main__":
    main()
