"""The executor interface (:mod:`airfoil_tool.executor`) on a Dask distributed cluster, and the
one place that picks an executor for a batch.

:class:`DaskExecutor` implements the same ``map(fn, items, *, on_done=None) -> list[Outcome]``
as :class:`~airfoil_tool.executor.LocalExecutor`:

* every item is one task that carries its inputs (the item is sent with the task; ``fn`` is
  sent once to every worker with :meth:`distributed.Client.scatter`), so no task reads a path
  that exists only on the client;
* each task runs with a fresh temporary folder of its worker as its working folder (removed
  afterwards), so files it writes never meet another task's;
* the outcomes come back to the client in the order of ``items``; ``on_done`` runs in the
  client as each one arrives (finishing order), which is where a caller writes results;
* a task that raises is retried once (Dask ``retries=1``, possibly on another worker), then
  reported as a failed :class:`~airfoil_tool.executor.Outcome`; a task whose worker dies is
  rescheduled by the scheduler on a live worker; one that keeps killing workers is reported as
  ``WorkerDied``. Nothing is dropped.

Workers should run one task thread each (``dask worker --nthreads 1 --nworkers N``): the
working folder is process-wide, so tasks of one worker process take turns.

:func:`executor_from` chooses: a scheduler address (argument, else ``$AIRFOIL_SCHEDULER``) gives
a DaskExecutor; otherwise ``workers`` processes on this machine. Dask is an optional extra
(``pip install "airfoil-tool[dask]"``); without it a scheduler request raises
EnvironmentProblem.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import threading
import time
import uuid
from typing import Any, Callable

from airfoil_tool.errors import EnvironmentProblem, InputError
from airfoil_tool.executor import ErrorInfo, Executor, LocalExecutor, Outcome, SerialExecutor

#: the environment variable naming the scheduler (``tcp://HOST:PORT``)
SCHEDULER_ENV = "AIRFOIL_SCHEDULER"
#: how many times a task that raised is run again before it is reported
RETRIES = 1

_CWD_LOCK = threading.Lock()


class TaskFailed(Exception):
    """Raised inside a task so that Dask retries it; carries the :class:`ErrorInfo` and the
    wall time [s] of the failed call (plain values, so it pickles)."""

    def __init__(self, info: ErrorInfo, wall_s: float):
        super().__init__(info, wall_s)
        self.info, self.wall_s = info, wall_s

    def __str__(self) -> str:
        return self.info.message


def _task(fn: Callable[[Any], Any], index: int, item: Any) -> Outcome:
    """Run ``fn(item)`` on a worker inside its own temporary working folder."""
    with _CWD_LOCK:
        here = os.getcwd()
        folder = tempfile.mkdtemp(prefix="airfoil-task-")
        t0 = time.perf_counter()
        try:
            os.chdir(folder)
            try:
                value = fn(item)
            except Exception as e:   # failures are data, after Dask's retry
                raise TaskFailed(ErrorInfo.of(e), time.perf_counter() - t0) from None
            return Outcome(index, value=value, wall_s=time.perf_counter() - t0)
        finally:
            os.chdir(here)
            shutil.rmtree(folder, ignore_errors=True)


def _distributed():
    try:
        import distributed
    except ImportError:
        raise EnvironmentProblem('Dask is not installed: pip install "airfoil-tool[dask]"') from None
    return distributed


def _failure(index: int, exc: BaseException) -> Outcome:
    """The outcome of a task whose future ended in ``exc``."""
    if isinstance(exc, TaskFailed):
        return Outcome(index, error=exc.info, wall_s=exc.wall_s)
    if type(exc).__name__ == "KilledWorker":
        return Outcome(index, error=ErrorInfo("WorkerDied", "the workers running this item ended "
                                              "abruptly, every time it was tried"))
    return Outcome(index, error=ErrorInfo.of(exc))


class DaskExecutor:
    """Items as tasks on a Dask distributed cluster (see the module docstring).

    ``scheduler``: ``"tcp://HOST:PORT"`` (a running scheduler), a ``distributed.Client``
    (used as it is, not closed here), or None: ``$AIRFOIL_SCHEDULER`` when set, else a
    ``LocalCluster`` of ``workers`` single-threaded processes on this machine, started on first
    use and closed by :meth:`close`. ``retries``: runs again after a task raised (default 1).
    """

    def __init__(self, scheduler=None, *, workers: int | None = None, retries: int = RETRIES):
        if isinstance(retries, bool) or not isinstance(retries, int) or retries < 0:
            raise InputError(f"need a whole number of retries >= 0, not {retries!r}", field="retries")
        if scheduler is None:
            scheduler = os.environ.get(SCHEDULER_ENV) or None
        if isinstance(scheduler, str) and "://" not in scheduler:
            raise InputError(f"scheduler '{scheduler}' is not an address like tcp://HOST:PORT",
                             field="scheduler")
        _distributed()
        self.scheduler = scheduler
        self.retries = retries
        self._n_local = workers
        self._client = None
        self._cluster = None
        self._own_client = False

    # -- connection ----------------------------------------------------------------------------
    @property
    def client(self):
        """The ``distributed.Client`` (connected or started on first use)."""
        if self._client is None:
            distributed = _distributed()
            if isinstance(self.scheduler, distributed.Client):
                self._client = self.scheduler
            elif self.scheduler is None:
                from airfoil_tool.executor import default_workers

                n = self._n_local or default_workers()
                import logging

                self._cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1,
                                                         processes=True, dashboard_address=None,
                                                         silence_logs=logging.ERROR)
                self._client = distributed.Client(self._cluster)
                self._own_client = True
            else:
                try:
                    self._client = distributed.Client(self.scheduler, timeout=30)
                except (OSError, TimeoutError) as e:
                    raise EnvironmentProblem(f"cannot reach the Dask scheduler {self.scheduler}: "
                                             f"{e}") from None
                self._own_client = True
        return self._client

    @property
    def workers(self) -> int:
        """Worker threads the scheduler knows of now (at least 1)."""
        info = self.client.scheduler_info()
        return max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))

    @property
    def dashboard_link(self) -> str | None:
        """The Dask dashboard's address, when the cluster serves one."""
        try:
            link = self.client.dashboard_link
        except Exception:
            return None
        return link or None

    def close(self) -> None:
        """Close the client and cluster this executor started (a given Client stays open)."""
        if self._own_client and self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None

    def __enter__(self) -> "DaskExecutor":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- the interface -------------------------------------------------------------------------
    def map(self, fn, items, *, on_done=None) -> list[Outcome]:
        items = list(items)
        if not items:
            return []
        distributed = _distributed()
        client = self.client
        batch = uuid.uuid4().hex[:12]
        [fn_remote] = client.scatter([fn], broadcast=True, hash=False)
        futures = [client.submit(_task, fn_remote, i, item, key=f"airfoil-{batch}-{i}",
                                 retries=self.retries, pure=False)
                   for i, item in enumerate(items)]
        index = {f.key: i for i, f in enumerate(futures)}
        out: list[Outcome | None] = [None] * len(items)
        try:
            for fut in distributed.as_completed(futures):
                i = index[fut.key]
                try:
                    o = fut.result()
                except Exception as e:  # the task's own failure, or its workers' deaths
                    o = _failure(i, e)
                out[i] = o
                if on_done is not None:
                    on_done(o)
        finally:
            client.cancel([f for f in futures if not f.done()] + [fn_remote])
        return out  # type: ignore[return-value]

    def __repr__(self) -> str:
        where = self.scheduler if isinstance(self.scheduler, str) else (
            "local cluster" if self.scheduler is None else "client")
        return f"DaskExecutor({where!r})"


def executor_from(workers: int | None = None, scheduler=None) -> Executor:
    """The executor for a batch: a :class:`DaskExecutor` on ``scheduler`` (an address or a
    Client; else ``$AIRFOIL_SCHEDULER`` when set), otherwise ``workers`` processes on this
    machine (:class:`LocalExecutor`; one worker runs in this process; None = every CPU)."""
    if scheduler is None:
        scheduler = os.environ.get(SCHEDULER_ENV) or None
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if workers == 1:
        return SerialExecutor()
    return LocalExecutor(workers)
