"""A fast, deterministic stand-in for XFOIL in the scale-out tests: an analytic polar of a foil
from its coordinates (thin-airfoil lift slope and zero-lift angle from the camber, a parabolic
drag polar centred on a design Cl that grows with camber, whose profile drag grows with
thickness and falls with Re).

``fake_polar(foil, re, settings)`` has the signature of the polar farm's ``compute``;
``fake_envelope_cl_cd`` is the same model evaluated directly (the tests' second method).
"""

from __future__ import annotations

import time

import numpy as np


def shape(coords) -> tuple[float, float]:
    """(thickness, camber) of a foil as chord fractions: max y - min y, and their mean."""
    y = np.asarray(coords, dtype=float)[:, 1]
    return float(y.max() - y.min()), float((y.max() + y.min()) / 2)


def coefficients(coords, re: float, alpha_deg):
    """(cl, cd) of the analytic model at ``alpha_deg``."""
    t, m = shape(coords)
    a = np.radians(np.asarray(alpha_deg, dtype=float))
    cl = 2 * np.pi * (a + 2.0 * m)
    cd = (0.006 + 0.08 * t * t) * (6e4 / re) ** 0.5 + 0.012 * (cl - 8.0 * m) ** 2
    return cl, cd


def fake_polar(foil, re: float, settings, *, delay_s: float = 0.0):
    from airfoil_tool.polars.xfoil import make_polar

    if delay_s:
        time.sleep(delay_s)
    if "bad" in foil.name:
        raise RuntimeError("the analysis did not converge")
    alphas = np.asarray(settings.alphas_deg, dtype=float)
    cl, cd = coefficients(foil.coords, re, alphas)
    rows = np.column_stack([alphas, cl, cd, 0.5 * cd, -0.05 * cl, np.full_like(cl, 0.5),
                            np.full_like(cl, 0.9)])
    return make_polar(foil.name, re, rows, -1.0 - 2.0 * cl, mach=settings.mach,
                      ncrit=settings.ncrit, panels=settings.panels, source="fake", n_failed=0,
                      xtr=settings.xtr_forced)


def fake_envelope_cl_cd(coords, re_values, alphas_deg) -> float:
    """Mean over ``re_values`` of the best Cl/Cd over ``alphas_deg`` (the screen's metric)."""
    best = []
    for re in re_values:
        cl, cd = coefficients(coords, re, alphas_deg)
        best.append(float(np.max(cl / cd)))
    return float(np.mean(best))


def sleep_then_square(x: float, *, delay_s: float = 0.5) -> float:
    time.sleep(delay_s)
    return x * x
