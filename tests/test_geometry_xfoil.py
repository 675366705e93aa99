"""Second method: XFOIL's own INTE command builds Franky / Franky-2 from the same parents."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from conftest import DATA, needs_xfoil
from airfoil_tool.geometry import read_airfoil

COORDS = DATA / "coordinates"


@needs_xfoil
@pytest.mark.parametrize("fid,ratio", [("franky", 0.26), ("franky-2", 0.60)])
def test_golden_arc_blend_matches_xfoil_inte(tmp_path, fid, ratio):
    shutil.copy(COORDS / "s1223.dat", tmp_path / "a.dat")
    shutil.copy(COORDS / "sd7037.dat", tmp_path / "b.dat")
    # XFOIL's fraction is the weight of airfoil "1" (the second one): 1 - ratio
    script = (f"PLOP\nG F\n\nINTE\nF\na.dat\nF\nb.dat\n{1 - ratio}\nx\nPCOP\nSAVE x.dat\n\nQUIT\n")
    subprocess.run(["xfoil"], input=script, text=True, cwd=tmp_path, capture_output=True, timeout=60)
    if not (tmp_path / "x.dat").exists():
        pytest.skip("xfoil did not write its INTE result")
    xf = read_airfoil(tmp_path / "x.dat")
    ours = read_airfoil(COORDS / f"{fid}.dat")
    assert xf.n_points == ours.n_points
    np.testing.assert_allclose(ours.coords, xf.coords, atol=2e-6)   # XFOIL writes ~7 digits
