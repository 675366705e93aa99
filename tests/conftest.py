"""Shared test fixtures and the test tiers.

Tiers: the default ``pytest -q`` runs the fast tier (unit, golden, invariant and in-process CLI
tests); tests marked with a slower tier (:data:`SLOW_TIERS`: ``slow``, ``xfoil``, ...) are
deselected unless ``--all`` is given (or ``AIRFOIL_TEST_ALL=1``). ``pytest -q --all`` runs every
tier; it is the README's test command and what ``.ci/run`` runs.

Isolation: the parse cache (``AIRFOIL_CACHE``) and the polar store (``AIRFOIL_POLAR_STORE``) point
at a temporary folder of the test session, so no test reads or writes the user's folders; the
variables are set in ``os.environ`` so that subprocess runs of the CLI inherit them.

``shared_dir`` is the workplace's ``../shared`` reference folder beside the repository;
tests that need it skip cleanly when it is absent (a user's clone does not have it).
"""

from __future__ import annotations

import base64
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "data"
SHARED = REPO.parent / "shared"

#: markers of the tiers that the default run leaves out
SLOW_TIERS = ("slow", "xfoil", "dask", "slicer", "browser")

_SESSION_TMP = Path(tempfile.mkdtemp(prefix="airfoil-tests-"))
os.environ["AIRFOIL_CACHE"] = str(_SESSION_TMP / "cache")
os.environ["AIRFOIL_POLAR_STORE"] = str(_SESSION_TMP / "polar-store")


def pytest_addoption(parser):
    parser.addoption("--all", action="store_true", default=False,
                     help="run every test tier (slow, xfoil, ...), not only the fast one")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--all") or os.environ.get("AIRFOIL_TEST_ALL") == "1":
        return
    keep, drop = [], []
    for item in items:
        (drop if any(item.get_closest_marker(m) for m in SLOW_TIERS) else keep).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


def pytest_sessionfinish(session, exitstatus):
    shutil.rmtree(_SESSION_TMP, ignore_errors=True)


@pytest.fixture
def parse_cache(tmp_path, monkeypatch):
    """The polar parse cache switched on, with its default cap, in a fresh folder of this test's
    own (not made yet)."""
    cache = tmp_path / "cache"
    monkeypatch.setenv("AIRFOIL_CACHE", str(cache))
    monkeypatch.delenv("AIRFOIL_NO_CACHE", raising=False)
    monkeypatch.delenv("AIRFOIL_CACHE_MAX_MB", raising=False)
    return cache


@pytest.fixture
def shared_dir() -> Path:
    if not SHARED.is_dir():
        pytest.skip("../shared reference folder is absent")
    return SHARED


def xfoil_available() -> bool:
    """XFOIL and an X server to run it under (Xvfb or xvfb-run) are both installed."""
    return shutil.which("xfoil") is not None and bool(shutil.which("Xvfb") or shutil.which("xvfb-run"))


_skip_no_xfoil = pytest.mark.skipif(not xfoil_available(), reason="xfoil or Xvfb is not installed")


def needs_xfoil(f):
    """Mark a test as needing XFOIL: it joins the ``xfoil`` tier and skips when XFOIL is absent."""
    return pytest.mark.xfoil(_skip_no_xfoil(f))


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


#: a 1x1 PNG
PNG_1PX = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")


@pytest.fixture
def quick_figures(monkeypatch):
    """Replace the design's figure writers by ones that write a 1x1 PNG (a test of the write step's
    bookkeeping or of a command's checks, not of the drawings)."""
    def one(path, *a, **k):
        Path(path).write_bytes(PNG_1PX)
        return Path(path)

    monkeypatch.setattr("airfoil_tool.plots.geometry.plot_outlines", lambda foils, path, **k: one(path))
    monkeypatch.setattr("airfoil_tool.plots.scoring.plot_sweep", lambda r, path, **k: one(path))
    monkeypatch.setattr("airfoil_tool.plots.polars.plot_polars", lambda ps, re, path, **k: one(path))
    monkeypatch.setattr("airfoil_tool.plots.planform.plot_planform", lambda pf, path, **k: one(path))
    monkeypatch.setattr("airfoil_tool.plots.planform.render_mesh", lambda m, path, **k: one(path))
    monkeypatch.setattr("airfoil_tool.plots.sim.plot_runs", lambda runs, vehicle, path, **k: one(path))
