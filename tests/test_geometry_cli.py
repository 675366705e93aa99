"""End to end: `airfoil blend`, `airfoil info`, `airfoil plot` through the real CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from conftest import DATA, REPO, run_cli
from airfoil_tool.geometry import read_airfoil

COORDS = DATA / "coordinates"


def _one_line_error(r, *words):
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("airfoil") and "error" in lines[0], r.stderr
    for w in words:
        assert w in lines[0], lines[0]


def test_e2e_blend_rebuilds_franky_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / "franky.dat"
    r = run_cli("blend", COORDS / "s1223.dat", COORDS / "sd7037.dat", "--ratio", "0.26",
                "--name", "franky", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "franky: 26% S1223 + 74% SD7037 (arc)" in r.stdout and "9.87%" in r.stdout
    np.testing.assert_allclose(read_airfoil(out).coords, read_airfoil(COORDS / "franky.dat").coords,
                               atol=1e-9)
    before = out.read_bytes()
    r = run_cli("blend", "s1223", "sd7037", "--ratio", "0.5", "-o", out)
    _one_line_error(r, str(out), "--force")
    assert out.read_bytes() == before
    r = run_cli("blend", "s1223", "sd7037", "--ratio", "0.5", "-o", out, "--force",
                "--method", "camber-thickness", "--points", "121")
    assert r.returncode == 0, r.stderr
    f = read_airfoil(out)
    assert f.n_points == 121 and f.name == "50% S1223 + 50% SD7037 (camber-thickness)"
    assert list(tmp_path.iterdir()) == [out]          # no temporary files left behind


def test_robust_blend_bad_options_and_bad_files_leave_no_output(tmp_path):
    out = tmp_path / "x.dat"
    bad = tmp_path / "bad.dat"
    bad.write_text("bad\n1.0 0.0\n0.5 oops\n" + "\n".join(f"{i / 20} 0.01" for i in range(20)))
    cases = [
        (["s1223", "sd7037", "--ratio", "1.2", "-o", out], ["--ratio"]),
        (["s1223", "sd7037", "--ratio", "abc", "-o", out], ["ratio"]),
        (["s1223", "sd7037", "--ratio", "0.3", "--points", "4", "-o", out], ["--points"]),
        (["s1223", "sd7037", "--ratio", "0.3", "--method", "spline", "-o", out], ["--method"]),
        (["s1223", "sd7037", "--ratio", "0.3"], ["output"]),
        ([bad, "sd7037", "--ratio", "0.3", "-o", out], [f"{bad}:3"]),
        (["s1223", "nosuchfoil", "--ratio", "0.3", "-o", out], ["nosuchfoil", "sd7037"]),
    ]
    for args, words in cases:
        _one_line_error(run_cli("blend", *args), *words)
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.dat"]


def test_e2e_info_table_and_json():
    r = run_cli("info", "naca4412", "franky", str(COORDS / "franky-2.dat"))
    assert r.returncode == 0, r.stderr
    assert "t_max_%c" in r.stdout and "franky-2: 60% S1223 + 40% SD7037 (arc)" in r.stdout
    r = run_cli("info", "franky", "Franky-2", "--json")
    d = json.loads(r.stdout)
    f1, f2 = d["foils"]
    assert round(100 * f1["max_thickness"], 1) == 9.9 and round(100 * f1["max_camber"], 1) == 4.5
    assert round(100 * f2["max_thickness"], 1) == 10.8 and round(100 * f2["max_camber"], 1) == 6.4
    assert f1["points"] == 300 and d["warnings"] == []
    _one_line_error(run_cli("info", "frank"), "frank")


def test_e2e_plot_writes_png_and_svg_and_checks_the_extension(tmp_path):
    png, svg = tmp_path / "shapes.png", tmp_path / "shapes.svg"
    r = run_cli("plot", "s1223", "sd7037", "franky", "-o", png)
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    _one_line_error(run_cli("plot", "franky", "-o", png), "--force")
    r = run_cli("plot", "franky", "-o", svg, "--no-camber")
    assert r.returncode == 0 and b"<svg" in svg.read_bytes()[:2000]
    _one_line_error(run_cli("plot", "franky", "-o", tmp_path / "shapes.jpgx"), "--output")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shapes.png", "shapes.svg"]


def test_invariant_geometry_commands_import_no_numpy_at_startup():
    code = ("import sys, airfoil_tool.cli.geometry_cmds as g; "
            "print(any(m in sys.modules for m in ('numpy', 'scipy', 'matplotlib')))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.stdout.strip() == "False", r.stderr
