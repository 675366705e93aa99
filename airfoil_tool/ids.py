"""The one foil-id rule used everywhere.

A foil id is matched case-insensitively, ignoring spaces, hyphens and underscores:
``"franky 2"``, ``"Franky-2"`` and ``"franky_2"`` are one foil, and ``"franky"`` never
matches it (exact match on the normalized key, never a prefix match, never a partial name:
``"naca4412-modified"`` is not ``naca4412``).
"""

from __future__ import annotations

import re
from typing import Iterable

from airfoil_tool.errors import InputError

_DROP = re.compile(r"[\s\-_]+")


def check_id(name: str, field: str = "foils") -> str:
    """``name`` when it can be a foil id: one plain name that may name a file or folder (no path
    separator, not hidden, not ``.`` or ``..``, no surrounding spaces), so a name from any file or
    option never becomes a path; else an InputError naming ``field``."""
    fid = str(name)
    if (not fid.strip() or fid.startswith(".") or any(c in fid for c in "/\\\0")
            or fid != fid.strip()):
        raise InputError(f"foil id '{fid}' is not a plain name (no '/', no leading '.')", field=field)
    return fid


def foil_key(name: str) -> str:
    """Normalized comparison key of a foil name: lowercase, no spaces/hyphens/underscores."""
    return _DROP.sub("", str(name)).lower()


def resolve_foil(name: str, known: Iterable[str], *, field: str | None = None,
                 option: str | None = None) -> str:
    """Return the entry of ``known`` that is the same foil as ``name`` (equal :func:`foil_key`).

    Raises :class:`InputError` listing the known ids when there is no exact match; the error
    names ``field`` (the caller's parameter that held ``name``). ``option`` is accepted for
    callers that still locate the error at a command-line option themselves.
    """
    known = list(known)
    key = foil_key(name)
    for k in known:
        if foil_key(k) == key:
            return k
    listing = ", ".join(sorted(known)) if known else "none"
    raise InputError(f"unknown foil '{name}'; known foils: {listing}", field=field, option=option)
