#!/usr/bin/env python3
"""Whole-process time of `airfoil planform` + STL for 30 stations (goal: < 1 s).

    python bench/bench_planform.py                 # the bundled data/polars
    python bench/bench_planform.py --synthetic     # 10 foils x 12 Re x 41 alpha in a temp folder
    python bench/bench_planform.py --polars DIR

    python bench/bench_planform.py --against DIR   # also time another checkout of the toolkit

Prints rows in the ``bench/run.py`` format: the median wall time of several runs of
`python -m airfoil_tool planform --omega 9.27 --n-stations 30 --export csv --export stl` (and of
the other checkout's, with the ratio), the station scoring of design_planform (every station's
Re group in one ``score_groups`` call against one ``score_at_re`` call per station, in this
run); then the in-process split (imports, load_polars, design_planform, loft, STL write) and the
time of one hover-BEM call for 30 elements (the simulator calls it every control step). Figures
are printed, never asserted.
"""

from __future__ import annotations

import argparse
import os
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


def station_scoring(polars: Path | None, runs: int) -> list[dict]:
    """Rows: the station scoring of a 30-station planform, one call for all stations against a
    ``score_at_re`` per station (the same groups, in this run)."""
    import statistics

    from airfoil_tool import scoring
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.rotor import Air, ChordLaw, Rotor

    rotor = Rotor.from_chord_law(4, 0.40, 0.65, ChordLaw.default(), n_stations=30)
    with collect_warnings():
        ps = load_polar_set([polars] if polars else None)
        re = Air().reynolds(9.27 * rotor.r_m, rotor.chord_m)
        foils = list(ps.foils)
        scoring.score_groups(ps, re, foils)

        def clock(fn):
            ts = []
            for _ in range(runs):
                t0 = time.perf_counter()
                fn()
                ts.append(time.perf_counter() - t0)
            return statistics.median(ts)

        one = clock(lambda: scoring.score_groups(ps, re, foils))
        each = clock(lambda: [scoring.score_at_re(ps, float(x), foils).best for x in re])
    row = {"runs": runs, "peak_mib": float("nan"), "unit": "ms"}
    return [{**row, "name": "  station scoring, 30 Re x all foils: one score_groups call", "value": one * 1e3,
             "median_wall_s": one},
            {**row, "name": "  the same as a score_at_re (and its table) per station", "value": each * 1e3,
             "median_wall_s": each},
            {**row, "name": "  per station / one call", "value": each / one, "unit": "x", "median_wall_s": each}]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--synthetic", action="store_true")
    ap.add_argument("--polars", type=Path)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--against", type=Path, default=None, metavar="DIR",
                    help="another checkout of the toolkit: its planform process is timed too")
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
    sys.path.insert(0, str(REPO / "bench"))
    import bench_scoring as bs

    bs.CACHE = str(tmp / "cache")
    args = cmd[1:]
    bs.output_of(args)  # warm the parse cache
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=str(REPO), AIRFOIL_CACHE=bs.CACHE))
    if r.returncode != 0:
        print(r.stderr.strip())
        sys.exit(1)
    specs = [("planform + STL, 30 stations (whole process)", args, REPO)]
    if a.against is not None:
        other = a.against.resolve()
        bs.output_of(args, other)
        specs.append(("planform + STL, 30 stations, the other checkout (whole process)", args, other))
    rows = bs.times_many(specs, a.runs)
    if a.against is not None:
        rows.append(bs.over("  other checkout / this one", rows[1], rows[0]))
        rows.append(bs.over("  other checkout / this one, CPU time", rows[1], rows[0], "median_cpu_s"))
    rows += station_scoring(polars, a.runs)
    bs.print_rows(rows)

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
