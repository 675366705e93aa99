"""Where the bundled data lives (``data/`` at the repository root, or ``$AIRFOIL_DATA``)."""

from __future__ import annotations

import os
from pathlib import Path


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
