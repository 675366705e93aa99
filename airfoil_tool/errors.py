"""The toolkit's error and warning types.

Every expected failure (bad file, bad option, missing program) is an :class:`AirfoilError`
whose ``str()`` is one line that names the file and line, or the option, and what is wrong.
The CLI prints it as ``airfoil: error: <message>`` and exits with status 2.

Warnings go through one channel: :func:`warn` raises an :class:`AirfoilWarning` through the
standard :mod:`warnings` machinery. The CLI prints them on stderr; commands with ``--json``
collect them with :func:`collect_warnings` and carry them in a ``warnings`` list.
"""

from __future__ import annotations

import contextlib
import warnings
from pathlib import Path
from typing import Iterator


class AirfoilError(Exception):
    """An expected failure with a one-line, user-facing message.

    Parameters
    ----------
    message: what is wrong, one line.
    path: the file concerned, if any (prefixed to the message).
    line: 1-based line number in that file, if known.
    option: the command-line option concerned, e.g. ``"--ratio"``.
    """

    def __init__(self, message: str, *, path: str | Path | None = None,
                 line: int | None = None, option: str | None = None):
        self.message = " ".join(str(message).split())  # force one line
        self.path = None if path is None else str(path)
        self.line = line
        self.option = option
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = ""
        if self.path is not None:
            where = self.path + (f":{self.line}" if self.line is not None else "")
        elif self.option is not None:
            where = f"option {self.option}"
        return f"{where}: {self.message}" if where else self.message


class InputError(AirfoilError):
    """A malformed input file or a bad option value."""


class SolverError(AirfoilError):
    """An external solver (XFOIL) is missing or failed as a whole."""


class AirfoilWarning(UserWarning):
    """A warning to show the user (clamping, dropped terms, flagged points...)."""


def warn(message: str) -> None:
    """Emit a toolkit warning through the one warning channel."""
    warnings.warn(" ".join(str(message).split()), AirfoilWarning, stacklevel=2)


@contextlib.contextmanager
def collect_warnings() -> Iterator[list[str]]:
    """Collect toolkit warnings raised inside the block into a list of strings.

    Duplicates are kept once, in first-seen order.
    """
    out: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", AirfoilWarning)
        try:
            yield out
        finally:
            for w in caught:
                if issubclass(w.category, AirfoilWarning):
                    msg = str(w.message)
                    if msg not in out:
                        out.append(msg)
                else:  # re-emit foreign warnings untouched
                    warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
