"""The one foil-id rule used everywhere.

A foil id is matched case-insensitively, ignoring spaces, hyphens and underscores:
``"franky 2"``, ``"Franky-2"`` and ``"franky_2"`` are one foil, and ``"franky"`` never
matches it (exact match on the normalized key, never a prefix match).
"""

from __future__ import annotations

import re
from typing import Iterable

from airfoil_tool.errors import InputError

_DROP = re.compile(r"[\s\-_]+")


def foil_key(name: str) -> str:
    """Normalized comparison key of a foil name: lowercase, no spaces/hyphens/underscores."""
    return _DROP.sub("", str(name)).lower()


def resolve_foil(name: str, known: Iterable[str], *, option: str | None = None) -> str:
    """Return the entry of ``known`` that is the same foil as ``name``.

    Raises :class:`InputError` listing the known ids when there is no exact match.
    """
    known = list(known)
    key = foil_key(name)
    for k in known:
        if foil_key(k) == key:
            return k
    listing = ", ".join(sorted(known)) if known else "none"
    raise InputError(f"unknown foil '{name}'; known foils: {listing}", option=option)
