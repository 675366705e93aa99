#!/usr/bin/env python3
"""Whole-process time of `airfoil score` for 12 Re x 10 foils (goal: < 1 s).

    python bench/bench_scoring.py                 # the bundled data/polars
    python bench/bench_scoring.py --synthetic     # 10 foils x 12 Re x 41 alpha, written to a temp folder
    python bench/bench_scoring.py --polars DIR

Prints the median wall time of several runs of `python -m airfoil_tool score --re <12 values> --json`,
plus the in-process split (import, load_polars, scoring). Figures are printed, never asserted.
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
RES = "20000,30000,40000,50000,60000,70000,80000,90000,100000,130000,160000,200000"


def synthetic(folder: Path) -> Path:
    import numpy as np
    import pandas as pd

    sys.path.insert(0, str(REPO))
    from airfoil_tool.polars.formats import write_xflr5, xflr5_filename
    from airfoil_tool.polars.model import Polar

    a = np.arange(-5, 15.5, 0.5)
    for i in range(10):
        for re in [20e3, 30e3, 40e3, 50e3, 60e3, 70e3, 80e3, 90e3, 100e3, 130e3, 160e3, 200e3]:
            k = 1 + 0.05 * i
            cl = 0.1 * k * (a + 3) - 0.002 * np.maximum(a - 10, 0) ** 2
            cd = 0.01 + 0.0004 * (a - 2) ** 2 + 2 / np.sqrt(re)
            cp = -0.3 - 0.12 * k * np.maximum(a + 2, 0)
            p = Polar(foil=f"foil{i}", re=re, data=pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": cd, "cpmin": cp}))
            d = folder / f"foil{i}"
            d.mkdir(parents=True, exist_ok=True)
            write_xflr5(p, d / xflr5_filename(p))
    return folder


def whole_process(polars: Path, runs: int) -> list[float]:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    walls = []
    for _ in range(runs):
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "airfoil_tool", "score", "--re", RES, "--polars", str(polars),
                            "--json"], env=env, capture_output=True, text=True)
        walls.append(time.perf_counter() - t0)
        if r.returncode != 0:
            print(f"exit {r.returncode}: {r.stderr.strip()[-300:]}", file=sys.stderr)
            break
    return walls


def split(polars: Path) -> str:
    code = f"""
import time; t0 = time.perf_counter()
import typer, numpy, pandas
from airfoil_tool.cli import app
t1 = time.perf_counter()
from airfoil_tool.polars.formats import load_polars
from airfoil_tool import scoring
ps, fail = load_polars({str(polars)!r})
t2 = time.perf_counter()
res = scoring.score(ps, [{RES}])
t3 = time.perf_counter()
n = sum(len(p.data) for p in ps.polars)
print(f"in-process: imports {{t1-t0:.3f}} s, load_polars {{t2-t1:.3f}} s ({{len(ps.polars)}} files, {{n}} points, "
      f"{{len(ps.foils)}} foils), score 12 Re {{t3-t2:.3f}} s")
"""
    r = subprocess.run([sys.executable, "-W", "ignore", "-c", code], env=dict(os.environ, PYTHONPATH=str(REPO)),
                       capture_output=True, text=True)
    return (r.stdout or r.stderr).strip()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--polars", type=Path, default=None)
    ap.add_argument("--synthetic", action="store_true")
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as td:
        if args.synthetic:
            polars = synthetic(Path(td) / "polars")
        else:
            polars = args.polars or REPO / "data" / "polars"
        walls = whole_process(polars, args.runs)
        print(f"airfoil score, 12 Re x all foils of {polars}: median {statistics.median(walls):.3f} s "
              f"(min {min(walls):.3f}, max {max(walls):.3f}, {len(walls)} runs; goal < 1 s)")
        print(split(polars))


if __name__ == "__main__":
    main()
