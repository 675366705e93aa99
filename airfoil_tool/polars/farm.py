"""A polar farm: many (foil, Re) polars computed through any executor, each kept in the polar
store as it arrives, so an interrupted batch resumes with only what is missing.

:func:`farm_polars` turns foils, Reynolds numbers and :class:`PolarSettings` into one
:class:`PolarTask` per polar (identity as in :mod:`airfoil_tool.polars.store`). A polar the
store already holds under that identity is not computed. The others go to the executor
(:class:`~airfoil_tool.executor.LocalExecutor`, :class:`~airfoil_tool.executor_dask.DaskExecutor`,
...) as tasks that carry the foil's analysis coordinates and the settings, never a file path;
the client puts each answer in the store (:meth:`PolarStore.put`, atomic: sidecar first, then
the polar) from the executor's ``on_done``, in finishing order. A run killed at any moment
therefore keeps every polar that had arrived, and a polar cut short never reads as done.

``compute(foil, re, settings) -> Polar`` is the analysis run on the worker (default
:func:`backend_polar`: the settings' backend, one polar, checked to be the version named in
the identity); it raises when the run fails.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from airfoil_tool.errors import EnvironmentProblem
from airfoil_tool.polars.identity import PolarIdentity, PolarRecord, PolarSettings, today

#: statuses of a :class:`FarmResult`
FARM_STATUSES = ("stored", "computed", "failed")


@dataclass(frozen=True)
class PolarTask:
    """One polar to compute, carrying all its inputs: foil id, the foil's name line and analysis
    coordinates ((N, 2), chord units, Selig order), Reynolds number [-], settings, identity."""

    foil_id: str
    name: str
    coords: np.ndarray
    re: float
    settings: PolarSettings
    identity: PolarIdentity


@dataclass(frozen=True)
class FarmResult:
    """What :func:`farm_polars` did for one (foil, Re): ``status`` ``stored`` (already in the
    store), ``computed`` (computed now and put in the store) or ``failed`` (``error`` says why);
    ``path``: the store file (None when failed); ``polar``: the polar with its identity, as
    read back from the store (so a computed and a stored polar carry the same numbers)."""

    foil: str
    re: float
    identity: PolarIdentity
    status: str
    path: Path | None
    polar: object = None
    error: str | None = None


def backend_polar(foil, re: float, settings: PolarSettings, *, version: str | None = None,
                  timeout_s: float | None = None, point_timeout_s: float | None = None):
    """One polar of ``foil`` at ``re`` with the settings' backend (one process, no pool).

    ``version``: the backend version the identity names; EnvironmentProblem when the installed
    one differs (a worker with another XFOIL must not fill the store under this identity).
    ``timeout_s`` / ``point_timeout_s``: XFOIL's limits per polar and per point [s] (default:
    the backend's). Raises RuntimeError when the run produces no polar."""
    from airfoil_tool.polars import backends
    from airfoil_tool.polars.xfoil import PolarJob

    if version is not None:
        have = backends.backend_version(settings.backend)
        if have != version:
            raise EnvironmentProblem(f"this worker has {settings.backend} {have}, the batch asks "
                                     f"for {version}")
    kw = {k: float(v) for k, v in (("timeout_s", timeout_s), ("point_timeout_s", point_timeout_s))
          if v is not None}
    [run] = backends.compute_polars([PolarJob(foil, re, settings.alphas_deg)], settings.backend,
                                    ncrit=settings.ncrit, mach=settings.mach,
                                    panels=settings.panels, iterations=settings.iterations,
                                    workers=1, model_size=settings.model_size,
                                    min_confidence=settings.min_confidence,
                                    xtr=settings.xtr_forced, **kw)
    if run.polar is None:
        raise RuntimeError(run.error or "no polar")
    return run.polar


def _run_task(compute: Callable, task: PolarTask):
    """Worker side: rebuild the foil from the task's coordinates and compute its polar."""
    from airfoil_tool.geometry import Airfoil

    foil = Airfoil(task.name, task.coords)
    return compute(foil, task.re, task.settings)


def polar_tasks(foils: Mapping[str, object], re_values: Sequence[float], settings: PolarSettings,
                version: str) -> list[PolarTask]:
    """One task per (foil, Re), in foil-then-Re order (foil ids checked as folder names)."""
    from airfoil_tool.polars.identity import analysis_coordinates
    from airfoil_tool.polars.store import _requests

    out = []
    for q in _requests(foils, re_values, settings, version):
        name, xy = analysis_coordinates(q.foil)
        out.append(PolarTask(q.foil_id, name, xy, q.re, settings, q.identity))
    return out


def farm_polars(foils: Mapping[str, object], re_values: Sequence[float], settings: PolarSettings,
                *, executor=None, store=None, compute: Callable | None = None,
                version: str | None = None,
                on_done: Callable[[FarmResult], None] | None = None) -> list[FarmResult]:
    """The polar of every (foil, Re) at ``settings``, from the store or computed through
    ``executor`` (default :func:`~airfoil_tool.executor.default_executor`) and put in ``store``
    (a PolarStore, a folder, or None = the user's polar store) as each arrives.

    ``compute``: the analysis (see the module docstring; default :func:`backend_polar`);
    ``version``: the backend version in the identities (default: the installed backend's).
    ``on_done(result)`` runs in this process for each polar computed, as it is stored.
    Returns one :class:`FarmResult` per (foil, Re), in request order; failures are results.
    """
    from airfoil_tool.executor import default_executor
    from airfoil_tool.polars.formats import with_record
    from airfoil_tool.polars.store import open_store

    st = open_store(store)
    if version is None:
        from airfoil_tool.polars import backends

        version = backends.backend_version(settings.backend)
    if compute is None:
        compute = partial(backend_polar, version=version)
    tasks = polar_tasks(foils, re_values, settings, version)
    results: list[FarmResult | None] = [None] * len(tasks)
    todo = []
    for i, t in enumerate(tasks):
        hit = st.get(t.identity)
        if hit is not None:
            results[i] = FarmResult(t.foil_id, t.re, t.identity, "stored",
                                    st.path_for(t.identity), hit[0])
        else:
            todo.append(i)

    def arrived(o) -> None:
        i = todo[o.index]
        t = tasks[i]
        if not o.ok:
            results[i] = FarmResult(t.foil_id, t.re, t.identity, "failed", None,
                                    error=o.error.message)
        else:
            pol = o.value
            rec = PolarRecord(t.identity, attempted=len(t.settings.alphas_deg),
                              converged=len(pol.data), date=today())
            pol = with_record(replace(pol, foil=t.foil_id), rec)
            path = st.put(pol, rec)
            back = st.get(t.identity)        # the polar as stored: a rerun sees the same numbers
            results[i] = FarmResult(t.foil_id, t.re, t.identity, "computed", path,
                                    back[0] if back is not None else pol)
        if on_done is not None:
            on_done(results[i])

    if todo:
        ex = executor if executor is not None else default_executor(len(todo))
        ex.map(partial(_run_task, compute), [tasks[i] for i in todo], on_done=arrived)
    return results  # type: ignore[return-value]
