"""Benchmark of the geometry stage: CLI start-up and blend time (prints figures; no assertions).

Usage: python bench/bench_geometry.py [--runs N]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _median_run(cmd: list[str], runs: int) -> tuple[float, float]:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def _median_call(fn, runs: int) -> float:
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=15)
    n = ap.parse_args().runs

    exe = shutil.which("airfoil")
    if exe:
        med, best = _median_run([exe, "--help"], n)
        print(f"airfoil --help                 median {med * 1000:7.1f} ms  (min {best * 1000:.1f} ms, {n} runs)")
    med, best = _median_run([sys.executable, "-m", "airfoil_tool", "--help"], n)
    print(f"python -m airfoil_tool --help  median {med * 1000:7.1f} ms  (min {best * 1000:.1f} ms, {n} runs)")
    med, best = _median_run([sys.executable, "-c", "pass"], n)
    print(f"python -c pass (baseline)      median {med * 1000:7.1f} ms")

    sys.path.insert(0, str(REPO))
    t0 = time.perf_counter()
    from airfoil_tool.geometry import blend, read_airfoil  # noqa: E402
    print(f"import airfoil_tool.geometry   {1000 * (time.perf_counter() - t0):7.1f} ms")
    c = REPO / "data" / "coordinates"
    print(f"read s1223.dat (300 points)    median {1000 * _median_call(lambda: read_airfoil(c / 's1223.dat'), 20):7.2f} ms")
    a, b = read_airfoil(c / "s1223.dat"), read_airfoil(c / "sd7037.dat")
    first = time.perf_counter()
    blend(a, b, 0.26)
    print(f"first blend (imports included){1000 * (time.perf_counter() - first):7.1f} ms")
    for method, pts in (("arc", None), ("arc", 161), ("camber-thickness", None)):
        def run():
            # fresh parents each time so cached splines are rebuilt (worst case)
            blend(read_airfoil(c / "s1223.dat"), read_airfoil(c / "sd7037.dat"), 0.26, method=method, points=pts)
        print(f"blend {method:16s} points={str(pts):4s} median {1000 * _median_call(run, 20):7.2f} ms")
    blend(a, b, 0.26)
    print(f"info figures of franky         median {1000 * _median_call(lambda: read_airfoil(c / 'franky.dat').summary(), 10):7.2f} ms")


if __name__ == "__main__":
    main()
