"""The toolkit's error and warning types.

Every expected failure (bad file, bad option, missing program) is an :class:`AirfoilError`
whose ``str()`` is one line that names the file and line, the option, or the field, and what is
wrong. The CLI prints it as ``airfoil: error: <message>`` and exits with the status of
:data:`EXIT_CODES` (2 for bad input, 3 for the environment).

Library code names the *field* it checked (a parameter or dataclass field such as
``omega_rad_s`` or ``chord_law``), never a command-line flag or a TOML key: the caller that knows
what the user wrote maps the field to it with :func:`fields_named` (the CLI to its options, the
design-file loader to its keys).

Warnings go through one channel: :func:`warn` raises an :class:`AirfoilWarning` through the
standard :mod:`warnings` machinery. The CLI prints them on stderr; commands with ``--json``
collect them with :func:`collect_warnings` and carry them in a ``warnings`` list.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path
from typing import Iterator, Mapping

#: exit status per outcome, the table of ``docs/cli.md``
EXIT_CODES = {"ok": 0, "check_failed": 1, "input": 2, "environment": 3, "bug": 70}


class AirfoilError(Exception):
    """An expected failure with a one-line, user-facing message.

    Parameters
    ----------
    message: what is wrong, one line.
    path: the file concerned, if any (prefixed to the message).
    line: 1-based line number in that file, if known.
    option: the command-line option concerned, e.g. ``"--ratio"`` (set by the CLI layer).
    field: the library field concerned, e.g. ``"omega_rad_s"``; shown when neither a path nor
        an option is known, and mapped to what the user wrote by :func:`fields_named`.
    """

    exit_code = EXIT_CODES["input"]

    def __init__(self, message: str, *, path: str | Path | None = None,
                 line: int | None = None, option: str | None = None, field: str | None = None):
        self.message = " ".join(str(message).split())  # force one line
        self.path = None if path is None else str(path)
        self.line = line
        self.option = option
        self.field = field
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path + (f":{self.line}" if self.line is not None else "")
        elif self.option is not None:
            where = f"option {self.option}"
        elif self.field is not None:
            where = self.field
        return f"{where}: {self.message}" if where else self.message

    def renamed(self, *, option: str | None = None, key: str | None = None,
                path: str | Path | None = None) -> "AirfoilError":
        """The same error, located at a CLI ``option`` or at a file ``key`` (of ``path``)."""
        if key is not None:
            new = type(self)(f"{key}: {self.message}", path=path if path is not None else self.path,
                             line=self.line)
        else:
            new = type(self)(self.message, option=option, path=path, line=self.line)
        return new


class InputError(AirfoilError):
    """A malformed input file or a bad option value."""


class EnvironmentProblem(AirfoilError):
    """The machine, not the input: a missing program, a read-only or full disk, a permission."""

    exit_code = EXIT_CODES["environment"]


class SolverError(AirfoilError):
    """An external solver (XFOIL, a slicer) or a numerical solve failed as a whole: the run
    completed but gave no usable result, exit status 1 as for a failed check."""

    exit_code = EXIT_CODES["check_failed"]


class AirfoilWarning(UserWarning):
    """A warning to show the user (clamping, dropped terms, flagged points...)."""


def warn(message: str) -> None:
    """Emit a toolkit warning through the one warning channel."""
    warnings.warn(" ".join(str(message).split()), AirfoilWarning, stacklevel=2)


@contextlib.contextmanager
def fields_named(names: Mapping[str, str], *, as_keys: bool = False,
                 path: str | Path | None = None) -> Iterator[None]:
    """Map library field names to what the user wrote, for errors raised inside the block.

    ``names`` maps a field (``"omega_rad_s"``) to an option (``"--omega"``), or with
    ``as_keys=True`` to a file key (``"[planform] omega_rad_s"``) of the file ``path``. Errors
    whose field is not in ``names``, or that already name a path or option, pass unchanged.
    """
    try:
        yield
    except AirfoilError as e:
        if e.field is None or e.field not in names or e.path is not None or e.option is not None:
            raise
        if as_keys:
            raise e.renamed(key=names[e.field], path=path) from None
        raise e.renamed(option=names[e.field]) from None


@contextlib.contextmanager
def collect_warnings() -> Iterator[list[str]]:
    """Collect toolkit warnings raised inside the block into a list of strings.

    Duplicates are kept once, in first-seen order. Foreign warnings (numpy, matplotlib...) are
    passed on unchanged once the block has ended.
    """
    out: list[str] = []
    foreign: list = []
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", AirfoilWarning)
            try:
                yield out
            finally:
                for w in list(caught):
                    if issubclass(w.category, AirfoilWarning):
                        msg = str(w.message)
                        if msg not in out:
                            out.append(msg)
                    else:
                        foreign.append(w)
    finally:
        for w in foreign:  # re-emitted outside the recording context, so they are not re-caught
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
