"""Wing loft (airfoil_tool.loft): closed, consistently wound meshes with outward flat caps."""

from __future__ import annotations

import re

import numpy as np
import pytest

from conftest import DATA
from airfoil_tool.errors import InputError
from airfoil_tool.geometry import read_airfoil
from airfoil_tool.loft import (default_foil_coords, loft_sections, polygon_area, section_outline,
                               stl_bytes, triangulate_polygon, write_mesh)

trimesh = pytest.importorskip("trimesh")

R = np.array([0.40, 0.45, 0.50, 0.55, 0.60, 0.65])
C = np.interp(R, [0.40, 0.45, 0.50, 0.65], [0.10, 0.19, 0.285, 0.24])


def naca4(code: str, n: int = 201, closed=True) -> np.ndarray:
    """NACA 4-digit outline from the textbook equations (Selig order)."""
    m, p, t = int(code[0]) / 100, int(code[1]) / 10, int(code[2:]) / 100
    x = 0.5 * (1 - np.cos(np.linspace(0, np.pi, n)))
    a4 = 0.1036 if closed else 0.1015
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - a4 * x**4)
    if m == 0:
        yc = dyc = 0 * x
    else:
        yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p)**2 * (1 - 2 * p + 2 * p * x - x**2))
        dyc = np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p)**2 * (p - x))
    th = np.arctan(dyc)
    up = np.column_stack([x - yt * np.sin(th), yc + yt * np.cos(th)])
    lo = np.column_stack([x + yt * np.sin(th), yc - yt * np.cos(th)])
    return np.concatenate([up[::-1], lo[1:]])


FOILS = {"n0012": naca4("0012"), "n4412": naca4("4412"), "n9415": naca4("9415"),
         "n4415open": naca4("4415", closed=False)}


def coords(name):
    return FOILS[name]


def unit_area(name):
    return abs(polygon_area(FOILS[name]))  # dense independent outline


def expected_volume(r, c, foils):
    """Integral of section area along the span: A(r) = a(r) c(r)^2, a linear between stations."""
    vol = 0.0
    for i in range(len(r) - 1):
        t = np.linspace(0, 1, 201)
        cc = c[i] + t * (c[i + 1] - c[i])
        a = (1 - t) * unit_area(foils[i]) + t * unit_area(foils[i + 1])
        vol += np.trapezoid(a * cc**2, t) * (r[i + 1] - r[i])
    return vol


def check_closed(mesh, n_caps=2):
    tm = mesh.to_trimesh()
    assert tm.is_watertight
    assert tm.is_winding_consistent
    assert tm.volume > 0
    # no folded cap triangle: every cap face normal (trimesh's own) is the outward cap normal
    for fi, want in mesh.cap_faces:
        cos = tm.face_normals[fi] @ want
        assert np.all(cos > 1 - 1e-9), f"{np.sum(cos <= 1 - 1e-9)} folded cap triangles"
    assert mesh.folded_cap_faces() == 0
    assert len(mesh.cap_faces) == n_caps
    return tm


@pytest.mark.parametrize("units,scale", [("mm", 1000.0), ("m", 1.0)])
def test_golden_plain_wing_volume_and_extents(units, scale):
    foils = ["n4412"] * 6
    mesh = loft_sections(R, C, np.zeros(6), foils, foil_coords=coords, units=units)
    tm = check_closed(mesh)
    assert tm.volume == pytest.approx(expected_volume(R, C, foils) * scale**3, rel=0.02)
    ext = tm.extents
    assert ext[1] == pytest.approx((R[-1] - R[0]) * scale, rel=1e-12)   # span
    assert ext[0] == pytest.approx(C.max() * scale, rel=1e-6)           # chord (quarter chords aligned)
    assert tm.bounds[0][0] == pytest.approx(-0.25 * C.max() * scale, rel=1e-6)  # LE towards -X


def test_golden_twisted_wing_keeps_volume_and_the_le_goes_up():
    foils = ["n4412"] * 6
    pitch = np.linspace(35, 15, 6)
    mesh = loft_sections(R, C, pitch, foils, foil_coords=coords)
    tm = check_closed(mesh)
    assert tm.volume == pytest.approx(expected_volume(R, C, foils) * 1e9, rel=0.02)
    # root section: LE vertex at x = -c/4 cos(pitch), z = +c/4 sin(pitch)
    le = mesh.vertices[60]  # ring index m - 1 (61 points per side) is the LE
    assert le[0] == pytest.approx(-0.25 * 100 * np.cos(np.radians(35)), abs=1e-6)
    assert le[2] == pytest.approx(0.25 * 100 * np.sin(np.radians(35)), abs=1e-6)


def test_golden_foil_change_is_blended_not_jumped():
    foils = ["n0012", "n9415", "n9415", "n4412", "n4412", "n4412"]
    mesh = loft_sections(R, C, np.linspace(20, 10, 6), foils, foil_coords=coords, blend_sections=8)
    tm = check_closed(mesh)
    assert mesh.info["sections"] == 6 + 2 * 8
    assert tm.volume == pytest.approx(expected_volume(R, C, foils) * 1e9, rel=0.02)
    # the foil change is bridged by intermediate sections strictly between the two stations
    ys = np.unique(np.round(mesh.vertices[:, 1], 6))
    assert np.sum((ys > 400) & (ys < 450)) == 8


@pytest.mark.parametrize("height,tip_pitch", [(0.08, 5.0), (0.08, 0.0), (0.01, 5.0)])
def test_golden_wing_with_winglet_stays_inside_r_tip(height, tip_pitch):
    foils = ["n4412"] * 6
    pitch = np.full(6, tip_pitch)
    mesh = loft_sections(R, C, pitch, foils, foil_coords=coords, winglet_m=height)
    tm = check_closed(mesh)
    w = mesh.info["winglet"]
    # the span ends at r_tip: the bend starts inboard by its own radius plus the lower surface
    assert tm.bounds[0][1] == pytest.approx(400.0)
    assert tm.bounds[1][1] == pytest.approx(650.0, abs=1e-6)
    yb = w["bend_start_m"]
    assert R[-2] < yb < R[-1]
    # volume: the straight wing cut at yb (chord interpolated there) + the bend by Pappus (area x
    # angle x radius of the section centroid about the bend axis) + the straight winglet part
    keep = R < yb
    Rc = np.append(R[keep], yb)
    Cc = np.append(C[keep], np.interp(yb, R, C))
    a_base = unit_area("n4412") * Cc[-1] ** 2
    xy = FOILS["n4412"]
    nx = np.roll(xy, -1, axis=0)
    cr = xy[:, 0] * nx[:, 1] - nx[:, 0] * xy[:, 1]
    cz = np.sum((xy[:, 1] + nx[:, 1]) * cr) / (6 * polygon_area(xy))
    zbar = cz * Cc[-1]
    rb, ang = w["bend_radius_m"], np.radians(w["bend_angle_deg"])
    straight = w["path_m"] - rb * ang
    exp = expected_volume(Rc, Cc, ["n4412"] * len(Rc)) + a_base * (ang * (rb - zbar) + straight)
    assert tm.volume == pytest.approx(exp * 1e9, rel=0.02)
    if tip_pitch == 0 and rb < height:  # full upright winglet: the top cap is the plane z = height
        assert tm.bounds[1][2] == pytest.approx(height * 1000, rel=1e-9)
        assert tm.extents[0] == pytest.approx(C.max() * 1000, rel=1e-9)


def test_robust_a_winglet_taller_than_the_span_allows_names_the_height():
    with pytest.raises(InputError) as e:
        loft_sections(R, C, np.zeros(6), ["n4412"] * 6, foil_coords=coords, winglet_m=2.0)
    assert e.value.field == "winglet_m" and "span" in str(e.value)


def test_golden_blunt_te_closed_by_a_strip_and_mixed_te():
    mesh = loft_sections(R, C, np.zeros(6), ["n4415open"] * 6, foil_coords=coords)
    check_closed(mesh)
    assert not mesh.info["sharp_te"]
    mesh = loft_sections(R, C, np.zeros(6), ["n4415open"] * 3 + ["n4412"] * 3, foil_coords=coords)
    check_closed(mesh)


def test_golden_rotor_places_b_copies_around_the_hub():
    mesh = loft_sections(R, C, np.full(6, 10.0), ["n4412"] * 6, foil_coords=coords, rotor=True, n_wings=4)
    tm = check_closed(mesh, n_caps=8)
    assert len(tm.split(only_watertight=True)) == 4
    single = loft_sections(R, C, np.full(6, 10.0), ["n4412"] * 6, foil_coords=coords)
    assert tm.volume == pytest.approx(4 * single.volume(), rel=1e-9)
    assert tm.extents[0] == pytest.approx(tm.extents[1], rel=1e-6)


def test_invariant_ear_clipping_covers_the_polygon_without_folds():
    rng = np.random.default_rng(3)
    for n in (5, 17, 60):
        ang = np.sort(rng.uniform(0, 2 * np.pi, n))
        rad = rng.uniform(0.3, 1.0, n)
        P = np.column_stack([rad * np.cos(ang), rad * np.sin(ang)])  # star-shaped, simple
        for poly in (P, P[::-1]):
            tri = triangulate_polygon(poly)
            assert tri.shape == (n - 2, 3)
            a = [polygon_area(poly[t]) for t in tri]
            sign = np.sign(polygon_area(poly))
            assert np.all(np.sign(a) == sign)
            assert sum(a) == pytest.approx(polygon_area(poly), rel=1e-12)


def test_invariant_centroid_fan_would_fold_on_a_cambered_section():
    # the reason for ear clipping: on a strongly cambered section, the centroid fan folds
    ring = section_outline(FOILS["n9415"], 41)[:-1]
    cen = ring.mean(axis=0)
    fan = [polygon_area(np.array([cen, ring[k], ring[(k + 1) % len(ring)]])) for k in range(len(ring))]
    assert min(fan) < 0 < max(fan)
    tri = triangulate_polygon(ring)
    assert all(polygon_area(ring[t]) > 0 for t in tri)


def test_e2e_stl_header_states_units_and_file_round_trips(tmp_path):
    mesh = loft_sections(R, C, np.zeros(6), ["n4412"] * 6, foil_coords=coords)
    data = stl_bytes(mesh)
    assert b"units: mm" in data[:80]
    p = write_mesh(mesh, tmp_path / "w.stl")
    tm = trimesh.load(p)
    assert tm.is_watertight and tm.volume == pytest.approx(mesh.volume(), rel=1e-5)
    with pytest.raises(InputError, match="exists"):
        write_mesh(mesh, p)
    for suf in (".obj", ".ply"):
        q = write_mesh(mesh, tmp_path / f"w{suf}")
        assert trimesh.load(q).is_watertight


def test_robust_bad_loft_input_names_the_parameter_not_a_flag(tmp_path):
    cases = [
        (dict(chord_m=-C), "chord_m"),
        (dict(r_m=R[::-1]), "r_m"),
        (dict(units="in"), "units"),
        (dict(winglet_m=-1), "winglet_m"),
        (dict(rotor=True, n_wings=0), "n_wings"),
    ]
    for kw, field in cases:
        args = dict(r_m=R, chord_m=C, pitch_deg=np.zeros(6), foils=["n4412"] * 6, foil_coords=coords)
        args.update(kw)
        with pytest.raises(InputError) as e:
            loft_sections(**args)
        assert e.value.field == field and "--" not in str(e.value), (kw, str(e.value))
    mesh = loft_sections(R, C, np.zeros(6), ["n4412"] * 6, foil_coords=coords, units="MM")
    assert mesh.units == "mm"
    with pytest.raises(InputError) as e:
        write_mesh(mesh, tmp_path / "w.step")
    assert e.value.field == "path" and not list(tmp_path.iterdir())


def test_robust_loft_foil_ids_are_exact_never_a_partial_name():
    # the one foil-id rule: case, spaces, hyphens and underscores ignored, nothing else
    bundled = read_airfoil(DATA / "coordinates" / "naca4412.dat").coords
    for alias in ("naca4412", "NACA_4412", "Naca 4412"):
        np.testing.assert_array_equal(default_foil_coords(alias), bundled)
    for other in ("naca4412-modified", "naca4412 (thick TE)", "sd7037-092-88", "naca44"):
        with pytest.raises(InputError, match=re.escape(other)) as e:
            default_foil_coords(other)
        assert e.value.field == "foils"
    with pytest.raises(InputError, match="naca4412-modified"):
        loft_sections(R, C, np.zeros(6), ["naca4412-modified"] * 6)


def test_golden_te_min_thickens_every_trailing_edge_and_keeps_the_wing_closed():
    pitch = np.linspace(30, 15, 6)
    sharp = loft_sections(R, C, pitch, ["n4412"] * 6, foil_coords=coords)
    mesh = loft_sections(R, C, pitch, ["n4412"] * 6, foil_coords=coords, te_min_m=0.001)
    tm = check_closed(mesh)
    assert sharp.info["sharp_te"] and not mesh.info["sharp_te"]
    nr = mesh.info["ring_points"]
    for j in range(mesh.info["sections"]):
        ring = mesh.vertices[j * nr:(j + 1) * nr]
        g = 5e-4 * mesh.info["section_chord_m"][j] * 1000   # the sharp TE first opened to 5e-4 chords
        assert np.linalg.norm(ring[0] - ring[-1]) == pytest.approx((g**4 + 1.0) ** 0.25, rel=1e-9)  # mm
    # only the aft part moved: the volume grows by about t_min x (aft chord fraction) x span
    dv = tm.volume - sharp.volume()
    assert 0 < dv < 1.0 * 0.5 * C.max() * 1000 * 250


def test_golden_mirrored_loft_is_the_mirror_image_with_outward_caps():
    base = loft_sections(R, C, np.full(6, 20.0), ["n4412"] * 6, foil_coords=coords)
    mir = loft_sections(R, C, np.full(6, 20.0), ["n4412"] * 6, foil_coords=coords, mirror=True)
    check_closed(mir)
    np.testing.assert_array_equal(mir.vertices[:, 0], -base.vertices[:, 0])
    np.testing.assert_array_equal(mir.vertices[:, 1:], base.vertices[:, 1:])
    assert mir.volume() == pytest.approx(base.volume(), rel=1e-12)
    # the leading edge (ring index m - 1) is now towards +X
    assert mir.vertices[60][0] > 0 > base.vertices[60][0]


def test_robust_bad_te_min_names_the_field_and_station():
    for t, frag in ((-0.001, "> 0"), (0.03, "r = 0.4 m")):
        with pytest.raises(InputError) as e:
            loft_sections(R, C, np.zeros(6), ["n4412"] * 6, foil_coords=coords, te_min_m=t)
        assert e.value.field == "te_min_m" and frag in str(e.value)
