"""Run the ``airfoil`` CLI inside the test process.

:func:`invoke` calls :func:`airfoil_tool.cli.main` (the console script's entry point, which maps
errors to exit statuses) with stdout and stderr captured, and returns what a subprocess run would:
``returncode``, ``stdout``, ``stderr``. It saves the ~1 s interpreter and import start-up of a
real process; ``conftest.run_cli`` stays the real end-to-end path.
"""

from __future__ import annotations

import contextlib
import io
import os
import warnings
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class Run:
    """The outcome of one in-process CLI run (the fields of ``subprocess.CompletedProcess``)."""

    returncode: int
    stdout: str
    stderr: str


def invoke(*args, cwd: str | Path | None = None) -> Run:
    """Run ``airfoil ARGS...`` in this process, in folder ``cwd`` (default: the current one)."""
    from airfoil_tool.cli import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    code = 0
    try:
        if cwd is not None:
            os.chdir(cwd)
        with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                main([str(a) for a in args])
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
    finally:
        if cwd is not None:
            os.chdir(here)
    return Run(code, out.getvalue(), err.getvalue())
