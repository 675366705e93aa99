"""The column table behind polars, wing tables and simulation records: immutable, shape-checked,
and the same numbers after a trip through pandas."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from airfoil_tool.columns import Columns
from airfoil_tool.polars.model import COLUMNS, Polar

REPO = Path(__file__).resolve().parents[1]


def test_invariant_columns_are_read_only_and_never_freeze_or_alias_the_callers_arrays():
    a = np.array([1.0, 2.0, 3.0])
    t = Columns({"x": a, "n": [1, 2, 3]})
    with pytest.raises(ValueError):
        t["x"][0] = 9.0
    a[0] = 5.0                                 # the caller's array stays writable ...
    assert t["x"][0] == 1.0                    # ... and the table does not see the change
    assert t["n"].dtype.kind == "i" and len(t) == 3 and t.columns == ("x", "n") and t.size == 6


@pytest.mark.parametrize("bad, words", [({"x": [1.0, 2.0], "y": [1.0]}, "column 'y' has 1 rows, expected 2"),
                                        ({"x": np.zeros((2, 2))}, "column 'x' is 2-D")])
def test_robust_columns_of_other_lengths_or_shapes_are_refused(bad, words):
    with pytest.raises(ValueError, match=words):
        Columns(bad)


def test_invariant_row_and_column_selection_and_nan_aware_equality():
    t = Columns({"a": [1.0, np.nan, 3.0], "b": [4.0, 5.0, 6.0]})
    sub = t[np.array([True, False, True])]
    assert sub["a"].tolist() == [1.0, 3.0] and sub["b"].tolist() == [4.0, 6.0]
    assert t[["b"]].columns == ("b",)
    assert t.equals(Columns({"a": [1.0, np.nan, 3.0], "b": [4.0, 5.0, 6.0]}))          # NaN == NaN
    assert not t.equals(Columns({"a": [1.0, np.nan, 3.0], "b": [4.0, 5.0, 7.0]}))
    assert not t.equals(Columns({"b": [4.0, 5.0, 6.0], "a": [1.0, np.nan, 3.0]}))      # column order
    np.testing.assert_array_equal(t.to_numpy(), np.array([[1.0, 4.0], [np.nan, 5.0], [3.0, 6.0]]))
    with pytest.raises(KeyError, match="no column 'c'"):
        t["c"]


def test_invariant_from_block_gives_views_of_the_block_without_copying():
    block = np.arange(6.0).reshape(2, 3)
    t = Columns.from_block(block, ["p", "q"])
    assert len(t) == 3 and np.shares_memory(t["q"], block) and t["q"].tolist() == [3.0, 4.0, 5.0]


def test_roundtrip_a_polar_through_a_pandas_frame_gives_its_table_back_bit_for_bit():
    rng = np.random.default_rng(3)
    a = np.array([4.0, -2.0, 0.5, 0.5, np.nan, 10.0])           # unsorted, a duplicate and a NaN alpha
    p = Polar(foil="x", re=6e4, data={"alpha_deg": a, "cl": rng.normal(size=6), "cd": rng.uniform(0.01, 0.1, 6),
                                       "cm": rng.normal(size=6), "cpmin": ["-1.5", "bad", "", "-2", "-3", "-4"]})
    assert p.data["alpha_deg"].tolist() == [-2.0, 0.5, 4.0, 10.0]   # sorted, first duplicate kept, NaN dropped
    cp = p.data["cpmin"].tolist()                                 # a text that is not a number is NaN
    assert np.isnan(cp[0]) and np.isnan(cp[1]) and cp[2:] == [-1.5, -4.0]
    assert list(p.data.columns[:len(COLUMNS)]) == COLUMNS
    q = Polar(foil="x", re=6e4, data=p.data.to_frame())
    assert q.data.equals(p.data)
    assert np.array_equal(q.data.to_numpy().view(np.uint64), p.data.to_numpy().view(np.uint64))


@pytest.mark.parametrize("float_format", [None, "%.6g", "%.3e"])
def test_golden_csv_text_is_the_bytes_pandas_writes(float_format):
    # the second method is pandas' own writer on the same table
    import pandas as pd

    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 1.0, 400) * 10.0 ** rng.integers(-20, 20, 400)
    x[:12] = [0.0, -0.0, np.nan, np.inf, -np.inf, 1e16, 1e-5, 0.1 + 0.2, 5e-324, 1e308, 100.0, 2.5]
    t = Columns({"t_s": np.arange(400) * 0.01, "x": x, "flag": x > 0,
                 "name": np.array(["a", 'b,"c"', "d e", "f\ng"] * 100, dtype=object), "n": np.arange(400)})
    want = t.to_frame().to_csv(index=False, float_format=float_format, lineterminator="\n")
    assert t.to_csv(float_format) == want
    assert Columns({"a": np.array([])}).to_csv() == pd.DataFrame({"a": []}).to_csv(index=False)


def test_golden_a_simulated_history_as_csv_is_the_bytes_pandas_writes():
    from airfoil_tool.polars.formats import load_polar_set
    from airfoil_tool.sim import load_vehicle
    from airfoil_tool.sim.run import simulate

    r = simulate(load_vehicle("paper-sim"), None, load_polar_set(None), aero="paper", duration_s=1.0)
    assert r.records.to_csv() == r.history.to_csv(index=False)
    assert r.records.to_csv("%.6g") == r.history.to_csv(index=False, float_format="%.6g")


@pytest.mark.slow
def test_invariant_simulate_trim_stability_score_and_optimize_run_without_importing_pandas(tmp_path):
    WING = REPO / "data" / "designs" / "hardware-wing.csv"
    assert WING.is_file()
    code = ("import sys\n"
            "from airfoil_tool.cli import main\n"
            "for argv in (['simulate', '--vehicle', 'paper-sim', '--duration', '0.5', '--json'],\n"
            "             ['trim', '--vehicle', 'config-1', '--json'], ['score', '--re', '60000'],\n"
            "             ['stability', '--vehicle', 'paper-sim', '--json'],\n"
            "             ['score', '--re', '60000', '--json'],\n"
            f"             ['optimize', '--popsize', '4', '--maxiter', '1', '--workers', '1', '--json',\n"
            f"              '-o', {str(tmp_path / 'opt')!r}],\n"
            f"             ['simulate', '--wing', {str(WING)!r}, '--duration', '0.5', '--json'],\n"
            f"             ['trim', '--wing', {str(WING)!r}, '--json'],\n"
            f"             ['stability', '--wing', {str(WING)!r}, '--json']):\n"
            "    try:\n"
            "        main(argv)\n"
            "    except SystemExit as e:\n"
            "        assert e.code in (0, None), (argv, e.code)\n"
            "sys.stderr.write('pandas loaded: %s' % ('pandas' in sys.modules))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stderr.strip().endswith("pandas loaded: False"), r.stderr[-2000:]


def test_golden_sort_by_gives_the_order_of_pandas_stable_sort_ties_kept_nan_last():
    rng = np.random.default_rng(5)
    x = rng.integers(0, 6, 200).astype(float)          # many ties
    x[rng.integers(0, 200, 20)] = np.nan
    t = Columns({"x": x, "i": np.arange(200)})
    df = t.to_frame()
    for desc in (False, True):
        want = df.sort_values("x", ascending=not desc, kind="stable")["i"].tolist()
        assert t.sort_by("x", descending=desc)["i"].tolist() == want
    names = Columns({"f": ["b", "a", "c", "a"], "i": [0, 1, 2, 3]})
    assert names.sort_by("f")["i"].tolist() == [1, 3, 0, 2]


def test_invariant_rows_are_python_scalars_as_pandas_to_dict_gives_them():
    t = Columns({"r_m": [0.4, 0.45], "n": [1, 2], "ok": [True, False], "foil": ["sd7037", "franky"],
                 "flags": [["gap"], []]})
    want = t.to_frame().to_dict(orient="records")
    got = t.records()
    assert got == want
    assert [type(v) for v in got[0].values()] == [float, int, bool, str, list]
    assert t.row(-1) == want[-1] and type(t.row(0)["n"]) is int and type(t.row(0)["foil"]) is str
    assert t.by("foil")["franky"] == want[1]
    with pytest.raises(ValueError, match="repeats"):
        Columns({"f": ["a", "a"]}).by("f")


def test_invariant_from_rows_types_each_column_as_a_dataframe_of_the_rows_does():
    import pandas as pd

    rows = [(1, "a", 0.5, True, ["x"]), (2, "b", float("nan"), False, [])]
    names = ["rank", "foil", "v", "kept", "flags"]
    t = Columns.from_rows(rows, names)
    df = pd.DataFrame(rows, columns=names)
    assert [t[c].dtype.kind for c in names] == ["i", "U", "f", "b", "O"]
    assert [df[c].dtype.kind for c in names] == ["i", "O", "f", "b", "O"]
    assert t.to_csv() == df.to_csv(index=False, lineterminator="\n")
    assert Columns.from_rows([], names).to_csv() == pd.DataFrame(columns=names).to_csv(index=False)
    with pytest.raises(ValueError, match="a row of 2 values for 5 columns"):
        Columns.from_rows([(1, 2)], names)


def test_invariant_with_column_and_row_selection_build_new_tables_and_leave_the_old_one():
    t = Columns({"a": [1.0, 2.0], "b": [3, 4]})
    u = t.with_column("rank", [1, 2], at=0).with_column("b", [5, 6]).with_column("tag", "x")
    assert u.columns == ("rank", "a", "b", "tag") and u["b"].tolist() == [5, 6] and u["tag"].tolist() == ["x", "x"]
    assert t.columns == ("a", "b") and t["b"].tolist() == [3, 4]
    assert t[[True, False]]["b"].tolist() == [3] and t[[1, 0, 1]]["a"].tolist() == [2.0, 1.0, 2.0]
    assert t[:1]["a"].tolist() == [1.0] and t[["b"]].columns == ("b",) and t[[]].columns == ()


def test_roundtrip_pickle_and_a_dataframe_give_the_same_read_only_table_back():
    import pickle

    t = Columns({"x": [0.1, np.nan], "n": [1, 2], "f": ["a", "b"], "ok": [True, False]})
    back = pickle.loads(pickle.dumps(t))
    assert back.equals(t) and not back["x"].flags.writeable and not back["f"].flags.writeable
    again = Columns.of(t.to_frame())
    assert again.to_csv() == t.to_csv() and again.columns == t.columns
    assert Columns.of(t) is t


def test_invariant_digest_changes_with_any_value_name_or_type_and_only_then():
    t = Columns({"r_m": [0.4, 0.5], "foil": ["a", "b"]})
    assert t.digest() == Columns({"r_m": [0.4, 0.5], "foil": ["a", "b"]}).digest()
    for other in (Columns({"r_m": [0.4, 0.5000001], "foil": ["a", "b"]}), Columns({"r_m": [0.4, 0.5], "foil": ["a", "c"]}),
                  Columns({"r": [0.4, 0.5], "foil": ["a", "b"]}), Columns({"r_m": [0.4, 0.5], "foil": np.array(["a", "b"], dtype=object)})):
        assert other.digest() != t.digest()


def test_golden_csv_of_text_columns_with_missing_cells_is_what_pandas_writes():
    t = Columns({"name": np.array(["a", None, float("nan"), "x,y"], dtype=object), "n": [1, 2, 3, 4]})
    assert t.to_csv() == t.to_frame().to_csv(index=False, lineterminator="\n") == 'name,n\na,1\n,2\n,3\n"x,y",4\n'
