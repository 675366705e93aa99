"""Shared test fixtures.

``shared_dir`` is the workplace's ``../shared`` reference folder beside the repository;
tests that need it skip cleanly when it is absent (a user's clone does not have it).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"
SHARED = REPO.parent / "shared"


@pytest.fixture
def shared_dir() -> Path:
    if not SHARED.is_dir():
        pytest.skip("../shared reference folder is absent")
    return SHARED


def xfoil_available() -> bool:
    """XFOIL and an X server to run it under (Xvfb or xvfb-run) are both installed."""
    return shutil.which("xfoil") is not None and bool(shutil.which("Xvfb") or shutil.which("xvfb-run"))


needs_xfoil = pytest.mark.skipif(not xfoil_available(), reason="xfoil or Xvfb is not installed")


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 300, input: str | None = None):
    """Run the real CLI (``python -m airfoil_tool``) in a subprocess; return CompletedProcess."""
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", str(REPO))
    return subprocess.run([sys.executable, "-m", "airfoil_tool", *map(str, args)],
                          cwd=cwd or REPO, capture_output=True, text=True, timeout=timeout,
                          env=env, input=input)


@pytest.fixture
def cli():
    return run_cli
