"""Blade-element momentum (BEM) theory for the spinning wings in hover and axial climb.

Shared by the planform stage (angle of attack held, pitch follows) and the ``bemt`` model
of the simulator (pitch held, angle of attack follows). Paper context: Sec. "Problem
Premise" (V = omega*r, no axial free stream in hover) and Sec. "Wing Planform Design for
Spinning Hover"; the induced-inflow correction itself is not in the paper.

Equations, per annulus ``i`` (radius ``r``, width ``dr``) of ``B`` wings spinning at
``omega`` with the vehicle climbing at ``v_axial`` (+ up, so the air comes through the
disc from above at ``U = v_axial + v_i``):

* inflow angle and relative wind: ``phi = atan2(U, omega*r)``, ``W^2 = (omega*r)^2 + U^2``;
* momentum: ``dT = 4*pi*rho*r*F*|U|*v_i*dr`` (``= 4*pi*rho*r*F*v_i^2*dr`` in hover; the
  ``|U|`` keeps the sign of the thrust for negative loading);
* blade element: ``dT = B*0.5*rho*W^2*c*(Cl*cos(phi) - Cd*sin(phi))*dr`` and
  ``dQ = B*0.5*rho*W^2*c*(Cl*sin(phi) + Cd*cos(phi))*r*dr``;
* Prandtl loss ``F = F_tip*F_root`` with ``F_tip = 2/pi*acos(exp(-B/2*(R_tip - r)/(r*sin(phi))))``
  and ``F_root = 2/pi*acos(exp(-B/2*(r - R_root)/(R_root*sin(phi))))`` (the CCBlade form;
  the hub inside ``R_root`` carries no wing).

Discretization: the stations ``r`` (strictly increasing, inside ``[r_root, r_tip]``) each
own the annulus between the midpoints to their neighbours (the first from ``r_root``, the
last to ``r_tip``). ``F`` of a station is the mean of Prandtl's point factor over its annulus
(6-point Gauss-Legendre at the station's ``phi``), so a station exactly at the tip or root
has a finite ``F`` in (0, 1] instead of the point value 0, which would make the momentum
equation degenerate. ``loss_average=False`` uses the point value instead. Totals are the
sums over annuli: ``thrust = B*sum(dT_dr*dr)``, ``torque = B*sum(dQ_dr*dr)``,
``power = torque*omega``.

Reynolds number: ``Re = rho*W*c/mu`` with the relative wind ``W`` by default
(``re_speed="W"``); ``re_speed="omega_r"`` uses the tangential speed ``omega*r`` as the
planform table does (``airfoil planform`` passes that, so that its ``cl``/``cd`` columns are
the ones the BEM used).

Solution: the unknown is ``phi`` per station. Dividing the residual momentum - blade element
by ``0.5*rho*W^2`` gives ``g(phi) = 4*pi*r*F*|s|*(s - lam*cos(phi)) - B*c*Cn/2`` with
``s = sin(phi)`` and ``lam = v_axial/(omega*r)``. ``g(-pi/2) < 0 < g(pi/2)`` whenever
``Cd >= 0`` and ``F > 0``, and ``g(phi0)``, ``phi0 = atan2(v_axial, omega*r)`` (no induced
velocity), has the sign of ``-Cn``: the root is bracketed in ``[phi0, pi/2]`` for positive
loading and ``[-pi/2, phi0]`` for negative loading, and is found by a vectorized Illinois
(regula falsi) iteration until ``|g| <= tol*4*pi*r``. Zero loading gives ``v_i = 0`` exactly.
Stations with ``omega*r`` ~ 0 (the wing does not turn) get no induced velocity: ``v_i = 0``,
``phi = +-pi/2`` (or 0 with no axial flow) and only the blade-element forces of the axial
wind.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from airfoil_tool.errors import InputError, SolverError

_TWO_OVER_PI = 2.0 / np.pi
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)
_GL_X = 0.5 * (_GL_X + 1.0)  # on [0, 1]
_GL_W = 0.5 * _GL_W
_SIN_MIN = 1e-12
#: points of the branch scan of pitch-held solves (see solve_hover)
_BRANCH_SCAN = 180
_OMEGA_R_MIN = 1e-9  # m/s: below this the station is taken as not turning


def prandtl_loss(r_m, r_root_m, r_tip_m, n_wings, phi_rad) -> np.ndarray:
    """Prandtl's tip x root loss factor F at radius ``r_m`` for inflow angle ``phi_rad``.

    ``F_tip = 2/pi*acos(exp(-B/2*(R_tip - r)/(r*|sin phi|)))``,
    ``F_root = 2/pi*acos(exp(-B/2*(r - R_root)/(R_root*|sin phi|)))``.
    ``F`` is in (0, 1] strictly between root and tip, tends to 1 as ``phi -> 0`` (no inflow:
    no loss; handled without dividing by zero) and is 0 at ``r = r_tip`` and ``r = r_root``
    (and outside). Broadcasts over its array arguments.
    """
    r = np.asarray(r_m, dtype=float)
    s = np.maximum(np.abs(np.sin(np.asarray(phi_rad, dtype=float))), _SIN_MIN)
    half_b = 0.5 * float(n_wings)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        f_tip = half_b * np.maximum(r_tip_m - r, 0.0) / (np.maximum(r, 1e-300) * s)
        f_root = half_b * np.maximum(r - r_root_m, 0.0) / (max(float(r_root_m), 1e-300) * s)
    F = (_TWO_OVER_PI * np.arccos(np.exp(-f_tip))) * (_TWO_OVER_PI * np.arccos(np.exp(-f_root)))
    if r_root_m <= 0:  # no hub: no root loss
        F = _TWO_OVER_PI * np.arccos(np.exp(-f_tip))
    return np.clip(F, 0.0, 1.0)


@dataclass
class BemResult:
    """Solution of :func:`solve_hover`; arrays are per station, SI units.

    ``dT_dr_N_per_m`` and ``dQ_dr_Nm_per_m`` are per wing; ``thrust_N`` and ``torque_Nm`` are
    for all ``n_wings`` wings; ``power_W = torque_Nm*omega``. ``dr_m`` is the width of each
    station's annulus. ``F`` is the loss factor used in the momentum equation.
    """

    r_m: np.ndarray
    dr_m: np.ndarray
    v_i_m_s: np.ndarray
    phi_rad: np.ndarray
    alpha_rad: np.ndarray
    pitch_rad: np.ndarray
    W_m_s: np.ndarray
    re: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    F: np.ndarray
    dT_dr_N_per_m: np.ndarray
    dQ_dr_Nm_per_m: np.ndarray
    thrust_N: float
    torque_Nm: float
    power_W: float
    n_wings: int = 4
    omega_rad_s: float = 0.0
    iterations: int = 0
    residual: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def mean_v_i_m_s(self) -> float:
        """Annulus-area-weighted mean induced velocity over the wing annulus, m/s."""
        w = self.r_m * self.dr_m
        return float(np.sum(w * self.v_i_m_s) / np.sum(w)) if np.sum(w) > 0 else 0.0

    def momentum_dT_dr(self, rho: float = 1.225, v_axial_m_s: float = 0.0) -> np.ndarray:
        """Momentum-theory thrust per unit radius of the annulus (all wings), N/m."""
        U = v_axial_m_s + self.v_i_m_s
        return 4.0 * np.pi * rho * self.r_m * self.F * np.abs(U) * self.v_i_m_s


def annulus_edges(r_m: np.ndarray, r_root_m: float, r_tip_m: float) -> np.ndarray:
    """Annulus edges of stations ``r_m``: midpoints between stations, ``r_root``/``r_tip`` at the ends."""
    r = np.asarray(r_m, dtype=float)
    mids = 0.5 * (r[1:] + r[:-1])
    return np.concatenate(([r_root_m], mids, [r_tip_m]))


def solve_hover(r_m, chord_m, omega_rad_s, n_wings, r_root_m, r_tip_m,
                coeffs: Callable, *, alpha_rad=None, pitch_rad=None, v_axial_m_s: float = 0.0,
                rho: float = 1.225, mu: float = 1.81e-5, tip_loss: bool = True,
                root_loss: bool = True, tol: float = 1e-10, re_speed: str = "W",
                loss_average: bool = True, max_iter: int = 200) -> BemResult:
    """Solve BEM for ``n_wings`` wings spinning at ``omega_rad_s`` (see the module docstring).

    Parameters
    ----------
    r_m, chord_m: station radii (strictly increasing, within [r_root_m, r_tip_m]) and chords, m.
    omega_rad_s: spin rate, rad/s (either sign; the magnitude is used).
    coeffs: ``coeffs(re, alpha_rad) -> (cl, cd)``, vectorized over station arrays; must give
        finite values with ``cd >= 0`` for any alpha in [-pi, pi] the iteration visits
        (pitch held) and any Re.
    alpha_rad / pitch_rad: exactly one, scalar or per station. ``alpha_rad`` holds the angle
        of attack (planform: pitch = alpha + phi); ``pitch_rad`` holds the geometric pitch
        (simulation: alpha = pitch - phi).
    v_axial_m_s: vehicle climb speed (+ up), added to the inflow through the disc.
    tip_loss, root_loss: include Prandtl's tip / root factor.
    tol: converge ``|g| <= tol*4*pi*r`` (``g`` = residual / (0.5*rho*W^2), metres).
    re_speed: ``"W"`` (Re from the relative wind) or ``"omega_r"`` (from the tangential speed).
    loss_average: F as the annulus mean (default) or the point value at the station.
    """
    if (alpha_rad is None) == (pitch_rad is None):
        raise InputError("give exactly one of alpha_rad (alpha held) or pitch_rad (pitch held)")
    if re_speed not in ("W", "omega_r"):
        raise InputError(f"re_speed must be 'W' or 'omega_r', not '{re_speed}'")
    r = np.atleast_1d(np.asarray(r_m, dtype=float))
    n = r.size
    c = np.asarray(chord_m, dtype=float)
    if c.shape != r.shape:
        c = np.broadcast_to(c, r.shape).astype(float)
    B = int(n_wings)
    if B < 1:
        raise InputError(f"n_wings must be >= 1, not {n_wings}")
    if not (r_tip_m > r_root_m >= 0):
        raise InputError(f"need r_tip > r_root >= 0 (r_root {r_root_m:g} m, r_tip {r_tip_m:g} m)")
    if n == 0:
        raise InputError("no stations")
    if np.any(np.diff(r) <= 0):
        raise InputError("station radii must be strictly increasing")
    eps = 1e-12 * r_tip_m
    if r[0] < r_root_m - eps or r[-1] > r_tip_m + eps:
        raise InputError(f"stations must lie within r_root..r_tip ({r_root_m:g}..{r_tip_m:g} m)")
    if np.any(~(c > 0)):
        raise InputError("chord must be > 0 at every station")
    held_alpha = alpha_rad is not None
    held = np.asarray(alpha_rad if held_alpha else pitch_rad, dtype=float)
    if held.shape != r.shape:
        held = np.broadcast_to(held, r.shape).astype(float)
    om = abs(float(omega_rad_s))
    va = float(v_axial_m_s)
    omr = om * r

    edges = annulus_edges(r, r_root_m, r_tip_m)
    dr = np.diff(edges)

    # geometric factors of the loss exponents at the Gauss points (n, 6) or the stations (n, 1)
    if loss_average:
        x = edges[:-1, None] + dr[:, None] * _GL_X[None, :]
        wts = _GL_W[None, :]
    else:
        x = r[:, None]
        wts = np.ones((1, 1))
    half_b = 0.5 * B
    a_tip = half_b * np.maximum(r_tip_m - x, 0.0) / x if tip_loss else None
    a_root = (half_b * np.maximum(x - r_root_m, 0.0) / r_root_m
              if (root_loss and r_root_m > 0) else None)

    def loss(s):
        if a_tip is None and a_root is None:
            return np.ones(n)
        inv = 1.0 / np.maximum(np.abs(s), _SIN_MIN)[:, None]
        Fp = 1.0
        if a_tip is not None:
            Fp = _TWO_OVER_PI * np.arccos(np.exp(-a_tip * inv))
        if a_root is not None:
            Fp = Fp * (_TWO_OVER_PI * np.arccos(np.exp(-a_root * inv)))
        return np.sum(Fp * wts, axis=1)

    turning = omr > _OMEGA_R_MIN
    # quantities that stay fixed through the iteration
    const_coeffs = held_alpha and re_speed == "omega_r"
    re_fixed = rho * np.where(turning, omr, abs(va)) * c / mu
    if const_coeffs:
        cl0, cd0 = _call(coeffs, re_fixed, held)
    lam = np.where(turning, va / np.where(turning, omr, 1.0), 0.0)
    four_pi_r = 4.0 * np.pi * r
    half_bc = 0.5 * B * c

    def evaluate(phi):
        s, co = np.sin(phi), np.cos(phi)
        if held_alpha:
            alpha = held
        else:
            alpha = held - phi
        if const_coeffs:
            cl, cd = cl0, cd0
        else:
            if re_speed == "W":
                re = rho * omr / np.maximum(np.abs(co), 1e-12) * c / mu
            else:
                re = re_fixed
            cl, cd = _call(coeffs, re, alpha)
        F = loss(s)
        g = four_pi_r * F * np.abs(s) * (s - lam * co) - half_bc * (cl * co - cd * s)
        return g, F, cl, cd, alpha

    def scan(X):
        """The residual g on a (K, n) grid of inflow angles in one vectorized call (pitch held)."""
        S, CO = np.sin(X), np.cos(X)
        if re_speed == "W":
            RE = rho * omr[None, :] / np.maximum(np.abs(CO), 1e-12) * c[None, :] / mu
        else:
            RE = np.broadcast_to(re_fixed[None, :], X.shape)
        CL, CD = _call(coeffs, RE, held[None, :] - X)
        if a_tip is None and a_root is None:
            FF = np.ones(X.shape)
        else:
            inv = 1.0 / np.maximum(np.abs(S), _SIN_MIN)[..., None]
            Fp = 1.0
            if a_tip is not None:
                Fp = _TWO_OVER_PI * np.arccos(np.exp(-a_tip[None] * inv))
            if a_root is not None:
                Fp = Fp * (_TWO_OVER_PI * np.arccos(np.exp(-a_root[None] * inv)))
            FF = np.sum(Fp * wts[None], axis=2)
        return (four_pi_r[None, :] * FF * np.abs(S) * (S - lam[None, :] * CO)
                - half_bc[None, :] * (CL * CO - CD * S))

    # --- bracket and first guess -------------------------------------------------------
    phi0 = np.arctan2(va, np.where(turning, omr, 1.0))
    last = evaluate(phi0)
    g0 = last[0]
    sign = np.where(g0 <= 0.0, 1.0, -1.0)  # positive loading (g0 < 0): root above phi0
    scale = tol * four_pi_r
    done = (np.abs(g0) <= scale) | ~turning
    phi = phi0
    it = 0
    if not np.all(done):
        # bracket [a, b] with g(a) of the sign of g0 and g(b) of the opposite sign; at +-pi/2
        # only the sign of g is known a priori (|g| >= 4*pi*r*F), no evaluation is needed there
        a, b = phi0.copy(), sign * (0.5 * np.pi)
        # first guess: hover closed form with F = 1, Cd = 0 at the loading of phi0:
        # 4*pi*r*s^2 = (B*c/2)*|Cn|*sqrt(1 - s^2)  ->  s^2 = (sqrt(k^4 + 4k^2) - k^2)/2
        k = np.abs(g0) / four_pi_r
        s2 = 0.5 * (np.sqrt(k ** 4 + 4.0 * k ** 2) - k ** 2)
        x_prev, g_prev = phi0, g0
        x_cur = phi0 + sign * np.arcsin(np.sqrt(np.clip(s2, 0.0, 1.0)))
        if not held_alpha:
            # With pitch held, a stall drop in Cl can give several roots: a stalled one at small
            # inflow and the attached-flow one at larger inflow. Take the attached branch: scan
            # g from phi0 towards +-pi/2 and bracket the sign change nearest to +-pi/2.
            t = np.linspace(0.0, 1.0, _BRANCH_SCAN + 1)[:-1]
            X = phi0[None, :] + (b - phi0)[None, :] * t[:, None]          # (K, n), X[0] = phi0
            G = scan(X)
            G[0] = g0
            same = np.sign(G) == np.sign(g0)[None, :]
            k_last = same.shape[0] - 1 - np.argmax(same[::-1], axis=0)    # last index still on g0's side
            cols = np.arange(n)
            a = np.where(done, a, X[k_last, cols])
            nxt = np.minimum(k_last + 1, X.shape[0] - 1)
            b = np.where(done | (k_last == X.shape[0] - 1), b, X[nxt, cols])
            x_prev, g_prev = a, G[k_last, cols]
            x_cur = 0.5 * (a + b)
        x_cur = np.where(done, phi0, np.clip(x_cur, np.minimum(a, b) + 1e-9, np.maximum(a, b) - 1e-9))
        last = evaluate(x_cur)
        g_cur = last[0]
        it = 1
        while True:
            opposite = np.sign(g_cur) != np.sign(g0)
            a = np.where(~done & ~opposite, x_cur, a)
            b = np.where(~done & opposite, x_cur, b)
            phi = np.where(done, phi, x_cur)
            done = done | (np.abs(g_cur) <= scale) | (np.abs(b - a) <= 1e-15)
            if np.all(done):
                break
            if it >= max_iter:
                raise SolverError(f"BEM did not converge in {max_iter} iterations")
            if not np.all(np.isfinite(g_cur[~done])):
                raise SolverError("BEM: the coefficient function returned a non-finite value "
                                  "(extend the polars over the whole alpha range)")
            it += 1
            with np.errstate(divide="ignore", invalid="ignore"):
                cand = x_cur - g_cur * (x_cur - x_prev) / (g_cur - g_prev)  # secant step
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            bad = ~np.isfinite(cand) | (cand <= lo) | (cand >= hi)
            if it % 12 == 0:  # a plain bisection now and then guarantees progress
                bad = np.ones(n, dtype=bool)
            cand = np.where(bad, 0.5 * (lo + hi), cand)
            cand = np.where(done, phi, cand)
            x_prev, g_prev = x_cur, g_cur
            x_cur = cand
            last = evaluate(x_cur)
            g_cur = last[0]

    g, F, cl, cd, alpha = last
    all_turning = bool(np.all(turning))
    if all_turning:
        U = omr * np.tan(phi)
        v_i = U - va
    else:
        # explicit handling of non-turning stations: no induced velocity, axial wind only
        phi = np.where(turning, phi, np.where(va > 0, 0.5 * np.pi, np.where(va < 0, -0.5 * np.pi, 0.0)))
        U = np.where(turning, omr * np.tan(phi), va)
        v_i = np.where(turning, U - va, 0.0)
    if held_alpha:
        alpha = held.copy()
        pitch = alpha + phi
    else:
        pitch = held.copy()
        alpha = pitch - phi
    if not all_turning:
        re_nt = rho * np.abs(va) * c / mu
        cl_nt, cd_nt = _call(coeffs, np.where(turning, 1.0, re_nt), alpha)
        cl = np.where(turning, cl, cl_nt)
        cd = np.where(turning, cd, cd_nt)
    W = np.sqrt(omr ** 2 + U ** 2)
    re = rho * (W if re_speed == "W" else np.where(turning, omr, np.abs(va))) * c / mu
    q = 0.5 * rho * W ** 2 * c
    s, co = np.sin(phi), np.cos(phi)
    dT = q * (cl * co - cd * s)
    dQ = q * (cl * s + cd * co) * r
    if not all_turning:  # no wind at all: no force, whatever the coefficients say
        dT = np.where(q > 0, dT, 0.0)
        dQ = np.where(q > 0, dQ, 0.0)
    thrust = float(B * np.sum(dT * dr))
    torque = float(B * np.sum(dQ * dr))
    res = float(np.max(np.abs(g if all_turning else np.where(turning, g, 0.0))))
    return BemResult(r_m=r, dr_m=dr, v_i_m_s=v_i, phi_rad=phi, alpha_rad=np.asarray(alpha, float),
                     pitch_rad=np.asarray(pitch, float), W_m_s=W, re=re, cl=np.asarray(cl, float),
                     cd=np.asarray(cd, float), F=F, dT_dr_N_per_m=dT, dQ_dr_Nm_per_m=dQ,
                     thrust_N=thrust, torque_Nm=torque, power_W=torque * om, n_wings=B,
                     omega_rad_s=om, iterations=it, residual=res)


def _call(coeffs, re, alpha):
    cl, cd = coeffs(np.maximum(re, 1.0), alpha)  # Re < 1 (a still wing in still air) asks for Re = 1
    cl = np.asarray(cl, dtype=float)
    cd = np.asarray(cd, dtype=float)
    shape = np.shape(re)
    if cl.shape != shape:
        cl = np.broadcast_to(cl, shape)
    if cd.shape != shape:
        cd = np.broadcast_to(cd, shape)
    return cl, cd
