#!/usr/bin/env python3
"""CPU time of each figure of `airfoil design` (the paper's design on the bundled data), each
drawn by a forked child of one process that computed the design once and loaded matplotlib (as
the design's drawing process does), read from the child's rusage (``os.wait4``).

    python bench/bench_figures.py             # 7 runs of each figure, interleaved
    python bench/bench_figures.py --runs 3

Prints rows in the ``bench/run.py`` format: the median CPU time of each figure, their sum, and
two ratios against baselines drawn in this run, in the same children: the runs figure with
matplotlib's own tick locator (``AutoLocator``, its ticks beyond the view and its y spacing)
instead of :func:`airfoil_tool.plots.layout.in_view_locator`, and the PNG encoding of the
figures' pixels by PIL (level 3) against :func:`airfoil_tool.plots.figures.encode_png`.
Figures are printed, never asserted.
"""

from __future__ import annotations

import argparse
import gc
import io
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _child_cpu(job) -> float:
    """CPU seconds [user + system] a forked child takes to run ``job``."""
    pid = os.fork()
    if pid == 0:                                   # pragma: no cover - the child
        code = 1
        try:
            job()
            code = 0
        finally:
            os._exit(code)
    _, status, ru = os.wait4(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError("a figure job failed")
    return ru.ru_utime + ru.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    sys.path.insert(0, str(REPO))
    import warnings

    import airfoil_tool.design as D
    from airfoil_tool.designcfg import load_design
    from airfoil_tool.plots.parallel import _load_matplotlib

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = D.compute_design(load_design(None))
    _load_matplotlib()
    import airfoil_tool.plots.layout as layout
    from airfoil_tool.plots.figures import encode_png

    folder = Path(tempfile.mkdtemp(prefix="bench-figures-"))
    P = {k: folder / f"{k}.png" for k in D.FIGURES}

    def job(key, default_ticks=False):
        def run():
            if default_ticks:
                from matplotlib.ticker import AutoLocator

                layout.use_in_view_ticks = lambda ax: (ax.xaxis.set_major_locator(AutoLocator()),
                                                       ax.yaxis.set_major_locator(AutoLocator()))
            P[key].unlink(missing_ok=True)
            D._figure_jobs(res, P, [key])[key]()
        return run

    gc.collect()
    gc.freeze()
    cpu = {k: [] for k in D.FIGURES}
    auto = []
    for _ in range(a.runs):
        for k in D.FIGURES:
            cpu[k].append(_child_cpu(job(k)))
        auto.append(_child_cpu(job("sim_compare", default_ticks=True)))
    rows = [(f"figure {k}", statistics.median(v)) for k, v in cpu.items()]
    total = sum(v for _, v in rows)
    print(f"{'figure':<60}  {'value':>8}  unit  runs")
    for name, v in rows + [("the seven figures (sum of medians)", total)]:
        print(f"{name:<60}  {v:8.3f}  s     {a.runs:4d}")
    print(f"{'  runs figure, AutoLocator / in-view ticks':<60}  "
          f"{statistics.median(auto) / statistics.median(cpu['sim_compare']):8.2f}  x     {a.runs:4d}")
    from PIL import Image
    import numpy as np

    pixels = [np.asarray(Image.open(P[k]).convert("RGBA")) for k in D.FIGURES]
    t_pil = t_own = 0.0
    for _ in range(3):
        for px in pixels:
            im = Image.fromarray(px)
            t = time.process_time()
            im.save(io.BytesIO(), "png", compress_level=3)
            t_pil += time.process_time() - t
            t = time.process_time()
            encode_png(px, dpi=150)
            t_own += time.process_time() - t
    print(f"{'PNG encoding of the seven figures, encode_png':<60}  {t_own / 3:8.3f}  s     {3:4d}")
    print(f"{'  PIL (compress_level 3) / encode_png':<60}  {t_pil / t_own:8.2f}  x     {3:4d}")


if __name__ == "__main__":
    main()
