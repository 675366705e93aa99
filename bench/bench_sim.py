"""Speed of `simulate`: wall time for 30 s of simulated flight (RK4, 1 ms) per aero model.

Goal: under 2.5 s of wall time for 30 s simulated; the reference (MuJoCo + Python BEMT
each step) needs about 0.8 s of wall time per simulated second (24 s for 30 s).
Usage: python bench/bench_sim.py [--duration 30] [--polars PATH]
Uses the bundled polars when present, else a smooth hand-made polar set (printed).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

REFERENCE_S_PER_S = 0.8


def _fallback_polars():
    import numpy as np
    import pandas as pd

    from airfoil_tool.polars.model import Polar, PolarSet

    out = []
    for f in ("sd7037", "franky"):
        for re in (20e3, 40e3, 60e3, 80e3, 100e3, 150e3):
            a = np.arange(-6, 16.01, 0.5)
            out.append(Polar(foil=f, re=re, data=pd.DataFrame(
                {"alpha_deg": a, "cl": 0.4 + 0.1 * a, "cd": 0.015 + 0.0008 * a ** 2})))
    return PolarSet(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--polars", default=None)
    a = ap.parse_args()
    from airfoil_tool.paths import polars_dir
    from airfoil_tool.polars.formats import load_polars
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import simulate

    src = a.polars or (str(polars_dir()) if any(polars_dir().rglob("*.txt")) else None)
    t0 = time.perf_counter()
    ps = load_polars(src)[0] if src else None
    if ps is not None:
        try:
            for f in ("sd7037", "franky"):
                ps.resolve(f)
        except Exception:  # the bundled database is incomplete
            src, ps = None, None
    if ps is None:
        ps = _fallback_polars()
    t_load = time.perf_counter() - t0
    print(f"polars: {src or 'hand-made fallback'} (load {t_load:.2f} s, not counted)")
    v = load_vehicle("paper-sim")
    ref = REFERENCE_S_PER_S * a.duration
    for aero in ("paper", "bemt"):
        t0, c0 = time.perf_counter(), time.process_time()
        r = simulate(v, None, ps, aero=aero, duration_s=a.duration)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(f"aero {aero:5s}: {a.duration:g} s simulated in {wall:.2f} s wall "
              f"(cpu {cpu:.2f} s; {wall / a.duration * 1000:.1f} ms per simulated s; {r.info['table_nodes']} table nodes; "
              f"reference {ref:.0f} s -> {ref / wall:.1f}x faster; goal < 2.5 s: "
              f"{'met' if wall < 2.5 else 'MISSED'})")


if __name__ == "__main__":
    main()
