"""The compiled pitch-held BEM solve (:func:`airfoil_tool.bem.solve_hover`'s branch scan and
safeguarded secant), in numba.

The branch scan looks, per (state, station), for the sign change of the residual nearest
``+-pi/2`` on the scan grid (:func:`airfoil_tool.bem.scan_grid`): the last grid point beyond
``phi0`` on ``g0``'s side. The numpy scan evaluates the residual on the whole grid (or, in hover,
on the points the polars' envelope leaves open) and then picks that point. This kernel walks each
element's grid down from ``+-pi/2``, skips the points whose sign the polars' envelope over Re
decides at any spin rate, climb speed and swirl (:func:`airfoil_tool.bem.scan_bounds`), and stops
at the first point on ``g0``'s side, which is the same point by definition (:func:`_walk`).
:func:`_solve` then runs, per element, the safeguarded secant of
:func:`~airfoil_tool.bem.solve_hover` (same steps, same bisection every 12th iteration, same
stopping rule) from the same bracket. :mod:`airfoil_tool.bem` builds the kernels' arrays
(``bem.compiled_solve``, ``bem.compiled_last_on_side``); this module holds only the kernels.

The residual is a transcription of :func:`airfoil_tool.bem.residual` (Prandtl's annulus loss of
:func:`~airfoil_tool.bem.annulus_loss`, the swirl of :func:`~airfoil_tool.bem.swirl_ratio` with
its Re update, the Reynolds number of the relative wind or of ``omega r``) and of
:meth:`airfoil_tool.polars.section.SectionPolars.__call__` (linear in Re between polars, linear
in alpha on the resampled grid), the same operations in the same order; its transcendental
functions are libm's where numpy has its own, so a compiled solve agrees with the numpy one to
rounding, not bit for bit (the tests hold the scan's index exactly and the solves to 1e-10).

numba is optional (the ``fast`` extra); :func:`airfoil_tool.bem.solve_hover` uses this kernel
when numba is loaded already (``scan="auto"``) or when asked (``scan="compiled"``). The JIT
cache is kept on disk as for :mod:`airfoil_tool.sim.fastloop`; importing this module starts numba
(:func:`airfoil_tool.jit.setup`).
"""

from __future__ import annotations

import math

import numpy as np

from airfoil_tool.jit import njit, setup

_jit = njit(error_model="numpy")   # x / 0 is inf or nan, as in numpy
setup()
_TWO_OVER_PI = 2.0 / math.pi
_DEG_PER_RAD = 180.0 / math.pi
_SIN_MIN = 1e-12
#: per-station columns of the kernels' ``st`` array
HELD, FOUR_PI_R, HALF_BC, BC, EIGHT_PI_R, CHORD = range(6)
#: :func:`_solve` status per element
OK, NOT_CONVERGED, NOT_FINITE = 0, 1, 2


@_jit
def _coeff(re, alpha_rad, i, sec):
    """(cl, cd) of station ``i`` at ``re``, ``alpha_rad`` (``SectionPolars.__call__``); ``sec`` is
    ``SectionPolars.flat_tables()``."""
    group, row0, base, R, dR, nR, cl_tab, cd_tab, ng, grid0, step = sec
    g = group[i]
    if re < 1.0:
        re = 1.0
    n = nR[g]
    if n == 1:
        j0 = 0
        w = 0.0
    else:
        rc = re
        if rc < R[g, 0]:
            rc = R[g, 0]
        if rc > R[g, n - 1]:
            rc = R[g, n - 1]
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
    k0 = base[g] + (row0[i] + j0) * ng + i0
    k1 = k0 + ng if n > 1 else k0
    u = 1.0 - t
    v = 1.0 - w
    cl = v * (cl_tab[k0] * u + cl_tab[k0 + 1] * t) + w * (cl_tab[k1] * u + cl_tab[k1 + 1] * t)
    cd = v * (cd_tab[k0] * u + cd_tab[k0 + 1] * t) + w * (cd_tab[k1] * u + cd_tab[k1 + 1] * t)
    return cl, cd


@_jit
def _loss(i, s, loss):
    """Prandtl's annulus loss (``bem.annulus_loss``) of station ``i`` at ``s = max(|sin phi|, 1e-12)``;
    ``loss`` = (tip_num, r_den, root_num, r_root, has_tip, has_root, weights)."""
    tip_num, r_den, root_num, r_root, has_tip, has_root, weights = loss
    if not (has_tip or has_root):
        return 1.0
    F = 0.0
    for p in range(weights.size):
        f = 1.0
        if has_tip:
            f = _TWO_OVER_PI * math.acos(math.exp(-(tip_num[i, p] / (r_den[i, p] * s))))
        if has_root:
            fr = _TWO_OVER_PI * math.acos(math.exp(-(root_num[i, p] / (r_root * s))))
            f = fr if not has_tip else f * fr
        if f < 0.0:
            f = 0.0
        if f > 1.0:
            f = 1.0
        F += f * weights[p]
    return F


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
def _residual(s, co, F, i, alpha, rho_omr, lam, re_fixed, st, opts, sec):
    """``bem.residual``'s ``g`` of station ``i`` (pitch held) at an inflow angle of sine ``s`` and
    cosine ``co``, with loss factor ``F`` and angle of attack ``alpha`` there; ``opts`` =
    (mu, re from W, swirl, swirl limit over |cos phi|)."""
    mu, re_w, swirl, swirl_lim = opts
    chord = st[i, CHORD]
    re = rho_omr / max(abs(co), 1e-12) * chord / mu if re_w else re_fixed
    cl, cd = _coeff(re, alpha, i, sec)
    x = 0.0
    if swirl:
        kf = st[i, BC] / (st[i, EIGHT_PI_R] * max(F, 1e-12))
        lim = abs(co) * swirl_lim
        x = _swirl(kf, s, co, cl, cd, lim)
        if re_w:
            re = rho_omr / max(abs(co + x), 1e-12) * chord / mu
            cl, cd = _coeff(re, alpha, i, sec)
            x = _swirl(kf, s, co, cl, cd, lim)
    return st[i, FOUR_PI_R] * F * abs(s) * (s - lam * (co + x)) - st[i, HALF_BC] * (cl * co - cd * s)


@_jit
def _g(phi, i, rho_omr, lam, re_fixed, st, opts, sec, loss):
    """The residual at any inflow angle ``phi`` (the loss factor computed there)."""
    s = math.sin(phi)
    sa = abs(s)
    F = _loss(i, sa if sa > _SIN_MIN else _SIN_MIN, loss)
    return _residual(s, math.cos(phi), F, i, st[i, HELD] - phi, rho_omr, lam, re_fixed, st, opts, sec)


@_jit
def _walk(i, p0, gz, rho_omr, lam, re_fixed, grid, st, opts, sec):
    """The scan of one element: the last index ``k`` of the grid whose point ``sign Xp[k]`` lies
    strictly beyond ``p0`` and whose residual has the sign of ``gz`` (-1: none); points whose sign
    the bounds decide are not evaluated. ``grid`` = (Xp, sin Xp, cos Xp, F (K, n), bounds
    (4, K, n): Cn's least and greatest value over Re, up then down)."""
    Xp, S, C, F_tab, bounds = grid
    swirl, swirl_lim = opts[2], opts[3]
    up = gz <= 0.0
    for k in range(Xp.size - 1, -1, -1):
        if up:
            X = Xp[k]
            if not X > p0:
                break
            s = S[k]
            lo = bounds[0, k, i]
            hi = bounds[1, k, i]
        else:
            X = -Xp[k]
            if not X < p0:
                break
            s = -S[k]
            lo = bounds[2, k, i]
            hi = bounds[3, k, i]
        co = C[k]
        F = F_tab[k, i]
        # the residual's range over all Re and swirl (|x| <= swirl_lim |cos phi|)
        mom = st[i, FOUR_PI_R] * F * abs(s)
        hb = st[i, HALF_BC]
        t0 = s - lam * co
        dt = abs(lam) * abs(co) * swirl_lim if swirl else 0.0
        g_lo = mom * (t0 - dt) - hb * hi
        g_hi = mom * (t0 + dt) - hb * lo
        margin = 1e-9 * (mom * (abs(t0) + dt) + hb * max(abs(lo), abs(hi))) + 1e-300
        if g_lo > margin:
            if gz > 0.0:
                return k
            continue
        if g_hi < -margin:
            if gz < 0.0:
                return k
            continue
        G = _residual(s, co, F, i, st[i, HELD] - X, rho_omr, lam, re_fixed, st, opts, sec)
        if (G > 0.0) if gz > 0.0 else (G < 0.0):
            return k
    return -1


@_jit
def _last_on_side(phi0, g0, skip, rho_omr, lam, re_fixed, grid, st, opts, sec, k_last):
    m, n = phi0.shape
    for a in range(m):
        for i in range(n):
            k_last[a, i] = -1
            if not skip[a, i]:
                k_last[a, i] = _walk(i, phi0[a, i], g0[a, i], rho_omr[a, i], lam[a, i],
                                     re_fixed[a, i], grid, st, opts, sec)


@_jit
def _solve(phi0, turning, rho_omr, lam, re_fixed, scale, max_iter, grid, st, opts, sec, loss,
           phi, iters, status):
    """``bem.solve_hover``'s pitch-held solve per element: ``g0``, the scan's cell, then the
    safeguarded secant; writes ``phi``, the iterations and the status of each element."""
    Xp = grid[0]
    K = Xp.size
    half_pi = 0.5 * math.pi
    m, n = phi0.shape
    for e in range(m):
        for i in range(n):
            p0 = phi0[e, i]
            phi[e, i] = p0
            iters[e, i] = 0
            status[e, i] = OK
            if not turning[e, i]:
                continue
            ro, la, rf, sc = rho_omr[e, i], lam[e, i], re_fixed[e, i], scale[i]
            g0 = _g(p0, i, ro, la, rf, st, opts, sec, loss)
            if abs(g0) <= sc:
                continue
            sign = 1.0 if g0 <= 0.0 else -1.0
            k = _walk(i, p0, g0, ro, la, rf, grid, st, opts, sec)
            # the cell (bem._scan_cell): [phi0 or the point, the next point or +-pi/2]
            if k < 0:
                a = p0
                nxt = 0
                while nxt < K and not Xp[nxt] > sign * p0:
                    nxt += 1
                g_a = g0
            else:
                a = sign * Xp[k]
                nxt = k + 1
                g_a = _g(a, i, ro, la, rf, st, opts, sec, loss)
            b = sign * half_pi if nxt >= K else sign * Xp[nxt]
            x_prev, g_prev = a, g_a
            x_cur = 0.5 * (a + b)
            lo, hi = min(a, b) + 1e-9, max(a, b) - 1e-9
            x_cur = min(max(x_cur, lo), hi)       # np.clip
            g_cur = _g(x_cur, i, ro, la, rf, st, opts, sec, loss)
            it = 1
            while True:
                if (g_cur > 0.0) - (g_cur < 0.0) != (g0 > 0.0) - (g0 < 0.0):
                    b = x_cur
                else:
                    a = x_cur
                phi[e, i] = x_cur
                if abs(g_cur) <= sc or abs(b - a) <= 1e-15:
                    break
                if it >= max_iter:
                    status[e, i] = NOT_CONVERGED
                    break
                if not math.isfinite(g_cur):
                    status[e, i] = NOT_FINITE
                    break
                it += 1
                cand = x_cur - g_cur * (x_cur - x_prev) / (g_cur - g_prev)   # secant step
                lo, hi = min(a, b), max(a, b)
                if not math.isfinite(cand) or cand <= lo or cand >= hi or it % 12 == 0:
                    cand = 0.5 * (lo + hi)
                x_prev, g_prev = x_cur, g_cur
                x_cur = cand
                g_cur = _g(x_cur, i, ro, la, rf, st, opts, sec, loss)
            iters[e, i] = it


def warm() -> None:
    """Load (or compile, the first time on this machine) :func:`_solve`'s kernel in this process
    with the argument types it is called with, so that forked workers start with it loaded."""
    f2, i1 = np.zeros((1, 1)), np.zeros(1, np.intp)
    z1 = np.zeros(1)
    grid = (z1, z1, z1, f2, np.zeros((4, 1, 1)))
    sec = (i1, i1, i1, f2, f2, i1, z1, z1, 2, 0.0, 1.0)
    loss = (f2, f2, f2, 0.0, False, False, z1)
    i2 = np.zeros((1, 1), np.intp)
    _solve(f2, np.zeros((1, 1), bool), f2, f2, f2, z1, 1, grid, np.zeros((1, 6)), (1.0, True, False, 1.0),
           sec, loss, f2.copy(), i2, i2.copy())
