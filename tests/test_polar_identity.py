"""A polar's identity: the geometry hash as analysed, the key, the sidecar, the bundled records."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import re
import sys
import types
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import DATA

from airfoil_tool.errors import InputError, collect_warnings
from airfoil_tool.geometry import Airfoil, blend, load_foil, naca4, read_airfoil, write_selig
from airfoil_tool.polars import Polar, load_polars, write_xflr5
from airfoil_tool.polars import identity as I
from airfoil_tool.polars.identity import (PolarIdentity, PolarRecord, PolarSettings, geometry_hash,
                                          read_record, sidecar_path, text_sha256, write_record)

BUNDLED = sorted(p.stem for p in (DATA / "coordinates").glob("*.dat"))


def ident(**kw) -> PolarIdentity:
    base = dict(foil="sd7037", geometry_sha256="ab" * 32, re=60000.0, mach=0.0, ncrit=9.0,
                xtr_forced=(1.0, 1.0), alphas_deg=(0.0, 0.5, 1.0), panels=160, iterations=100,
                backend="xfoil", backend_version="6.99")
    base.update(kw)
    return PolarIdentity(**base)


# ---- geometry as analysed -------------------------------------------------------------------

def test_golden_geometry_hash_is_sha256_of_the_seven_decimal_coordinate_lines():
    xy = [[1.0, 0.0], [0.5, 0.06], [0.0, -0.0], [0.5, -0.04], [1.0, 1e-9 * -1]]
    foil = Airfoil("anything", xy)
    # written by hand: 7 decimals, a negative zero written as 0
    text = ("1.0000000 0.0000000\n0.5000000 0.0600000\n0.0000000 0.0000000\n"
            "0.5000000 -0.0400000\n1.0000000 0.0000000\n")
    assert geometry_hash(foil) == hashlib.sha256(text.encode()).hexdigest()
    assert geometry_hash(foil.with_name("another name")) == geometry_hash(foil)


@pytest.mark.parametrize("fid", BUNDLED)
def test_invariant_geometry_hash_survives_a_dat_round_trip(tmp_path, fid):
    foil = load_foil(fid)
    back = read_airfoil(write_selig(foil, tmp_path / f"{fid}.dat"))
    assert geometry_hash(back) == geometry_hash(foil)
    # a change of 2e-7 chord in one node (above the 7-decimal precision) is a new geometry
    xy = np.array(foil.coords)
    xy[len(xy) // 3, 1] += 2e-7
    assert geometry_hash(Airfoil(foil.name, xy)) != geometry_hash(foil)


def test_invariant_geometry_hash_of_a_fresh_blend_survives_its_dat_file(tmp_path):
    b = blend(load_foil("s1223"), load_foil("sd7037"), 0.4, name="franky-40")
    back = read_airfoil(write_selig(b, tmp_path / "franky-40.dat"))
    assert geometry_hash(back) == geometry_hash(b)
    n = naca4("2412", n=121)
    assert geometry_hash(read_airfoil(write_selig(n, tmp_path / "n.dat"))) == geometry_hash(n)


def test_invariant_xfoil_is_handed_exactly_the_hashed_coordinates(tmp_path):
    from airfoil_tool.polars import xfoil as X

    foil = blend(load_foil("s1223"), load_foil("sd7037"), 0.26, name="franky")
    name, xy = I.analysis_coordinates(foil)
    X._write_dat(tmp_path / "f.dat", name, xy)
    body = (tmp_path / "f.dat").read_text().split("\n", 1)[1]
    assert hashlib.sha256(body.encode()).hexdigest() == geometry_hash(foil)


def test_invariant_neuralfoil_is_handed_exactly_the_hashed_coordinates(monkeypatch):
    from airfoil_tool.polars import neural as N

    seen = {}

    def fake(coordinates, alpha, Re, n_crit, model_size, **kw):
        seen["xy"] = np.array(coordinates)
        n = np.size(alpha)
        out = {k: np.zeros(n) for k in ("CL", "CD", "CM", "Top_Xtr", "Bot_Xtr")}
        out["analysis_confidence"] = np.ones(n)
        for i in range(N.N_STATIONS):
            out[f"upper_bl_ue/vinf_{i}"] = np.ones(n)
            out[f"lower_bl_ue/vinf_{i}"] = np.ones(n)
        return out

    monkeypatch.setitem(sys.modules, "neuralfoil",
                        types.SimpleNamespace(get_aero_from_coordinates=fake, __version__="0"))
    foil = naca4("4412", n=81)
    N.run_neuralfoil_polars(foil, [1e5], [0.0, 2.0])
    lines = [f"{x:.7f} {y:.7f}".replace("-0.0000000", "0.0000000") for x, y in seen["xy"]]
    assert hashlib.sha256(("\n".join(lines) + "\n").encode()).hexdigest() == geometry_hash(foil)


# ---- identity and key ---------------------------------------------------------------------

def test_golden_identity_key_is_the_sha256_of_the_canonical_fields():
    i = ident()
    text = ('{"alphas_deg":[0.0,0.5,1.0],"backend":"xfoil","backend_version":"6.99",'
            '"foil":"sd7037","geometry_sha256":"' + "ab" * 32 + '","iterations":100,"mach":0.0,'
            '"ncrit":9.0,"options":{},"panels":160,"re":60000.0,"xtr_forced":[1.0,1.0]}')
    assert i.key == hashlib.sha256(text.encode()).hexdigest()


def test_invariant_identity_values_that_went_through_text_give_the_same_key():
    a = ident(re=6e4, alphas_deg=(1.0, 0.5, 0.0, 0.5))
    b = ident(re=float("60000.0000000001"), alphas_deg=(0, 0.5000000001, 1), ncrit=9)
    assert a == b and a.key == b.key
    assert PolarIdentity.from_dict(json.loads(json.dumps(a.to_dict()))) == a


#: another value for every identity field
CHANGED = {"foil": "sd7032", "geometry_sha256": "cd" * 32, "re": 60001.0, "mach": 0.1,
           "ncrit": 5.0, "xtr_forced": (0.5, 1.0), "alphas_deg": (0.0, 1.0), "panels": None,
           "iterations": 50, "backend": "neuralfoil", "backend_version": "6.97",
           "options": (("model_size", "large"),)}


def test_invariant_every_identity_field_is_part_of_the_key():
    base = ident()
    assert set(CHANGED) == {f.name for f in fields(PolarIdentity)}
    for name, value in CHANGED.items():
        other = replace(base, **{name: value})
        assert other.key != base.key and base.differences(other) == [name], name
    assert base.matches(replace(base, backend_version="7.0"), any_version=True)
    assert not base.matches(replace(base, backend_version="7.0"))


def test_invariant_versionless_identities_are_equal_exactly_when_they_match_up_to_the_version():
    base = ident()
    for name, value in CHANGED.items():
        other = replace(base, **{name: value})
        same = base.versionless() == other.versionless()
        assert same == base.matches(other, any_version=True) == (name == "backend_version"), name
        assert not same or hash(base.versionless()) == hash(other.versionless())


def test_invariant_settings_give_the_identity_of_their_fields():
    s = PolarSettings(alphas_deg=(4, 0, 2, 2), ncrit=5, mach=0.05, xtr_forced=(0.3, 0.9),
                      panels=200, iterations=70)
    foil = naca4("0012")
    i = s.identity("n12", foil, 1e5, "6.99")
    assert (i.foil, i.re, i.ncrit, i.mach, i.xtr_forced, i.alphas_deg, i.panels, i.iterations,
            i.backend, i.backend_version) == ("n12", 1e5, 5.0, 0.05, (0.3, 0.9), (0.0, 2.0, 4.0),
                                              200, 70, "xfoil", "6.99")
    assert i.geometry_sha256 == geometry_hash(foil)
    nf = replace(s, backend="neuralfoil").identity("n12", foil, 1e5, "0.3.3")
    assert nf.panels is None and nf.options == (("min_confidence", "0"), ("model_size", "xlarge"))


@pytest.mark.parametrize("kw, field", [({"alphas_deg": ()}, "alphas_deg"),
                                       ({"alphas_deg": (0, 95)}, "alphas_deg"),
                                       ({"ncrit": 0}, "ncrit"), ({"mach": 1.0}, "mach"),
                                       ({"xtr_forced": (0, 1)}, "xtr_forced"),
                                       ({"panels": 10}, "panels"), ({"iterations": 0}, "iterations"),
                                       ({"backend": "cfd"}, "backend"),
                                       ({"min_confidence": 2}, "min_confidence")])
def test_robust_settings_name_the_field_they_refuse(kw, field):
    args = {"alphas_deg": (0.0,), **kw}
    with pytest.raises(InputError) as e:
        PolarSettings(**args)
    assert e.value.field == field


# ---- sidecars -----------------------------------------------------------------------------

def test_golden_sidecar_name_beside_the_polar_file():
    assert sidecar_path("a/sd7037_T1_Re0.060_M0.00_N9.0.txt") == \
        Path("a/sd7037_T1_Re0.060_M0.00_N9.0.polar.json")
    assert sidecar_path("b/mine.csv").name == "mine.polar.json"
    assert sidecar_path("b/noext_N9.0").name == "noext_N9.0.polar.json"


def _polar(foil="f1", re=6e4, cl=(0.3, 0.4, 0.5)) -> Polar:
    a = np.arange(len(cl), dtype=float)
    return Polar(foil=foil, re=re, data=pd.DataFrame({"alpha_deg": a, "cl": list(cl),
                                                      "cd": 0.02 + 0.001 * a, "cpmin": -a}))


def test_e2e_loader_attaches_the_sidecar_identity_and_never_reads_sidecars_as_polars(tmp_path):
    d = tmp_path / "p"
    d.mkdir()
    known = write_xflr5(_polar("f1"), d)
    unknown = write_xflr5(_polar("f2"), d)
    i = ident(foil="f1", re=6e4, alphas_deg=(0, 1, 2, 3, 4))
    write_record(PolarRecord(i, 5, 3, "2026-01-02", text_sha256(known.read_bytes())), known)
    ps, failures = load_polars(d)
    assert failures == [] and len(ps) == 2
    by = {p.foil: p for p in ps.polars}
    assert by["f1"].identity == i and by["f1"].n_failed == 2      # 5 attempted, 3 converged
    assert by["f2"].identity is None
    assert read_record(known) == PolarRecord(i, 5, 3, "2026-01-02", text_sha256(known.read_bytes()))
    assert read_record(unknown) is None


def test_robust_a_sidecar_that_does_not_describe_its_file_gives_unknown_identity(tmp_path):
    f = write_xflr5(_polar("f1"), tmp_path)
    write_record(PolarRecord(ident(foil="f1"), 3, 3, "2026-01-02", text_sha256(f.read_bytes())), f)
    write_xflr5(_polar("f1", cl=(0.3, 0.4, 0.9)), f, force=True)      # edited afterwards
    with collect_warnings() as w:
        ps, _ = load_polars(tmp_path)
    assert ps.polars[0].identity is None and any("does not describe" in m for m in w)
    sidecar_path(f).write_text("{not json")
    with collect_warnings() as w:
        ps, _ = load_polars(tmp_path)
    assert ps.polars[0].identity is None and any("not a polar identity record" in m for m in w)


@pytest.mark.parametrize("field, value", [("re", "9" * 400), ("panels", "1e999"),
                                          ("iterations", "[1, 2]"), ("options", "[3]")])
def test_robust_a_sidecar_with_an_impossible_value_is_one_line_input_error(tmp_path, field, value):
    import json

    f = write_xflr5(_polar("f1"), tmp_path)
    write_record(PolarRecord(ident(foil="f1"), 3, 3, "2026-01-02", text_sha256(f.read_bytes())), f)
    sc = sidecar_path(f)
    doc = json.loads(sc.read_text())
    text = json.dumps(doc).replace(f'"{field}": {json.dumps(doc["identity"][field])}',
                                   f'"{field}": {value}', 1)
    assert text != json.dumps(doc)
    sc.write_text(text)
    with pytest.raises(InputError, match="not a polar identity record") as e:
        read_record(f)
    assert str(e.value).startswith(str(sc)) and "\n" not in str(e.value)


def test_robust_a_sidecar_of_another_flow_setting_is_not_attached(tmp_path):
    f = write_xflr5(_polar("f1", re=6e4), tmp_path)
    write_record(PolarRecord(ident(foil="f1", re=9e4), 3, 3, "d", text_sha256(f.read_bytes())), f)
    with collect_warnings():
        ps, _ = load_polars(tmp_path)
    assert ps.polars[0].identity is None


# ---- the bundled polars ---------------------------------------------------------------------

def _make_sidecars():
    spec = importlib.util.spec_from_file_location("make_sidecars", DATA / "polars" / "make_sidecars.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_invariant_bundled_sidecar_geometry_hash_equals_the_bundled_dat_now():
    files = sorted((DATA / "polars").glob("*/*.txt"))
    assert len(files) == 120
    for f in files:
        rec = read_record(f)
        assert rec is not None, f
        fid = f.parent.name
        assert rec.identity.geometry_sha256 == geometry_hash(read_airfoil(DATA / "coordinates" / f"{fid}.dat")), f


@pytest.mark.slow
def test_invariant_bundled_sidecars_are_what_the_documented_settings_give():
    assert _make_sidecars().main(["--check"]) == 0


def test_golden_bundled_counts_match_the_readme_table():
    """Converged points per polar in data/polars/README.md (written at generation) = the sidecars."""
    text = (DATA / "polars" / "README.md").read_text()
    head = next(ln for ln in text.splitlines() if ln.startswith("| foil | name |"))
    res = [float(c.strip()[:-1]) * 1e3 for c in head.strip("|").split("|")[2:-1]]
    width = head.count("|")
    rows = [ln for ln in text.splitlines()
            if re.match(r"\| [a-z0-9-]+ \| ", ln) and ln != head and ln.count("|") == width]
    ps, _ = load_polars(DATA / "polars")
    got = {(p.identity.foil, p.identity.re): p for p in ps.polars}
    n = 0
    for ln in rows:
        cells = [c.strip() for c in ln.strip("|").split("|")]
        for re_v, count in zip(res, cells[2:-1]):
            p = got[(cells[0], re_v)]
            assert (len(p.data), len(p.data) + p.n_failed) == (int(count), 49), (cells[0], re_v)
            n += 1
    assert n == 120
