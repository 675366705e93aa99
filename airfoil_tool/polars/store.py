"""The polar store, and the two batch functions that reuse polars by identity.

**Store.** :class:`PolarStore` keeps computed polars by their
:class:`~airfoil_tool.polars.identity.PolarIdentity`, one XFLR5 file plus its sidecar each::

    <root>/<foil id>/<foil>_T1_Re0.060_M0.00_N9.0-<first 16 hex digits of the key>.txt
    <root>/<foil id>/<foil>_T1_Re0.060_M0.00_N9.0-<first 16 hex digits of the key>.polar.json

``<root>`` is :func:`airfoil_tool.paths.polar_store_dir` (``$AIRFOIL_POLAR_STORE``, else
``$XDG_DATA_HOME/airfoil/polars``, else ``~/.local/share/airfoil/polars``) or an explicit folder.
The store is data, not a cache: nothing is ever removed from it automatically. Every file is
written to a temporary file and renamed; the sidecar (which holds the SHA-256 of the polar's
text) is written before the polar, so a run killed at any point never leaves a polar that
reads as done: a polar whose sidecar is missing or names another text is not taken.

**Batches.** :func:`gather_polars` (the design chain) returns a PolarSet of one polar per
(foil, Re) plus its provenance: it reuses a polar whose identity equals the request (from the
given folders, bundled first, then from the store), takes polars of unknown identity (no
sidecar) from folders the caller trusts, and computes only the rest (put in the store).
:func:`write_polars` (the ``airfoil polar`` command) writes the polars into an output folder with
their sidecars: an identical polar on disk is kept, one with other settings is recomputed, one
without a sidecar is kept unless forced; the store answers before the backend does.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Mapping, Sequence

from airfoil_tool.errors import EnvironmentProblem, InputError, warn
from airfoil_tool.ids import foil_key
from airfoil_tool.polars.identity import (PolarIdentity, PolarRecord, PolarSettings,
                                          check_reynolds, geometry_hash, read_record,
                                          text_sha256, today, write_record)
from airfoil_tool.polars.model import Polar, PolarSet

#: what a provenance entry's ``origin`` can be
ORIGINS = ("bundled", "user", "store", "computed", "user-unknown", "failed")


# --------------------------------------------------------------------------- files


def polar_filename(identity: PolarIdentity) -> str:
    """The XFLR5 file name of the polar of ``identity`` (``sd7037_T1_Re0.060_M0.00_N9.0.txt``)."""
    from airfoil_tool.polars.formats import xflr5_filename

    return xflr5_filename(Polar(foil=identity.foil, re=identity.re, data=None,
                                mach=identity.mach, ncrit=identity.ncrit))


def save_polar(polar: Polar, record: PolarRecord, path: str | os.PathLike) -> PolarRecord:
    """Write ``polar`` (XFLR5 text) to ``path`` with its sidecar, both atomically; replaces both.

    The sidecar is written first and carries the SHA-256 of the text written after it, so an
    interrupted call leaves either the old pair, or a sidecar that does not describe the file
    beside it (never trusted), never a polar taken for one it is not. Returns the record
    written (``converged`` = the polar's rows, ``polar_sha256`` set).
    """
    from airfoil_tool.fileio import write_text
    from airfoil_tool.polars.formats import format_xflr5

    from airfoil_tool.fileio import os_problem

    p = Path(path)
    text = format_xflr5(polar)
    rec = replace(record, converged=len(polar.data), polar_sha256=text_sha256(text.encode("utf-8")))
    try:   # the folder of a polar belongs to its writer (the store, or the output folder's foil)
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise os_problem(e, p.parent, "cannot create the folder") from None
    write_record(rec, p)
    write_text(p, text, force=True)
    return rec


def load_polar_file(path: str | os.PathLike) -> tuple[Polar, PolarRecord] | None:
    """The polar at ``path`` and its record, when both read and the record describes the file;
    else None (no file, no sidecar, unreadable, or changed after its sidecar was written)."""
    from airfoil_tool.errors import AirfoilError
    from airfoil_tool.polars.formats import _describes, _parse_polar, _read_bytes, with_record

    p = Path(path)
    try:
        rec = read_record(p)
        if rec is None:
            return None
        raw = _read_bytes(p)
        pol = _parse_polar(p, raw)
    except (AirfoilError, OSError):
        return None
    if pol.empty or not _describes(rec, pol, text_sha256(raw)):
        return None
    return with_record(pol, rec), rec


# --------------------------------------------------------------------------- the store


class PolarStore:
    """Computed polars kept by identity under ``root`` (see the module docstring).

    ``PolarStore()`` uses :func:`airfoil_tool.paths.polar_store_dir`. Nothing is written until
    :meth:`put`; reading a store that does not exist finds nothing.
    """

    def __init__(self, root: str | os.PathLike | None = None):
        from airfoil_tool.paths import polar_store_dir

        self.root = Path(root) if root is not None else polar_store_dir()
        if self.root.exists() and not self.root.is_dir():
            raise InputError("the polar store is not a folder", path=self.root)

    def __repr__(self) -> str:
        return f"PolarStore({str(self.root)!r})"

    def path_for(self, identity: PolarIdentity) -> Path:
        """Where the polar of ``identity`` lives in the store."""
        from airfoil_tool.polars.formats import _BAD_CHARS

        folder = _BAD_CHARS.sub("_", identity.foil) or "foil"
        if folder.startswith("."):               # never "." or "..": stay inside the store
            folder = "_" + folder
        stem = polar_filename(identity)[: -len(".txt")]
        return self.root / folder / f"{stem}-{identity.key[:16]}.txt"

    def get(self, identity: PolarIdentity, *, any_version: bool = False) -> tuple[Polar, PolarRecord] | None:
        """The stored polar of ``identity`` and its record, or None.

        ``any_version``: also accept the polar of another version of the same backend (used when
        the backend is not installed, so that its version cannot be asked).
        """
        hit = load_polar_file(self.path_for(identity))
        if hit is not None and hit[1].identity == identity:
            return hit
        if not any_version:
            return None
        stem = polar_filename(identity)[: -len(".txt")]
        folder = self.path_for(identity).parent
        for f in sorted(folder.glob(f"{stem}-*.txt")) if folder.is_dir() else []:
            hit = load_polar_file(f)
            if hit is not None and identity.matches(hit[1].identity, any_version=True):
                return hit
        return None

    def put(self, polar: Polar, record: PolarRecord) -> Path:
        """Keep ``polar`` under ``record.identity`` (atomic; replaces an entry of that identity)."""
        path = self.path_for(record.identity)
        try:
            save_polar(replace(polar, foil=record.identity.foil), record, path)
        except OSError as e:
            raise EnvironmentProblem(f"cannot write the polar store: {e.strerror or e}",
                                     path=path) from None
        return path

    def records(self) -> list[PolarRecord]:
        """The records of every polar in the store that reads back."""
        out = []
        for sc in sorted(self.root.glob("*/*.polar.json")) if self.root.is_dir() else []:
            hit = load_polar_file(sc.with_name(sc.name[: -len(".polar.json")] + ".txt"))
            if hit is not None:
                out.append(hit[1])
        return out


def open_store(store: "PolarStore | str | os.PathLike | None") -> PolarStore:
    """A PolarStore from a store, a folder, or None (the default location)."""
    return store if isinstance(store, PolarStore) else PolarStore(store)


# --------------------------------------------------------------------------- requests


@dataclass(frozen=True)
class _Request:
    foil_id: str
    foil: object
    re: float
    identity: PolarIdentity


def _check_folder_name(foil_id: str) -> None:
    """A foil id names a folder of its polars: one plain name (no separator, not hidden, not
    ``.`` or ``..``), so nothing is written outside the folder given (InputError, field ``foils``)."""
    from airfoil_tool.ids import check_id

    check_id(foil_id, "foils")


def _distinct_re(re_values: Sequence[float]) -> list[float]:
    """The distinct Reynolds numbers of a request, each within
    :data:`~airfoil_tool.polars.identity.RE_RANGE` (InputError, field ``re_values``)."""
    res: list[float] = []
    for r in check_reynolds(re_values, "re_values"):
        if not any(abs(r - q) <= 1e-9 * q for q in res):
            res.append(r)
    if not res:
        raise InputError("no Reynolds number given", field="re_values")
    return res


def _requests(foils: Mapping[str, object], re_values: Sequence[float], settings: PolarSettings,
              version: str) -> list[_Request]:
    res = _distinct_re(re_values)
    out = []
    for fid, foil in foils.items():
        _check_folder_name(fid)
        named = foil.with_name(fid) if hasattr(foil, "with_name") else foil
        geo = geometry_hash(named)
        for r in res:
            out.append(_Request(fid, named, r, settings.identity(fid, named, r, version,
                                                                 geometry_sha256=geo)))
    return out


def _check_run_options(settings: PolarSettings, workers, timeout_s, point_timeout_s) -> None:
    """Check the run options (fields ``workers``, ``timeout_s``, ``point_timeout_s``)."""
    import math

    if workers is not None and int(workers) < 1:
        raise InputError("must be at least 1", field="workers")
    for name, v in (("timeout_s", timeout_s), ("point_timeout_s", point_timeout_s)):
        if v is not None and not (math.isfinite(float(v)) and float(v) > 0):
            raise InputError("must be positive", field=name)
    if settings.backend == "neuralfoil" and settings.mach > 0:
        warn("NeuralFoil is incompressible: Mach is recorded in the files but not modelled")


def _backend_version(settings: PolarSettings) -> str | None:
    """The installed backend's version, or None when the backend is not installed."""
    from airfoil_tool.polars import backends

    try:
        return backends.backend_version(settings.backend)
    except EnvironmentProblem:
        return None


def _compute(reqs: Sequence[_Request], settings: PolarSettings, store: PolarStore | None, *,
             workers: int | None, timeout_s: float | None, point_timeout_s: float | None,
             on_done: Callable | None, after: Callable | None = None) -> list:
    """Compute ``reqs`` with the settings' backend; returns [(request, run, polar|None, record|None)].

    Each finished polar is named by its foil id, carries its identity, and is put in ``store``
    (from the worker thread that finished it, so a killed batch keeps what it finished);
    ``after(request, polar, record)`` runs next, then ``on_done(run)``.
    """
    from airfoil_tool.polars import backends
    from airfoil_tool.polars.xfoil import PolarJob

    if not reqs:
        return []
    jobs = [PolarJob(q.foil, q.re, settings.alphas_deg, tag=i) for i, q in enumerate(reqs)]
    results: dict[int, tuple] = {}
    lock = threading.Lock()

    def finished(run) -> None:
        q = reqs[run.tag]
        pol = rec = None
        if run.polar is not None:
            rec = PolarRecord(q.identity, attempted=int(run.n_attempted),
                              converged=int(run.n_converged), date=today())
            pol = run.polar
            if pol.foil != q.foil_id:
                pol = replace(pol, foil=q.foil_id)
            from airfoil_tool.polars.formats import with_record

            pol = with_record(pol, rec)
            if store is not None:
                store.put(pol, rec)
            if after is not None:
                after(q, pol, rec)
        with lock:
            results[run.tag] = (q, run, pol, rec)
        if on_done is not None:
            on_done(run)

    kw = {}
    if timeout_s is not None:
        kw["timeout_s"] = float(timeout_s)
    if point_timeout_s is not None:
        kw["point_timeout_s"] = float(point_timeout_s)
    runs = backends.compute_polars(jobs, settings.backend, ncrit=settings.ncrit, mach=settings.mach,
                                   panels=settings.panels, iterations=settings.iterations,
                                   workers=workers, model_size=settings.model_size,
                                   min_confidence=settings.min_confidence, xtr=settings.xtr_forced,
                                   on_done=finished, **kw)
    for run in runs:          # a backend that did not call back for a run
        if run.tag not in results:
            finished(run)
    return [results[i] for i in range(len(reqs))]


# --------------------------------------------------------------------------- gather_polars


@dataclass(frozen=True)
class PolarSource:
    """A folder (or file) of polars offered to :func:`gather_polars`.

    ``origin``: what provenance calls its polars (``"bundled"`` or ``"user"``);
    ``trust_unknown``: also use its polars that have no sidecar (unknown identity) when their
    foil, Re, Ncrit and Mach (read from the file) agree with the request.
    """

    path: Path
    origin: str = "user"
    trust_unknown: bool = False

    def __post_init__(self):
        object.__setattr__(self, "path", Path(self.path))
        if self.origin not in ("bundled", "user"):
            raise InputError(f"unknown polar source origin '{self.origin}'", field="origin")


def bundled_source() -> PolarSource:
    """The bundled ``data/polars`` folder (identities from its sidecars; no unknowns used)."""
    from airfoil_tool.paths import polars_dir

    return PolarSource(polars_dir(), "bundled", False)


@dataclass(frozen=True)
class PolarProvenance:
    """Where the polar of one (foil, Re) came from.

    ``origin``: one of :data:`ORIGINS`; ``identity``: the used polar's identity (None for
    ``user-unknown``; the requested one for ``failed``); ``attempted`` / ``converged``: points
    (``attempted`` None when unknown); ``source``: the file used (or the backend for a failed
    run); ``error``: why a computation failed.
    """

    foil: str
    re: float
    origin: str
    identity: PolarIdentity | None
    attempted: int | None
    converged: int
    source: str
    error: str | None = None


@dataclass(frozen=True)
class GatheredPolars:
    """The result of :func:`gather_polars`: the PolarSet (one polar per (foil, Re) that has
    one, selected at the settings' Ncrit and Mach), the provenance per requested (foil, Re)
    in request order, and the backend runs made."""

    polars: PolarSet
    provenance: tuple[PolarProvenance, ...]
    runs: tuple

    def count(self, origin: str) -> int:
        return sum(1 for p in self.provenance if p.origin == origin)

    @property
    def computed(self) -> list[PolarProvenance]:
        return [p for p in self.provenance if p.origin == "computed"]

    @property
    def failed(self) -> list[PolarProvenance]:
        return [p for p in self.provenance if p.origin == "failed"]


def _provenance(q: _Request, origin: str, pol: Polar) -> PolarProvenance:
    n = len(pol.data)
    attempted = None if pol.identity is None else n + int(pol.n_failed)
    return PolarProvenance(q.foil_id, q.re, origin, pol.identity, attempted, n, pol.source)


def gather_polars(foils: Mapping[str, object], re_values: Sequence[float], settings: PolarSettings,
                  *, sources: Sequence[PolarSource | str | os.PathLike] | None = None,
                  store: PolarStore | str | os.PathLike | None = None,
                  workers: int | None = None, on_done: Callable | None = None,
                  timeout_s: float | None = None, point_timeout_s: float | None = None,
                  on_plan: Callable[[int], None] | None = None) -> GatheredPolars:
    """One polar per (foil, Re) at ``settings``, reused where its identity matches, else computed.

    ``foils`` maps foil ids to Airfoils (the polar's foil name is the id). For every (foil, Re)
    the requested identity is ``settings.identity(id, foil, Re, installed backend version)``.
    It is looked up, in this order: in each folder of ``sources`` (default: the bundled polars;
    plain paths are user folders), then in ``store`` (a PolarStore or folder; default the user's
    polar store); then among the unknown-identity polars of sources with ``trust_unknown`` whose
    file says the same foil, Re, Ncrit and Mach. What is still missing is computed with the
    settings' backend (``workers``, ``timeout_s``, ``point_timeout_s`` as in
    :func:`~airfoil_tool.polars.backends.compute_polars`; ``on_plan(n)`` first with the number
    to compute, then ``on_done(run)`` per finished run, from worker threads) and put in the store. When the backend is not installed, polars of any version of it are reused
    and computing raises EnvironmentProblem. A failed computation is reported in the provenance
    (origin ``failed``), not raised.
    """
    from airfoil_tool.polars.formats import load_polars

    _check_run_options(settings, workers, timeout_s, point_timeout_s)
    _distinct_re(re_values)
    st = open_store(store)
    srcs = [s if isinstance(s, PolarSource) else PolarSource(Path(s)) for s in
            (sources if sources is not None else
             ([bundled_source()] if bundled_source().path.exists() else []))]
    version = _backend_version(settings)
    any_version = version is None
    reqs = _requests(foils, re_values, settings, version or "")
    wanted = {foil_key(q.foil_id) for q in reqs}

    loaded: list[tuple[PolarSource, list[Polar], dict[PolarIdentity, list[Polar]]]] = []
    for src in srcs:
        if not src.path.exists():
            raise InputError("no such polar folder or file", path=src.path)
        ps, failures = load_polars(src.path)
        for f, why in failures:
            warn(f"skipped polar file {f}: {why}")
        pols = [p for p in ps.polars if p.key in wanted and p.polar_type in (1, 2)]
        by_identity: dict[PolarIdentity, list[Polar]] = {}
        for p in pols:
            if p.identity is not None:
                by_identity.setdefault(p.identity.versionless(), []).append(p)
        loaded.append((src, pols, by_identity))

    chosen: list[tuple[_Request, PolarProvenance, Polar] | None] = []
    missing: list[int] = []
    for i, q in enumerate(reqs):
        hit = None
        for src, pols, by_identity in loaded:
            pol = next((p for p in by_identity.get(q.identity.versionless(), ())
                        if q.identity.matches(p.identity, any_version=any_version)), None)
            if pol is not None:
                hit = (q, _provenance(q, src.origin, pol), pol)
                break
        if hit is None:
            got = st.get(q.identity, any_version=any_version)
            if got is not None:
                pol = replace(got[0], source=str(st.path_for(got[1].identity)))
                hit = (q, _provenance(q, "store", pol), pol)
        if hit is None:
            for src, pols, _ in loaded:
                if not src.trust_unknown:
                    continue
                pol = next((p for p in pols if p.identity is None and _same_flow(p, q.identity)),
                           None)
                if pol is not None:
                    hit = (q, _provenance(q, "user-unknown", pol), pol)
                    break
        chosen.append(hit)
        if hit is None:
            missing.append(i)

    runs: list = []
    if on_plan is not None:
        on_plan(len(missing))
    if missing:
        from airfoil_tool.polars import backends

        backends.check_backend(settings.backend)
        todo = [reqs[i] for i in missing]
        done = _compute(todo, settings, st, workers=workers, timeout_s=timeout_s,
                        point_timeout_s=point_timeout_s, on_done=on_done)
        for i, (q, run, pol, rec) in zip(missing, done):
            runs.append(run)
            if pol is None:
                chosen[i] = (q, PolarProvenance(q.foil_id, q.re, "failed", q.identity,
                                                int(run.n_attempted), 0, settings.backend,
                                                run.error or "failed"), None)
            else:
                pol = replace(pol, source=str(st.path_for(rec.identity)))
                chosen[i] = (q, PolarProvenance(q.foil_id, q.re, "computed", rec.identity,
                                                rec.attempted, rec.converged, pol.source), pol)
    polars = [c[2] for c in chosen if c is not None and c[2] is not None]
    prov = tuple(c[1] for c in chosen if c is not None)
    return GatheredPolars(PolarSet(polars, ncrit=settings.ncrit, mach=settings.mach), prov,
                          tuple(runs))


def _same_flow(p: Polar, ident: PolarIdentity) -> bool:
    """A polar of unknown identity whose own file says the requested foil, Re, Ncrit and Mach."""
    import math

    return (p.key == foil_key(ident.foil) and math.isclose(p.re, ident.re, rel_tol=1e-9)
            and math.isclose(p.ncrit, ident.ncrit, rel_tol=1e-9, abs_tol=1e-12)
            and math.isclose(p.mach, ident.mach, rel_tol=1e-9, abs_tol=1e-12)
            and tuple(p.xtr_forced) == tuple(ident.xtr_forced))


# --------------------------------------------------------------------------- write_polars


#: statuses of :class:`PolarFileOutcome`
STATUSES = ("kept", "kept-unknown", "copied", "computed", "failed")


@dataclass(frozen=True)
class PolarFileOutcome:
    """What :func:`write_polars` did for one (foil, Re).

    ``status``: ``kept`` (the file on disk has the requested identity), ``kept-unknown`` (the
    file has no sidecar: its identity is unknown; only forcing recomputes it), ``copied`` (from
    the polar store), ``computed``, or ``failed`` (the backend failed; ``error`` says why).
    ``reason``: why a file was written over one on disk (``"settings differ: ncrit, panels"``,
    ``"unreadable: ..."``, ``"forced"``), "" otherwise. ``attempted`` / ``converged``: points
    (``attempted`` None when unknown).
    """

    foil: str
    re: float
    path: Path
    status: str
    reason: str
    identity: PolarIdentity
    attempted: int | None
    converged: int | None
    run: object = None
    error: str | None = None


def _check_target(path: Path, force: bool) -> None:
    """Refuse (InputError) an output polar path that is not a regular file, or a dangling
    symbolic link without ``force``, before anything is computed."""
    from airfoil_tool.fileio import check_writable

    check_writable(path, force=True)          # folders, devices, FIFOs: never replaced
    if not force and path.is_symlink() and not path.exists():
        raise InputError("is a dangling symbolic link; --force replaces the link", path=path)


def _on_disk(path: Path, want: PolarIdentity) -> tuple[str, str, PolarRecord | None, int | None]:
    """(decision, reason, record, rows) for an existing output file: ``keep``, ``unknown`` or ``redo``.

    The file is read before it is trusted: one that does not parse (empty, cut short, garbled),
    holds no data row, or whose sidecar does not describe it or names other settings is redone;
    one without a sidecar that reads is ``unknown``. A file this user cannot read raises
    EnvironmentProblem."""
    from airfoil_tool.polars.formats import _describes, _parse_polar, _read_bytes

    try:
        raw = _read_bytes(path)
        pol = _parse_polar(path, raw)
    except InputError as e:
        return "redo", "unreadable" + ("" if e.line is None else f" at line {e.line}"), None, None
    if pol.empty:
        return "redo", "it holds no data row", None, None
    try:
        rec = read_record(path)
    except InputError:
        return "redo", "its identity record is unreadable", None, None
    if rec is None:
        return "unknown", "", None, len(pol.data)
    if pol.empty or not _describes(rec, pol, text_sha256(raw)):
        return "redo", "the file changed after its identity record was written", None, None
    diff = want.differences(rec.identity)
    if diff:
        return "redo", "settings differ: " + ", ".join(diff), rec, None
    return "keep", "", rec, len(pol.data)


def write_polars(foils: Mapping[str, object], re_values: Sequence[float], settings: PolarSettings,
                 out_dir: str | os.PathLike, *, force: bool = False,
                 store: PolarStore | str | os.PathLike | None = None,
                 workers: int | None = None, timeout_s: float | None = None,
                 point_timeout_s: float | None = None, on_plan: Callable[[int], None] | None = None,
                 on_done: Callable | None = None) -> list[PolarFileOutcome]:
    """Write the polar of every (foil, Re) into ``out_dir/<foil id>/`` with its sidecar.

    For each target file (``<foil id>/<id>_T1_Re0.060_M0.00_N9.0.txt``): a file whose sidecar
    identity equals the request is kept; one with another identity, one that does not parse,
    or one whose sidecar does not describe it is recomputed; one without a sidecar (unknown
    identity) is kept. ``force`` recomputes every file and bypasses the store. Otherwise a
    polar in ``store`` (a PolarStore or folder; default the user's polar store) with the
    requested identity is copied out instead of computed; every computed polar is put in the
    store. ``out_dir`` is created if missing, but not its parent folders (InputError).
    ``on_plan(n)`` is called with the number of polars about to be computed,
    ``on_done(run)`` per finished run (from worker threads). The backend must be installed
    (EnvironmentProblem otherwise). Returns one outcome per (foil, Re), in request order.
    """
    from airfoil_tool.polars import backends

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise InputError("exists and is not a folder", path=out)
    parent = out.parent if str(out.parent) else Path(".")
    if not out.exists() and not parent.is_dir():   # the output folder is made, not its parents
        raise InputError(f"folder {parent} does not exist (create it first)", path=out)
    _check_run_options(settings, workers, timeout_s, point_timeout_s)
    _distinct_re(re_values)
    backends.check_backend(settings.backend)
    st = open_store(store)
    reqs = _requests(foils, re_values, settings, backends.backend_version(settings.backend))
    outcomes: list[PolarFileOutcome | None] = [None] * len(reqs)
    todo: list[tuple[int, str]] = []
    for q in reqs:
        _check_target(out / q.foil_id / polar_filename(q.identity), force)
    for i, q in enumerate(reqs):
        path = out / q.foil_id / polar_filename(q.identity)
        reason = "forced" if force else ""
        if path.exists() and not force:
            decision, reason, rec, rows = _on_disk(path, q.identity)
            if decision == "keep":
                outcomes[i] = PolarFileOutcome(q.foil_id, q.re, path, "kept", "", q.identity,
                                               rec.attempted, rec.converged)
                continue
            if decision == "unknown":
                outcomes[i] = PolarFileOutcome(q.foil_id, q.re, path, "kept-unknown", "",
                                               q.identity, None, rows)
                continue
        if not force:
            got = st.get(q.identity)
            if got is not None:
                rec = save_polar(got[0], got[1], path)
                outcomes[i] = PolarFileOutcome(q.foil_id, q.re, path, "copied", reason,
                                               q.identity, rec.attempted, rec.converged)
                continue
        todo.append((i, reason))
    if on_plan is not None:
        on_plan(len(todo))

    def write_out(q: _Request, pol: Polar, rec: PolarRecord) -> None:
        save_polar(pol, rec, out / q.foil_id / polar_filename(q.identity))

    done = _compute([reqs[i] for i, _ in todo], settings, st, workers=workers,
                    timeout_s=timeout_s, point_timeout_s=point_timeout_s, on_done=on_done,
                    after=write_out)
    for (i, reason), (q, run, pol, rec) in zip(todo, done):
        path = out / q.foil_id / polar_filename(q.identity)
        if pol is None:
            outcomes[i] = PolarFileOutcome(q.foil_id, q.re, path, "failed", reason, q.identity,
                                           int(run.n_attempted), 0, run, run.error or "failed")
        else:
            outcomes[i] = PolarFileOutcome(q.foil_id, q.re, path, "computed", reason, q.identity,
                                           rec.attempted, rec.converged, run)
    return outcomes  # type: ignore[return-value]
