"""One interface for every batch of independent tasks: polar generation, sweeps, optimizer
evaluations, scoring many files, :func:`airfoil_tool.sim.batch.simulate_many`.

The protocol (:class:`Executor`) is one method::

    executor.map(fn, items, *, on_done=None) -> list[Outcome]

* ``fn(item)`` is called once per item; the answer has one :class:`Outcome` per item, **in the
  order of** ``items``, whatever order they finished in.
* A failing item is **data, not an exception**: its outcome has ``ok`` False and an
  :class:`ErrorInfo` (exception type, one-line message, and for toolkit errors the field, path
  and exit code); the other items still run. :meth:`Outcome.unwrap` gives the value or raises
  the error again (toolkit errors as their own class).
* ``on_done(outcome)`` is called in the calling process as each item finishes (in finishing
  order), e.g. for a progress bar; ``outcome.index`` says which item it was.
* For executors that run items in other processes, ``fn`` and the items must be picklable
  (module-level functions, :func:`functools.partial` of them, dataclasses). ``fn`` is sent to
  each worker once, not once per item, so a partial that carries a large shared object (a
  :class:`~airfoil_tool.polars.model.PolarSet`) costs one transfer per worker.

Implementations: :class:`SerialExecutor` (this process, in order) and :class:`LocalExecutor`
(a pool of ``workers`` processes on this machine; with the ``fork`` start method, the Linux
default here, the workers inherit what the caller has loaded: polars, compiled code). An
executor for a cluster (Dask) implements the same ``map`` and the callers do not change.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Protocol, Sequence, runtime_checkable


@dataclass(frozen=True)
class ErrorInfo:
    """Why an item failed: the exception's class name, its one-line message (``str(e)``), and
    for toolkit errors (:class:`~airfoil_tool.errors.AirfoilError`) its ``exit_code`` and the
    ``field``/``path``/``option``/``line`` it named (None otherwise)."""

    type: str
    message: str
    exit_code: int | None = None
    field: str | None = None
    path: str | None = None
    option: str | None = None
    line: int | None = None
    raw_message: str | None = None

    @classmethod
    def of(cls, exc: BaseException) -> "ErrorInfo":
        from airfoil_tool.errors import AirfoilError

        text = " ".join(str(exc).split()) or type(exc).__name__
        if isinstance(exc, AirfoilError):
            return cls(type(exc).__name__, text, exc.exit_code, exc.field, exc.path, exc.option,
                       exc.line, exc.message)
        return cls(type(exc).__name__, text)

    def exception(self) -> Exception:
        """The error as an exception again: the toolkit's own class for toolkit errors, else a
        :class:`RuntimeError` naming the original type."""
        from airfoil_tool import errors

        kind = getattr(errors, self.type, None)
        if isinstance(kind, type) and issubclass(kind, errors.AirfoilError):
            return kind(self.raw_message if self.raw_message is not None else self.message,
                        path=self.path, line=self.line, option=self.option, field=self.field)
        return RuntimeError(f"{self.type}: {self.message}")


@dataclass(frozen=True)
class Outcome:
    """The result of one item: ``value`` when ``ok``, else ``error``; ``wall_s`` is the time the
    item took where it ran."""

    index: int
    value: Any = None
    error: ErrorInfo | None = None
    wall_s: float = 0.0

    @property
    def ok(self) -> bool:
        return self.error is None

    def unwrap(self):
        """The value, or the error raised again (:meth:`ErrorInfo.exception`)."""
        if self.error is not None:
            raise self.error.exception()
        return self.value


@runtime_checkable
class Executor(Protocol):
    """Runs ``fn`` over ``items`` (see the module docstring for the contract)."""

    workers: int

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], *,
            on_done: Callable[[Outcome], None] | None = None) -> list[Outcome]:
        ...


def _run_one(fn, index: int, item) -> Outcome:
    t0 = time.perf_counter()
    try:
        value = fn(item)
    except Exception as e:  # failures are data
        return Outcome(index, error=ErrorInfo.of(e), wall_s=time.perf_counter() - t0)
    return Outcome(index, value=value, wall_s=time.perf_counter() - t0)


class SerialExecutor:
    """Every item in this process, one after the other, in input order."""

    workers = 1

    def map(self, fn, items, *, on_done=None) -> list[Outcome]:
        out = []
        for i, item in enumerate(items):
            o = _run_one(fn, i, item)
            out.append(o)
            if on_done is not None:
                on_done(o)
        return out

    def __repr__(self) -> str:
        return "SerialExecutor()"


# -- process pool ------------------------------------------------------------------------------
_WORKER_FN: Callable | None = None


def _install(fn) -> None:
    global _WORKER_FN
    _WORKER_FN = fn


def _worker_call(index: int, item) -> Outcome:
    return _run_one(_WORKER_FN, index, item)


class LocalExecutor:
    """A pool of ``workers`` processes on this machine (default: the CPUs this process may use).

    ``start_method``: a :mod:`multiprocessing` start method (default ``fork`` where the platform
    has it, else ``spawn``). ``workers=1`` runs the items in this process (as
    :class:`SerialExecutor`). A pool lives for one :meth:`map` call. A worker that dies (killed,
    out of memory, a crash in native code) breaks the pool: every item not finished by then
    fails with an :class:`ErrorInfo` of type ``WorkerDied``; the items already done keep their
    results.
    """

    def __init__(self, workers: int | None = None, start_method: str | None = None):
        from airfoil_tool.errors import InputError

        if workers is None:
            workers = default_workers()
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise InputError(f"need a whole number of workers >= 1, not {workers!r}", field="workers")
        self.workers = workers
        self.start_method = start_method

    def _context(self):
        import multiprocessing as mp

        method = self.start_method
        if method is None:
            method = "fork" if "fork" in mp.get_all_start_methods() else "spawn"
        return mp.get_context(method)

    def map(self, fn, items, *, on_done=None) -> list[Outcome]:
        items = list(items)
        n = min(self.workers, len(items))
        if n <= 1:
            return SerialExecutor().map(fn, items, on_done=on_done)
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        out: list[Outcome | None] = [None] * len(items)
        from airfoil_tool.forking import defer_signals_in_forks

        defer_signals_in_forks()
        with ProcessPoolExecutor(max_workers=n, mp_context=self._context(), initializer=_install,
                                 initargs=(fn,)) as pool:
            futures = {pool.submit(_worker_call, i, item): i for i, item in enumerate(items)}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    o = fut.result()
                except BrokenProcessPool:
                    o = Outcome(i, error=ErrorInfo("WorkerDied", "the worker process running this "
                                                   "item ended abruptly"))
                except Exception as e:  # the item or its result could not be sent (pickling)
                    o = Outcome(i, error=ErrorInfo.of(e))
                out[i] = o
                if on_done is not None:
                    on_done(o)
        return out  # type: ignore[return-value]

    def __repr__(self) -> str:
        return f"LocalExecutor(workers={self.workers})"


def default_workers() -> int:
    """The CPUs this process may run on (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def default_executor(n_items: int | None = None) -> Executor:
    """A :class:`LocalExecutor` over the available CPUs, or a :class:`SerialExecutor` when
    there is one CPU or at most one item."""
    w = default_workers()
    if w <= 1 or (n_items is not None and n_items <= 1):
        return SerialExecutor()
    return LocalExecutor(w)


def map_values(executor: Executor, fn, items: Sequence, **kw) -> list:
    """``executor.map`` and :meth:`Outcome.unwrap` of each, for callers that want the first
    failure raised (in input order)."""
    return [o.unwrap() for o in executor.map(fn, items, **kw)]
