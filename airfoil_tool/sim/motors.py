"""Motor dynamics of the time-stepped simulator: a first-order thrust lag and a command delay.

Both are vehicle parameters (``[control] motor_time_constant_s``, ``control_delay_s``) and are the
model :mod:`airfoil_tool.stability` linearizes:

* **Delay** ``T_d``: the thrust command a motor receives at step ``k`` is the one the controller
  computed ``n_d = round(T_d / dt)`` steps earlier (a ring buffer of commands; the analytic loop
  replaces ``exp(-s T_d)`` by its first-order Pade approximant, which agrees with the pure delay at
  the attitude loop's frequencies). Before the run the buffer holds the first command.
* **Lag** ``tau_m``: each motor's thrust ``T`` follows its (delayed) command ``u`` by
  ``tau_m dT/dt = u - T``. The command is held over a step, so within the step
  ``T(h) = u + (T_0 - u) exp(-h / tau_m)`` exactly; the rigid body's RK4 stages (at ``h = 0, dt/2,
  dt/2, dt``) see the thrust of their own time, which keeps the scheme 4th order. The thrust starts
  at the first command (the motors hold the vehicle at ``t = 0``).

``tau_m = 0`` and ``T_d = 0`` give thrust = command, the simulator without motor dynamics.
"""

from __future__ import annotations

import math

from airfoil_tool.errors import InputError, warn


def delay_steps(delay_s: float, dt_s: float) -> int:
    """Whole time steps of command delay for ``delay_s`` [s] at a step of ``dt_s`` [s] (a delay that
    is not a multiple of the step is rounded, with a warning; a delay > 0 is at least one step)."""
    if not (math.isfinite(delay_s) and delay_s >= 0):
        raise InputError(f"{delay_s!r} s must be a finite delay >= 0", field="control_delay_s")
    if delay_s == 0:
        return 0
    n = max(1, int(round(delay_s / dt_s)))
    if abs(n * dt_s - delay_s) > 1e-6 * delay_s:
        warn(f"control delay {delay_s:g} s is not a multiple of the time step {dt_s:g} s: the run delays "
             f"the commands by {n} steps ({n * dt_s:g} s)")
    return n


def lag_weights(tau_s: float, dt_s: float) -> tuple[float, float, float, float]:
    """``exp(-h / tau_s)`` at the four RK4 stage times ``h = 0, dt/2, dt/2, dt`` (all 0 when
    ``tau_s = 0``: thrust = command)."""
    if tau_s <= 0:
        return (0.0, 0.0, 0.0, 0.0)
    wh = math.exp(-0.5 * dt_s / tau_s)
    return (1.0, wh, wh, math.exp(-dt_s / tau_s))
