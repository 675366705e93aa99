"""Helpers shared by the command modules: option parsing, the help layout, output, progress.

The conventions they implement are those of ``docs/cli.md``: numbers parsed as numbers (with
``30k`` = 30000), ``START:STOP:STEP`` grids and ``MIN:MAX`` windows, one number style in every
table (:mod:`airfoil_tool.numfmt`), deprecated spellings that still work and say so, progress
that shows on a terminal and in a log. Kept light at import time (no numpy/pandas at top level).
"""

from __future__ import annotations

import math
import sys
import time
from typing import Any, Callable, Iterable, Sequence

import typer
from typer.core import TyperCommand

from airfoil_tool.errors import InputError, warn
from airfoil_tool.jsonio import dumps_json  # noqa: F401  (the one JSON writer; re-exported for the commands)
from airfoil_tool.numfmt import ZERO_TOL, format_number, format_re, format_span  # noqa: F401  (re-exported)


#: the most values one START:STOP:STEP grid may give
MAX_GRID_VALUES = 100000


def parse_float(text: str, option: str) -> float:
    """Parse one finite float, or raise an InputError naming ``option``."""
    try:
        v = float(str(text).strip())
    except ValueError:
        raise InputError(f"'{text}' is not a number", option=option) from None
    if not math.isfinite(v):
        raise InputError(f"'{text}' is not a finite number", option=option)
    return v


def _number(text: str, option: str) -> float:
    """One number, thousands allowed as ``k`` (``30k`` = 30000)."""
    t = str(text).strip()
    mult = 1.0
    if t.lower().endswith("k"):
        t, mult = t[:-1], 1e3
    return parse_float(t, option) * mult


def parse_number_list(text: str, option: str) -> list[float]:
    """Parse ``"V"``, ``"A,B,C"`` or the grid ``"START:STOP:STEP"`` (STOP included) into floats.

    Thousands may be written with a ``k`` suffix (``30k`` = 30000).
    """
    s = str(text).strip()
    if not s:
        raise InputError("is empty", option=option)

    if ":" in s:
        parts = s.split(":")
        if len(parts) != 3:
            raise InputError(f"'{text}' is not a grid START:STOP:STEP", option=option)
        a, b, step = (_number(p, option) for p in parts)
        if step <= 0:
            raise InputError(f"step in '{text}' must be positive", option=option)
        if b < a:
            raise InputError(f"STOP < START in '{text}'", option=option)
        q = (b - a) / step + 1e-9
        if not (math.isfinite(q) and q + 1 <= MAX_GRID_VALUES):
            n = f"{math.floor(q) + 1.0:.3g}" if math.isfinite(q) else "more than 1e+308"
            raise InputError(f"'{text}' gives {n} values, above the cap of {MAX_GRID_VALUES}", option=option)
        n = int(q) + 1
        return [round(a + i * step, 10) for i in range(n)]
    return [_number(p, option) for p in s.split(",") if p.strip()]


def parse_range(text: str, option: str) -> tuple[float, float]:
    """Parse the window ``"MIN:MAX"`` into a (min, max) pair (``k`` suffix allowed: ``30k:100k``)."""
    parts = str(text).split(":")
    if len(parts) != 2 or not all(p.strip() for p in parts):
        raise InputError(f"'{text}' is not a window MIN:MAX", option=option)
    lo, hi = (_number(p, option) for p in parts)
    if hi < lo:
        raise InputError(f"MAX < MIN in '{text}'", option=option)
    return lo, hi


def parse_weights(text: str, option: str) -> tuple[float, float, float]:
    """Parse ``"W1,W2,W3"`` into three floats (their meaning is checked by the library)."""
    parts = str(text).split(",")
    if len(parts) != 3 or not all(p.strip() for p in parts):
        raise InputError(f"'{text}' is not three comma-separated weights W_CLCD,W_CL,W_CPMIN",
                         option=option)
    return tuple(parse_float(p, option) for p in parts)  # type: ignore[return-value]


def parse_id_list(text: str | None, option: str) -> list[str] | None:
    """Parse ``"ID,ID,..."`` into a list of ids (``None`` stays ``None``); an empty list is refused."""
    if text is None:
        return None
    ids = [f.strip() for f in str(text).split(",") if f.strip()]
    if not ids:
        raise InputError("is empty", option=option)
    return ids



# ----------------------------------------------------------------------------------------------
# typer parsers: the value is a number (or numbers) by the time the command runs
# ----------------------------------------------------------------------------------------------

class Numbers(tuple):
    """The floats of a ``V``, ``A,B,C`` or ``START:STOP:STEP`` option (a tuple)."""


def numbers(option: str) -> Callable[[str], Numbers]:
    """A typer ``parser`` for a list or grid of numbers (:func:`parse_number_list`); a bad value
    is an :class:`InputError` naming ``option``."""
    def parse(text: str) -> Numbers:
        if isinstance(text, Numbers):
            return text
        vals = parse_number_list(text, option)
        if not vals:
            raise InputError("is empty", option=option)
        return Numbers(vals)

    return parse


def number(option: str) -> Callable[[str], float]:
    """A typer ``parser`` for one number, thousands allowed as ``k`` (``60k``); a bad value is an
    :class:`InputError` naming ``option``."""
    def parse(text: str) -> float:
        if isinstance(text, float):
            return text
        return _number(text, option)

    return parse


def deprecated_alias(value: Any, old_value: Any, *, new: str, old: str) -> Any:
    """The value of option ``new``, or of its hidden deprecated spelling ``old`` (with a warning).

    Both given is an error; neither gives ``value`` (its default).
    """
    if old_value is None:
        return value
    if value is not None:
        raise InputError(f"is the deprecated spelling of {new}; give only {new}", option=old)
    warn(f"{old} is deprecated and will be removed; use {new}")
    return old_value


def required(value: Any, option: str) -> Any:
    """``value``, or an :class:`InputError` saying the option is missing (for an option that is
    required but has a deprecated alias, so typer cannot require it)."""
    if value is None:
        raise InputError("is required", option=option)
    return value


# ----------------------------------------------------------------------------------------------
# help layout
# ----------------------------------------------------------------------------------------------

class Command(TyperCommand):
    """The help layout of every ``airfoil`` command: arguments shown by their metavar alone
    (``FOIL...``, not ``FOIL... <list[str]>``), usage ``FOIL...`` / ``[DESIGN]`` instead of
    ``{FOIL...}...``; options as typer shows them (their metavar, or a ``<type>`` the
    conventions test refuses)."""

    @staticmethod
    def _arg_name(param) -> str:
        name = param.metavar or param.name.upper()
        if param.nargs != 1 and not name.endswith("..."):
            name += "..."
        return name

    def collect_usage_pieces(self, ctx) -> list[str]:
        pieces = [self.options_metavar] if self.options_metavar else []
        for p in self.get_params(ctx):
            if p.param_type_name != "argument" or getattr(p, "hidden", False):
                continue
            name = self._arg_name(p)
            pieces.append(name if p.required or name.startswith("[") else f"[{name}]")
        return pieces

    def format_options(self, ctx, formatter) -> None:
        args, opts = [], []
        for p in self.get_params(ctx):
            if p.param_type_name == "argument":
                if getattr(p, "hidden", False):
                    continue
                extra = []
                default = p.get_default(ctx, call=False)
                if default not in (None, (), []) and getattr(p, "show_default", True):
                    extra.append(f"default: {default}")
                if p.required:
                    extra.append("required")
                help_ = (p.help or "") + (f"  [{'; '.join(extra)}]" if extra else "")
                args.append((self._arg_name(p), help_.strip()))
            elif p.param_type_name == "option":
                rv = p.get_help_record(ctx)
                if rv is not None:
                    opts.append(rv)
        if args:
            with formatter.section("Arguments"):
                formatter.write_dl(args)
        if opts:
            with formatter.section("Options"):
                formatter.write_dl(opts)


# ----------------------------------------------------------------------------------------------
# output
# ----------------------------------------------------------------------------------------------

def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON (:func:`airfoil_tool.jsonio.dumps_json`) on stdout."""
    sys.stdout.write(dumps_json(obj) + "\n")


#: a table cell in the toolkit's number style (:func:`airfoil_tool.numfmt.format_number`)
fmt = format_number


def print_table(rows: Iterable[Sequence[Any]], headers: Sequence[str], title: str | None = None,
                digits: int = 4, file=None) -> None:
    """Print a plain aligned text table (no colours; safe to pipe).

    Cells go through :func:`~airfoil_tool.numfmt.format_number` (``digits`` significant figures,
    round-off below :data:`~airfoil_tool.numfmt.ZERO_TOL` as 0, missing as ``-``); strings pass
    unchanged, so a Reynolds-number column is given as :func:`format_re` strings. Headers carry
    no spaces (``name_unit``), so every line splits on whitespace into its cells.
    """
    out = file or sys.stdout
    cells = [[format_number(c, digits) for c in r] for r in rows]
    widths = [len(h) for h in headers]
    for r in cells:
        for i, c in enumerate(r):
            widths[i] = max(widths[i], len(c))
    if title:
        out.write(title + "\n")
    out.write("  ".join(h.rjust(w) for h, w in zip(headers, widths)) + "\n")
    out.write("  ".join("-" * w for w in widths) + "\n")
    for r in cells:
        out.write("  ".join(c.rjust(w) for c, w in zip(r, widths)) + "\n")


def print_warnings(messages: Iterable[str]) -> None:
    """Print collected warnings on stderr, one ``airfoil: warning: ...`` line each."""
    for m in messages:
        typer.echo(f"airfoil: warning: {m}", err=True)


# ----------------------------------------------------------------------------------------------
# progress
# ----------------------------------------------------------------------------------------------

#: in a log (stderr not a terminal), at most one progress line per this many seconds
LOG_INTERVAL_S = 5.0


def progress(iterable=None, total: int | None = None, desc: str = "", disable: bool | None = None,
             *, unit: str = "", interval_s: float | None = None, stream=None, workers: int | None = None):
    """Progress of ``total`` units of work on stderr (no dependency).

    On a terminal: one bar redrawn in place. In a log or CI (stderr not a TTY): a line
    ``DESC: N/TOTAL UNIT (P %), T s`` when a unit completes and at least ``interval_s`` have
    passed since the start or the last line (a line per unit when units are slower than that,
    one every ``interval_s`` when they are faster), and a last line at :meth:`close` when any
    line was printed, so a short run stays silent. ``interval_s`` defaults to
    :data:`LOG_INTERVAL_S`. ``disable=True`` prints nothing; ``total`` may be set later
    (``bar.total = n``).

    A batch of tasks (``workers`` given: the processes running them, 0 when unknown) also shows
    how many failed (``update(failed=1)``), how many are running (``min(workers, total - done)``)
    and the time left at the rate so far:
    ``polars: 12/40 polars (30 %), 1 failed, 2 running, 31 s, ETA 72 s``.
    """
    return _Progress(iterable, total, desc, disable, unit, interval_s, stream, workers)


class _Progress:
    def __init__(self, iterable, total, desc, disable, unit, interval_s, stream, workers=None):
        self.iterable = iterable
        self.total = total if total is not None else (len(iterable) if hasattr(iterable, "__len__") else None)
        self.desc = desc
        self.unit = unit
        self.n = 0
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.disable = bool(disable)
        self.interval_s = float(LOG_INTERVAL_S if interval_s is None else interval_s)
        self.t0 = self.last = time.monotonic()
        self.lines = 0
        self.closed = False
        self.workers = workers
        self.failed = 0

    def __iter__(self):
        for x in self.iterable:
            yield x
            self.update()
        self.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _text(self) -> str:
        unit = f" {self.unit}" if self.unit else ""
        if self.total:
            return (f"{self.desc}: {self.n}/{self.total}{unit} ({100.0 * min(1.0, self.n / self.total):.0f} %)"
                    + self._counts())
        return f"{self.desc}: {self.n}{unit} done" + self._counts()

    def _counts(self) -> str:
        """``, F failed, R running`` of a batch (nothing for other work)."""
        if self.workers is None:
            return ""
        out = f", {self.failed} failed" if self.failed else ""
        if self.workers and self.total and self.n < self.total:
            out += f", {min(self.workers, self.total - self.n)} running"
        return out

    def _eta(self, now: float) -> str:
        """``, ETA T s`` of a batch once a task has finished (nothing when unknown or done)."""
        if self.workers is None or not self.total or not 0 < self.n < self.total:
            return ""
        return f", ETA {(now - self.t0) / self.n * (self.total - self.n):.0f} s"

    def update(self, k: int = 1, failed: int = 0) -> None:
        self.n += k
        self.failed += failed
        if self.disable or self.closed or k <= 0:
            return
        now = time.monotonic()
        if self.tty:
            if self.total:
                bar = "#" * int(30 * min(1.0, self.n / self.total))
                self.stream.write(f"\r{self.desc} [{bar:<30}] {self.n}/{self.total}{self._counts()}{self._eta(now)}")
            else:
                self.stream.write(f"\r{self.desc} {self.n}{self._counts()}")
            self.stream.flush()
            self.lines = 1
            return
        if now - self.last >= self.interval_s:
            self.last = now
            self.lines += 1
            self.stream.write(f"{self._text()}, {now - self.t0:.0f} s{self._eta(now)}\n")
            self.stream.flush()

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.disable or not self.lines:
            return
        if self.tty:
            self.stream.write("\n")
        else:
            self.stream.write(f"{self._text()}, {time.monotonic() - self.t0:.0f} s in all\n")
        self.stream.flush()


# -- the options every vehicle-level command shares (simulate, trim, stability, optimize) -------

def vehicle_option():
    """``--vehicle NAME|FILE``: a preset or a vehicle TOML file."""
    return typer.Option("paper-sim", "--vehicle", metavar="NAME|FILE",
                        help="Preset name (paper-sim, config-1, config-2) or a vehicle .toml file.")


def wing_option():
    """``--wing FILE``: a wing table replacing the vehicle's."""
    return typer.Option(None, "--wing", metavar="FILE",
                        help="Wing table CSV/JSON (from `airfoil planform` or `airfoil measure`) replacing "
                             "the vehicle's (r_m, chord_m, foil, pitch_deg and/or alpha_deg).")


def polars_option():
    """``--polars PATH`` (repeatable): polar folders or files."""
    return typer.Option(None, "--polars", metavar="PATH",
                        help="Polar folder or file (repeatable); default: the bundled data/polars.")


def aero_option():
    """``--aero bemt|paper``: the wing model."""
    return typer.Option("bemt", "--aero", metavar="bemt|paper",
                        help="Wing model: bemt (momentum + Prandtl loss, pitch held) or paper (the "
                             "paper's uniform-inflow model).")


def swirl_option():
    """``--swirl/--no-swirl``: the ``bemt`` model's tangential induction (default: the vehicle's
    ``[wings] swirl``, on unless the file says ``swirl = false``)."""
    return typer.Option(None, "--swirl/--no-swirl",
                        help="bemt: with or without swirl (tangential induction, angular momentum); "
                             "default: the vehicle's [wings] swirl, on unless its file says false.")


def workers_option(default: int | None = 1, what: str = "the batch"):
    """``--workers N``: worker processes on this machine for ``what``."""
    return typer.Option(default, "--workers", metavar="N",
                        help=f"Worker processes on this machine for {what} [-]"
                             + (" (default: every CPU)." if default is None else f" (default {default})."))


def scheduler_option(what: str = "the batch"):
    """``--scheduler ADDR``: a Dask scheduler that runs the batch instead of local workers."""
    return typer.Option(None, "--scheduler", metavar="ADDR",
                        help=f"Run {what} on a Dask cluster (tcp://HOST:PORT; default $AIRFOIL_SCHEDULER); "
                             "needs the dask extra. See docs/scale-out.md.")
