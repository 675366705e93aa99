"""Several figures drawn at once, each in a forked worker process.

matplotlib draws one figure on one core; a design's seven figures cost several seconds of
rendering, text layout and PNG encoding. :func:`draw_figures` runs independent figure jobs (each a
callable that writes its own file) in a pool of forked workers, so they share the parent's loaded
modules and data without pickling them; the calling process does other work meanwhile (a
design writes its data files). Where ``fork`` does not exist, or with one core or one job, the
jobs run one after another in this process. :func:`start_figures` draws jobs in one forked
process and returns at once, so figures whose data is ready can be drawn while the caller computes
the rest.

matplotlib is imported by the calling process before it forks (:func:`_load_matplotlib`), so the
forked processes share it instead of each importing it again.

Workers ignore SIGINT (the parent handles it and stops the pool) and die with the parent
(``PR_SET_PDEATHSIG`` on Linux), so an interrupted or killed run leaves no drawing process behind.
"""

from __future__ import annotations

import os
import signal
import sys
from typing import Callable, Sequence, TypeVar

T = TypeVar("T")

#: the jobs of the pool being run; forked workers inherit them and are told only an index
_JOBS: list[Callable[[], object]] = []


def _worker_init() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
        except (OSError, AttributeError):  # pragma: no cover
            pass


def _run(i: int):
    """Run job ``i``; None when it succeeded, else what is needed to raise its error here."""
    try:
        _JOBS[i]()
        return None
    except Exception as e:   # sent back to the parent, which raises it
        from airfoil_tool.errors import AirfoilError

        if isinstance(e, AirfoilError):
            return ("airfoil", type(e).__name__, e.message, e.path, e.field)
        if isinstance(e, OSError):     # the machine (disk full, permission): kept an OSError
            return ("os", e.errno, e.strerror or str(e), e.filename, None)
        return ("other", type(e).__name__, str(e), None, None)


def _raise(outcome) -> None:
    from airfoil_tool import errors

    kind, name, message, path, field = outcome
    if kind == "os":
        raise OSError(name, message, path) if path is not None else OSError(name, message)
    cls = getattr(errors, name, None) if kind == "airfoil" else None
    if isinstance(cls, type) and issubclass(cls, errors.AirfoilError):
        raise cls(message, path=path, field=field)
    raise RuntimeError(f"drawing a figure failed: {name}: {message}")


def _load_matplotlib() -> None:
    """Import matplotlib's pyplot (Agg) here, once, before forking: the forked processes share the
    loaded modules instead of each importing them (about 0.7 s of CPU per process)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401


def default_figure_workers(n_jobs: int) -> int:
    """Worker processes for ``n_jobs`` figures: one per core, at most one per job."""
    return max(1, min(n_jobs, os.cpu_count() or 1))


def draw_figures(jobs: Sequence[Callable[[], object]], workers: int | None = None,
                 meanwhile: Callable[[], T] | None = None) -> T | None:
    """Run the figure ``jobs`` (callables that each write one file), ``workers`` at a time.

    Jobs are handed out in the given order (put the slowest first). ``meanwhile``: work of the
    calling process that does not need the figures (writing the data files); it runs here while the
    workers draw, and its result is returned once every figure is drawn (after the jobs, in the
    serial path). The first job that raised is raised here, after every job has finished; an
    :class:`~airfoil_tool.errors.AirfoilError` keeps its type, message, path and field. When
    ``meanwhile`` raises, the workers are stopped and its error is raised.
    """
    global _JOBS
    jobs = list(jobs)
    n = default_figure_workers(len(jobs)) if workers is None else max(1, int(workers))
    import multiprocessing as mp

    if n <= 1 or len(jobs) <= 1 or "fork" not in mp.get_all_start_methods():
        for job in jobs:
            job()
        return meanwhile() if meanwhile is not None else None
    _load_matplotlib()
    _JOBS = jobs
    try:
        from airfoil_tool.forking import defer_signals_in_forks

        defer_signals_in_forks()
        with mp.get_context("fork").Pool(n, initializer=_worker_init) as pool:
            pending = pool.map_async(_run, range(len(jobs)), chunksize=1)
            got = meanwhile() if meanwhile is not None else None
            outcomes = pending.get()
    finally:
        _JOBS = []
    for o in outcomes:
        if o is not None:
            _raise(o)
    return got


class Drawing:
    """Figure jobs being drawn by one forked process while the caller goes on (:func:`start_figures`)."""

    def __init__(self, proc, conn):
        self._proc, self._conn = proc, conn

    def wait(self) -> None:
        """Wait until every job has run; the first job that raised is raised here (as
        :func:`draw_figures` does)."""
        try:
            outcomes = self._conn.recv()
        except EOFError:       # the process ended without reporting (killed)
            outcomes = [("other", "RuntimeError", "the drawing process ended before it had drawn every figure",
                         None, None)]
        finally:
            self._proc.join()
            self._conn.close()
        for o in outcomes:
            if o is not None:
                _raise(o)

    def stop(self) -> None:
        """End the drawing process if it still runs (the caller failed or was interrupted)."""
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join()
        self._conn.close()


def _draw_all(n: int, conn) -> None:
    _worker_init()
    conn.send([_run(i) for i in range(n)])
    conn.close()


def start_figures(jobs: Sequence[Callable[[], object]]) -> Drawing | None:
    """Start drawing the figure ``jobs`` one after another in a forked process and return at once
    (:meth:`Drawing.wait` collects them). The process sees the caller's data as it is now; it
    ignores SIGINT and dies with the caller, like the workers of :func:`draw_figures`. Returns None
    (nothing started: the caller draws the jobs itself) where ``fork`` does not exist or with one
    core, where drawing beside the caller gains nothing."""
    global _JOBS
    import multiprocessing as mp

    jobs = list(jobs)
    if not jobs or (os.cpu_count() or 1) <= 1 or "fork" not in mp.get_all_start_methods():
        return None
    _load_matplotlib()
    from airfoil_tool.forking import defer_signals_in_forks

    defer_signals_in_forks()
    ctx = mp.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    _JOBS = jobs
    try:
        proc = ctx.Process(target=_draw_all, args=(len(jobs), send), daemon=True)
        proc.start()
    finally:
        _JOBS = []
        send.close()
    return Drawing(proc, recv)
