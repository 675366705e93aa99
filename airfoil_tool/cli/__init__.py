"""The ``airfoil`` command line: a thin typer layer over the library.

Each command group lives in its own module: module-level command functions that parse the
options, call the library and print, and a ``register(app)`` function that attaches them. The
library names the field it checked; each command maps fields to its options with
:func:`airfoil_tool.errors.fields_named`. Modules import only light things at top level (typer,
pathlib); numpy, scipy, pandas, matplotlib and trimesh are imported inside the command
functions, so ``airfoil --help`` is fast.

Every command follows the conventions of ``docs/cli.md`` (option names, metavars, units, one
number style, one ``--json`` shape per command) and is laid out by
:class:`airfoil_tool.cli.common.Command`.

Exit status (:data:`airfoil_tool.errors.EXIT_CODES`, the table of ``docs/cli.md``): 0 success;
1 the run completed but a check failed (the command says which); 2 bad input: an
:class:`~airfoil_tool.errors.AirfoilError` printed as one line ``airfoil: error: ...`` on
stderr, or a click usage error; 3 the environment
(:class:`~airfoil_tool.errors.EnvironmentProblem`: a missing program, a read-only or full disk);
70 any other exception, a bug: one line ``airfoil: internal error: ...`` (``AIRFOIL_DEBUG=1``
re-raises it with its traceback). Never a traceback otherwise.
"""

from __future__ import annotations

import sys
import warnings

import typer

from airfoil_tool.errors import EXIT_CODES, AirfoilError, AirfoilWarning

app = typer.Typer(
    name="airfoil",
    help="Screen low-Re airfoils and design the rotating wings of a spinning quadrotor "
    "(blend -> polar -> score -> planform -> simulate -> design).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _version(value: bool) -> None:
    if value:
        from airfoil_tool import __version__

        print(f"airfoil {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                        help="Print the version and exit."),
          no_cache: bool = typer.Option(False, "--no-cache",
                                        help="Neither read nor write the polar parse cache (the "
                                        "same as AIRFOIL_NO_CACHE=1).")) -> None:
    """Screen low-Re airfoils and design the rotating wings of a spinning quadrotor."""
    if no_cache:
        import os

        from airfoil_tool.paths import NO_CACHE_ENV

        os.environ[NO_CACHE_ENV] = "1"      # this process and the workers it starts


from airfoil_tool.cli import (  # noqa: E402  (registration order = help order)
    geometry_cmds,
    polar_cmds,
    polardb_cmds,
    score_cmds,
    planform_cmds,
    simulate_cmds,
    trim_cmds,
    stability_cmds,
    optimize_cmds,
    flight_cmds,
    measure_cmds,
    design_cmds,
)

for _mod in (geometry_cmds, polar_cmds, polardb_cmds, score_cmds, planform_cmds, simulate_cmds, trim_cmds,
             stability_cmds, optimize_cmds, flight_cmds, measure_cmds, design_cmds):
    _mod.register(app)

from typer.core import TyperCommand  # noqa: E402

from airfoil_tool.cli.common import Command  # noqa: E402

for _info in app.registered_commands:  # one help layout for every command
    if _info.cls is None or _info.cls is TyperCommand:
        _info.cls = Command


def _show_warning(message, category, filename, lineno, file=None, line=None):
    if issubclass(category, AirfoilWarning):
        print(f"airfoil: warning: {message}", file=sys.stderr)
    else:  # pragma: no cover - foreign warnings keep their usual form
        print(warnings.formatwarning(message, category, filename, lineno, line),
              file=sys.stderr, end="")


class _Interrupted(BaseException):
    """SIGINT or SIGTERM (typer would turn a KeyboardInterrupt into a silent exit 130)."""


def _on_signal(signum, frame):
    import signal

    from airfoil_tool.forking import deferred_by_fork    # (imported by main already)

    if deferred_by_fork(signum):                # inside a fork's hooks: raised there, it would be lost
        return
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)        # the cleanup that follows is not cut short
    raise _Interrupted(signum)


def main(argv: list[str] | None = None) -> None:
    """Entry point of the ``airfoil`` console script."""
    import os
    import signal
    import threading

    import airfoil_tool.forking  # noqa: F401  (the signal handler asks it; not imported inside a handler)
    from airfoil_tool.paths import NO_CACHE_ENV

    old = ({s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
           if threading.current_thread() is threading.main_thread() else {})
    for s in old:
        signal.signal(s, _on_signal)
    no_cache = os.environ.get(NO_CACHE_ENV)
    try:
        _main(argv)
    finally:
        if no_cache is None:                    # --no-cache lasts one run, also in-process
            os.environ.pop(NO_CACHE_ENV, None)
        else:
            os.environ[NO_CACHE_ENV] = no_cache
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


def run() -> None:
    """The ``airfoil`` console script and ``python -m airfoil_tool``: :func:`main`, then an exit
    that skips the interpreter's teardown.

    Freeing the modules a command loaded (numba's compiler, scipy, pandas, matplotlib) takes
    0.1-0.6 s and has no effect outside the process, so the process ends with ``os._exit`` once
    what the normal exit does first has run: non-daemon threads are joined, the ``atexit``
    handlers run (logging flushes its files, temporary folders go, multiprocessing cleans up) and
    the standard streams are flushed. The exit status is :func:`main`'s. (:func:`main` itself
    exits normally: in-process callers keep their interpreter.)
    """
    try:
        main()
        code = 0
    except SystemExit as e:
        code = e.code
    _exit_now(code)


def _exit_now(code) -> None:
    """End the process with the status of ``sys.exit(code)``, after the exit work of the
    interpreter (see :func:`run`) but without its teardown."""
    import atexit
    import os
    import threading

    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:
        print(code, file=sys.stderr)
        status = 1
    shutdown = getattr(threading, "_shutdown", None)   # what the interpreter's exit runs first
    if shutdown is not None:
        shutdown()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):        # a closed pipe or stream: nothing more can be said
            pass
    os._exit(status)


def _main(argv: list[str] | None) -> None:
    try:  # typer >= 0.20 vendors click as typer._click; older ones use click itself
        from typer._click import exceptions as click_exc
        from typer._click.utils import PacifyFlushWrapper
    except ImportError:  # pragma: no cover
        from click import exceptions as click_exc
        from click.utils import PacifyFlushWrapper

    warnings.showwarning = _show_warning
    warnings.simplefilter("default", AirfoilWarning)
    try:
        rv = app(args=argv, standalone_mode=False, prog_name="airfoil")
    except SystemExit as e:
        if e.code == 1 and isinstance(sys.stdout, PacifyFlushWrapper):
            sys.exit(0)      # click's exit for a closed stdout (EPIPE: `airfoil ... | head`), not a failed check
        raise
    except _Interrupted:
        print("airfoil: interrupted", file=sys.stderr)
        sys.exit(130)
    except AirfoilError as e:
        print(f"airfoil: error: {e}", file=sys.stderr)
        sys.exit(e.exit_code)
    except getattr(click_exc, "NoArgsIsHelpError", ()) as e:  # bare group: help was shown
        print(e.ctx.get_help() if e.ctx else "", file=sys.stdout)
        sys.exit(0)
    except click_exc.BadParameter as e:  # a value that does not parse: named like any bad value
        opts = [o for o in (getattr(e.param, "opts", None) or []) if o.startswith("--")]
        if not opts or isinstance(e, click_exc.MissingParameter):
            cmd = e.ctx.command_path if e.ctx is not None else "airfoil"
            print(f"{cmd}: error: {e.format_message()} (see '{cmd} --help')", file=sys.stderr)
        else:
            print(f"airfoil: error: option {opts[0]}: {e.message}", file=sys.stderr)
        sys.exit(EXIT_CODES["input"])
    except click_exc.UsageError as e:
        cmd = e.ctx.command_path if e.ctx is not None else "airfoil"
        print(f"{cmd}: error: {e.format_message()} (see '{cmd} --help')", file=sys.stderr)
        sys.exit(2)
    except typer.Exit as e:
        sys.exit(e.exit_code)
    except (typer.Abort, KeyboardInterrupt):
        print("airfoil: interrupted", file=sys.stderr)
        sys.exit(130)
    except BrokenPipeError:
        sys.exit(0)
    except OSError as e:  # the machine, not the input: read-only, full, permission, ...
        from airfoil_tool.fileio import os_problem

        print(f"airfoil: error: {os_problem(e, e.filename or '', 'failed')}", file=sys.stderr)
        sys.exit(EXIT_CODES["environment"])
    except Exception as e:  # a bug, not bad input: one line, the traceback on request
        import os

        if os.environ.get("AIRFOIL_DEBUG"):
            raise
        print(f"airfoil: internal error: {type(e).__name__}: {e} (set AIRFOIL_DEBUG=1 for the "
              "traceback, and please report it)", file=sys.stderr)
        sys.exit(EXIT_CODES["bug"])
    if isinstance(rv, int):
        sys.exit(rv)
