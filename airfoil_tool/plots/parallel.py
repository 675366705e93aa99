"""Several figures drawn at once, each in a forked worker process.

matplotlib draws one figure on one core; a design's seven figures cost several seconds of
rendering, text layout and PNG encoding. :func:`draw_figures` runs independent figure jobs (each a
callable that writes its own file) in a pool of forked workers, so they share the parent's loaded
modules and data without pickling them; the calling process does other work meanwhile (a
design writes its data files). Where ``fork`` does not exist, or with one core or one job, the
jobs run one after another in this process. :func:`start_drawing` forks a drawing process and
returns at once: it draws the jobs whose data is ready and, later, the batches the caller submits
as their data comes (:meth:`Drawing.submit`), each batch in a process of its own, while the caller
computes the rest.

matplotlib is imported once before the drawing processes fork (:func:`_load_matplotlib`: by the
caller for :func:`draw_figures`, by the drawing process for :func:`start_drawing`), so they share
it instead of each importing it again.

Workers ignore SIGINT (the parent handles it and stops the pool) and die with the parent
(``PR_SET_PDEATHSIG`` on Linux), so an interrupted or killed run leaves no drawing process behind.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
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


@contextlib.contextmanager
def _frozen_for_fork():
    """Hold every object of this process out of the garbage collector's reach (:func:`gc.freeze`)
    while it forks, and give them back afterwards (:func:`gc.unfreeze`): a forked child keeps them
    frozen, so its collections do not walk, and so copy page by page, every object it inherited
    (a drawing process spent about 10 % more CPU per figure that way). This process collects as
    before; a child of :func:`os.fork` that leaves the block keeps its objects frozen."""
    import gc

    me = os.getpid()
    gc.freeze()
    try:
        yield
    finally:
        if os.getpid() == me:
            gc.unfreeze()


def _load_matplotlib() -> None:
    """Import matplotlib's pyplot (Agg) here, once, before forking: the forked processes share the
    loaded modules instead of each importing them (about 0.7 s of CPU per process); and find the
    fonts of the figures' text sizes (:func:`airfoil_tool.plots.figures.warm_fonts`), which every
    process would otherwise look up again (2-5 sizes a figure, 12 ms each)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401

    from airfoil_tool.plots.figures import warm_fonts

    warm_fonts()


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
        with _frozen_for_fork():
            pool = mp.get_context("fork").Pool(n, initializer=_worker_init)
        with pool:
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
    """A forked drawing process that draws batches of figure jobs while the caller goes on
    (:func:`start_drawing`).

    Each batch (the first one given at the start, later ones by :meth:`submit`) is drawn by a
    process of its own, forked from the drawing process once it has imported matplotlib, so the
    batches are drawn side by side and every one shares the loaded modules.
    """

    def __init__(self, proc, conn):
        self._proc, self._conn = proc, conn
        self._sending: threading.Event | None = None    # set once the last submission is written

    def submit(self, make_jobs: Callable[[T], Sequence[Callable[[], object]]], payload: T,
               nice: int = 0) -> None:
        """Have the jobs ``make_jobs(payload)`` drawn, by a process ``nice`` steps below this
        one's scheduling priority (``os.nice``). ``make_jobs`` is a module-level function and
        ``payload`` a picklable object: both are sent to the drawing process, which was forked
        before the payload existed. A drawing process that is gone is reported by :meth:`wait`.

        The payload is pickled here, as it is now, and returns at once: the bytes are written by a
        thread, after those of the submissions before, so the caller does not wait while the
        drawing process is still importing matplotlib and the pipe is full (a design's scores are
        about a megabyte; a pipe holds 64 KiB)."""
        from multiprocessing.reduction import ForkingPickler

        data = bytes(ForkingPickler.dumps(("jobs", make_jobs, payload, int(nice))))
        before, sent = self._sending, threading.Event()

        def send() -> None:
            try:
                if before is not None:
                    before.wait()
                self._conn.send_bytes(data)
            except OSError:            # the process ended (killed): wait() says so
                pass
            finally:
                sent.set()

        self._sending = sent
        threading.Thread(target=send, name="figure-batches", daemon=True).start()

    def _sent(self) -> None:
        """Wait until every submission is written (or failed to be: the process is gone). An event
        the writing thread sets, not ``Thread.join``: a join that a signal interrupts can leave the
        thread marked as ended while it still writes."""
        if self._sending is not None:
            self._sending.wait()
            self._sending = None

    def wait(self) -> None:
        """Wait until every job of every batch has run; the first job that raised is raised here
        (as :func:`draw_figures` does). Interrupted while it waits (a signal's exception), it ends
        the drawing process (:meth:`stop`) before the exception goes on: one that was not yet
        told ``done`` would wait for it for ever."""
        try:
            self._sent()
            self._conn.send(("done",))
            outcomes = self._conn.recv()
        except (EOFError, OSError):    # the process ended without reporting (killed)
            outcomes = [_LOST]
        except BaseException:
            self.stop()
            raise
        self._proc.join()
        self._conn.close()
        for o in outcomes:
            if o is not None:
                _raise(o)

    def stop(self) -> None:
        """End the drawing process (and the batches it draws) if it still runs: the caller failed
        or was interrupted."""
        if self._proc.is_alive():
            self._proc.kill()          # it has nothing to clean up; its batches die with it (PDEATHSIG)
        self._proc.join()
        self._sent()                   # a write still pending fails now that the reader is gone
        self._conn.close()


_LOST = ("other", "RuntimeError", "a drawing process ended before it had drawn every figure", None, None)


def _fork_batch(jobs: Sequence[Callable[[], object]], nice: int = 0):
    """Draw ``jobs`` in a forked child of this (drawing) process, ``nice`` steps lower in priority;
    returns (pid, connection) on which the child sends its outcomes."""
    global _JOBS
    import multiprocessing.connection as mpc

    recv, send = mpc.Pipe(duplex=False)
    _JOBS = list(jobs)
    with _frozen_for_fork():
        pid = os.fork()
    if pid == 0:         # pragma: no cover - runs in the child (its coverage is not collected)
        code = 1
        try:
            recv.close()
            _worker_init()
            if nice > 0:
                os.nice(nice)
            send.send([_run(i) for i in range(len(_JOBS))])
            code = 0
        finally:
            os._exit(code)
    send.close()
    _JOBS = []
    return pid, recv


def _failing(error: Exception) -> Callable[[], object]:
    def job():
        raise error
    return job


def _serve(sizes: Sequence[int], nice: int, conn) -> None:
    """The drawing process: import matplotlib, draw the first batches (``_JOBS`` cut into batches of
    ``sizes`` jobs, with ``nice``) and every batch the caller submits, each in a forked child;
    report every outcome when told ``done``."""
    _worker_init()
    _load_matplotlib()
    first, batches = list(_JOBS), []
    for n in sizes:
        batches.append(_fork_batch(first[:n], nice))
        first = first[n:]
    while True:
        try:
            msg = conn.recv()
        except EOFError:             # the caller is gone: so are the batches (they die with this process)
            return
        if msg[0] != "jobs":
            break
        try:
            jobs = msg[1](msg[2])
        except Exception as e:       # building the jobs failed: reported as the batch's failure
            jobs = [_failing(e)]
        batches.append(_fork_batch(jobs, msg[3]))
    outcomes: list = []
    for pid, recv in batches:
        try:
            outcomes += recv.recv()
        except EOFError:
            outcomes.append(_LOST)
        recv.close()
        os.waitpid(pid, 0)
    conn.send(outcomes)
    conn.close()


def start_drawing(batches: Sequence[Sequence[Callable[[], object]]], nice: int = 0) -> Drawing | None:
    """Start a drawing process that draws the figure jobs of ``batches`` (closures over the
    caller's data as it is now: the process is forked; each batch in a process of its own) and,
    later, the batches given to :meth:`Drawing.submit`; return at once (:meth:`Drawing.wait`
    collects every outcome). With no ``batches`` the process imports matplotlib and waits for the
    first :meth:`Drawing.submit`: started before the caller's data exists, it has matplotlib loaded
    by the time the data comes. ``nice``: these first batches are drawn that many steps lower in
    scheduling priority (``os.nice``), so the caller's own work, when it is what the last figures
    wait for, keeps its core.

    matplotlib is imported by the drawing process, not by the caller, so the caller goes on
    computing meanwhile. The process and the ones it draws in ignore SIGINT and die with their
    parent, like the workers of :func:`draw_figures`. Returns None (nothing started: the caller
    draws the jobs itself) where ``fork`` does not exist or with one core, where drawing beside the
    caller gains nothing."""
    global _JOBS
    import multiprocessing as mp

    batches = [list(b) for b in batches if len(b)]
    if (os.cpu_count() or 1) <= 1 or "fork" not in mp.get_all_start_methods():
        return None
    from airfoil_tool.forking import defer_signals_in_forks

    defer_signals_in_forks()
    ctx = mp.get_context("fork")
    here, there = ctx.Pipe(duplex=True)
    _JOBS = [job for b in batches for job in b]
    try:
        proc = ctx.Process(target=_serve, args=([len(b) for b in batches], int(nice), there), daemon=True)
        with _frozen_for_fork():
            proc.start()
    finally:
        _JOBS = []
        there.close()
    return Drawing(proc, here)
