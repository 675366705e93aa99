"""Speed of the polar model's hot paths (prints figures; no assertions).

Run: python bench/bench_polar_model.py
"""

from __future__ import annotations

import timeit

import numpy as np
import pandas as pd

from airfoil_tool.polars import Polar, PolarSet


def main() -> None:
    a = np.arange(-4, 20.001, 0.5)
    res = [2e4, 3e4, 4e4, 5e4, 6e4, 7e4, 8e4, 9e4, 1e5, 1.3e5, 1.6e5, 2e5]
    ps = PolarSet([Polar("f", re, pd.DataFrame({"alpha_deg": a, "cl": 0.1 * a * re / 1e5,
                                                "cd": 0.01 + 1e-4 * a**2, "cpmin": -a}))
                   for re in res])
    rng = np.random.default_rng(0)
    re30, al30 = rng.uniform(2.2e4, 1.9e5, 30), rng.uniform(-4, 20, 30)
    f = ps.lookup("f", ("cl", "cd"))

    def per_call(fn, n):
        return timeit.timeit(fn, number=n) / n

    print(f"lookup(cl, cd) 30 points : {per_call(lambda: f(re30, al30), 5000) * 1e6:8.1f} us/call")
    print(f"at(cl) 30 points         : {per_call(lambda: ps.at('f', re30, al30), 5000) * 1e6:8.1f} us/call")
    print(f"at(cl) scalar            : {per_call(lambda: ps.at('f', 5e4, 3.0), 5000) * 1e6:8.1f} us/call")
    R, A = rng.uniform(2e4, 2e5, 100_000), rng.uniform(-4, 20, 100_000)
    print(f"lookup(cl, cd) 100k pts  : {per_call(lambda: f(R, A), 5) * 1e3:8.1f} ms/call")
    print(f"at_re (new Polar)        : {per_call(lambda: ps.at_re('f', 45000), 300) * 1e6:8.1f} us/call")


if __name__ == "__main__":
    main()
