"""Wing table files (airfoil_tool.wingtable): round trip and one-line errors with file:line."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from airfoil_tool.errors import InputError
from airfoil_tool.wingtable import WING_COLUMNS, read_wing_table, write_wing_table


def _table():
    r = np.array([0.65, 0.40, 0.525])
    return pd.DataFrame({
        "r_m": r, "V_m_s": 9.27 * r, "Re": 1.225 * 9.27 * r * 0.2 / 1.81e-5, "foil": ["franky", "sd7037", "franky"],
        "alpha_deg": [10.0, 8.6, 1 / 3], "phi_deg": [15.1, 20.0, 17.0], "pitch_deg": [25.1, 28.6, 17 + 1 / 3],
        "chord_m": [0.24, 0.10, 0.2775], "cl": [1.2, 0.8, 1.1], "cd": [0.03, 0.09, 0.028],
        "cl_cd": [40.0, 8.9, 39.3], "lift_N_per_m": [3.0, 0.7, 2.5], "drag_N_per_m": [0.1, 0.08, 0.06],
        "F": [0.1, 0.2, 0.9]})


def test_golden_round_trip_is_exact_and_sorted(tmp_path):
    df = _table()
    p = write_wing_table(df, tmp_path / "w.csv")
    back = read_wing_table(p)
    assert list(back.columns) == WING_COLUMNS + ["F"]
    assert list(back["r_m"]) == sorted(df["r_m"])
    exp = df.sort_values("r_m").reset_index(drop=True)[back.columns]
    pd.testing.assert_frame_equal(back, exp, check_exact=True)


def test_robust_refuses_overwrite_without_force(tmp_path):
    p = write_wing_table(_table(), tmp_path / "w.csv")
    with pytest.raises(InputError, match="exists"):
        write_wing_table(_table(), p)
    write_wing_table(_table(), p, force=True)


def test_golden_minimal_table_and_planform_json(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("r_m,chord_m,foil,pitch_deg\n0.5,0.2,SD7037,12\n0.4,0.1,sd7037,14\n")
    df = read_wing_table(p)
    assert list(df["r_m"]) == [0.4, 0.5] and list(df["pitch_deg"]) == [14.0, 12.0]
    j = tmp_path / "w.json"
    j.write_text(json.dumps({"table": [{"r_m": 0.4, "chord_m": 0.1, "foil": "a", "alpha_deg": 5}],
                             "totals": {}}))
    assert read_wing_table(j)["alpha_deg"].tolist() == [5.0]


@pytest.mark.parametrize("text,line,what", [
    ("r_m,foil,pitch_deg\n0.4,a,3\n", 1, "chord_m"),
    ("r_m,chord_m,foil\n0.4,0.1,a\n", 1, "pitch_deg"),
    ("r_m,chord_m,foil,pitch_deg\n0.4,0.1,a,3\n0.5,abc,a,3\n", 3, "not a number"),
    ("r_m,chord_m,foil,pitch_deg\n0.4,0.1,a,3\n0.5,0,a,3\n", 3, "> 0"),
    ("r_m,chord_m,foil,pitch_deg\n0.4,0.1,a,3\n0.4,0.2,a,3\n", 3, "repeats"),
    ("r_m,chord_m,foil,pitch_deg\n0.4,0.1,a\n", 2, "fields"),
    ("r_m,chord_m,foil,pitch_deg\n0.4,0.1,,3\n", 2, "empty foil"),
    ("r_m,chord_m,foil,pitch_deg\n", 1, "no rows"),
])
def test_robust_bad_tables_name_file_and_line(tmp_path, text, line, what):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        read_wing_table(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}:{line}:") and what in msg and "\n" not in msg


def test_robust_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_wing_table(tmp_path / "nope.csv")


def test_robust_a_wing_table_with_old_mac_line_ends_reads_like_the_original(tmp_path):
    from conftest import DATA

    from airfoil_tool.wingtable import read_wing_table

    src = DATA / "designs" / "paper-wing.csv"
    p = tmp_path / "cr.csv"
    p.write_bytes(src.read_bytes().replace(b"\r\n", b"\n").replace(b"\n", b"\r"))
    a, b = read_wing_table(src), read_wing_table(p)
    assert list(a.columns) == list(b.columns) and a.drop(columns=[]).equals(b)


def test_invariant_a_read_wing_table_names_its_file_and_tables_made_in_memory_name_none(tmp_path):
    import pickle

    from airfoil_tool.columns import Columns
    from airfoil_tool.wingtable import read_wing_columns, table_source

    path = tmp_path / "w.csv"
    path.write_text("r_m,chord_m,foil,pitch_deg\n0.5,0.1,sd7037,5\n0.4,0.1,sd7037,6\n")
    t = read_wing_columns(path)
    assert table_source(t) == str(path) == read_wing_table(path).attrs["source"]
    back = pickle.loads(pickle.dumps(t))
    assert back.source == str(path) and back.equals(t)
    fresh = Columns({c: t[c] for c in t.columns})
    assert table_source(fresh) is None and fresh.equals(t) and fresh.digest() == t.digest()
    assert t[[True, False]].source is None and list(t["r_m"]) == [0.4, 0.5]
    old = object.__new__(Columns)
    old.__setstate__((dict(t._cols), len(t)))        # the state tables pickled before they had one
    assert old.source is None and old.equals(t)
