#!/usr/bin/env python3
"""Whole-process time of `airfoil planform` + STL for 30 stations (goal: < 1 s).

    python bench/bench_planform.py                 # the bundled data/polars
    python bench/bench_planform.py --synthetic     # 10 foils x 12 Re x 41 alpha in a temp folder
    python bench/bench_planform.py --polars DIR

Prints the median wall time of several runs of
`python -m airfoil_tool planform --omega 9.27 --n-stations 30 --export csv --export stl`,
the in-process split (imports, load_polars, design_planform, loft, STL write) and the time of one
hover-BEM call for 30 elements (the simulator calls it every control step). Figures are printed,
never asserted.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def synthetic(folder: Path) -> Path:
    import numpy as np
    import pandas as pd

    sys.path.insert(0, str(REPO))
    from airfoil_tool.polars.formats import write_xflr5, xflr5_filename
    from airfoil_tool.polars.model import Polar

    a = np.arange(-5, 15.5, 0.5)
    names = ["sd7037", "franky", "s1223", "rg15", "ag14", "sd7032", "sd7062", "rg14", "naca4412", "franky-2"]
    for i, name in enumerate(names):
        for re in [20e3, 30e3, 40e3, 50e3, 60e3, 70e3, 80e3, 90e3, 100e3, 130e3, 160e3, 200e3]:
            k = 1 + 0.05 * i
            cl = 0.1 * k * (a + 3) - 0.002 * np.maximum(a - 10, 0) ** 2
            cd = 0.01 + 0.0004 * (a - 2) ** 2 + 2 / np.sqrt(re)
            p = Polar(name, re, pd.DataFrame({"alpha_deg": a, "cl": cl, "cd": cd, "cpmin": -0.5 - cl}))
            write_xflr5(p, folder / xflr5_filename(p), force=True)
    return folder


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--synthetic", action="store_true")
    ap.add_argument("--polars", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="bench_planform_"))
    polars = a.polars
    if a.synthetic:
        polars = synthetic(tmp / "polars")
        polars.mkdir(exist_ok=True)
    cmd = [sys.executable, "-m", "airfoil_tool", "planform", "--omega", "9.27", "--n-stations", "30",
           "--export", "csv", "--export", "stl", "--out", str(tmp / "wing"), "--force"]
    if polars:
        cmd += ["--polars", str(polars)]
    times = []
    for _ in range(a.runs):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
        times.append(time.perf_counter() - t0)
        if r.returncode != 0:
            print(r.stderr.strip())
            sys.exit(1)
    print(f"planform + STL, 30 stations, whole process: median {statistics.median(times):.3f} s "
          f"(min {min(times):.3f}, {a.runs} runs; goal < 1 s)")

    # in-process split
    sys.path.insert(0, str(REPO))
    t0 = time.perf_counter()
    import numpy as np  # noqa: F401
    import pandas  # noqa: F401

    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.loft import loft_table, write_mesh
    from airfoil_tool.planform import design_planform
    t1 = time.perf_counter()
    with collect_warnings():
        ps = load_polar_set([polars] if polars else None)
        t2 = time.perf_counter()
        from airfoil_tool.rotor import ChordLaw, Rotor

        pf = design_planform(ps, 9.27, Rotor.from_chord_law(4, 0.40, 0.65, ChordLaw.default(), n_stations=30))
        t3 = time.perf_counter()
        mesh = loft_table(pf.table)
        t4 = time.perf_counter()
        write_mesh(mesh, tmp / "w2.stl", force=True)
        t5 = time.perf_counter()
    print(f"  imports {t1 - t0:.3f} s, load_polars {t2 - t1:.3f} s, design_planform {t3 - t2:.3f} s, "
          f"loft {t4 - t3:.3f} s ({len(mesh.faces)} faces), STL write {t5 - t4:.3f} s")

    from airfoil_tool.bem import solve_hover
    from airfoil_tool.rotor import Air, Rotor

    r = np.linspace(0.40, 0.65, 30)
    c = np.interp(r, [0.40, 0.45, 0.50, 0.65], [0.10, 0.19, 0.285, 0.24])
    rotor = Rotor(4, 0.40, 0.65, r, c)

    def coeffs(re, al):
        return 2 * np.pi * al, 0.02 + 0.0 * al

    for label, rot, kw in (("pitch held", rotor.with_pitch(np.radians(22.0)), {}),
                           ("alpha held", rotor, dict(alpha_rad=np.radians(8.0)))):
        n = 2000
        t0 = time.perf_counter()
        for _ in range(n):
            res = solve_hover(rot, Air(), coeffs, 9.27, **kw)
        dt = (time.perf_counter() - t0) / n
        print(f"  solve_hover, 30 elements, {label}: {dt * 1e3:.3f} ms per call ({res.iterations} iterations)")


if __name__ == "__main__":
    main()
