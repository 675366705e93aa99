"""A small immutable table of named, equal-length 1-D numpy columns.

:class:`Columns` is the toolkit's one table class: a polar's points (``alpha_deg``, ``cl``, ``cd``,
...), a wing table, the screening and scoring tables, a simulation's records. It needs no pandas, so
the commands that read, compute and write these tables (``design``, ``planform``, ``score``,
``screen``, ``simulate``, ...) never import it. It reads like the few parts
of a DataFrame the toolkit uses: ``len(t)`` is the number of rows, ``t["cl"]`` one column (a
read-only array), ``t[["alpha_deg", "cl"]]`` a sub-table, ``t[mask]`` / ``t[:5]`` rows, ``"cl" in
t`` asks for a column, ``t.columns`` names them, ``t.to_numpy()`` is the (rows, columns) block,
:meth:`~Columns.records` the rows as dicts (:meth:`~Columns.by` keyed by a column),
:meth:`~Columns.sort_by` a sorted copy,
:meth:`~Columns.with_column` one more column. :meth:`Columns.to_csv` writes the bytes pandas'
``to_csv(index=False)`` writes; :meth:`Columns.to_frame` gives a pandas DataFrame for the places
that want one (interactive use), and :meth:`Columns.of` takes one back.
"""

from __future__ import annotations

from typing import Iterable, Mapping

import numpy as np


class Columns:
    """Named 1-D columns of one length; immutable (every column array is read-only).

    ``Columns({"alpha_deg": a, "cl": cl})``: the mapping's order is the column order; every value
    must be 1-D and all of one length. Each column keeps its dtype as numpy gives it (float, int,
    bool, text); a list of lists (e.g. the flags of a score table) is kept as an object column of
    those lists. ``source``: the file the table was read from (None for a table made in memory);
    it names the file in messages and is no part of the table's equality or digest. Tables made
    from this one (sub-tables, row selections, :meth:`with_column`) have none.
    """

    __slots__ = ("_cols", "_n", "source")

    def __init__(self, cols: Mapping[str, Iterable] | None = None, source: str | None = None):
        self.source = source
        out: dict[str, np.ndarray] = {}
        n = None
        for name, v in (cols or {}).items():
            a = _column(v)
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
        t.source = None
        b = np.asarray(block, dtype=float)
        b.setflags(write=False)
        t._cols = {str(c): b[i] for i, c in enumerate(names)}
        t._n = b.shape[1] if b.ndim == 2 else 0
        return t

    @classmethod
    def from_rows(cls, rows: Iterable[Iterable], names: Iterable[str]) -> "Columns":
        """A table of ``rows`` (one sequence of values per row, in the order of ``names``), each
        column typed as numpy types its values (no rows: empty float columns)."""
        names = [str(c) for c in names]
        rows = [tuple(r) for r in rows]
        for r in rows:
            if len(r) != len(names):
                raise ValueError(f"a row of {len(r)} values for {len(names)} columns")
        cols = list(zip(*rows)) if rows else [() for _ in names]
        return cls({c: list(v) for c, v in zip(names, cols)})

    @classmethod
    def of(cls, table) -> "Columns":
        """``table`` as Columns: itself when it is one, else a pandas DataFrame's columns (read
        through ``columns`` and ``to_numpy``, without importing pandas) or a mapping of columns."""
        if isinstance(table, Columns):
            return table
        if hasattr(table, "columns") and hasattr(table, "to_numpy"):        # a pandas DataFrame
            return cls({str(c): table[c].to_numpy() for c in table.columns})
        return cls(table)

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
        if isinstance(key, (list, tuple)) and all(isinstance(k, str) for k in key):
            return Columns({k: self[k] for k in key})
        if isinstance(key, (list, tuple)):
            key = np.asarray(key, dtype=bool if isinstance(key[0], (bool, np.bool_)) else np.intp)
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

    def records(self) -> list[dict]:
        """One dict per row, column name -> value as a Python scalar (``float``, ``int``, ``bool``,
        ``str``; the objects of an object column), what ``DataFrame.to_dict(orient="records")``
        gives."""
        names = list(self._cols)
        return [dict(zip(names, row)) for row in zip(*(v.tolist() for v in self._cols.values()))]

    def row(self, i: int) -> dict:
        """Row ``i`` (negative counts from the end) as a dict of Python scalars."""
        return {k: v[i].item() if isinstance(v[i], np.generic) else v[i] for k, v in self._cols.items()}

    def by(self, name: str) -> dict:
        """The rows keyed by the values of column ``name`` (each value once): value -> :meth:`row`
        dict, in row order (what ``DataFrame.set_index(name).loc[value]`` reads)."""
        keys = self[name].tolist()
        if len(set(keys)) != len(keys):
            raise ValueError(f"column '{name}' repeats a value; it is no key")
        return dict(zip(keys, self.records()))

    # -- new tables -----------------------------------------------------------------------
    def sort_by(self, name: str, descending: bool = False) -> "Columns":
        """The rows sorted by column ``name``, stably (equal values keep their order, also when
        ``descending``), NaN last: the order of pandas' ``sort_values(name, kind="stable")``."""
        v = self[name]
        nan = np.isnan(v) if v.dtype.kind == "f" else np.zeros(len(v), dtype=bool)
        idx = np.flatnonzero(~nan)
        vals = v[idx]
        if descending:
            idx, vals = idx[::-1], vals[::-1]
        order = idx[np.argsort(vals, kind="stable")]
        if descending:
            order = order[::-1]
        return self[np.concatenate([order, np.flatnonzero(nan)])]

    def with_column(self, name: str, values, at: int | None = None) -> "Columns":
        """A copy with column ``name`` set to ``values`` (a scalar fills every row): in place of the
        column of that name, else inserted at position ``at`` (default last)."""
        a = _column(values)
        if a.ndim == 0:
            a = np.full(self._n, a.item(), dtype=a.dtype if a.dtype.kind != "U" else object)
        cols = dict(self._cols)
        if name in cols or at is None:
            cols[name] = a
        else:
            items = list(cols.items())
            items.insert(at, (name, a))
            cols = dict(items)
        return Columns(cols)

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

    def digest(self) -> str:
        """A SHA-1 hex digest of the column names, dtypes and values: equal tables, equal digests
        (a key for caches of results per table)."""
        import hashlib

        h = hashlib.sha1()
        for k, v in self._cols.items():
            h.update(f"{k}\0{v.dtype.str}\0".encode())
            h.update(repr(v.tolist()).encode() if v.dtype.kind == "O" else np.ascontiguousarray(v).tobytes())
        return h.hexdigest()

    # -- other forms ----------------------------------------------------------------------
    def to_frame(self):
        """A pandas DataFrame of the same columns (imports pandas)."""
        import pandas as pd

        return pd.DataFrame({k: np.array(v) for k, v in self._cols.items()})

    def to_csv(self, float_format: str | None = None) -> str:
        """The table as CSV text, the bytes ``self.to_frame().to_csv(index=False,
        float_format=float_format, lineterminator="\\n")`` gives, without pandas: a header line, then
        one line per row; floats in their shortest round-trip form (numpy's, which is pandas') or
        ``float_format % x``; NaN (and None in a text column) as an empty field; ints as ``1``,
        bools as ``True``/``False``; a text field quoted when it holds a comma, a quote or a line
        break (quotes doubled)."""
        fields = []
        for v in self._cols.values():
            if v.dtype.kind == "f":
                xs = v.tolist()          # Python floats: repr is the shortest round trip, as numpy's str
                out = list(map(repr, xs)) if float_format is None else [float_format % x for x in xs]
                for i in np.flatnonzero(np.isnan(v)).tolist():
                    out[i] = ""
            else:
                out = [_csv_field(_text(x)) for x in v.tolist()]
            fields.append(out)
        lines = [",".join(_csv_field(c) for c in self._cols)]
        lines += [",".join(row) for row in zip(*fields)]
        return "\n".join(lines) + "\n"

    def __getstate__(self):
        return self._cols, self._n, self.source

    def __setstate__(self, state):
        cols, n, *rest = state            # (cols, n) from before tables kept their source
        source = rest[0] if rest else None
        for a in cols.values():           # an unpickled array comes back writable
            a.setflags(write=False)
        self._cols, self._n, self.source = cols, n, source

    def __repr__(self) -> str:
        return f"Columns({len(self)} rows: {', '.join(self._cols)})"


def _column(v) -> np.ndarray:
    """``v`` as a column array: numpy's array of it, or an object array of its items when they are
    lists or tuples (one per row)."""
    if isinstance(v, (list, tuple)) and any(isinstance(x, (list, tuple)) for x in v):
        a = np.empty(len(v), dtype=object)
        for i, x in enumerate(v):
            a[i] = x
        return a
    return np.asarray(v)


def _text(x) -> str:
    """A cell of a column that is not float, as pandas writes it (None and NaN empty)."""
    if x is None or (isinstance(x, float) and x != x):
        return ""
    return str(x)


def _csv_field(text: str) -> str:
    """``text`` as a CSV field (quoted as the csv module's QUOTE_MINIMAL quotes it)."""
    if any(ch in text for ch in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text
