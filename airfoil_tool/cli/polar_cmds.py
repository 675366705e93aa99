"""CLI command of the polar stage: ``airfoil polar`` (compute polars with XFOIL or NeuralFoil).

The command parses its options, calls :func:`airfoil_tool.polars.store.write_polars` and prints
one row per polar; the library checks the values and names the field it checked, which
:func:`~airfoil_tool.errors.fields_named` maps to the option typed. Only typer/pathlib/stdlib at
top level; numpy/pandas and the backends are imported inside.
"""

from __future__ import annotations

import sys
import threading
import time
from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import number, parse_float, parse_number_list, print_table, progress
from airfoil_tool.errors import InputError, fields_named

HELP_POLAR = """Compute polars of airfoils and write them as XFLR5 .txt files into DIR/<foil_id>/.

FOIL is a coordinate file (Selig or Lednicer) or a bundled foil id (sd7037, franky-2, ...).
One polar per (foil, Re); alpha is swept from 0 up to the maximum, then (after INIT) from 0
down to the minimum, one ALFA per point. When that sweep loses more than a tenth of the points
(and at least 3), the lost ones are solved again in retry rounds (a fresh XFOIL after 2 failures
in a row; no history tried before is run again) until a round recovers nothing. Points that
still do not converge are left out and counted.

Every polar gets a sidecar STEM.polar.json with its identity: foil geometry hash, Re, Mach,
Ncrit, forced transition, alpha grid, panels, iterations, backend and version, and the attempted
and converged points. A polar on disk whose sidecar holds the same identity is skipped, one with
other settings is recomputed, one without a sidecar (unknown settings) is kept unless --force.
Computed polars also go into the polar store (--polar-store), and a polar found there with the
same identity is copied instead of computed.

Backends: xfoil (Debian's xfoil 6.99 run under a virtual X server Xvfb; install with
'sudo apt-get install xfoil xvfb xauth') or neuralfoil (optional extra: pip install
".[neural]"). Exit status 1 when a polar failed as a whole (timeout, crash, nothing converged),
3 when the backend is not installed.
"""

#: library field -> option of `airfoil polar`
POLAR_OPTIONS = {"alphas_deg": "--alpha", "ncrit": "--ncrit", "mach": "--mach",
                 "xtr_forced": "--xtr", "panels": "--panels", "iterations": "--iter",
                 "backend": "--backend", "model_size": "--model-size",
                 "min_confidence": "--min-confidence", "re_values": "--re", "re": "--re",
                 "timeout_s": "--timeout", "point_timeout_s": "--point-timeout",
                 "workers": "--workers", "out_dir": "-o", "store": "--polar-store",
                 "max_points": "--max-points"}


def _parse_alpha(text: str, max_points: int) -> tuple[float, ...]:
    """The angles of ``--alpha``: a grid START:STOP:STEP (counted before it is made, capped at
    ``max_points``) or a list. More than the cap is one short line that says how to lift it."""
    from airfoil_tool.polars.identity import PointCapExceeded, alpha_grid

    try:
        if ":" in str(text):
            parts = str(text).split(":")
            if len(parts) != 3:
                raise InputError(f"'{text}' is not a grid START:STOP:STEP", option="--alpha")
            a, b, step = (parse_float(p, "--alpha") for p in parts)
            return alpha_grid(a, b, step, max_points=max_points)
        vals = tuple(parse_number_list(text, "--alpha"))
        if len(vals) > max_points:
            raise PointCapExceeded.of(len(vals), max_points)
        return vals
    except PointCapExceeded as e:
        lift = f"--max-points {int(e.count)}" if e.count <= 1e7 else "--max-points N"
        raise InputError(f"'{text}' gives {e.describe(e.count)} angles of attack, above the cap "
                         f"of {e.cap} per polar; {lift} lifts the cap", option="--alpha") from None


def _parse_panels(text: str) -> Optional[int]:
    s = str(text).strip().lower()
    if s == "raw":
        return None
    try:
        return int(s)
    except ValueError:
        raise InputError(f"'{text}' is neither a node count nor 'raw'", option="--panels") from None


def _parse_xtr(text: str) -> tuple[float, float]:
    vals = [parse_float(t, "--xtr") for t in str(text).split(",") if t.strip()]
    if len(vals) == 1:
        vals = vals * 2
    if len(vals) != 2:
        raise InputError(f"'{text}' is not TOP,BOTTOM", option="--xtr")
    return vals[0], vals[1]


def foil_id(foil) -> str:
    """The folder name of a foil's polars: its file stem (``rg15.dat`` -> ``rg15``)."""
    from airfoil_tool.ids import foil_key

    if getattr(foil, "source", ""):
        return Path(foil.source).stem
    return foil_key(foil.name) or "foil"


def _status(o) -> str:
    if o.status == "kept":
        return "skipped (on disk, same settings)"
    if o.status == "kept-unknown":
        return "skipped (on disk, unknown settings; --force recomputes it)"
    if o.status == "failed":
        return "FAILED"
    verb = {"copied": "copied from the polar store", "computed": "written"}[o.status]
    if o.reason and o.reason != "forced":
        verb = ("recomputed" if o.status == "computed" else "replaced, " + verb) + f" ({o.reason})"
    run = o.run
    if run is not None and "confidence" in getattr(run, "info", {}) and run.polar is not None:
        import numpy as np

        n_edge = int(np.count_nonzero(~run.info["cpmin_reliable"]))
        verb += (f"; NeuralFoil's mean confidence {np.mean(run.info['confidence']):.2f}"
                 + (f"; at {n_edge} angles Cp,min falls on the first surface station, so it is unreliable there"
                    if n_edge else ""))
    return verb


def _farm_on_cluster(scheduler, loaded, res, settings, store, force, timeout_s,
                     point_timeout_s) -> None:
    """With a scheduler (option or ``$AIRFOIL_SCHEDULER``), fill the polar store through the
    Dask cluster first; the local write then copies the polars from the store."""
    import os
    from functools import partial

    from airfoil_tool.executor_dask import SCHEDULER_ENV

    scheduler = scheduler or os.environ.get(SCHEDULER_ENV) or None
    if scheduler is None:
        return
    if force:
        raise InputError("--force recomputes on this machine, past the polar store the cluster "
                         "fills; leave one of them out", option="--scheduler")
    from airfoil_tool.executor_dask import DaskExecutor
    from airfoil_tool.polars import backends
    from airfoil_tool.polars.farm import backend_polar, farm_polars

    with fields_named({"scheduler": "--scheduler"}):
        ex = DaskExecutor(scheduler)
    backends.check_backend(settings.backend)
    version = backends.backend_version(settings.backend)
    with ex:
        if ex.dashboard_link:
            print(f"Dask dashboard: {ex.dashboard_link}", file=sys.stderr)
        bar = progress(total=len(loaded) * len(res), desc=f"{settings.backend} polars on the cluster",
                       unit="polars", workers=0)
        try:
            farm_polars(loaded, res, settings, executor=ex, store=store, version=version,
                        compute=partial(backend_polar, version=version, timeout_s=timeout_s,
                                        point_timeout_s=point_timeout_s),
                        on_done=lambda result: bar.update(failed=int(result.polar is None)))
        finally:
            bar.close()


def polar_cmd(
    foils: List[str] = typer.Argument(..., metavar="FOIL...",
                                      help="Coordinate files or bundled foil ids."),
    re: str = typer.Option(..., "--re", metavar="RE,RE,...",
                           help="Reynolds numbers [-]: a list '20000,40k' or a grid START:STOP:STEP "
                                "(each within 1000..1e8)."),
    alpha: str = typer.Option("-4:20:0.5", "--alpha", metavar="START:STOP:STEP",
                              help="Angles of attack [deg]: a grid START:STOP:STEP (STOP included) or a list."),
    ncrit: float = typer.Option(9.0, "--ncrit", metavar="NCRIT", parser=number("--ncrit"),
                                help="e^N transition amplification Ncrit [-] (0 < Ncrit <= 20)."),
    mach: float = typer.Option(0.0, "--mach", metavar="MACH", parser=number("--mach"),
                               help="Free-stream Mach number [-] (0 <= Mach < 0.9)."),
    xtr: str = typer.Option("1,1", "--xtr", metavar="TOP,BOTTOM",
                            help="Forced transition x/c TOP,BOTTOM [-] (1,1 = free)."),
    backend: str = typer.Option("xfoil", "--backend", metavar="xfoil|neuralfoil", help="Polar backend."),
    panels: str = typer.Option("160", "--panels", metavar="PANELS",
                               help="XFOIL panel nodes, a count (PPAR N + PANE) or 'raw' for the file's own nodes [-]."),
    iterations: int = typer.Option(100, "--iter", metavar="N",
                                   help="XFOIL viscous iterations per point [-] (1..10000)."),
    max_points: int = typer.Option(1000, "--max-points", metavar="N",
                                   help="Cap on the angles of attack per polar [-]."),
    timeout: float = typer.Option(300.0, "--timeout", metavar="S", parser=number("--timeout"),
                                  help="XFOIL wall-time limit per polar [s]."),
    point_timeout: float = typer.Option(5.0, "--point-timeout", metavar="S", parser=number("--point-timeout"),
                                        help="XFOIL: a point unfinished after this long is a hang; "
                                             "it is skipped and the sweep goes on [s]."),
    workers: Optional[int] = typer.Option(None, "--workers", metavar="N",
                                          help="Parallel XFOIL processes [-] (default: one per core)."),
    model_size: str = typer.Option("xlarge", "--model-size", metavar="SIZE", help="NeuralFoil model size."),
    min_confidence: float = typer.Option(0.0, "--min-confidence", metavar="F", parser=number("--min-confidence"),
                                         help="NeuralFoil: drop points with analysis_confidence below this [-]."),
    out: Path = typer.Option(..., "-o", "--out", metavar="DIR", help="Output folder DIR (DIR/<foil_id>/*.txt)."),
    polar_store: Optional[Path] = typer.Option(
        None, "--polar-store", metavar="DIR", help="Polar store folder (default: $AIRFOIL_POLAR_STORE, else "
        "$XDG_DATA_HOME/airfoil/polars, else ~/.local/share/airfoil/polars)."),
    force: bool = typer.Option(False, "--force", "-f", help="Recompute and overwrite polars already on disk "
                                                            "(also those of unknown settings)."),
    scheduler: Optional[str] = typer.Option(
        None, "--scheduler", metavar="ADDR",
        help="Compute the missing polars on a Dask cluster (tcp://HOST:PORT; default "
             "$AIRFOIL_SCHEDULER) into the polar store, then write them out; needs the dask extra. "
             "See docs/scale-out.md."),
) -> None:
    from airfoil_tool.geometry import load_foil
    from airfoil_tool.polars.identity import PolarSettings
    from airfoil_tool.polars.store import PolarStore, write_polars

    res = parse_number_list(re, "--re")
    with fields_named(POLAR_OPTIONS):
        if max_points < 1:
            raise InputError(f"{max_points} must be at least 1", option="--max-points")
        alphas = _parse_alpha(alpha, max_points)
        settings = PolarSettings(alphas_deg=tuple(alphas), ncrit=ncrit,
                                 mach=mach, xtr_forced=_parse_xtr(xtr),
                                 panels=_parse_panels(panels), iterations=iterations,
                                 backend=backend, model_size=model_size,
                                 min_confidence=min_confidence,
                                 max_points=max_points)
        from airfoil_tool.polars.identity import check_reynolds

        check_reynolds(res, "re_values")
        loaded: dict[str, object] = {}
        specs: dict[str, str] = {}
        for spec in foils:
            f = load_foil(spec)
            fid = foil_id(f)
            if fid in specs and specs[fid] != spec:
                raise InputError(f"'{spec}' and '{specs[fid]}' both map to folder '{fid}'")
            specs[fid] = spec
            # the polar's foil name is the foil id, so polars, coordinates and wing tables
            # meet by the foil-id rule (the name line may be "SD7037-092-88")
            loaded[fid] = f.with_name(fid)
        store = PolarStore(polar_store)

        lock = threading.Lock()
        from airfoil_tool.executor import default_workers

        bar = progress(total=0, desc=f"{settings.backend} polars", unit="polars",
                       workers=workers or default_workers())

        def plan(n: int) -> None:
            bar.total = n

        def done(run) -> None:
            with lock:
                bar.update(failed=int(run.polar is None))

        t0 = time.monotonic()
        try:
            _farm_on_cluster(scheduler, loaded, res, settings, store, force,
                             float(timeout),
                             float(point_timeout))
            outcomes = write_polars(loaded, res, settings, out, force=force, store=store,
                                    workers=workers, timeout_s=float(timeout),
                                    point_timeout_s=float(point_timeout),
                                    on_plan=plan, on_done=done)
        except KeyboardInterrupt:
            # the runner stopped XFOIL, its temporary folders and Xvfb (SIGINT or SIGTERM);
            # typer would turn the interrupt into a silent exit status 130
            bar.close()
            print("airfoil: interrupted", file=sys.stderr)
            raise typer.Exit(130) from None
        finally:
            bar.close()
    wall = time.monotonic() - t0
    rows = []
    for o in outcomes:
        pts = "-" if o.converged is None else \
            f"{o.converged}/{o.attempted if o.attempted is not None else '?'}"
        el = round(o.run.elapsed_s, 2) if o.run is not None else "-"
        rows.append([o.foil, o.re, pts, el, _status(o)])
    a = settings.alphas_deg
    print_table(rows, ["foil", "Re", "converged/attempted", "time_s", "status"],
                title=f"{settings.backend} polars in {out}  (alpha {a[0]:g}..{a[-1]:g} deg, "
                      f"Ncrit {settings.ncrit:g}, Mach {settings.mach:g}; wall {wall:.1f} s)")
    unknown = sum(o.status == "kept-unknown" for o in outcomes)
    if unknown:
        print(f"airfoil: note: {unknown} polar(s) on disk have no identity record (settings "
              "unknown) and were kept; --force recomputes them", file=sys.stderr)
    if any(o.status in ("computed", "copied") for o in outcomes):
        print(f"polar store: {store.root}")
    failures = [o for o in outcomes if o.status == "failed"]
    if failures:
        print(f"{len(failures)} polar(s) failed:", file=sys.stderr)
        for o in failures:
            print(f"  {o.foil} Re {o.re:g}: {o.error}", file=sys.stderr)
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""
    app.command("polar", help=HELP_POLAR)(polar_cmd)
