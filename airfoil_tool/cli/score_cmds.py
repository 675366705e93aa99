"""CLI commands of the score stage: ``airfoil score`` and ``airfoil screen``.

Only typer/pathlib/stdlib at top level; numpy/pandas/matplotlib are imported inside the commands.
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer

from airfoil_tool.cli.common import parse_float, parse_number_list, parse_range, print_json, print_table
from airfoil_tool.errors import InputError

PLOT_SUFFIXES = (".png", ".svg", ".pdf")

HELP_SCORE = """Score foils per Reynolds number with the paper's J and find each foil's best angle alpha*.

For each Re every foil's polar is taken at that Re (interpolated in Re between files, clamped
with a warning outside), all converged (foil, alpha) points are pooled and normalized as one
group, J = w1 n(Cl/Cd) + w2 n(Cl) + w3 n(Cp,min) is computed on every point and alpha* = argmax J
per foil. Foils are ranked by J*. See docs/scoring.md.

--plot FILE draws J* and alpha* against Re when several Re are given, and the four-panel polar
comparison (Cl-alpha, Cl/Cd-alpha, Cpmin-alpha, Cl-Cd, alpha* marked) when one Re is given or
--plot-re selects one.
"""


def _parse_weights(text: str) -> tuple[float, float, float]:
    parts = [p for p in str(text).split(",")]
    if len(parts) != 3 or not all(p.strip() for p in parts):
        raise InputError(f"'{text}' is not three comma-separated weights W_CLCD,W_CL,W_CPMIN",
                         option="--weights")
    w = tuple(parse_float(p, "--weights") for p in parts)
    if sum(w) <= 0:
        raise InputError(f"weights '{text}' sum to {sum(w):g}; the sum must be positive", option="--weights")
    return w  # type: ignore[return-value]


def _parse_re_span(text: str, option: str = "--re") -> tuple[float, float]:
    """'LO:HI' (k suffix allowed), or any number list (its min and max)."""
    s = str(text).strip()
    if s.count(":") == 1:
        a, b = s.split(":")
        lo, hi = (parse_number_list(a, option)[0] if a.strip() else None,
                  parse_number_list(b, option)[0] if b.strip() else None)
        if lo is None or hi is None:
            raise InputError(f"'{text}' is not LO:HI", option=option)
        if hi < lo:
            raise InputError(f"HI < LO in '{text}'", option=option)
        return lo, hi
    vals = parse_number_list(s, option)
    if not vals:
        raise InputError("is empty", option=option)
    return min(vals), max(vals)


def _check_res(res: list[float]) -> list[float]:
    if not res:
        raise InputError("no Reynolds number given", option="--re")
    for r in res:
        if r <= 0:
            raise InputError(f"Reynolds number {r:g} must be positive", option="--re")
    return res


def _foil_list(text: Optional[str]) -> Optional[list[str]]:
    if text is None:
        return None
    foils = [f.strip() for f in text.split(",") if f.strip()]
    if not foils:
        raise InputError("is empty", option="--foils")
    return foils


def _check_plot_path(plot: Optional[Path], force: bool) -> None:
    if plot is None:
        return
    if plot.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"'{plot}' must end in {', '.join(PLOT_SUFFIXES)}", option="--plot")
    from airfoil_tool.fileio import check_writable

    check_writable(plot, force)


def _rows(best):
    return [[r.foil, r.alpha_deg, r.cl, r.cd, r.cl_cd, r.cpmin, r.J, ",".join(r.flags) or "-"]
            for r in best.itertuples(index=False)]


HEAD = ["foil", "alpha*_deg", "Cl", "Cd", "Cl/Cd", "Cpmin", "J*", "flags"]


def _print_screen(df, header: str, file=None) -> None:
    rows = [[r.rank, r.foil, r.cl_cd_mean, r.cl_cd_min, r.cl_cd_peak, r.alpha_peak_deg, r.re_peak,
             f"{r.n_re_ok}/{r.n_re}", "yes" if r.kept else "no"] for r in df.itertuples(index=False)]
    print_table(rows, ["rank", "foil", "mean max Cl/Cd", "min max Cl/Cd", "peak Cl/Cd", "alpha_peak_deg",
                       "Re_peak", "Re ok", "kept"], title=header, file=file)


def _csv_text(results) -> str:
    import io
    import pandas as pd

    frames = []
    for res in results:
        b = res.best.copy()
        b.insert(0, "rank", range(1, len(b) + 1))
        b.insert(0, "re", res.re)
        b["flags"] = [";".join(f) for f in b["flags"]]
        b["weights"] = ";".join(f"{w:g}" for w in res.options.weights)
        b["norm"] = res.options.norm
        b["cpmin_sense"] = res.options.cpmin
        frames.append(b)
    buf = io.StringIO()
    pd.concat(frames, ignore_index=True).to_csv(buf, index=False, float_format="%.6g")
    return buf.getvalue()


def register(app: typer.Typer) -> None:
    """Add this module's commands to app."""

    @app.command("score", help=HELP_SCORE)
    def score_cmd(
        re: str = typer.Option(..., "--re", metavar="RE",
                               help="Reynolds number(s) [-]: V, A,B,C or START:STOP:STEP (30k = 30000)."),
        polars: Optional[List[Path]] = typer.Option(None, "--polars", metavar="PATH",
                                                    help="Polar folder or file (repeatable); default: bundled data/polars."),
        foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...",
                                            help="Foils to score (default all); 'franky 2' = Franky-2."),
        weights: str = typer.Option("0.5,0.3,0.2", "--weights", metavar="W1,W2,W3",
                                    help="Weights of Cl/Cd, Cl, Cp,min [-]; used as given, sum must be > 0."),
        cpmin: str = typer.Option("reward", "--cpmin", metavar="reward|penalize",
                                  help="reward: most negative Cp,min scores 1 (paper's ranking); "
                                       "penalize: mildest Cp,min scores 1 (paper's text)."),
        norm: str = typer.Option("max", "--norm", metavar="max|minmax", help="Per-Re normalization."),
        alpha: Optional[str] = typer.Option(None, "--alpha", metavar="MIN:MAX",
                                            help="Angle-of-attack window [deg]; default the whole polar."),
        screen_k: Optional[int] = typer.Option(None, "--screen", metavar="K",
                                               help="First screen by Cl/Cd over the Re span and --alpha window; "
                                                    "score only the best K."),
        min_cl: Optional[float] = typer.Option(None, "--min-cl", metavar="CL", help="Screening: minimum Cl [-] of a point."),
        as_json: bool = typer.Option(False, "--json", help="Print JSON (one object per Re; a list when several)."),
        csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Also write the rows as CSV."),
        plot: Optional[Path] = typer.Option(None, "--plot", metavar="FILE",
                                            help="Write a figure (.png/.svg/.pdf); see above."),
        plot_re: Optional[str] = typer.Option(None, "--plot-re", metavar="RE",
                                              help="Make --plot the four-panel comparison at this Re [-]."),
        force: bool = typer.Option(False, "--force", help="Overwrite existing output files."),
    ) -> None:
        import sys

        from airfoil_tool import scoring
        from airfoil_tool.errors import collect_warnings, warn

        res_list = _check_res(parse_number_list(re, "--re"))
        w = _parse_weights(weights)
        win = parse_range(alpha, "--alpha") if alpha is not None else None
        opts = scoring.ScoreOptions(weights=w, norm=norm.strip().lower(), cpmin=cpmin.strip().lower(),
                                    alpha_range_deg=win).validate()
        foil_ids = _foil_list(foils)
        pre = None
        if plot_re is not None:
            if plot is None:
                raise InputError("needs --plot FILE", option="--plot-re")
            pre = parse_number_list(plot_re, "--plot-re")
            if len(pre) != 1 or pre[0] <= 0:
                raise InputError(f"'{plot_re}' must be one positive Reynolds number", option="--plot-re")
            pre = pre[0]
        if screen_k is not None and screen_k < 1:
            raise InputError(f"must keep at least 1 foil, got {screen_k}", option="--screen")
        _check_plot_path(plot, force)
        if csv is not None:
            from airfoil_tool.fileio import check_writable

            check_writable(csv, force)

        with collect_warnings() as load_warnings:
            from airfoil_tool.polars.formats import load_polar_set

            ps = load_polar_set(polars)
        for m in load_warnings:
            warn(m)
        if foil_ids is not None:
            foil_ids = [ps.resolve(f, option="--foils") for f in foil_ids]

        out = sys.stderr if as_json else sys.stdout
        if screen_k is not None:
            with collect_warnings() as sw:
                sdf = scoring.screen(ps, (min(res_list), max(res_list)), win, min_cl=min_cl, k=screen_k,
                                     foils=foil_ids)
            for m in sw:
                warn(m)
            hdr = (f"Screening by max Cl/Cd over Re {min(res_list):g}..{max(res_list):g}"
                   + (f", alpha {win[0]:g}..{win[1]:g} deg" if win else "")
                   + (f", Cl >= {min_cl:g}" if min_cl is not None else "") + f": keep best {screen_k}")
            _print_screen(sdf, hdr, file=out)
            out.write("\n")
            foil_ids = [str(f) for f in sdf.loc[sdf["kept"], "foil"]]

        with collect_warnings() as score_warnings:  # shown once each, not once per Re
            results = scoring.score(ps, res_list, foil_ids, opts)
        for m in score_warnings:
            warn(m)
        for r in results:
            r.warnings[:0] = [m for m in load_warnings if m not in r.warnings]

        if as_json:
            objs = [r.to_dict() for r in results]
            print_json(objs[0] if len(objs) == 1 else objs)
        else:
            print(opts.header())
            for r in results:
                print_table(_rows(r.best), HEAD, title=f"\nRe = {r.re:g}")
            if len(results) > 1:
                rows = [[r.re, r.winner, r.best["alpha_deg"].iloc[0], r.best["J"].iloc[0]] for r in results]
                print_table(rows, ["Re", "winner", "alpha*_deg", "J*"], title="\nWinner per Re")

        if csv is not None:
            from airfoil_tool.fileio import write_text

            write_text(csv, _csv_text(results), force=force)
        if plot is not None:
            from airfoil_tool.plots import scoring as splots

            if pre is not None or len(results) == 1:
                one = results[0] if pre is None else next(
                    (r for r in results if abs(r.re - pre) < 1e-9 * pre), None)
                if one is None:
                    one = scoring.score_at_re(ps, pre, foil_ids, opts)
                splots.plot_comparison(ps, one, plot, force=force)
            else:
                splots.plot_sweep(results, plot, force=force)

    @app.command("screen", help="Screen foils by Cl/Cd inside an operating envelope and keep the best K "
                                "(the paper's first selection step; see docs/scoring.md).")
    def screen_cmd(
        re: str = typer.Option(..., "--re", metavar="LO:HI",
                               help="Reynolds range [-]: LO:HI or a list (its min and max); 30k = 30000."),
        alpha: Optional[str] = typer.Option(None, "--alpha", metavar="MIN:MAX",
                                            help="Angle-of-attack window [deg]; default the whole polar."),
        min_cl: Optional[float] = typer.Option(None, "--min-cl", metavar="CL", help="Minimum Cl [-] of a qualifying point."),
        keep: Optional[int] = typer.Option(None, "--keep", "-k", metavar="K", help="Keep the best K (default all)."),
        n_re: int = typer.Option(5, "--n-re", metavar="N", help="Number of Re samples spread over the range."),
        polars: Optional[List[Path]] = typer.Option(None, "--polars", metavar="PATH",
                                                    help="Polar folder or file (repeatable); default: bundled data/polars."),
        foils: Optional[str] = typer.Option(None, "--foils", metavar="ID,ID,...", help="Candidate foils (default all)."),
        as_json: bool = typer.Option(False, "--json", help="Print the table as JSON rows."),
        csv: Optional[Path] = typer.Option(None, "--csv", metavar="FILE", help="Also write the table as CSV."),
        force: bool = typer.Option(False, "--force", help="Overwrite existing output files."),
    ) -> None:
        from airfoil_tool import scoring
        from airfoil_tool.errors import collect_warnings, warn

        lo, hi = _parse_re_span(re)
        _check_res([lo, hi])
        win = parse_range(alpha, "--alpha") if alpha is not None else None
        if keep is not None and keep < 1:
            raise InputError(f"must keep at least 1 foil, got {keep}", option="--keep")
        if n_re < 1:
            raise InputError(f"must be >= 1, got {n_re}", option="--n-re")
        if csv is not None:
            from airfoil_tool.fileio import check_writable

            check_writable(csv, force)
        foil_ids = _foil_list(foils)
        with collect_warnings() as caught:
            from airfoil_tool.polars.formats import load_polar_set

            ps = load_polar_set(polars)
            if foil_ids is not None:
                foil_ids = [ps.resolve(f, option="--foils") for f in foil_ids]
            df = scoring.screen(ps, (lo, hi), win, min_cl=min_cl, k=keep, foils=foil_ids, n_re=n_re)
        for m in caught:
            warn(m)
        if as_json:
            print_json({"re_range": [lo, hi], "alpha_range_deg": list(win) if win else None, "min_cl": min_cl,
                        "keep": keep, "results": df.to_dict(orient="records"), "warnings": list(caught)})
        else:
            hdr = (f"Screening by max Cl/Cd over Re {lo:g}..{hi:g} ({df['n_re'].iloc[0]} samples)"
                   + (f", alpha {win[0]:g}..{win[1]:g} deg" if win else "")
                   + (f", Cl >= {min_cl:g}" if min_cl is not None else "")
                   + (f": keep best {keep}" if keep else ""))
            _print_screen(df, hdr)
        if csv is not None:
            from airfoil_tool.fileio import write_text

            write_text(csv, df.to_csv(index=False, float_format="%.6g"), force=force)
