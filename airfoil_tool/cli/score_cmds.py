"""CLI commands of the score stage: ``airfoil score`` and ``airfoil screen``.

Each command parses its options, calls the library (:func:`airfoil_tool.scoring.score_study`,
:func:`airfoil_tool.scoring.screen`) and prints; the library checks the values and names the
field it checked, mapped to the option the user typed by
:func:`~airfoil_tool.errors.fields_named`. Only typer/pathlib/stdlib at top level;
numpy/matplotlib are imported inside the commands.
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import (Numbers, format_number, format_re, format_span, number, numbers,
                                     parse_id_list, parse_number_list, parse_range, parse_weights,
                                     print_json, print_table)
from airfoil_tool.errors import InputError, fields_named

HELP_SCORE = """Score foils per Reynolds number with the paper's J and find each foil's best angle alpha*.

For each Re every foil's polar is taken at that Re (interpolated in Re between files, clamped
with a warning outside), all converged (foil, alpha) points are pooled and normalized as one
group, J = w1 n(Cl/Cd) + w2 n(Cl) + w3 n(Cp,min) is computed on every point and alpha* = argmax J
per foil. Foils are ranked by J*. See docs/scoring.md.

--plot FILE draws J* and alpha* against Re when several Re are given, and the four-panel polar
comparison (Cl-alpha, Cl/Cd-alpha, Cpmin-alpha, Cl-Cd, alpha* marked) when one Re is given or
--plot-re selects one.
"""

#: library field -> option of `airfoil score`
SCORE_OPTIONS = {"res": "--re", "re": "--re", "weights": "--weights", "norm": "--norm",
                 "cpmin": "--cpmin", "alpha_range_deg": "--alpha", "foils": "--foils",
                 "ps": "--polars", "paths": "--polars", "k": "--screen", "min_cl": "--min-cl",
                 "path": "--plot"}
#: library field -> option of `airfoil screen`
SCREEN_OPTIONS = {"re_range": "--re", "alpha_range_deg": "--alpha", "min_cl": "--min-cl",
                  "k": "--keep", "n_re": "--n-re", "foils": "--foils", "ps": "--polars",
                  "paths": "--polars", "rank_by": "--rank", "solidity": "--solidity"}

#: what the screen's title says it ranks by
RANK_TITLES = {"clcd": "max Cl/Cd", "j": "J* (the J-score at alpha*)", "lq": "max r dL/dQ (hovering element)"}
HEAD = ["foil", "alpha*_deg", "Cl", "Cd", "Cl/Cd", "Cpmin", "J*", "flags"]
SCREEN_HEAD = ["rank", "foil", "merit", "mean_max_Cl/Cd", "min_max_Cl/Cd", "peak_Cl/Cd", "alpha_peak_deg",
               "Re_peak", "Re_ok", "kept"]


def _parse_re_window(text: str, option: str = "--re") -> tuple[float, float]:
    """The window 'MIN:MAX' (k suffix allowed), or one Reynolds number (a window of one)."""
    s = str(text).strip()
    if ":" in s:
        return parse_range(s, option)
    vals = parse_number_list(s, option)
    if len(vals) != 1:
        raise InputError(f"'{text}' is not a window MIN:MAX", option=option)
    return vals[0], vals[0]


def _rows(result):
    return [[foil, a, cl, cd, e, cp, j, ",".join(fl) or "-"]
            for foil, a, cl, cd, e, cp, j, fl in result.best_rows()]


def _print_screen(table, header: str, file=None) -> None:
    """The rows of a screen table; the paper's screen has no ``merit`` column: its merit is the mean
    best Cl/Cd."""
    rows = [[r["rank"], r["foil"], r.get("merit", r["cl_cd_mean"]), r["cl_cd_mean"], r["cl_cd_min"],
             r["cl_cd_peak"], r["alpha_peak_deg"], format_re(r["re_peak"]), f"{r['n_re_ok']}/{r['n_re']}",
             bool(r["kept"])] for r in table.records()]
    print_table(rows, SCREEN_HEAD, title=header, file=file)


def _envelope(lo: float, hi: float, win, min_cl) -> str:
    return (f"Re {format_span(lo, hi, re=True)}"
            + (f", alpha {format_span(*win)} deg" if win else "")
            + (f", Cl >= {format_number(min_cl)}" if min_cl is not None else ""))


def score_cmd(
    re: Numbers = typer.Option(..., "--re", metavar="RE", parser=numbers("--re"),
                               help="Reynolds number(s) [-]: one RE, a list RE,RE,... or a grid "
                                    "START:STOP:STEP (STOP included); 30k = 30000."),
    polars: Optional[List[Path]] = typer.Option(None, "--polars", metavar="PATH",
                                                help="Polar folder or file (repeatable); default: the "
                                                     "bundled data/polars."),
    foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...",
                                        help="Foils to score (default all); 'franky 2' = Franky-2."),
    weights: str = typer.Option("0.5,0.3,0.2", "--weights", metavar="W1,W2,W3",
                                help="Weights of Cl/Cd, Cl, Cp,min [-]; used as given, sum must be > 0."),
    cpmin: str = typer.Option("reward", "--cpmin", metavar="reward|penalize",
                              help="reward: most negative Cp,min scores 1 (paper's ranking); "
                                   "penalize: mildest Cp,min scores 1 (paper's text)."),
    norm: str = typer.Option("max", "--norm", metavar="max|minmax", help="Per-Re normalization."),
    alpha: Optional[str] = typer.Option(None, "--alpha", metavar="MIN:MAX",
                                        help="Angle-of-attack window MIN:MAX [deg]; default the whole "
                                             "polar."),
    screen_k: Optional[int] = typer.Option(None, "--screen", metavar="K",
                                           help="First screen by Cl/Cd over the Re span and --alpha window; "
                                                "score only the best K."),
    min_cl: Optional[float] = typer.Option(None, "--min-cl", metavar="CL",
                                           help="Screening: minimum Cl [-] of a point."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object (the same shape for one "
                                 "Re or many): options, screening, one group per Re under by_re, "
                                 "warnings; see docs/schemas/score.schema.json."),
    csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Also write the rows as CSV."),
    plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE",
                                        help="Write one figure (.png/.svg/.pdf); see above."),
    plot_re: Optional[float] = typer.Option(None, "--plot-re", metavar="RE", parser=number("--plot-re"),
                                            help="Make --plot the four-panel comparison at this Re [-]."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
) -> None:
    from airfoil_tool import scoring
    from airfoil_tool.errors import collect_warnings, warn
    from airfoil_tool.fileio import check_writable
    from airfoil_tool.plots.figures import check_figure_path
    from airfoil_tool.polars.formats import load_polar_set

    res_list = list(re)
    win = parse_range(alpha, "--alpha") if alpha is not None else None
    opts = scoring.ScoreOptions(weights=parse_weights(weights, "--weights"), norm=norm.strip().lower(),
                                cpmin=cpmin.strip().lower(), alpha_range_deg=win)
    foil_ids = parse_id_list(foils, "--foils")
    pre = None
    if plot_re is not None:
        if plot is None:
            raise InputError("needs --plot FILE", option="--plot-re")
        with fields_named({"res": "--plot-re"}):
            pre = scoring.check_res([plot_re])[0]

    with fields_named(SCORE_OPTIONS):  # score_study checks the values before it computes
        if plot is not None:
            check_figure_path(plot, force)
        if csv is not None:
            check_writable(csv, force)
        with collect_warnings() as load_warnings:
            ps = load_polar_set(polars)
        for m in load_warnings:
            warn(m)
        run_warnings: list[str] = []
        try:
            with collect_warnings() as run_warnings:  # shown once each, not once per Re
                study = scoring.score_study(ps, res_list, foil_ids, opts, screen_k=screen_k,
                                            min_cl=min_cl)
        finally:  # also when the run stops on an error
            for m in run_warnings:
                if m not in load_warnings:
                    warn(m)
    results = list(study.results)

    if as_json:
        print_json(study.to_dict(warnings=[*load_warnings, *run_warnings]))
    else:
        if study.screening is not None:
            _print_screen(study.screening, f"Screening by max Cl/Cd over "
                          f"{_envelope(min(res_list), max(res_list), win, min_cl)}: keep best {screen_k}")
            print()
        print(opts.header())
        for r in results:
            print_table(_rows(r), HEAD, title=f"\nRe = {format_re(r.re)}")
        if len(results) > 1:
            rows = [[format_re(r.re), r.winner, *((b[0][1], b[0][6]) if b else (float("nan"),) * 2)]
                    for r in results for b in [r.best_rows()]]
            print_table(rows, ["Re", "winner", "alpha*_deg", "J*"], title="\nWinner per Re")

    from airfoil_tool.fileio import all_or_none

    with all_or_none(csv, plot):
        _write_score_outputs(ps, results, study, opts, pre, csv, plot, force)


def _write_score_outputs(ps, results, study, opts, pre, csv, plot, force) -> None:
    from airfoil_tool import scoring

    if csv is not None:
        from airfoil_tool.fileio import write_text

        write_text(csv, scoring.results_table(results).to_csv(float_format="%.6g"),
                   force=force)
    if plot is not None:
        from airfoil_tool.plots import scoring as splots

        with fields_named(SCORE_OPTIONS):
            if pre is not None or len(results) == 1:
                one = results[0] if pre is None else next(
                    (r for r in results if abs(r.re - pre) < 1e-9 * pre), None)
                if one is None:
                    one = scoring.score_at_re(ps, pre, study.foils, opts)
                splots.plot_comparison(ps, one, plot, force=force)
            else:
                splots.plot_sweep(results, plot, force=force)


def screen_cmd(
    re: str = typer.Option(..., "--re", metavar="MIN:MAX",
                           help="Reynolds window MIN:MAX [-] (or one RE); 30k = 30000."),
    alpha: Optional[str] = typer.Option(None, "--alpha", metavar="MIN:MAX",
                                        help="Angle-of-attack window MIN:MAX [deg]; default the whole "
                                             "polar."),
    min_cl: Optional[float] = typer.Option(None, "--min-cl", metavar="CL",
                                           help="Minimum Cl [-] of a qualifying point."),
    keep: Optional[int] = typer.Option(None, "--keep", "-k", metavar="K", help="Keep the best K (default all)."),
    n_re: int = typer.Option(5, "--n-re", metavar="N", help="Number of Re samples spread over the window."),
    polars: Optional[List[Path]] = typer.Option(None, "--polars", metavar="PATH",
                                                help="Polar folder or file (repeatable); default: the "
                                                     "bundled data/polars."),
    foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...", help="Candidate foils (default all)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object: the envelope, the table "
                                 "rows under results, warnings; see docs/schemas/screen.schema.json."),
    csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Also write the table as CSV."),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite existing output files."),
    database: Optional[Path] = typer.Option(
        None, "--database", metavar="DIR",
        help="Screen every .dat of DIR instead of polars: pre-screen each foil, confirm the best "
             "--keep (default 5) with XFOIL at full resolution; needs --alpha. See docs/scale-out.md."),
    prescreen: str = typer.Option("xfoil-coarse", "--prescreen", metavar="KIND",
                                  help="With --database: xfoil-coarse (2 deg steps, Re at both ends "
                                       "of the window) or neuralfoil."),
    out: Optional[Path] = typer.Option(None, "--out", "-o", metavar="DIR",
                                       help="With --database: write screen.csv, unreadable.csv, "
                                            "polars/ and screen.png into DIR."),
    workers: Optional[int] = typer.Option(None, "--workers", metavar="N",
                                          help="With --database: parallel "
                                          "processes [-] (default: one per core)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDR",
                                            help="With --database: run on a Dask cluster "
                                                 "(tcp://HOST:PORT; default $AIRFOIL_SCHEDULER)."),
    rank: str = typer.Option("clcd", "--rank", metavar="clcd|j|lq",
                             help="Merit to rank by: clcd, the best Cl/Cd (the paper's screen); j, the "
                                  "J-score at alpha*; lq, the best lift-to-torque ratio r dL/dQ of a "
                                  "hovering blade element (what the vehicle's trim rewards)."),
    solidity: Optional[float] = typer.Option(None, "--solidity", metavar="SIGMA",
                                             help="Local solidity B c / (2 pi r) [-] of --rank lq (default "
                                                  "0.363: the paper's 4 wings at their 0.285 m chord, "
                                                  "r = 0.50 m)."),
) -> None:
    from airfoil_tool.errors import collect_warnings, warn
    from airfoil_tool.fileio import check_writable
    from airfoil_tool.polars.formats import load_polar_set

    lo, hi = _parse_re_window(re)
    win = parse_range(alpha, "--alpha") if alpha is not None else None
    if database is not None:
        _screen_database(database, (lo, hi), win, keep, min_cl, prescreen, out, workers,
                         scheduler, force, polars, foils, as_json, csv, rank, solidity)
        return
    from airfoil_tool.screen_db import PAPER_SOLIDITY, rank_polars

    sigma = PAPER_SOLIDITY if solidity is None else solidity
    foil_ids = parse_id_list(foils, "--foils")
    with fields_named(SCREEN_OPTIONS):
        if csv is not None:
            check_writable(csv, force)
        caught: list[str] = []
        try:
            with collect_warnings() as caught:
                ps = load_polar_set(polars)
                table = rank_polars(ps, (lo, hi), win, min_cl, n_re, rank, sigma, k=keep, foils=foil_ids)
        finally:  # also when the run stops on an error
            for m in caught:
                warn(m)
    if as_json:
        print_json({"re_range": [lo, hi], "alpha_range_deg": list(win) if win else None, "min_cl": min_cl,
                    "keep": keep, "n_re": int(table["n_re"][0]) if len(table) else n_re,
                    "rank_by": rank, "solidity": sigma,
                    "results": table.records(), "warnings": list(caught)})
    else:
        _print_screen(table, f"Screening by {RANK_TITLES[rank]} over {_envelope(lo, hi, win, min_cl)} "
                      f"({table['n_re'][0]} samples)" + (f": keep best {keep}" if keep else ""))
    if csv is not None:
        from airfoil_tool.fileio import write_text

        write_text(csv, table.to_csv(float_format="%.6g"), force=force)


DATABASE_OPTIONS = {"re_range": "--re", "alpha_range_deg": "--alpha", "min_cl": "--min-cl",
                    "top_k": "--keep", "prescreen": "--prescreen", "workers": "--workers",
                    "scheduler": "--scheduler", "path": "--out", "rank_by": "--rank",
                    "solidity": "--solidity"}
DATABASE_HEAD = ["rank", "foil", "confirmed", "merit", "mean_max_Cl/Cd", "min_max_Cl/Cd", "alpha_peak_deg",
                 "Re_peak", "prescreen_rank"]


def _screen_database(database, envelope, win, keep, min_cl, prescreen, out, workers, scheduler,
                     force, polars, foils, as_json, csv, rank="clcd", solidity=None) -> None:
    """``airfoil screen --database DIR``: :func:`airfoil_tool.screen_db.screen_database`."""
    import sys

    from airfoil_tool.cli.common import progress

    for given, flag in ((polars, "--polars"), (foils, "--foils"), (as_json, "--json"), (csv, "--csv")):
        if given:
            raise InputError(f"{flag} does not go with --database", option=flag)
    if win is None:
        raise InputError("--database needs the angle-of-attack window --alpha MIN:MAX",
                         option="--alpha")
    with fields_named(DATABASE_OPTIONS):
        from airfoil_tool.executor_dask import executor_from
        from airfoil_tool.screen_db import PAPER_SOLIDITY, screen_database, write_screen

        ex = executor_from(workers, scheduler)
        link = getattr(ex, "dashboard_link", None)
        if link:
            print(f"Dask dashboard: {link}", file=sys.stderr)
        bar = progress(total=0, desc="polars", unit="polars", workers=getattr(ex, "workers", 0) or 0)
        try:
            res = screen_database(database, envelope, win, executor=ex, prescreen=prescreen,
                                  top_k=keep if keep is not None else 5, min_cl=min_cl,
                                  on_done=lambda r: bar.update(failed=int(r.polar is None)), rank_by=rank,
                                  solidity=PAPER_SOLIDITY if solidity is None else solidity)
        finally:
            bar.close()
            if hasattr(ex, "close"):
                ex.close()
        if out is not None:
            write_screen(res, out, force=force)
    t = res.table
    rows = [[r.rank, r.foil, "yes" if r.confirmed else "-", r.merit, r.cl_cd_mean, r.cl_cd_min,
             r.alpha_peak_deg, r.re_peak, r.prescreen_rank] for r in t.head(20).itertuples(index=False)]
    print_table(rows, DATABASE_HEAD,
                title=f"Database screen of {database.name}: {len(t)} foils over "
                      f"{_envelope(envelope[0], envelope[1], win, min_cl)} (best 20 shown)")
    for name, why in res.unreadable:
        print(f"airfoil: unreadable: {name}: {why}", file=sys.stderr)
    for foil, why in res.failed:
        print(f"airfoil: no polar: {foil}: {why}", file=sys.stderr)
    if out is not None:
        print(f"wrote {out}/screen.csv, unreadable.csv, polars/, screen.png")


def register(app: typer.Typer) -> None:
    """Attach this module's commands to ``app``."""
    app.command("score", help=HELP_SCORE)(score_cmd)
    app.command("screen", help="Screen foils by Cl/Cd inside an operating envelope and keep the best K "
                               "(the paper's first selection step; see docs/scoring.md).")(screen_cmd)
