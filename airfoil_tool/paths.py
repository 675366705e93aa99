"""Where the toolkit's folders live.

* bundled data: ``data/`` at the repository root, or ``$AIRFOIL_DATA``;
* the parse cache (a cache: safe to delete at any time): ``$AIRFOIL_CACHE``, else
  ``$XDG_CACHE_HOME/airfoil``, else ``~/.cache/airfoil``; off when ``$AIRFOIL_NO_CACHE`` is set,
  capped at ``$AIRFOIL_CACHE_MAX_MB`` MiB (:mod:`airfoil_tool.polars.parse_cache`);
* the polar store (data: computed polars kept by identity, never trimmed automatically):
  ``$AIRFOIL_POLAR_STORE``, else ``$XDG_DATA_HOME/airfoil/polars``, else
  ``~/.local/share/airfoil/polars``.
"""

from __future__ import annotations

import os
from pathlib import Path

#: set (to anything but "") turns the parse cache off (``airfoil --no-cache`` sets it)
NO_CACHE_ENV = "AIRFOIL_NO_CACHE"
#: the cap of the parse cache folder [MiB]
CACHE_MAX_MB_ENV = "AIRFOIL_CACHE_MAX_MB"


def data_dir() -> Path:
    """The bundled data folder: ``$AIRFOIL_DATA`` if set, else ``<repo>/data``."""
    env = os.environ.get("AIRFOIL_DATA")
    if env:
        return Path(env)
    return Path(__file__).resolve().parent.parent / "data"


def coordinates_dir() -> Path:
    return data_dir() / "coordinates"


def polars_dir() -> Path:
    return data_dir() / "polars"


def designs_dir() -> Path:
    return data_dir() / "designs"


def vehicles_dir() -> Path:
    return data_dir() / "vehicles"


def cache_dir() -> Path:
    """The parse cache folder: ``$AIRFOIL_CACHE``, ``$XDG_CACHE_HOME/airfoil`` or ``~/.cache/airfoil``."""
    env = os.environ.get("AIRFOIL_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "airfoil"


def polar_store_dir() -> Path:
    """The default polar store: ``$AIRFOIL_POLAR_STORE``, ``$XDG_DATA_HOME/airfoil/polars``
    or ``~/.local/share/airfoil/polars``."""
    env = os.environ.get("AIRFOIL_POLAR_STORE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_DATA_HOME") or os.path.join(os.path.expanduser("~"), ".local", "share")
    return Path(base) / "airfoil" / "polars"
