"""Batches of simulations: :func:`simulate_many` flies many vehicles or wings with one call.

Each member is one :func:`~airfoil_tool.sim.run.simulate` run, exactly as a call of its own
would make it (same engine, same table fill, so the same numbers), run through one
:class:`~airfoil_tool.executor.Executor`: the polars are loaded once and shared, the compiled
loop (and, for ``bemt``, the compiled BEM solve) is loaded once in the calling process before
the workers start (with the ``fork`` start method they inherit it instead of loading it again),
and members that fly the same wing on the same vehicle air share one lazily filled
:class:`~airfoil_tool.sim.aero.WingLoadTable` inside a worker (a sweep of controller gains solves
the wing's nodes once).

A member is a :class:`SimCase`, a :class:`~airfoil_tool.sim.vehicle.Vehicle` (flown with its own
wing table), a wing table (Columns or a DataFrame, flown on ``vehicle=``) or a ``(vehicle, wing)`` pair.
Failures come back as data (:class:`~airfoil_tool.executor.Outcome`), in input order.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from airfoil_tool.errors import InputError
from airfoil_tool.sim.run import DEFAULT_DURATION_S, MAX_STEPS, resolve_engine


@dataclass(frozen=True)
class SimCase:
    """One member of a batch: ``vehicle`` and optionally a ``wing`` table replacing its own,
    and a ``spin_rate_rad_s`` overriding the batch's."""

    vehicle: Any
    wing: Any = None
    spin_rate_rad_s: float | None = None


@dataclass(frozen=True)
class _Settings:
    polars: Any
    aero: str
    duration_s: float
    dt_s: float
    spin_rate_rad_s: float | None
    record_dt_s: float
    engine: str
    max_steps: int


def _cases(members: Sequence, vehicle) -> list[SimCase]:
    from airfoil_tool.sim.vehicle import Vehicle

    out = []
    for k, m in enumerate(members):
        if isinstance(m, SimCase):
            out.append(m)
        elif isinstance(m, Vehicle):
            out.append(SimCase(m))
        elif isinstance(m, tuple) and len(m) == 2 and isinstance(m[0], Vehicle):
            out.append(SimCase(m[0], m[1]))
        elif hasattr(m, "columns"):
            if vehicle is None:
                raise InputError(f"member {k} is a wing table: give the vehicle to fly it on",
                                 field="vehicle")
            out.append(SimCase(vehicle, m))
        else:
            raise InputError(f"member {k} is a {type(m).__name__}, not a vehicle, a wing table, a "
                             "(vehicle, wing) pair or a SimCase", field="members")
    return out


#: the tables of one worker process, by wing (see the module docstring); small and per batch
_TABLES: dict = {}


def _table_key(case: SimCase, st: _Settings):
    v = case.vehicle
    w = case.wing
    if w is None:
        wing_id = ("file", v.wings.table)
    else:
        from airfoil_tool.columns import Columns

        wing_id = ("table", Columns.of(w).digest())
    # every field of [wings] and [air] (the model is built from them), the model and the polars
    return (wing_id, repr(v.wings), repr(v.air), st.aero, id(st.polars))


def _shared_table(case: SimCase, st: _Settings):
    """The worker's table for this member's wing, and the warnings its model was built with."""
    from airfoil_tool.errors import collect_warnings
    from airfoil_tool.sim.aero import WingLoadTable
    from airfoil_tool.sim.run import build_wing_model

    key = _table_key(case, st)
    hit = _TABLES.get(key)
    if hit is None:
        with collect_warnings() as built:
            model = build_wing_model(case.vehicle, case.wing, st.polars, st.aero)
        if len(_TABLES) >= 32:
            _TABLES.clear()
        hit = _TABLES[key] = (WingLoadTable(model), list(built))
    return hit


def _run_case(case: SimCase, settings: _Settings):
    from airfoil_tool.sim.run import simulate

    st = settings
    spin = case.spin_rate_rad_s if case.spin_rate_rad_s is not None else st.spin_rate_rad_s
    table, built = _shared_table(case, st) if case.vehicle.wings.count else (None, [])
    r = simulate(case.vehicle, polars=st.polars, aero=st.aero, duration_s=st.duration_s,
                 dt_s=st.dt_s, spin_rate_rad_s=spin, record_dt_s=st.record_dt_s,
                 max_steps=st.max_steps, engine=st.engine, table=table)
    if built:  # as a run of its own reports them: the model's warnings first
        r.warnings = list(dict.fromkeys(built + r.warnings))
    return r


def simulate_many(members: Sequence, *, vehicle=None, polars=None, aero: str = "bemt",
                  duration_s: float = DEFAULT_DURATION_S, dt_s: float = 1e-3,
                  spin_rate_rad_s: float | None = None, record_dt_s: float = 0.01,
                  engine: str = "auto", max_steps: int = MAX_STEPS, executor=None,
                  on_done: Callable | None = None) -> list:
    """Simulate every member (see the module docstring); one
    :class:`~airfoil_tool.executor.Outcome` per member, in order, whose ``value`` is the
    :class:`~airfoil_tool.sim.run.SimResult` that ``simulate`` gives for that member alone.

    ``executor``: any :class:`~airfoil_tool.executor.Executor` (default
    :func:`~airfoil_tool.executor.default_executor`). The other arguments are those of
    :func:`~airfoil_tool.sim.run.simulate`, the same for every member (``spin_rate_rad_s`` may be
    set per member with a :class:`SimCase`). ``on_done(outcome)`` as each member finishes.
    """
    from airfoil_tool.executor import default_executor

    cases = _cases(members, vehicle)
    engine = resolve_engine(engine)
    if engine == "compiled":
        from airfoil_tool.bemscan import warm as warm_bem
        from airfoil_tool.sim.fastloop import warm

        warm()
        if aero == "bemt":
            warm_bem()
    st = _Settings(polars, aero, float(duration_s), float(dt_s), spin_rate_rad_s, float(record_dt_s),
                   engine, int(max_steps))
    ex = executor if executor is not None else default_executor(len(cases))
    try:
        return ex.map(functools.partial(_run_case, settings=st), cases, on_done=on_done)
    finally:
        _TABLES.clear()
