"""What a polar is: its identity, the record kept beside its file, and the settings that make it.

A polar's numbers are decided by the foil's geometry as analysed, the flow (Re, Mach, Ncrit,
forced transition), the alpha grid, the solver settings (panels, iterations) and the solver
itself (backend and its version). :class:`PolarIdentity` holds exactly these; two polars with
equal identities are the same computation, and :attr:`PolarIdentity.key` (a SHA-256 of the
fields) names it in the polar store.

Geometry as analysed. Both backends are handed :func:`analysis_coordinates`: the foil's nodes
written with :data:`COORD_DECIMALS` decimals, the text XFOIL reads from its ``f.dat`` (XFOIL then
repanels them itself with ``PPAR N`` + ``PANE``, a deterministic function of these nodes and the
``panels`` count, both part of the identity; ``panels = None`` analyses the nodes as they are).
No other normalizing is applied before the analysis. :func:`geometry_hash` is the SHA-256 of
those coordinate lines, so a foil written to a ``.dat`` file with 7 or more decimals and read
back has the same hash, and the foil's name does not enter it.

The record (:class:`PolarRecord`) is the identity plus what is known about the run but is not
part of the key: attempted and converged point counts, the date of the computation, and the
SHA-256 of the polar file's text (line endings normalized) so a record that does not describe
the file beside it is recognized. It is stored as JSON in a *sidecar* next to the polar file:
``<stem>.polar.json`` for ``<stem>.txt`` (:func:`sidecar_path`). The XFLR5 file itself cannot
carry these fields.

:class:`PolarSettings` is the request of a batch (alpha grid, Ncrit, Mach, forced transition,
panels, iterations, backend); :meth:`PolarSettings.identity` turns it into the identity of one
(foil, Re) polar.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import re as _re
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from airfoil_tool.errors import InputError

#: decimals of the coordinates handed to a backend (and hashed)
COORD_DECIMALS = 7
#: the sidecar of ``<stem>.txt`` is ``<stem>`` + this
SIDECAR_SUFFIX = ".polar.json"
#: the ``format`` line of a sidecar
RECORD_FORMAT = "airfoil polar identity 1"
#: polar-file suffixes replaced by the sidecar suffix (other names get it appended)
_POLAR_SUFFIXES = (".txt", ".csv", ".dat", ".pol", ".polar")
#: decimals of the requested angles of attack [deg] (the XFOIL sweep rounds the same way)
ALPHA_DECIMALS = 6
#: the backends that compute polars (:mod:`airfoil_tool.polars.backends` runs them)
BACKENDS = ("xfoil", "neuralfoil")
#: the Reynolds numbers a polar may be computed at [-] (both ends included)
RE_RANGE = (1e3, 1e8)
#: the largest Ncrit [-] (e^N amplification; 9 is a wind tunnel, 11-14 a quiet one)
NCRIT_MAX = 20.0
#: Mach numbers must stay below this [-] (XFOIL's Karman-Tsien correction fails near 1)
MACH_MAX = 0.9
#: the largest viscous iteration limit per point [-]
ITERATIONS_MAX = 10_000
#: the default cap on the angles of attack of one polar [-] (``PolarSettings.max_points``)
MAX_ALPHA_POINTS = 1000


class PointCapExceeded(InputError):
    """More angles of attack requested for one polar than the cap allows (``count`` > ``cap``);
    made by :meth:`of` (field ``alphas_deg``)."""

    count: float = math.nan
    cap: int = 0

    @classmethod
    def of(cls, count: float, cap: int) -> "PointCapExceeded":
        e = cls(f"requested {cls.describe(count)} angles of attack, above the cap of {int(cap)} "
                "per polar", field="alphas_deg")
        e.count, e.cap = float(count), int(cap)
        return e

    @staticmethod
    def describe(count: float) -> str:
        """A count in three digits (``1e+300``), whatever its size."""
        return f"{float(count):.3g}" if math.isfinite(count) else "more than 1e+308"


def check_reynolds(values: Sequence[float], field: str = "re_values") -> list[float]:
    """The Reynolds numbers ``values`` as floats, each finite and within :data:`RE_RANGE`;
    InputError naming ``field`` and the range otherwise."""
    out = []
    lo, hi = RE_RANGE
    for v in values:
        r = float(v)
        if not (math.isfinite(r) and lo <= r <= hi):
            raise InputError(f"Reynolds number {r:g} is outside {lo:g}..{hi:g}", field=field)
        out.append(r)
    return out


def _canon(x: float) -> float:
    """A float rounded to 12 significant digits, so that values that went through text compare equal."""
    return float(f"{float(x):.12g}")


# --------------------------------------------------------------------------- geometry


def coordinate_lines(xy: np.ndarray) -> list[str]:
    """The ``x y`` lines of ``xy`` with :data:`COORD_DECIMALS` decimals (``-0`` written as ``0``)."""
    d = COORD_DECIMALS
    neg0 = "-0." + "0" * d
    out = []
    for x, y in np.asarray(xy, dtype=float):
        sx, sy = f"{x:.{d}f}", f"{y:.{d}f}"
        out.append(f"{sx if sx != neg0 else sx[1:]} {sy if sy != neg0 else sy[1:]}")
    return out


def analysis_coordinates(foil) -> tuple[str, np.ndarray]:
    """``(name, xy)``: the one-line name and the (N, 2) nodes a backend analyses.

    ``foil`` is anything with ``name`` and an (N, 2) ``coords`` array in Selig order. The nodes
    are those of :func:`coordinate_lines` read back, i.e. rounded to :data:`COORD_DECIMALS`
    decimals, exactly what XFOIL reads from its input file. InputError (field ``coords``) when
    they are not N x 2, N >= 5, finite.
    """
    name = " ".join(str(getattr(foil, "name", "") or "").split()) or "foil"
    xy = np.asarray(getattr(foil, "coords", None), dtype=float)
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) < 5 or not np.all(np.isfinite(xy)):
        raise InputError(f"airfoil '{name}' has no usable coordinates (need N x 2, N >= 5)",
                         field="coords")
    lines = coordinate_lines(xy)
    return name, np.array([[float(t) for t in ln.split()] for ln in lines], dtype=float)


def geometry_hash(foil) -> str:
    """SHA-256 (hex) of the coordinates as analysed (:func:`analysis_coordinates`), name excluded."""
    _, xy = analysis_coordinates(foil)
    text = "\n".join(coordinate_lines(xy)) + "\n"
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def text_sha256(data: bytes) -> str:
    """SHA-256 (hex) of a polar file's bytes with ``\\r\\n`` / ``\\r`` line ends read as ``\\n``."""
    return hashlib.sha256(data.replace(b"\r\n", b"\n").replace(b"\r", b"\n")).hexdigest()


# --------------------------------------------------------------------------- identity


@dataclass(frozen=True)
class PolarIdentity:
    """Every input that decides a polar's numbers (see module docstring).

    ``foil``: the foil id (the polar file's foil name); ``geometry_sha256``: :func:`geometry_hash`;
    ``re``: chord Reynolds number [-]; ``mach`` [-]; ``ncrit``: e^N amplification [-];
    ``xtr_forced``: forced transition x/c (top, bottom), 1 = free; ``alphas_deg``: the requested
    angles of attack [deg] (sorted, distinct); ``panels``: XFOIL panel nodes (None = the foil's
    own nodes); ``iterations``: viscous iteration limit per point; ``backend``, ``backend_version``
    (``"xfoil"``, ``"6.99"``); ``options``: further backend settings that change the numbers
    (NeuralFoil's model size and confidence threshold), as sorted (name, value) text pairs.
    Floats are rounded to 12 significant digits and alphas to 6 decimals on construction.
    """

    foil: str
    geometry_sha256: str
    re: float
    mach: float
    ncrit: float
    xtr_forced: tuple[float, float]
    alphas_deg: tuple[float, ...]
    panels: int | None
    iterations: int
    backend: str
    backend_version: str
    options: tuple[tuple[str, str], ...] = ()

    def __post_init__(self):
        s = object.__setattr__
        s(self, "foil", " ".join(str(self.foil).split()))
        for k in ("re", "mach", "ncrit"):
            s(self, k, _canon(getattr(self, k)))
        s(self, "xtr_forced", tuple(_canon(v) for v in self.xtr_forced))
        s(self, "alphas_deg", tuple(sorted({round(float(a), ALPHA_DECIMALS) + 0.0
                                            for a in self.alphas_deg})))
        s(self, "panels", None if self.panels is None else int(self.panels))
        s(self, "iterations", int(self.iterations))
        s(self, "options", tuple(sorted((str(k), str(v)) for k, v in dict(self.options).items())))
        if len(self.xtr_forced) != 2:
            raise InputError("forced transition needs two values (top, bottom)", field="xtr_forced")

    @classmethod
    def _restored(cls, d: Mapping[str, Any]) -> "PolarIdentity":
        """The identity of :meth:`to_dict` output of an identity built before (the parse
        cache): its values are canonical already, so they are not rounded again."""
        obj = object.__new__(cls)
        s = object.__setattr__
        for k in ("foil", "geometry_sha256", "re", "mach", "ncrit", "panels", "iterations",
                  "backend", "backend_version"):
            s(obj, k, d[k])
        s(obj, "xtr_forced", tuple(d["xtr_forced"]))
        s(obj, "alphas_deg", tuple(d["alphas_deg"]))
        s(obj, "options", tuple(sorted((str(k), str(v)) for k, v in dict(d["options"]).items())))
        return obj

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready fields (tuples as lists, options as an object)."""
        return {"foil": self.foil, "geometry_sha256": self.geometry_sha256, "re": self.re,
                "mach": self.mach, "ncrit": self.ncrit, "xtr_forced": list(self.xtr_forced),
                "alphas_deg": list(self.alphas_deg), "panels": self.panels,
                "iterations": self.iterations, "backend": self.backend,
                "backend_version": self.backend_version, "options": dict(self.options)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "PolarIdentity":
        """The inverse of :meth:`to_dict`; KeyError/TypeError/ValueError on a malformed mapping."""
        names = [f.name for f in fields(cls)]
        missing = [n for n in names if n not in d and n != "options"]
        if missing:
            raise KeyError(", ".join(missing))
        return cls(foil=str(d["foil"]), geometry_sha256=str(d["geometry_sha256"]),
                   re=float(d["re"]), mach=float(d["mach"]), ncrit=float(d["ncrit"]),
                   xtr_forced=tuple(float(v) for v in d["xtr_forced"]),
                   alphas_deg=tuple(float(a) for a in d["alphas_deg"]),
                   panels=None if d["panels"] is None else int(d["panels"]),
                   iterations=int(d["iterations"]), backend=str(d["backend"]),
                   backend_version=str(d["backend_version"]),
                   options=tuple(dict(d.get("options") or {}).items()))

    @property
    def key(self) -> str:
        """SHA-256 (hex) of the identity fields (canonical JSON): the polar store's name for it."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def differences(self, other: "PolarIdentity") -> list[str]:
        """Names of the fields in which ``other`` differs from this identity."""
        return [f.name for f in fields(self) if getattr(self, f.name) != getattr(other, f.name)]

    def versionless(self) -> "PolarIdentity":
        """This identity with the backend version blanked: identities that :meth:`matches` with
        ``any_version`` are equal (and hash equal) here, a key to look polars up by."""
        return replace(self, backend_version="")

    def matches(self, other: "PolarIdentity | None", *, any_version: bool = False) -> bool:
        """True when ``other`` is this identity (with ``any_version``: up to the backend version)."""
        if other is None:
            return False
        diff = self.differences(other)
        return not diff or (any_version and diff == ["backend_version"])

    def summary(self) -> str:
        """One line: ``sd7037 Re 60000 Ncrit 9 Mach 0, alpha -4..20 (49), xfoil 6.99, 160 panels``."""
        a = self.alphas_deg
        rng = f"{a[0]:g}..{a[-1]:g} ({len(a)})" if a else "none"
        pan = "own nodes" if self.panels is None else f"{self.panels} panels"
        xtr = "" if self.xtr_forced == (1.0, 1.0) else \
            f", trip {self.xtr_forced[0]:g}/{self.xtr_forced[1]:g}"
        return (f"{self.foil} Re {self.re:g} Ncrit {self.ncrit:g} Mach {self.mach:g}{xtr}, "
                f"alpha {rng}, {self.backend} {self.backend_version}, {pan}")


def today() -> str:
    """Today's date (UTC) as ``YYYY-MM-DD``."""
    return _dt.datetime.now(_dt.timezone.utc).date().isoformat()


@dataclass(frozen=True)
class PolarRecord:
    """The sidecar of one polar file: its identity and what is known about the run.

    ``attempted``: requested points; ``converged``: points in the file; ``date``: day of the
    computation (``YYYY-MM-DD``); ``polar_sha256``: :func:`text_sha256` of the polar file
    ("" = not recorded).
    """

    identity: PolarIdentity
    attempted: int
    converged: int
    date: str
    polar_sha256: str = ""

    @property
    def n_failed(self) -> int:
        """Requested points that did not converge."""
        return max(0, int(self.attempted) - int(self.converged))

    def to_json(self) -> str:
        doc = {"format": RECORD_FORMAT, "key": self.identity.key,
               "identity": self.identity.to_dict(), "attempted": int(self.attempted),
               "converged": int(self.converged), "date": self.date,
               "polar_sha256": self.polar_sha256}
        text = json.dumps(doc, indent=2)
        # lists of numbers on one line each
        text = _re.sub(r"\[\s+([^\[\]{}\"]*?)\s+\]",
                       lambda m: "[" + ", ".join(t.strip() for t in m.group(1).split(",")) + "]",
                       text)
        return text + "\n"

    @classmethod
    def from_json(cls, text: str, path: str | Path | None = None) -> "PolarRecord":
        """Parse a sidecar; InputError naming ``path`` when it is not one."""
        try:
            doc = json.loads(text)
            if not isinstance(doc, dict) or doc.get("format") != RECORD_FORMAT:
                raise ValueError(f"not a '{RECORD_FORMAT}' record")
            ident = PolarIdentity.from_dict(doc["identity"])
            rec = cls(ident, int(doc["attempted"]), int(doc["converged"]), str(doc["date"]),
                      str(doc.get("polar_sha256") or ""))
        except (ValueError, KeyError, TypeError, AttributeError, OverflowError) as e:
            raise InputError(f"not a polar identity record ({type(e).__name__}: {e})",
                             path=path) from None
        return rec

    def describes(self, polar_text_sha256: str) -> bool:
        """True when this record was written for the file whose text has that SHA-256."""
        return not self.polar_sha256 or self.polar_sha256 == polar_text_sha256


def sidecar_path(polar_path: str | os.PathLike) -> Path:
    """The sidecar of a polar file: ``a/b_T1_Re0.060_M0.00_N9.0.txt`` -> ``a/b_T1_Re0.060_M0.00_N9.0.polar.json``."""
    p = Path(polar_path)
    name = p.name
    for suf in _POLAR_SUFFIXES:
        if name.lower().endswith(suf) and len(name) > len(suf):
            name = name[: -len(suf)]
            break
    return p.with_name(name + SIDECAR_SUFFIX)


def is_sidecar(path: str | os.PathLike) -> bool:
    return Path(path).name.lower().endswith(SIDECAR_SUFFIX)


#: the largest sidecar read [bytes] (a 1000-angle identity is about 12 kB)
MAX_SIDECAR_BYTES = 1024 * 1024


def read_record(polar_path: str | os.PathLike) -> PolarRecord | None:
    """The record beside ``polar_path``; None when it has no sidecar; InputError when malformed,
    not a regular file or larger than :data:`MAX_SIDECAR_BYTES`."""
    from airfoil_tool.fileio import read_regular

    sc = sidecar_path(polar_path)
    try:
        os.lstat(sc)
    except FileNotFoundError:
        return None
    except OSError:
        pass            # read_regular names the problem
    raw = read_regular(sc, MAX_SIDECAR_BYTES, "polar identity record")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputError(f"not a polar identity record (not UTF-8 text: {e.reason})", path=sc) from None
    return PolarRecord.from_json(text, sc)


def write_record(record: PolarRecord, polar_path: str | os.PathLike) -> Path:
    """Write the sidecar of ``polar_path`` atomically (replacing an older one); returns its path."""
    from airfoil_tool.fileio import write_text

    return write_text(sidecar_path(polar_path), record.to_json(), force=True)


# --------------------------------------------------------------------------- settings


@dataclass(frozen=True)
class PolarSettings:
    """The request of a batch of polars, validated once here.

    ``alphas_deg``: angles of attack [deg] (within -90..90, at most ``max_points`` of them,
    default :data:`MAX_ALPHA_POINTS`; more raise :class:`PointCapExceeded`); ``ncrit`` in
    (0, :data:`NCRIT_MAX`]; ``mach`` in [0, :data:`MACH_MAX`); ``xtr_forced``: forced transition
    x/c (top, bottom) in (0, 1], 1 = free; ``panels``: XFOIL panel nodes 20..360 or None (the
    foil's own nodes); ``iterations`` in 1..:data:`ITERATIONS_MAX`; ``backend``: ``"xfoil"`` or
    ``"neuralfoil"``; NeuralFoil's ``model_size`` and ``min_confidence`` (0..1). Errors name the
    field and the bound. ``max_points`` bounds the work of a request; it is not part of the
    identity.
    """

    alphas_deg: tuple[float, ...]
    ncrit: float = 9.0
    mach: float = 0.0
    xtr_forced: tuple[float, float] = (1.0, 1.0)
    panels: int | None = 160
    iterations: int = 100
    backend: str = "xfoil"
    model_size: str = "xlarge"
    min_confidence: float = 0.0
    max_points: int = MAX_ALPHA_POINTS

    def __post_init__(self):
        s = object.__setattr__
        cap = int(self.max_points)
        if cap < 1:
            raise InputError(f"{cap} must be at least 1", field="max_points")
        s(self, "max_points", cap)
        if len(self.alphas_deg) > cap:
            raise PointCapExceeded.of(len(self.alphas_deg), cap)
        alphas = tuple(sorted({round(float(a), ALPHA_DECIMALS) + 0.0 for a in self.alphas_deg}))
        if not alphas:
            raise InputError("no angle of attack given", field="alphas_deg")
        if not all(math.isfinite(a) and abs(a) <= 90 for a in alphas):
            raise InputError("angles of attack must lie within -90..90 deg", field="alphas_deg")
        s(self, "alphas_deg", alphas)
        nc, ma = float(self.ncrit), float(self.mach)
        if not (math.isfinite(nc) and 0 < nc <= NCRIT_MAX):
            raise InputError(f"Ncrit {nc:g} is outside 0 < Ncrit <= {NCRIT_MAX:g}", field="ncrit")
        if not (math.isfinite(ma) and 0 <= ma < MACH_MAX):
            raise InputError(f"Mach {ma:g} is outside 0 <= Mach < {MACH_MAX:g}", field="mach")
        s(self, "ncrit", nc)
        s(self, "mach", ma)
        xtr = tuple(float(v) for v in self.xtr_forced)
        if len(xtr) != 2 or not all(math.isfinite(v) and 0 < v <= 1 for v in xtr):
            raise InputError(f"forced transition {xtr} must be two x/c values in (0, 1]",
                             field="xtr_forced")
        s(self, "xtr_forced", xtr)
        if self.panels is not None:
            n = int(self.panels)
            if not 20 <= n <= 360:
                raise InputError(f"{n} nodes is outside XFOIL's 20..360", field="panels")
            s(self, "panels", n)
        it = self.iterations
        if not (isinstance(it, (int, np.integer)) or (isinstance(it, float) and it.is_integer())) \
                or not 1 <= int(it) <= ITERATIONS_MAX:
            raise InputError(f"{it} iterations is outside 1..{ITERATIONS_MAX}", field="iterations")
        s(self, "iterations", int(it))
        b = str(self.backend).strip().lower()
        if b not in BACKENDS:
            raise InputError(f"unknown backend '{self.backend}'; choose {' or '.join(BACKENDS)}",
                             field="backend")
        s(self, "backend", b)
        mc = float(self.min_confidence)
        if not 0 <= mc <= 1:
            raise InputError(f"{mc:g} is outside 0..1", field="min_confidence")
        s(self, "min_confidence", mc)

    def options(self) -> tuple[tuple[str, str], ...]:
        """The backend settings beyond the common ones that change the numbers."""
        if self.backend == "neuralfoil":
            return (("min_confidence", f"{self.min_confidence:g}"), ("model_size", self.model_size))
        return ()

    def identity(self, foil_id: str, foil, re: float, backend_version: str, *,
                 geometry_sha256: str | None = None) -> PolarIdentity:
        """The identity of the polar of ``foil`` (an Airfoil, named ``foil_id``) at ``re``.

        ``geometry_sha256``: :func:`geometry_hash` of ``foil`` when the caller has it already.
        NeuralFoil has no panels or iterations: they are recorded as None and 0.
        """
        neural = self.backend == "neuralfoil"
        geo = geometry_sha256 or geometry_hash(foil)
        return PolarIdentity(foil=foil_id, geometry_sha256=geo, re=float(re),
                             mach=self.mach, ncrit=self.ncrit, xtr_forced=self.xtr_forced,
                             alphas_deg=self.alphas_deg,
                             panels=None if neural else self.panels,
                             iterations=0 if neural else self.iterations,
                             backend=self.backend, backend_version=backend_version,
                             options=self.options())


def alpha_grid(start_deg: float, stop_deg: float, step_deg: float, *,
               max_points: int = MAX_ALPHA_POINTS) -> tuple[float, ...]:
    """``start, start + step, ... <= stop`` [deg], rounded to :data:`ALPHA_DECIMALS` decimals.

    The count is checked before the grid is made: more than ``max_points`` angles raise
    :class:`PointCapExceeded` (whatever the count, the message stays short)."""
    vals = (float(start_deg), float(stop_deg), float(step_deg))
    if not all(math.isfinite(v) for v in vals):
        raise InputError("alpha start, stop and step must be finite", field="alphas_deg")
    a, b, step = vals
    if not step > 0:
        raise InputError("alpha step must be positive", field="alphas_deg")
    if b < a:
        raise InputError(f"alpha stop {b:g} is below the start {a:g}", field="alphas_deg")
    q = (b - a) / step + 1e-9            # a float (maybe inf): never a 300-digit integer
    count = float(math.floor(q)) + 1.0 if math.isfinite(q) else q
    if not count <= max_points:
        raise PointCapExceeded.of(count, max_points)
    return tuple(round(a + i * step, ALPHA_DECIMALS) + 0.0 for i in range(int(count)))
