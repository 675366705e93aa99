"""Wing measurement from a mesh (airfoil_tool.measure, airfoil_tool.meshcut, ``airfoil measure``).

Independent expectations: our own loft of a wing table with known chord, pitch and foil (the loft's
documented frame: span +Y, motion -X, up +Z, pitch nose-up), measured back through an STL file;
between stations the loft is ruled (each outline point moves linearly from one station to the
next), so the chord vector there is the linear interpolation of the stations' chord vectors; a
rotation about the span axis adds its angle to the pitch; rigid motions change nothing; the
NACA 4-digit thickness law gives the shape distance of two symmetric sections in closed form; the
flight wing's figures are those measured on the authors' CAD (chord ~103 mm at the root, 286 mm
at most, 241 mm at the tip; chord-line angle 8.8 deg at the root, 9.9-10.0 deg elsewhere).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import DATA, REPO
from airfoil_tool.errors import InputError

trimesh = pytest.importorskip("trimesh")

from airfoil_tool import measure as M  # noqa: E402
from airfoil_tool.loft import loft_table, write_mesh  # noqa: E402
from airfoil_tool.meshcut import MeshData, cut_section, section_loops  # noqa: E402

FLIGHT_WING = REPO.parent / "shared" / "hardware" / "feb_wing.stl"
R = np.array([0.40, 0.45, 0.50, 0.55, 0.60, 0.65])
CHORD = np.array([0.10, 0.19, 0.285, 0.27, 0.255, 0.24])
PITCH = np.array([20.0, 14.0, 11.5, 10.0, 9.0, 8.0])


def table(foil="sd7037", pitch=PITCH):
    return pd.DataFrame({"r_m": R, "chord_m": CHORD, "foil": [foil] * len(R), "pitch_deg": pitch})


def mesh_of(tab, **kw) -> MeshData:
    m = loft_table(tab, units="mm", **kw)
    return MeshData.from_arrays(m.vertices, m.faces, 1e-3)


def ruled(r_q):
    """Chord and pitch of the loft between stations: the chord vector c (cos t, -sin t) is linear in r."""
    th = np.radians(PITCH)
    vx, vz = np.interp(r_q, R, CHORD * np.cos(th)), np.interp(r_q, R, CHORD * np.sin(th))
    return np.hypot(vx, vz), np.degrees(np.arctan2(vz, vx))


def transformed(md: MeshData, rot: np.ndarray, shift=(0.0, 0.0, 0.0)) -> MeshData:
    faces = md.faces if np.linalg.det(rot) > 0 else md.faces[:, ::-1]
    return MeshData.from_arrays(md.vertices @ np.asarray(rot).T + np.asarray(shift), faces)


def quiet(fn, *a, **kw):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fn(*a, **kw)


# ---------------------------------------------------------------------------------------------
# round trips through our own loft
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("foil", ["sd7037", "s1223", "naca4412"])   # naca4412: a blunt TE (0.25 % of chord)
@pytest.mark.slow
def test_golden_round_trip_of_a_lofted_table_through_stl(foil, tmp_path):
    path = write_mesh(loft_table(table(foil), units="mm"), tmp_path / "wing.stl")
    m = M.measure_wing(path, r_m=R[1:-1])
    df = m.table()
    assert m.span_axis == "y" and m.span_detected and (m.motion, m.up, m.up_from) == ("-x", "+z", "camber")
    # asked: 0.5 mm and 0.1 deg; held far tighter (a TE corner taken for the TE midpoint is 0.07 deg)
    assert np.abs(df["chord_m"] - CHORD[1:-1]).max() < 0.05e-3
    assert np.abs(df["pitch_deg"] - PITCH[1:-1]).max() < 0.03
    assert list(df["foil"]) == [foil] * 4 and df["foil_distance"].max() < 0.002
    assert np.allclose(df["r_m"], R[1:-1])


@pytest.mark.slow
def test_golden_between_stations_the_loft_is_ruled():
    m = M.measure_wing(mesh_of(table("franky")), stations=13)
    df = m.table()
    chord, pitch = ruled(df["r_m"])
    assert np.abs(df["chord_m"] - chord).max() < 0.5e-3
    assert np.abs(df["pitch_deg"] - pitch).max() < 0.1
    # 1 % of the span inside each end face, evenly spaced
    assert df["r_m"][0] == pytest.approx(0.4025) and df["r_m"][-1] == pytest.approx(0.6475)


@pytest.mark.slow
def test_golden_round_trip_of_a_designed_planform():
    from airfoil_tool.planform import design_planform
    from airfoil_tool.polars.formats import load_polar_set

    tab = quiet(design_planform, load_polar_set(), 9.27).table
    inner = tab[1:-1]
    m = M.measure_wing(mesh_of(tab), r_m=inner["r_m"])
    df = m.table()
    assert np.abs(df["chord_m"] - inner["chord_m"]).max() < 0.5e-3
    assert np.abs(df["pitch_deg"] - inner["pitch_deg"]).max() < 0.1
    assert list(df["foil"]) == list(inner["foil"])


@pytest.mark.slow
def test_golden_round_trip_of_the_measured_table_through_simulate_reader(tmp_path):
    from airfoil_tool.wingtable import read_wing_table

    m = M.measure_wing(mesh_of(table()), r_m=R[1:-1])
    path = M.write_measured_table(m, tmp_path / "w.csv", alpha_from_pitch=True, command="airfoil measure w.stl")
    text = path.read_text()
    assert text.startswith("# Wing measured from the mesh (in memory): 4 sections cut normal to its y axis")
    assert "# Made by: airfoil measure w.stl" in text
    back = read_wing_table(path)
    assert np.allclose(back["pitch_deg"], PITCH[1:-1], atol=0.1)
    assert np.allclose(back["alpha_deg"], back["pitch_deg"]) and list(back["foil"]) == ["sd7037"] * 4
    with pytest.raises(InputError, match="exists"):
        M.write_measured_table(m, path)


# ---------------------------------------------------------------------------------------------
# frame: invariance and the sign conventions
# ---------------------------------------------------------------------------------------------

ROTATIONS = {   # proper rotations that map mesh axes onto mesh axes
    "x+90": [[1, 0, 0], [0, 0, -1], [0, 1, 0]],
    "y+90": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
    "z+90": [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
    "z180": [[-1, 0, 0], [0, -1, 0], [0, 0, 1]],
    "x180": [[1, 0, 0], [0, -1, 0], [0, 0, -1]],
    "cycle": [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
}


@pytest.fixture(scope="module")
def base():
    md = mesh_of(table("franky"))
    return md, M.measure_wing(md, stations=5).table()


@pytest.mark.parametrize("name", [n if n in ("x+90", "z180") else pytest.param(n, marks=pytest.mark.slow)
                                  for n in sorted(ROTATIONS)])
def test_invariant_a_rotated_and_translated_copy_measures_the_same(base, name):
    md, ref = base
    rot = np.array(ROTATIONS[name], dtype=float)
    span_dir = rot @ np.array([0.0, 1.0, 0.0])
    shift = 0.003 * (np.ones(3) - np.abs(span_dir))          # off the span axis: no change of r
    df = M.measure_wing(transformed(md, rot, shift), stations=5).table()
    assert np.allclose(df["r_m"], ref["r_m"], atol=1e-12)
    assert np.allclose(df["chord_m"], ref["chord_m"], atol=1e-9)
    assert np.allclose(df["pitch_deg"], ref["pitch_deg"], atol=1e-7)
    assert list(df["foil"]) == list(ref["foil"])


@pytest.mark.slow
def test_invariant_a_shift_along_the_span_is_taken_back_by_r_offset(base):
    md, ref = base
    df = M.measure_wing(transformed(md, np.eye(3), (0.0, -0.25, 0.0)), stations=5, r_offset_m=0.25).table()
    assert np.allclose(df["r_m"], ref["r_m"], atol=1e-12) and np.allclose(df["pitch_deg"], ref["pitch_deg"])


@pytest.mark.slow
def test_invariant_a_mirror_image_measures_the_same_and_spins_the_other_way(base):
    md, ref = base
    m = M.measure_wing(transformed(md, np.diag([-1.0, 1.0, 1.0])), stations=5)
    assert (m.motion, m.up, m.spin_sense) == ("+x", "+z", "cw")
    assert np.allclose(m.table()["pitch_deg"], ref["pitch_deg"], atol=1e-7)
    assert M.measure_wing(md, stations=2).spin_sense == "ccw"


@pytest.mark.slow
def test_golden_a_rotation_about_the_span_axis_adds_to_the_pitch(base):
    md, ref = base
    a = math.radians(3.0)   # about +Y: x' = x cos a + z sin a, z' = -x sin a + z cos a (LE at -x goes up)
    rot = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    df = M.measure_wing(transformed(md, rot), stations=5).table()
    assert np.allclose(df["pitch_deg"] - ref["pitch_deg"], 3.0, atol=1e-6)
    assert np.allclose(df["chord_m"], ref["chord_m"], atol=1e-9)


@pytest.mark.slow
def test_golden_a_symmetric_section_takes_up_from_the_right_hand_rule():
    from airfoil_tool.geometry import naca4

    coords = np.asarray(naca4("0012", closed_te=True).coords)
    md = mesh_of(table("n0012"), foil_coords=lambda _: coords)
    with pytest.warns(UserWarning, match="far from every bundled foil"):
        m = M.measure_wing(md, r_m=R[1:-1])
    assert (m.up, m.up_from, m.spin_sense) == ("+z", "right-hand rule", "ccw")
    assert np.abs(m.table()["pitch_deg"] - PITCH[1:-1]).max() < 0.1
    assert all(abs(s.camber) < 1e-3 and s.t_c == pytest.approx(0.12, abs=0.002) for s in m.stations)


@pytest.mark.slow
def test_golden_span_axis_is_not_the_longest_extent():
    # chords up to 285 mm against a span of 250 mm: the chord is the longest extent
    md = mesh_of(table())
    ext = np.ptp(md.vertices, axis=0)
    assert np.argmax(ext) == 0
    m = M.measure_wing(md, stations=3)
    assert m.span_axis == "y" and m.axis_scores["y"][1] < m.axis_scores["x"][1]


@pytest.mark.slow
def test_golden_given_span_axis_and_the_pitch_sign_of_a_negative_pitch():
    m = M.measure_wing(mesh_of(table(pitch=-PITCH / 4)), span_axis="Y", r_m=R[1:-1])
    assert not m.span_detected and np.abs(m.table()["pitch_deg"] + PITCH[1:-1] / 4).max() < 0.1


# ---------------------------------------------------------------------------------------------
# pieces: the cut, the shape distance
# ---------------------------------------------------------------------------------------------

def test_golden_cut_of_a_box_is_its_rectangle():
    box = trimesh.creation.box((0.3, 0.02, 0.25))
    md = MeshData.from_arrays(box.vertices, box.faces)
    (loop,) = section_loops(md, 2, 0.01)
    assert np.allclose(np.ptp(loop, axis=0), [0.3, 0.02, 0.0])
    from airfoil_tool.loft import polygon_area

    assert abs(polygon_area(loop[:, :2])) == pytest.approx(0.3 * 0.02)
    # a vertex on the plane counts as above it: the plane of the top face cuts the side walls at
    # their top edges, the plane of the bottom face leaves the whole box above (no section)
    (top,) = section_loops(md, 2, 0.125)
    assert np.allclose(top[:, 2], 0.125) and abs(polygon_area(top[:, :2])) == pytest.approx(0.3 * 0.02)
    assert not section_loops(md, 2, -0.125) and not section_loops(md, 2, 0.2)


def test_golden_cut_counts_bodies_and_holes():
    outer = trimesh.creation.box((0.2, 0.2, 0.1))
    inner = trimesh.creation.box((0.05, 0.05, 0.1))      # inside the outer box: a hole in the section
    far = trimesh.creation.box((0.05, 0.05, 0.1))
    far.apply_translation((0.5, 0.0, 0.0))
    mesh = trimesh.util.concatenate([outer, inner, far])
    cut = cut_section(MeshData.from_arrays(mesh.vertices, mesh.faces), 2, 0.0)
    assert (cut.bodies, cut.holes) == (2, 1) and np.ptp(cut.outer[:, 0]) == pytest.approx(0.2)


def test_golden_shape_distance_of_two_naca_thicknesses():
    from airfoil_tool.geometry import naca4

    # y_t = 5 t g(x): upper and lower differ by 5 (0.12 - 0.10) g(x) each -> d = 0.1 rms(g)
    x = M.FOIL_X
    g = 0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4
    want = 0.1 * math.sqrt(np.mean(g**2))
    got = M.shape_distance(naca4("0012", 301, closed_te=True), naca4("0010", 301, closed_te=True))
    assert got == pytest.approx(want, rel=2e-3)
    assert M.shape_distance(naca4("2412"), naca4("2412")) < 1e-12


def test_golden_nearest_foil_of_each_bundled_foil_is_itself():
    from airfoil_tool.geometry import bundled_foils, load_foil

    for fid in bundled_foils():
        assert M.nearest_foil(load_foil(fid)) == (fid, pytest.approx(0.0, abs=1e-9))


def test_golden_signed_camber_of_a_foil_upside_down():
    from airfoil_tool.geometry import Airfoil, naca4

    f = naca4("4412", 201, closed_te=True)
    flipped = Airfoil("down", np.asarray(f.coords)[::-1] * [1.0, -1.0])
    assert M.signed_camber(f)[0] == pytest.approx(0.04, abs=2e-4)
    assert M.signed_camber(flipped)[0] == pytest.approx(-0.04, abs=2e-4)


# ---------------------------------------------------------------------------------------------
# refusals and warnings
# ---------------------------------------------------------------------------------------------

@pytest.mark.parametrize("shape", ["cube", "sphere", "plate", "rod"])
def test_robust_a_mesh_that_is_not_a_wing_is_refused_in_one_line(shape):
    mk = {"cube": lambda: trimesh.creation.box((100, 100, 100)),
          "sphere": lambda: trimesh.creation.icosphere(3, 50.0),
          "plate": lambda: trimesh.creation.box((300, 20, 250)),
          "rod": lambda: trimesh.creation.cylinder(20.0, 300.0)}[shape]()
    with pytest.raises(InputError, match=r"^mesh: not a wing: along no axis") as e:
        M.measure_wing(MeshData.from_arrays(mk.vertices, mk.faces, 1e-3))
    assert "\n" not in str(e.value)


@pytest.mark.slow
def test_robust_bad_arguments_name_their_field():
    md = mesh_of(table())
    for kw, fld in [({"stations": 0}, "stations"), ({"stations": -3}, "stations"), ({"stations": 2.5}, "stations"),
                    ({"span_axis": "w"}, "span_axis"), ({"units": "inch"}, "units"),
                    ({"r_offset_m": float("nan")}, "r_offset_m"), ({"r_m": [0.3]}, "r_m"), ({"r_m": []}, "r_m")]:
        with pytest.raises(InputError) as e:
            M.measure_wing(md if "units" not in kw else "wing.stl", **kw)
        assert e.value.field == fld, (kw, e.value)
    for wrong in ("x", "z"):   # across the chord: thin strips; across the thickness: the planform
        with pytest.raises(InputError, match=f"sections across {wrong} are not airfoils .* the span runs along y") as e:
            M.measure_wing(md, span_axis=wrong)
        assert e.value.field == "span_axis"
    cube = trimesh.creation.box((100, 100, 100))
    with pytest.raises(InputError, match="^mesh: not a wing along x: most sections"):
        M.measure_wing(MeshData.from_arrays(cube.vertices, cube.faces, 1e-3), span_axis="x")


@pytest.mark.slow
def test_robust_a_station_through_two_bodies_is_measured_and_warned():
    wing = loft_table(table(), units="mm")
    hub = trimesh.creation.box((20.0, 30.0, 20.0))
    hub.apply_translation((300.0, 416.0, 0.0))                # beside the root, not touching it
    both = trimesh.util.concatenate([trimesh.Trimesh(wing.vertices, wing.faces, process=False), hub])
    with pytest.warns(UserWarning, match=r"r = 0\.4025 m: 2 separate bodies"):
        m = M.measure_wing(MeshData.from_arrays(both.vertices, both.faces, 1e-3), stations=8)
    flagged = [s for s in m.stations if not s.airfoil_like]
    assert [round(s.r_m, 4) for s in flagged] == [0.4025] and len(m.warnings) == 1
    assert m.span_axis == "y"


def test_robust_mesh_files_that_are_not_meshes(tmp_path):
    cases = {"text.stl": b"hello\nthis is not a mesh\n", "empty.stl": b"\0" * 84, "nothing.stl": b"",
             "solid.stl": b"solid x\nendsolid x\n", "points.obj": b"v 0 0 0\nv 1 0 0\n", "bad.ply": b"garbage"}
    want = {"text.stl": "not a mesh", "empty.stl": "empty", "nothing.stl": "empty", "solid.stl": "empty",
            "points.obj": "empty", "bad.ply": "not a mesh"}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(InputError, match=want[name]) as e:
            M.measure_wing(tmp_path / name)
        assert e.value.path and e.value.path.endswith(name)
    for name, msg in [("missing.stl", "no such file"), ("wing.csv", "must end in")]:
        with pytest.raises(InputError, match=msg):
            M.measure_wing(tmp_path / name)


@pytest.mark.slow
def test_robust_an_open_mesh_is_warned():
    md = mesh_of(table())
    keep = np.ones(len(md.faces), dtype=bool)
    keep[[0, 1]] = False   # two side-wall triangles between the first two stations
    with pytest.warns(UserWarning) as rec:
        m = M.measure_wing(MeshData.from_arrays(md.vertices, md.faces[keep]), r_m=[0.425, *R[2:-1]])
    said = [str(w.message) for w in rec]
    assert said[0].startswith("the mesh is not closed (6 edges") and said[1] == "r = 0.425 m: no closed section"
    assert np.abs(m.table()["pitch_deg"] - PITCH[2:-1]).max() < 0.1 and len(m.stations) == 3


# ---------------------------------------------------------------------------------------------
# the command
# ---------------------------------------------------------------------------------------------

@pytest.fixture
def cli(monkeypatch):
    """``airfoil`` with the measure command, through the console script's entry point."""
    import typer

    import airfoil_tool.cli as C
    from airfoil_tool.cli import measure_cmds
    from airfoil_tool.cli.common import Command
    from inproc import invoke

    app = typer.Typer(name="airfoil", add_completion=False, pretty_exceptions_enable=False, rich_markup_mode=None)
    app.callback()(lambda: None)
    measure_cmds.register(app)
    for info in app.registered_commands:
        info.cls = Command
    monkeypatch.setattr(C, "app", app)
    return invoke


@pytest.mark.slow
def test_e2e_measure_prints_the_table_and_writes_the_wing_table(cli, tmp_path):
    write_mesh(loft_table(table(), units="mm"), tmp_path / "wing.stl")
    r = cli("measure", "wing.stl", "--at", "0.45:0.60:0.05", "--alpha-from-pitch", "-o", "w.csv", cwd=tmp_path)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].startswith("wing.stl: span along y (found from the sections), motion -x, up +z")
    head = lines[1].split()
    rows = [ln.split() for ln in lines[3:7]]
    assert head[:3] == ["r_m", "chord_mm", "pitch_deg"]
    assert [float(c[1]) for c in rows] == pytest.approx(1000 * CHORD[1:-1], abs=0.5)
    assert [float(c[2]) for c in rows] == pytest.approx(PITCH[1:-1], abs=0.1)
    assert lines[-1] == "wrote w.csv"
    text = (tmp_path / "w.csv").read_text()
    assert "# Made by: airfoil measure wing.stl --at 0.45,0.5,0.55,0.6 --alpha-from-pitch -o w.csv" in text
    assert str(tmp_path) not in text
    r = cli("measure", "wing.stl", "-o", "w.csv", cwd=tmp_path)
    assert r.returncode == 2 and "exists; use --force" in r.stderr


@pytest.mark.slow
def test_e2e_measure_json_validates_against_its_schema(cli, tmp_path):
    write_mesh(loft_table(table(), units="mm"), tmp_path / "wing.stl")
    r = cli("measure", "wing.stl", "--stations", "3", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["source"] == "wing.stl" and len(doc["stations"]) == 3 and doc["span_axis"] == "y"
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((REPO / "docs" / "schemas" / "measure.schema.json").read_text())
    jsonschema.validators.validator_for(schema)(schema).validate(doc)


@pytest.mark.slow
def test_robust_measure_errors_name_the_option(cli, tmp_path):
    write_mesh(loft_table(table(), units="mm"), tmp_path / "wing.stl")
    for args, flag in [(["--stations", "-3"], "--stations"), (["--units", "inch"], "--units"),
                       (["--span-axis", "w"], "--span-axis"), (["--at", "0.1"], "--at"), (["--at", "x"], "--at")]:
        r = cli("measure", "wing.stl", *args, cwd=tmp_path)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert lines[0].startswith(f"airfoil: error: option {flag}: "), lines[0]


def test_robust_measure_bad_input_corpus_cases(cli, tmp_path):
    """The corpus cases of the measure command (tests/bad_inputs/cases.toml), through this app until
    the command is registered on the real one (then test_bad_inputs runs them)."""
    import shutil

    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover
        import tomli as tomllib
    bad = Path(__file__).resolve().parent / "bad_inputs"
    cases = [c for c in tomllib.loads((bad / "cases.toml").read_text())["case"] if c["args"][0] == "measure"]
    assert len(cases) >= 7
    for i, case in enumerate(cases):
        d = tmp_path / str(i)
        d.mkdir()
        shutil.copy(bad / "existing.txt", d / "existing.txt")
        args = [a.replace("{bad}", str(bad)).replace("{coord}", str(DATA / "coordinates")) for a in case["args"]]
        r = cli(*args, cwd=d)
        err = [ln for ln in r.stderr.splitlines() if ln.strip() and "warning:" not in ln]
        assert r.returncode == 2 and len(err) == 1 and case["expect"] in err[0], (case["name"], r.stderr)
        assert err[0].startswith("airfoil: error: ") and sorted(p.name for p in d.iterdir()) == ["existing.txt"]


# ---------------------------------------------------------------------------------------------
# the flight wing
# ---------------------------------------------------------------------------------------------

needs_flight_wing = pytest.mark.skipif(not FLIGHT_WING.is_file(), reason="the flight-wing mesh is absent")


@pytest.fixture(scope="module")
def flight():
    return M.measure_wing(FLIGHT_WING, r_offset_m=0.25, stations=26)


@needs_flight_wing
def test_golden_flight_wing_is_the_built_wing(flight):
    m = flight
    df = m.table()
    assert (m.span_axis, m.span_detected, m.motion, m.up, m.up_from) == ("z", True, "+y", "+x", "camber")
    assert (m.r_root_m, m.r_tip_m) == (pytest.approx(0.40), pytest.approx(0.65)) and not m.warnings
    c_mm, p = 1000 * df["chord_m"], df["pitch_deg"]
    assert 102 < c_mm[0] < 106 and c_mm.max() == pytest.approx(286, abs=1) and c_mm[-1] == pytest.approx(241, abs=1)
    assert p[0] == pytest.approx(8.8, abs=0.15)
    outer = p[df["r_m"] > 0.44]
    assert ((outer >= 9.85) & (outer <= 10.1)).all()
    assert df["foil"][0] == "sd7037" and (df["foil"][df["r_m"] > 0.43] == "franky").all()
    assert df["foil_distance"].max() < 0.005


@needs_flight_wing
def test_golden_shipped_hardware_wing_is_the_measurement_of_the_flight_wing(flight):
    from airfoil_tool.wingtable import read_wing_table

    shipped = read_wing_table(DATA / "designs" / "hardware-wing.csv")
    df = flight.table()
    assert list(shipped["foil"]) == list(df["foil"])
    for col, tol in [("r_m", 1e-6), ("chord_m", 1e-6), ("pitch_deg", 1e-4), ("t_c", 1e-5), ("camber", 1e-5)]:
        assert np.abs(shipped[col].to_numpy() - df[col]).max() <= tol, col
    assert np.allclose(shipped["alpha_deg"], shipped["pitch_deg"])


def test_e2e_shipped_hardware_wing_flies_in_the_simulator():
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import build_wing_model
    from airfoil_tool.trim import trim
    from airfoil_tool.wingtable import read_wing_table

    wing = read_wing_table(DATA / "designs" / "hardware-wing.csv")
    veh = load_vehicle("config-2")
    ps = load_polar_set()
    for aero in ("bemt", "paper"):
        t = quiet(trim, veh, build_wing_model(veh, wing, ps, aero))
        assert t.ok and t.wing_lift_N > 0.5
