"""Speed of the polar model's hot paths and of loading polar folders (prints figures; no
assertions).

Run: python bench/bench_polar_model.py            # hot paths, then the parse-cache rows
     python bench/bench_polar_model.py --cache    # only the parse-cache rows

The parse-cache rows (the row format of ``bench/run.py``) time ``load_polars`` of the bundled
``data/polars`` (120 polars with sidecars) without the cache (the baseline: every file parsed),
from a cold cache (parsed, then the cache file written) and from a warm one, in-process (median
of several loads) and as whole processes (``python -c 'load_polars(...)'``, with peak memory);
then a synthetic folder of 10,000 polar files (bundled files and sidecars copied under new
names) without the cache and warm, the cap raised to hold its cache file, and warm at the
default cap (where its cache file would exceed the cap, so none is written).
"""

from __future__ import annotations

import os
import shutil
import statistics
import sys
import tempfile
import time
import timeit
from pathlib import Path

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


REPO = Path(__file__).resolve().parents[1]
BUNDLED = REPO / "data" / "polars"


def _in_process(name: str, folder: Path, repeats: int, env: dict, fresh: bool = False) -> dict:
    """A row: the median wall time of ``repeats`` ``load_polars(folder)`` calls in this process,
    under the environment ``env`` (the cache variables; None removes one); ``fresh``: each call
    with a new, empty cache folder inside ``env["AIRFOIL_CACHE"]`` (a cold cache)."""
    from airfoil_tool.polars import load_polars

    old = {k: os.environ.get(k) for k in env}
    os.environ.update({k: v for k, v in env.items() if v is not None})
    for k, v in env.items():
        if v is None:
            os.environ.pop(k, None)
    try:
        walls = []
        for i in range(repeats):
            if fresh:
                os.environ["AIRFOIL_CACHE"] = os.path.join(env["AIRFOIL_CACHE"], f"run{i}")
            t0 = time.perf_counter()
            load_polars(folder)
            walls.append(time.perf_counter() - t0)
    finally:
        for k, v in old.items():
            os.environ.pop(k, None) if v is None else os.environ.__setitem__(k, v)
    med = statistics.median(walls)
    return {"name": name, "value": med, "unit": "s", "median_wall_s": med, "runs": repeats,
            "peak_mib": float("nan")}


def _synthetic_folder(root: Path, n_files: int) -> Path:
    """``n_files`` polar files (and their sidecars) in ``root``: the bundled ones copied under
    new names, round after round."""
    src = sorted(BUNDLED.rglob("*.txt"))
    root.mkdir(parents=True, exist_ok=True)
    for i in range(n_files):
        f = src[i % len(src)]
        stem = f"{i:05d}_{f.stem}"
        shutil.copyfile(f, root / f"{stem}.txt")
        sc = f.with_name(f.stem + ".polar.json")
        if sc.exists():
            shutil.copyfile(sc, root / f"{stem}.polar.json")
    return root


def cache_rows(repeats: int = 9, n_files: int = 10_000) -> list[dict]:
    """The parse-cache rows (see the module docstring); cache folders are temporary."""
    sys.path.insert(0, str(REPO / "bench"))
    from run import bench, ratio

    off = {"AIRFOIL_NO_CACHE": "1"}
    rows = []
    with tempfile.TemporaryDirectory() as td:
        td = Path(td)
        on = {"AIRFOIL_NO_CACHE": None, "AIRFOIL_CACHE": str(td / "c1"), "AIRFOIL_CACHE_MAX_MB": None}
        base = _in_process("load bundled polars, no cache (in-process)", BUNDLED, repeats, off)
        cold = _in_process("load bundled polars, cold cache (parse + write, in-process)", BUNDLED,
                           repeats, dict(on, AIRFOIL_CACHE=str(td / "c0")), fresh=True)
        warm = _in_process("load bundled polars, warm cache (in-process)", BUNDLED, repeats, on)
        rows += [base, cold, ratio("  no cache / cold cache", base, cold), warm,
                 ratio("  no cache / warm cache", base, warm)]
        code = f"from airfoil_tool.polars import load_polars; load_polars({str(BUNDLED)!r})"
        argv = lambda d: ["-c", code]  # noqa: E731
        imp = bench("import only (python -c 'import airfoil_tool.polars')", None, repeats,
                    argv_fn=lambda d: ["-c", "import airfoil_tool.polars"])
        pbase = bench("load bundled polars, no cache (whole process)", None, repeats, env=off,
                      argv_fn=argv)
        penv = {"AIRFOIL_CACHE": str(td / "c2")}
        bench("(writes the cache)", None, 1, env=penv, argv_fn=argv)
        pwarm = bench("load bundled polars, warm cache (whole process)", None, repeats, env=penv,
                      argv_fn=argv)
        rows += [imp, pbase, pwarm, ratio("  whole process: no cache / warm cache", pbase, pwarm)]
        big = _synthetic_folder(td / "big", n_files)
        text_mb = sum(f.stat().st_size for f in big.glob("*.txt")) / 2**20
        label = f"{n_files} files, {text_mb:.0f} MiB"
        big_base = _in_process(f"load {label}, no cache (in-process)", big, 1, off)
        roomy = dict(on, AIRFOIL_CACHE=str(td / "c3"), AIRFOIL_CACHE_MAX_MB=str(4 * text_mb))
        _in_process("(writes the cache)", big, 1, roomy)
        big_warm = _in_process(f"load {label}, warm cache, cap {4 * text_mb:.0f} MiB (in-process)",
                               big, max(3, repeats // 3), roomy)
        size_mb = sum(f.stat().st_size for f in (td / "c3").iterdir()) / 2**20
        rows += [big_base, big_warm, ratio(f"  no cache / warm cache (cache file {size_mb:.0f} MiB)",
                                           big_base, big_warm)]
        capped = dict(on, AIRFOIL_CACHE=str(td / "c4"))
        _in_process("(no cache file: over the default cap)", big, 1, capped)
        big_capped = _in_process(f"load {label}, default cap (in-process)", big, 1, capped)
        n_written = len(list((td / "c4").iterdir()))
        rows += [big_capped, ratio(f"  no cache / default cap ({n_written} cache files written)",
                                   big_base, big_capped)]
    return rows


if __name__ == "__main__":
    sys.path.insert(0, str(REPO / "bench"))
    from run import print_rows

    if "--cache" not in sys.argv[1:]:
        main()
        print()
    print_rows(cache_rows())
