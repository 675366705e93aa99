"""What a trim costs (airfoil_tool.trim.trim, airfoil_tool.optimize.Evaluator): no spin rate is solved twice.

Brent's method on the spin rate starts from the grid's loads at the bracket ends, the trim's final
loads are those of a spin rate it solved, and the optimizer's checks read the trimmed spin's loads
from that solve; the trim found is the one of a wing model that answers every call afresh.
"""

from __future__ import annotations

import collections

import numpy as np
import pytest

from airfoil_tool.sim import load_vehicle
from airfoil_tool.trim import trim


@pytest.fixture(scope="module")
def ps():
    from airfoil_tool.polars.formats import load_polar_set

    return load_polar_set(None)


class Recording:
    """A wing model passed through, recording the spin rates of ``solve`` and ``solve_many``."""

    def __init__(self, model):
        self.inner, self.single, self.grid = model, collections.Counter(), []
        self.model, self.rotor = model.model, model.rotor

    def solve(self, omega, v_axial=0.0):
        self.single[float(omega)] += 1
        return self.inner.solve(omega, v_axial)

    def solve_many(self, omegas, vs):
        self.grid.extend(float(w) for w in np.atleast_1d(omegas))
        return self.inner.solve_many(omegas, vs)


def test_golden_trim_solves_no_spin_rate_twice_and_is_the_plain_models_trim(ps):
    from airfoil_tool.sim.run import build_wing_model

    v = load_vehicle("paper-sim")
    model = build_wing_model(v, None, ps, "bemt")
    rec = Recording(model)
    t = trim(v, rec)
    assert t.ok
    assert max(rec.single.values()) == 1                  # each spin rate solved once
    assert not set(rec.single) & set(rec.grid)            # the grid's rates are not solved again
    assert t.evaluations == 1 + sum(rec.single.values())
    # the answer is the trim's balance at its spin rate, from a fresh solve there
    e = model.solve(t.omega_rad_s, 0.0)
    assert t.wing_lift_N == e.lift_N and t.wing_torque_Nm == e.torque_Nm
    assert abs(t.residual_Nm) <= 1e-6 * t.wing_torque_Nm + 1e-9


def test_invariant_optimizer_checks_read_the_trimmed_solve(ps, monkeypatch):
    from airfoil_tool.optimize import Evaluator, OptimizeSpec, reference_values
    from airfoil_tool.sim.aero import WingModel

    calls = collections.Counter()
    plain = WingModel.solve

    def counted(self, omega, v_axial=0.0):
        calls[(float(omega), float(v_axial))] += 1
        return plain(self, omega, v_axial)

    monkeypatch.setattr(WingModel, "solve", counted)
    v = load_vehicle("paper-sim")
    spec = OptimizeSpec()
    ev = Evaluator(v, ps, spec)
    e = ev.evaluate(reference_values(spec, v))
    assert np.isfinite(e.omega_rad_s)
    assert calls and max(calls.values()) == 1
    assert (e.omega_rad_s, 0.0) in calls                  # the checks' loads: the trim's own solve
