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
def test_invariant_simulate_trim_stability_and_score_run_without_importing_pandas():
    code = ("import sys\n"
            "from airfoil_tool.cli import main\n"
            "for argv in (['simulate', '--vehicle', 'paper-sim', '--duration', '0.5', '--json'],\n"
            "             ['trim', '--vehicle', 'config-1', '--json'], ['score', '--re', '60000'],\n"
            "             ['stability', '--vehicle', 'paper-sim', '--json'],\n"
            "             ['score', '--re', '60000', '--json']):\n"
            "    try:\n"
            "        main(argv)\n"
            "    except SystemExit as e:\n"
            "        assert e.code in (0, None), (argv, e.code)\n"
            "sys.stderr.write('pandas loaded: %s' % ('pandas' in sys.modules))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stderr.strip().endswith("pandas loaded: False"), r.stderr[-2000:]
