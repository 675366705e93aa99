"""Spinning-hover simulation (``airfoil simulate``): vehicle files, 6-DOF dynamics, wing
aerodynamics (``paper`` and ``bemt`` models), control, power budget and design checks.

Public API::

    load_vehicle(name_or_path) -> Vehicle
    simulate(vehicle, wing=None, polars=None, aero="bemt", duration_s=30.0, dt_s=1e-3,
             progress=None, spin_rate_rad_s=None, ...) -> SimResult
"""

from airfoil_tool.sim.vehicle import PRESETS, Vehicle, load_vehicle, vehicle_from_dict, with_swirl  # noqa: F401


def __getattr__(name):  # lazy: loading a vehicle does not need the simulation's modules
    if name in ("simulate", "SimResult", "build_wing_model"):
        from airfoil_tool.sim import run

        return getattr(run, name)
    raise AttributeError(name)
