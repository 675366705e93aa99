"""One entry point for computing polars with either backend (XFOIL or NeuralFoil).

:func:`compute_polars` takes foils and Reynolds numbers and returns one
:class:`~airfoil_tool.polars.xfoil.PolarRun` per (foil, Re) pair, whatever the backend, so
callers (the ``airfoil polar`` command, the design loop) handle results in one way.
:func:`backend_version` names the installed version that goes into a polar's identity.
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

from airfoil_tool.errors import InputError
from airfoil_tool.polars.identity import BACKENDS
from airfoil_tool.polars.xfoil import (DEFAULT_POINT_TIMEOUT_S, DEFAULT_TIMEOUT_S, PolarJob,
                                       PolarRun, find_xfoil, find_xvfb, run_xfoil_batch)



def check_backend(backend: str) -> None:
    """Raise a one-line error now if ``backend`` is unknown (InputError, field ``backend``) or its
    program/package is missing (EnvironmentProblem)."""
    if backend == "xfoil":
        find_xfoil()
        find_xvfb()
    elif backend == "neuralfoil":
        from airfoil_tool.polars.neural import _import

        _import()
    else:
        raise InputError(f"unknown backend '{backend}'; choose {' or '.join(BACKENDS)}",
                         field="backend")


def backend_version(backend: str) -> str:
    """The installed version of ``backend`` (``"6.99"`` for XFOIL, ``"0.3.3"`` for NeuralFoil).

    EnvironmentProblem when the backend is not installed; InputError when it is unknown.
    """
    if backend == "xfoil":
        from airfoil_tool.polars.xfoil import xfoil_version

        return xfoil_version()
    if backend == "neuralfoil":
        from airfoil_tool.polars.neural import neuralfoil_version

        return neuralfoil_version().split(" ", 1)[1]
    check_backend(backend)
    raise AssertionError("unreachable")  # pragma: no cover


def compute_polars(jobs: Sequence[PolarJob], backend: str = "xfoil", *, ncrit: float = 9.0,
                   mach: float = 0.0, panels: int | None = 160, iterations: int = 100,
                   timeout_s: float = DEFAULT_TIMEOUT_S,
                   point_timeout_s: float = DEFAULT_POINT_TIMEOUT_S, workers: int | None = None,
                   model_size: str = "xlarge", min_confidence: float = 0.0,
                   on_done: Callable[[PolarRun], None] | None = None,
                   xtr: tuple[float, float] = (1.0, 1.0)) -> list[PolarRun]:
    """Compute the polar of every job (foil, Re, alphas in degrees) with ``backend``.

    Common options: ``ncrit``, ``mach``, ``xtr`` (forced transition x/c, top and bottom; 1 = free).

    XFOIL options: ``panels`` (None = the file's own nodes), ``iterations``, ``timeout_s``
    (per polar, seconds), ``point_timeout_s`` (hang detection per point, seconds), ``workers``
    (parallel XFOIL processes). NeuralFoil options:
    ``model_size``, ``min_confidence``; its runs carry ``info = {"confidence": array,
    "cpmin_reliable": array}``. ``on_done`` is called once per finished run. Results come
    back in job order; failed runs have ``polar = None`` and ``error`` set.
    """
    check_backend(backend)
    if backend == "xfoil":
        return run_xfoil_batch(jobs, ncrit=ncrit, mach=mach, panels=panels, timeout_s=timeout_s,
                               point_timeout_s=point_timeout_s, iterations=iterations,
                               workers=workers, on_done=on_done, xtr=xtr)

    from airfoil_tool.polars.neural import run_neuralfoil_polars

    # group the jobs of one foil and one alpha list into one vectorized call
    groups: dict[tuple[int, tuple[float, ...]], list[int]] = {}
    for i, j in enumerate(jobs):
        groups.setdefault((id(j.foil), tuple(j.alphas_deg)), []).append(i)
    out: list[PolarRun | None] = [None] * len(jobs)
    for (_, alphas), idx in groups.items():
        foil = jobs[idx[0]].foil
        t0 = time.monotonic()
        res = run_neuralfoil_polars(foil, [jobs[i].re for i in idx], alphas, ncrit=ncrit,
                                    model_size=model_size, min_confidence=min_confidence,
                                    mach=mach, xtr=xtr)
        dt = (time.monotonic() - t0) / len(idx)
        for i, npol in zip(idx, res):
            j = jobs[i]
            run = PolarRun(npol.polar.foil, j.re, npol.polar, len(set(alphas)), dt, None, "", j.tag,
                           {"confidence": npol.confidence, "cpmin_reliable": npol.cpmin_reliable})
            if npol.polar.empty:
                run.polar, run.error = None, f"no point with confidence >= {min_confidence:g}"
            out[i] = run
            if on_done is not None:
                on_done(run)
    return out  # type: ignore[return-value]
