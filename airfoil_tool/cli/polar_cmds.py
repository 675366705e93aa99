"""CLI command of the polar stage: ``airfoil polar`` (compute polars with XFOIL or NeuralFoil).

Only typer/pathlib/stdlib at top level; numpy/pandas and the backends are imported inside.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import parse_float, parse_number_list, print_table, progress
from airfoil_tool.errors import InputError

HELP_POLAR = """Compute polars of airfoils and write them as XFLR5 .txt files into DIR/<foil_id>/.

FOIL is a coordinate file (Selig or Lednicer) or a bundled foil id (sd7037, franky-2, ...).
One polar per (foil, Re); alpha is swept from 0 up to the maximum, then (after INIT) from 0
down to the minimum, one ALFA per point; non-converged points are left out and counted.

Backends: xfoil (Debian's xfoil 6.99 run under a virtual X server Xvfb; install with
'sudo apt-get install xfoil xvfb xauth') or neuralfoil (optional extra: pip install
".[neural]"). Polars already on disk are skipped unless --force, so an interrupted run
resumes. Exit status 1 when a polar failed as a whole (timeout, crash, nothing converged).
"""


def _parse_panels(text: str) -> Optional[int]:
    s = str(text).strip().lower()
    if s == "raw":
        return None
    try:
        n = int(s)
    except ValueError:
        raise InputError(f"'{text}' is neither a node count nor 'raw'", option="--panels") from None
    if not 20 <= n <= 360:
        raise InputError(f"{n} nodes is outside XFOIL's 20..360", option="--panels")
    return n


def foil_id(foil) -> str:
    """The folder name of a foil's polars: its file stem (``rg15.dat`` -> ``rg15``)."""
    from airfoil_tool.ids import foil_key

    if getattr(foil, "source", ""):
        return Path(foil.source).stem
    return foil_key(foil.name) or "foil"


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""

    @app.command("polar", help=HELP_POLAR)
    def polar_cmd(
        foils: List[str] = typer.Argument(..., metavar="FOIL.dat|ID...",
                                          help="Coordinate files or bundled foil ids."),
        re: str = typer.Option(..., "--re", help="Reynolds numbers [-]: list '20000,40k' or START:STOP:STEP."),
        alpha: str = typer.Option("-4:20:0.5", "--alpha",
                                  help="Angles of attack [deg]: START:STOP:STEP or a list."),
        ncrit: str = typer.Option("9", "--ncrit", help="e^N transition amplification Ncrit [-]."),
        mach: str = typer.Option("0", "--mach", help="Free-stream Mach number [-]."),
        backend: str = typer.Option("xfoil", "--backend", help="xfoil or neuralfoil."),
        panels: str = typer.Option("160", "--panels",
                                   help="XFOIL panel nodes (PPAR N + PANE), or 'raw' for the file's own nodes."),
        iterations: int = typer.Option(100, "--iter", help="XFOIL viscous iterations per point [-]."),
        timeout: str = typer.Option("300", "--timeout", help="XFOIL wall-time limit per polar [s]."),
        point_timeout: str = typer.Option("5", "--point-timeout",
                                          help="XFOIL: a point unfinished after this long is a hang; "
                                               "it is skipped and the sweep goes on [s]."),
        workers: Optional[int] = typer.Option(None, "--workers",
                                              help="Parallel XFOIL processes [-] (default: one per core)."),
        model_size: str = typer.Option("xlarge", "--model-size", help="NeuralFoil model size."),
        min_confidence: str = typer.Option("0", "--min-confidence",
                                           help="NeuralFoil: drop points with analysis_confidence below this [0..1]."),
        out: Path = typer.Option(..., "-o", "--out", help="Output folder DIR (DIR/<foil_id>/*.txt)."),
        force: bool = typer.Option(False, "--force", help="Recompute and overwrite polars already on disk."),
    ) -> None:
        res = parse_number_list(re, "--re")
        if not res:
            raise InputError("no Reynolds number given", option="--re")
        for r in res:
            if r <= 0:
                raise InputError(f"Reynolds number {r:g} must be positive", option="--re")
        alphas = parse_number_list(alpha, "--alpha")
        if not alphas:
            raise InputError("no angle of attack given", option="--alpha")
        if max(abs(a) for a in alphas) > 90:
            raise InputError("angles of attack must lie within -90..90 deg", option="--alpha")
        nc = parse_float(ncrit, "--ncrit")
        if nc <= 0:
            raise InputError(f"Ncrit {nc:g} must be positive", option="--ncrit")
        ma = parse_float(mach, "--mach")
        if not 0 <= ma < 1:
            raise InputError(f"Mach {ma:g} must be in [0, 1)", option="--mach")
        npan = _parse_panels(panels)
        if iterations < 1:
            raise InputError("must be at least 1", option="--iter")
        tmo = parse_float(timeout, "--timeout")
        if tmo <= 0:
            raise InputError("must be positive", option="--timeout")
        ptmo = parse_float(point_timeout, "--point-timeout")
        if ptmo <= 0:
            raise InputError("must be positive", option="--point-timeout")
        if workers is not None and workers < 1:
            raise InputError("must be at least 1", option="--workers")
        mconf = parse_float(min_confidence, "--min-confidence")
        backend = backend.strip().lower()

        from airfoil_tool.errors import warn
        from airfoil_tool.geometry import load_foil
        from airfoil_tool.polars.backends import check_backend, compute_polars
        from airfoil_tool.polars.model import Polar
        from airfoil_tool.polars.formats import write_xflr5, xflr5_filename
        from airfoil_tool.polars.xfoil import PolarJob

        check_backend(backend)
        if backend == "neuralfoil" and ma > 0:
            warn("NeuralFoil is incompressible: --mach is recorded in the files but not modelled")

        loaded = []
        ids: dict[str, str] = {}
        for spec in foils:
            f = load_foil(spec)
            fid = foil_id(f)
            if fid in ids and ids[fid] != spec:
                raise InputError(f"'{spec}' and '{ids[fid]}' both map to folder '{fid}'")
            if fid not in ids:
                ids[fid] = spec
                # the polar's foil name is the foil id, so polars, coordinates and wing tables
                # meet by the foil-id rule (the name line may be "SD7037-092-88")
                loaded.append((fid, f.with_name(fid)))

        if out.exists() and not out.is_dir():
            raise InputError("exists and is not a folder", option="-o")

        jobs, skipped, targets = [], [], {}
        for fid, f in loaded:
            for r in res:
                stub = Polar(foil=f.name, re=r, data=None, mach=ma, ncrit=nc)
                path = out / fid / xflr5_filename(stub)
                if path.exists() and not force:
                    skipped.append((fid, r, path))
                    continue
                key = (fid, r)
                targets[key] = path
                jobs.append(PolarJob(f, r, tuple(alphas), tag=key))

        rows: list[list] = []
        failures: list[str] = []
        lock = threading.Lock()
        bar = progress(total=len(jobs), desc=f"{backend} polars")

        def done(run) -> None:
            fid, r = run.tag
            if run.polar is not None:
                path = targets[(fid, r)]
                path.parent.mkdir(parents=True, exist_ok=True)
                write_xflr5(run.polar, path, force=True)  # the skip rule decided already
                status = "written"
            else:
                status = "FAILED"
            with lock:
                extra = ""
                if "confidence" in run.info and run.polar is not None:
                    import numpy as np

                    extra = f"conf {np.mean(run.info['confidence']):.2f}, " \
                            f"{int(np.count_nonzero(~run.info['cpmin_reliable']))} Cpmin at 1st station"
                rows.append([fid, r, f"{run.n_converged}/{run.n_attempted}", round(run.elapsed_s, 2),
                             status if not extra else f"{status} ({extra})"])
                if run.error:
                    failures.append(f"{fid} Re {r:g}: {run.error}")
                bar.update()

        t0 = time.monotonic()
        if jobs:
            out.mkdir(parents=True, exist_ok=True)
            compute_polars(jobs, backend, ncrit=nc, mach=ma, panels=npan, iterations=iterations,
                           timeout_s=tmo, point_timeout_s=ptmo, workers=workers,
                           model_size=model_size,
                           min_confidence=mconf, on_done=done)
        bar.close()
        wall = time.monotonic() - t0
        for fid, r, _ in skipped:
            rows.append([fid, r, "-", "-", "skipped (on disk; --force to redo)"])
        order = {fid: i for i, (fid, _) in enumerate(loaded)}
        rows.sort(key=lambda x: (order[x[0]], x[1]))
        print_table(rows, ["foil", "Re", "converged/attempted", "time_s", "status"],
                    title=f"{backend} polars in {out}  (alpha {min(alphas):g}..{max(alphas):g} deg, "
                          f"Ncrit {nc:g}, Mach {ma:g}; wall {wall:.1f} s)")
        if failures:
            import sys

            print(f"{len(failures)} polar(s) failed:", file=sys.stderr)
            for line in failures:
                print(f"  {line}", file=sys.stderr)
            raise typer.Exit(1)
