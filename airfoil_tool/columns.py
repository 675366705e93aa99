"""A small immutable table of named, equal-length 1-D numpy columns.

:class:`Columns` holds what a polar's points are (``alpha_deg``, ``cl``, ``cd``, ...) without
pandas, so the commands that only read polars and compute (``simulate``, ``trim``, ``score``,
``polar``) never import it. It reads like the few parts of a DataFrame the toolkit uses:
``len(t)`` is the number of rows, ``t["cl"]`` one column (a read-only float array),
``t[["alpha_deg", "cl"]]`` a sub-table, ``"cl" in t`` asks for a column, ``t.columns`` names them,
``t.to_numpy()`` is the (rows, columns) block. :meth:`Columns.to_frame` gives a pandas DataFrame
for the places that want one (tables written as CSV, interactive use).
"""

from __future__ import annotations

from typing import Iterable, Mapping

import numpy as np


class Columns:
    """Named 1-D columns of one length; immutable (every column array is read-only).

    ``Columns({"alpha_deg": a, "cl": cl})``: the mapping's order is the column order; every value
    must be 1-D and all of one length. Numeric values are stored as float64 (other dtypes, e.g.
    the foil names of a wing table, are kept as they are).
    """

    __slots__ = ("_cols", "_n")

    def __init__(self, cols: Mapping[str, Iterable] | None = None):
        out: dict[str, np.ndarray] = {}
        n = None
        for name, v in (cols or {}).items():
            a = np.asarray(v)
            if a.dtype.kind in "iub":
                a = a.astype(float)
            if a.ndim != 1:
                raise ValueError(f"column '{name}' is {a.ndim}-D, expected 1-D")
            if n is None:
                n = len(a)
            elif len(a) != n:
                raise ValueError(f"column '{name}' has {len(a)} rows, expected {n}")
            if a.flags.writeable:
                a = a.copy() if a.base is not None or a is v else a
                a.setflags(write=False)
            out[str(name)] = a
        self._cols = out
        self._n = 0 if n is None else n

    @classmethod
    def from_block(cls, block: np.ndarray, names: Iterable[str]) -> "Columns":
        """A table whose columns are the rows of the 2-D ``block`` (shape (columns, rows)), as
        views: no copy."""
        t = object.__new__(cls)
        b = np.asarray(block, dtype=float)
        b.setflags(write=False)
        t._cols = {str(c): b[i] for i, c in enumerate(names)}
        t._n = b.shape[1] if b.ndim == 2 else 0
        return t

    # -- reading --------------------------------------------------------------------------
    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(self._cols)

    def __len__(self) -> int:
        return self._n

    def __contains__(self, name) -> bool:
        return name in self._cols

    def __iter__(self):
        return iter(self._cols)

    def __getitem__(self, key):
        if isinstance(key, str):
            try:
                return self._cols[key]
            except KeyError:
                raise KeyError(f"no column '{key}' (columns: {', '.join(self._cols)})") from None
        if isinstance(key, (list, tuple)):
            return Columns({k: self[k] for k in key})
        return Columns({k: v[key] for k, v in self._cols.items()})   # a row selection

    @property
    def size(self) -> int:
        """Number of cells (rows x columns)."""
        return self._n * len(self._cols)

    def to_numpy(self, dtype=float) -> np.ndarray:
        """The (rows, columns) block."""
        if not self._cols:
            return np.zeros((self._n, 0), dtype=dtype)
        return np.column_stack([np.asarray(v, dtype=dtype) for v in self._cols.values()])

    def equals(self, other: "Columns") -> bool:
        """Same column names in the same order and equal values (NaN equal to NaN)."""
        if not isinstance(other, Columns) or self.columns != other.columns or len(self) != len(other):
            return False
        for k, a in self._cols.items():
            b = other._cols[k]
            if a.dtype.kind == "f" and b.dtype.kind == "f":
                if not np.array_equal(a, b, equal_nan=True):
                    return False
            elif not np.array_equal(a, b):
                return False
        return True

    def to_frame(self):
        """A pandas DataFrame of the same columns (imports pandas)."""
        import pandas as pd

        return pd.DataFrame({k: np.array(v) for k, v in self._cols.items()})

    def to_csv(self, float_format: str | None = None) -> str:
        """The table as CSV text, the bytes ``self.to_frame().to_csv(index=False,
        float_format=float_format, lineterminator="\\n")`` gives, without pandas: a header line, then
        one line per row; floats in their shortest round-trip form (numpy's, which is pandas') or
        ``float_format % x``; NaN as an empty field; a text field quoted when it holds a comma, a
        quote or a line break (quotes doubled)."""
        fields = []
        for v in self._cols.values():
            if v.dtype.kind == "f":
                xs = v.tolist()          # Python floats: repr is the shortest round trip, as numpy's str
                out = list(map(repr, xs)) if float_format is None else [float_format % x for x in xs]
                for i in np.flatnonzero(np.isnan(v)).tolist():
                    out[i] = ""
            else:
                out = [_csv_field(str(x)) for x in v.tolist()]
            fields.append(out)
        lines = [",".join(_csv_field(c) for c in self._cols)]
        lines += [",".join(row) for row in zip(*fields)]
        return "\n".join(lines) + "\n"

    def __repr__(self) -> str:
        return f"Columns({len(self)} rows: {', '.join(self._cols)})"


def _csv_field(text: str) -> str:
    """``text`` as a CSV field (quoted as the csv module's QUOTE_MINIMAL quotes it)."""
    if any(ch in text for ch in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text
