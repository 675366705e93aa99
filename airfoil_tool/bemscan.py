"""The compiled branch scan of the pitch-held BEM (:func:`airfoil_tool.bem.bracket`), in numba.

The scan looks, per (state, station), for the sign change of the residual nearest ``+-pi/2`` on
the :data:`~airfoil_tool.bem.BRANCH_SCAN_POINTS`-point grid from ``phi0`` towards ``+-pi/2``: the
last grid point on ``g0``'s side. The numpy scan evaluates the residual on the whole grid (or, in
hover, on the points the polars' envelope leaves open) and then picks that point. This kernel
walks each element's grid down from ``+-pi/2`` and stops at the first point on ``g0``'s side,
which is the same point by definition, so it evaluates only the points above the root: typically
a third to two thirds of the grid, without temporaries.

It is a transcription of :func:`airfoil_tool.bem.residual` (Prandtl's annulus loss of
:func:`~airfoil_tool.bem.annulus_loss`, the swirl of :func:`~airfoil_tool.bem.swirl_ratio` with
its Re update, the Reynolds number of the relative wind or of ``omega r``) and of
:meth:`airfoil_tool.polars.section.SectionPolars.__call__` (linear in Re between polars, linear
in alpha on the resampled grid), the same operations in the same order. Only the grid index is
taken from it: the caller evaluates the bracket's ends with the numpy residual, so a solve gives
the numbers of the numpy scan whenever both find the same cell (they could differ only where a
residual on the grid is zero to rounding; the tests hold whole solves and wing-load tables equal).

numba is optional (the ``fast`` extra); :func:`airfoil_tool.bem.solve_hover` uses this kernel
when numba is loaded already (``scan="auto"``) or when asked (``scan="compiled"``). The JIT
cache is kept on disk as for :mod:`airfoil_tool.sim.fastloop`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True)
_TWO_OVER_PI = 2.0 / math.pi
_DEG_PER_RAD = 180.0 / math.pi
_SIN_MIN = 1e-12


@_jit
def _coeff(re, alpha_rad, g, row0, base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step):
    """(cl, cd) of a station of section group ``g`` at ``re``, ``alpha_rad`` (SectionPolars)."""
    if re < 1.0:
        re = 1.0
    n = nR[g]
    if n == 1:
        j0 = 0
        w = 0.0
    else:
        lo = R[g, 0]
        hi = R[g, n - 1]
        rc = re
        if rc < lo:
            rc = lo
        if rc > hi:
            rc = hi
        idx = 0
        while idx < n and R[g, idx] <= rc:          # searchsorted(side="right")
            idx += 1
        j0 = idx - 1
        if j0 > n - 2:
            j0 = n - 2
        w = (rc - R[g, j0]) / dR[g, j0]
    al = alpha_rad * _DEG_PER_RAD
    if al < -180.0:
        al = -180.0
    if al > 180.0:
        al = 180.0
    x = (al - grid0) / step
    i0 = math.floor(x)
    if i0 < 0:
        i0 = 0
    if i0 > ng - 2:
        i0 = ng - 2
    t = x - i0
    k0 = base[g] + (row0 + j0) * ng + i0
    k1 = k0 + ng if n > 1 else k0
    u = 1.0 - t
    v = 1.0 - w
    cl = v * (cl_tab[k0] * u + cl_tab[k0 + 1] * t) + w * (cl_tab[k1] * u + cl_tab[k1 + 1] * t)
    cd = v * (cd_tab[k0] * u + cd_tab[k0 + 1] * t) + w * (cd_tab[k1] * u + cd_tab[k1 + 1] * t)
    return cl, cd


@_jit
def _swirl(kappa_f, s, co, cl, cd, lim):
    x = kappa_f * (cl * s + cd * co) / (s if abs(s) > _SIN_MIN else _SIN_MIN)
    if x != x:
        x = 0.0
    if x < -lim:
        x = -lim
    if x > lim:
        x = lim
    return x


@_jit
def _residual(s, co, F, i, alpha, rho_omr, lam, re_fixed, chord, mu, four_pi_r, half_bc, bc, eight_pi_r,
              re_w, swirl, swirl_lim, group, row0, base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step):
    """:func:`airfoil_tool.bem.residual` ``g`` of station ``i`` (pitch held) at an inflow angle of
    sine ``s`` and cosine ``co``, loss factor ``F`` there and angle of attack ``alpha``."""
    g = group[i]
    if re_w:
        re = rho_omr / max(abs(co), 1e-12) * chord / mu
    else:
        re = re_fixed
    cl, cd = _coeff(re, alpha, g, row0[i], base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step)
    x = 0.0
    if swirl:
        kf = bc[i] / (eight_pi_r[i] * max(F, 1e-12))
        lim = abs(co) * swirl_lim
        x = _swirl(kf, s, co, cl, cd, lim)
        if re_w:
            re = rho_omr / max(abs(co + x), 1e-12) * chord / mu
            cl, cd = _coeff(re, alpha, g, row0[i], base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step)
            x = _swirl(kf, s, co, cl, cd, lim)
    return four_pi_r[i] * F * abs(s) * (s - lam * (co + x)) - half_bc[i] * (cl * co - cd * s)


@_jit
def _last_on_side(phi0, g0, skip, Xp, S, C, F_tab, bounds, held, omr, lam, re_fixed, four_pi_r, half_bc, bc,
                  eight_pi_r, chord, rho, mu, re_w, swirl, swirl_lim, group, row0, base, R, dR, nR,
                  cl_tab, cd_tab, ng, grid0, step, k_last):
    """Per (state, station) of the (m, n) arrays: the last index ``k`` of the scan grid
    ``sign Xp[k]`` strictly beyond ``phi0`` whose residual has the sign of ``g0`` (``sign`` + where
    ``g0 <= 0``), -1 when none has or when ``skip``; written into ``k_last``. A point whose sign
    ``bounds`` decide (Cn's range over Re, ``(4, K, n)``: lo, hi up; lo, hi down) is not evaluated."""
    m, n = phi0.shape
    K = Xp.size
    for a in range(m):
        for i in range(n):
            k_last[a, i] = -1
            if skip[a, i]:
                continue
            gz = g0[a, i]
            up = not (gz > 0.0)
            p0 = phi0[a, i]
            rho_omr = rho * omr[a, i]
            for k in range(K - 1, -1, -1):
                if up:
                    X = Xp[k]
                    if not X > p0:
                        break
                    s = S[k]
                else:
                    X = -Xp[k]
                    if not X < p0:
                        break
                    s = -S[k]
                co = C[k]
                F = F_tab[k, i]
                # the residual's range over all Re and swirl (bounds: Cn's range over Re)
                lo = bounds[0 if up else 2, k, i]
                hi = bounds[1 if up else 3, k, i]
                lm = lam[a, i]
                mom = four_pi_r[i] * F * abs(s)
                t0 = s - lm * co
                dt = abs(lm) * abs(co) * swirl_lim if swirl else 0.0
                g_lo = mom * (t0 - dt) - half_bc[i] * hi
                g_hi = mom * (t0 + dt) - half_bc[i] * lo
                margin = 1e-9 * (mom * (abs(t0) + dt) + half_bc[i] * max(abs(lo), abs(hi))) + 1e-300
                if g_lo > margin:
                    if gz > 0.0:
                        k_last[a, i] = k
                        break
                    continue
                if g_hi < -margin:
                    if gz < 0.0:
                        k_last[a, i] = k
                        break
                    continue
                G = _residual(s, co, F, i, held[i] - X, rho_omr, lam[a, i], re_fixed[a, i],
                              chord[i], mu, four_pi_r, half_bc, bc, eight_pi_r, re_w, swirl, swirl_lim,
                              group, row0, base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step)
                if (G > 0.0) if gz > 0.0 else (G < 0.0):
                    k_last[a, i] = k
                    break


def last_on_side(prob, phi0: np.ndarray, g0: np.ndarray, skip: np.ndarray, grid) -> np.ndarray:
    """The scan's last index on ``g0``'s side per (state, station) (int array shaped like
    ``phi0``, -1 for none) for the pitch-held problem ``prob`` of
    :func:`airfoil_tool.bem.solve_hover`, whose section is a
    :class:`~airfoil_tool.polars.section.SectionPolars`; ``grid`` = ``(Xp, F)`` of
    :func:`airfoil_tool.bem.scan_grid`."""
    from airfoil_tool.bem import SWIRL_MAX

    rotor = prob.rotor
    shape = np.shape(phi0)
    Xp, F = grid

    def full(x, dtype=float):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype), shape))

    def per_station(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, float), (rotor.n_stations,)))

    from airfoil_tool.bem import scan_bounds

    group, row0, base, R, dR, nR, cl, cd, ng, grid0, step = prob.section.flat_tables()
    bounds = np.ascontiguousarray(np.stack(scan_bounds(prob)))
    k_last = np.empty(shape, np.intp)
    _last_on_side(full(phi0), full(g0), full(skip, bool), Xp, np.sin(Xp), np.cos(Xp),
                  np.ascontiguousarray(F), bounds, per_station(prob.held), full(prob.omr), full(prob.lam),
                  full(prob.re_fixed), per_station(prob.four_pi_r), per_station(prob.half_bc),
                  per_station(rotor.n_wings * rotor.chord_m), per_station(8.0 * np.pi * rotor.r_m),
                  per_station(rotor.chord_m), float(prob.air.rho_kg_m3), float(prob.air.mu_Pa_s),
                  prob.re_speed == "W", bool(prob.swirl), SWIRL_MAX / (1.0 - SWIRL_MAX),
                  group, row0, base, R, dR, nR, cl, cd, int(ng), float(grid0), float(step), k_last)
    return k_last
