"""Blade-element momentum (BEM) theory for the spinning wings in hover and axial climb.

The one BEM of the toolkit, used by the planform (angle of attack held, pitch follows), the
as-built solve and both simulator paths (pitch held, angle of attack follows). Paper context:
Sec. "Problem Premise" (V = omega r, no axial free stream in hover) and Sec. "Wing Planform Design
for Spinning Hover"; the induced-inflow correction itself is not in the paper.

Equations, per annulus (radius ``r``, width ``dr``) of a :class:`~airfoil_tool.rotor.Rotor` with
``B`` wings spinning at ``omega`` while the vehicle climbs at ``v_axial`` (+ up, so the air comes
through the disc from above at ``U = v_axial + v_i``):

* inflow angle and relative wind: ``phi = atan2(U, omega r)``, ``W^2 = (omega r)^2 + U^2``;
* momentum: ``dT = 4 pi rho r F |U| v_i dr`` (``= 4 pi rho r F v_i^2 dr`` in hover; ``|U|`` keeps
  the sign of the thrust for negative loading);
* blade element: ``dT = B 0.5 rho W^2 c (Cl cos phi - Cd sin phi) dr`` and
  ``dQ = B 0.5 rho W^2 c (Cl sin phi + Cd cos phi) r dr``;
* Prandtl loss ``F = F_tip F_root`` (:func:`prandtl_loss`, the CCBlade form; the hub inside
  ``R_root`` carries no wing). A winglet (end plate) of height ``h`` at the tip moves the edge of the
  tip loss out to ``R_tip + 0.475 h`` (:attr:`Rotor.tip_loss_radius_m`, Hoerner's end-plate rule as a
  span extension), so the tip station keeps some load; the blade elements stay where they are.

Discretization: each station owns its annulus (:attr:`Rotor.edges_m`). ``F`` of a station is the
mean of Prandtl's point factor over its annulus (:func:`annulus_loss`, 6-point Gauss-Legendre at
the station's ``phi``), so a station exactly at the tip or root has a finite ``F`` in (0, 1]
instead of the point value 0, which would make the momentum equation degenerate;
``loss_average=False`` uses the point value. Totals are annulus sums: ``thrust = B sum(dT_dr dr)``,
``torque = B sum(dQ_dr dr)``, ``power = torque omega``.

Reynolds number: ``Re = rho W c / mu`` with the relative wind (``re_speed="W"``, default) or with
the tangential speed ``omega r`` (``re_speed="omega_r"``, the planform table's definition).

Solution, in three parts kept apart. The unknown is ``phi`` per station; dividing momentum minus
blade element by ``0.5 rho W^2`` gives the residual (:func:`residual`)
``g(phi) = 4 pi r F |s| (s - lam cos phi) - B c Cn / 2``, ``s = sin phi``, ``lam = v_axial/(omega r)``,
``Cn = Cl cos phi - Cd sin phi``. ``g(-pi/2) < 0 < g(pi/2)`` whenever ``Cd >= 0`` and ``F > 0``, and
``g(phi0)``, ``phi0 = atan2(v_axial, omega r)`` (no induced velocity), has the sign of ``-Cn``.
:func:`bracket` brackets the root in ``[phi0, +-pi/2]``; with the pitch held a stall drop in Cl
can give several roots, and the bracket is that of the attached-flow root: the sign change
nearest ``+-pi/2`` on the scan grid, the points of ``+-(pi/2) k / 180`` (0.5 deg apart) beyond
``phi0`` (:func:`scan_grid`; one grid for every state, so its loss factors are computed once per
rotor). In hover the numpy scan evaluates only the points whose sign the envelope of the
section's polars over Re leaves open, the same at every spin rate of a rotor (:func:`_hover_scan`,
cached per rotor); the compiled solve (:mod:`airfoil_tool.bemscan`) walks each station's grid
down from ``+-pi/2``, skips the points that envelope decides at any state and stops at the first
point on ``g0``'s side. All find the same cell. :func:`solve_hover` then runs a vectorized
safeguarded secant (regula falsi with bisection; per element in the compiled solve) until
``|g| <= tol 4 pi r``. Zero loading gives ``v_i = 0``
exactly. Stations with ``omega r`` ~ 0 (the wing does not turn) get no induced velocity and only
the blade-element forces of the axial wind.

Swirl (``swirl=True``): the tangential induction from angular momentum, ``dQ = 4 pi rho r^2 F U w_t dr``
(:func:`swirl_ratio`), slows the tangential wind to ``W cos(phi) = omega r - w_t``. With ``x = w_t / W``
the residual becomes ``g = 4 pi r F |s| (s - lam (cos phi + x)) - B c Cn / 2`` (``lam`` now relative to
``W (cos phi + x) = omega r``), so in hover the inflow angle is that of the swirl-free balance and the
swirl only lowers ``W`` (and the loads, about a third on paper-sim at 9.27 rad/s); in climb it also moves
phi. With Re from the relative wind, the coefficients are taken at the Re of one swirl update.

Batches: ``omega_rad_s`` and ``v_axial_m_s`` may be 1-D arrays of states (broadcast together);
every array of the result then has a leading state axis and the totals are arrays.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Callable

import numpy as np

from airfoil_tool.errors import InputError, SolverError
from airfoil_tool.rotor import Air, Rotor, annulus_edges  # noqa: F401  (annulus_edges re-exported)

_TWO_OVER_PI = 2.0 / np.pi
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)
_GL_X = 0.5 * (_GL_X + 1.0)  # on [0, 1]
_GL_W = 0.5 * _GL_W
_SIN_MIN = 1e-12
#: points of the branch scan of pitch-held solves (see :func:`bracket`)
BRANCH_SCAN_POINTS = 180
_OMEGA_R_MIN = 1e-9  # m/s: below this the station is taken as not turning
#: the largest disc swirl, as a fraction of omega r (see :func:`swirl_ratio`)
SWIRL_MAX = 0.5


def prandtl_loss(r_m, r_root_m: float, r_tip_m: float, n_wings: int, phi_rad, *,
                 tip: bool = True, root: bool = True) -> np.ndarray:
    """Prandtl's tip x root loss factor ``F`` at radius ``r_m`` for inflow angle ``phi_rad``.

    ``F_tip = 2/pi acos(exp(-B/2 (R_tip - r) / (r |sin phi|)))``,
    ``F_root = 2/pi acos(exp(-B/2 (r - R_root) / (R_root |sin phi|)))`` (no root factor when
    ``R_root <= 0``). ``F`` is in (0, 1] strictly between root and tip, tends to 1 as ``phi -> 0``
    (handled without dividing by zero) and is 0 at the tip and the root. Broadcasts.
    """
    r = np.asarray(r_m, dtype=float)
    s = np.maximum(np.abs(np.sin(np.asarray(phi_rad, dtype=float))), _SIN_MIN)
    return _prandtl(_prandtl_terms(r, r_root_m, r_tip_m, n_wings, tip, root), s)


def _prandtl_terms(r, r_root_m: float, r_tip_m: float, n_wings: int, tip: bool, root: bool):
    """The parts of :func:`prandtl_loss` that do not depend on the inflow angle."""
    half_b = 0.5 * float(n_wings)
    return (half_b * np.maximum(r_tip_m - r, 0.0) if tip else None, np.maximum(r, 1e-300),
            half_b * np.maximum(r - r_root_m, 0.0) if root and r_root_m > 0 else None, r_root_m, r.shape)


def _prandtl(terms, s):
    """:func:`prandtl_loss` from its angle-free ``terms`` and ``s = max(|sin phi|, 1e-12)``."""
    tip_num, r_den, root_num, r_root_m, shape = terms
    F = None
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # (2/pi) arccos(exp(-num / den)), evaluated in place in one buffer per factor (the
        # scans call this on (K, m, n, 6) arrays; the same operations in the same order)
        if tip_num is not None:
            F = _loss_factor(tip_num, np.multiply(r_den, s))
        if root_num is not None:
            Fr = _loss_factor(root_num, np.multiply(r_root_m, s))
            F = Fr if F is None else np.multiply(F, Fr, out=F if F.shape == Fr.shape else None)
    if F is None:
        return np.ones(np.broadcast_shapes(shape, np.shape(s)))
    if not isinstance(F, np.ndarray):
        return np.minimum(np.maximum(F, 0.0), 1.0)
    np.maximum(F, 0.0, out=F)
    return np.minimum(F, 1.0, out=F)


def _loss_factor(num, den):
    """``(2/pi) arccos(exp(-num / den))`` in one buffer (``den`` is reused when it has the full shape)."""
    shape = np.broadcast_shapes(np.shape(num), np.shape(den))
    x = den if (isinstance(den, np.ndarray) and den.shape == shape and den.dtype == float) else None
    x = np.divide(num, den, out=x)
    if not isinstance(x, np.ndarray):                   # scalars
        return _TWO_OVER_PI * np.arccos(np.exp(-x))
    np.negative(x, out=x)
    np.exp(x, out=x)
    np.arccos(x, out=x)
    return np.multiply(_TWO_OVER_PI, x, out=x)


def annulus_loss(rotor: Rotor, phi_rad, *, tip: bool = True, root: bool = True,
                 average: bool = True) -> np.ndarray:
    """Loss factor ``F`` per station for inflow angles ``phi_rad`` (shape (..., n_stations)):
    the mean of :func:`prandtl_loss` over each station's annulus (6-point Gauss-Legendre), or
    with ``average=False`` the point value at the station. The tip factor falls to zero at
    :attr:`Rotor.tip_loss_radius_m` (the tip, moved out by a winglet)."""
    phi = np.asarray(phi_rad, dtype=float)
    if not (tip or (root and rotor.r_root_m > 0)):
        return np.ones(phi.shape)
    if not average:
        return prandtl_loss(rotor.r_m, rotor.r_root_m, rotor.tip_loss_radius_m, rotor.n_wings, phi,
                            tip=tip, root=root)
    s = np.maximum(np.abs(np.sin(phi)), _SIN_MIN)
    return _prandtl(_gauss_terms(rotor, tip, root), s[..., None]) @ _GL_W


def _gauss_terms(rotor: Rotor, tip: bool, root: bool) -> tuple:
    """:func:`_prandtl_terms` on the (n, 6) Gauss points of the annuli, cached per rotor."""
    return _cached(rotor, ("gauss points", tip, root),
                   lambda: _prandtl_terms(_gauss_points(rotor), rotor.r_root_m, rotor.tip_loss_radius_m,
                                          rotor.n_wings, tip, root))


def _gauss_points(rotor: Rotor) -> np.ndarray:
    e = rotor.edges_m
    return e[:-1, None] + np.diff(e)[:, None] * _GL_X[None, :]


#: per rotor (a frozen :class:`Rotor`, held weakly): what depends on its geometry (and section) only
_ROTOR_CACHE: "weakref.WeakKeyDictionary[Rotor, dict]" = weakref.WeakKeyDictionary()


def _cached(rotor: Rotor, key, make: Callable):
    """``make()`` once per (rotor, key); the rotor is frozen, so the value stays valid while it lives."""
    try:
        d = _ROTOR_CACHE.setdefault(rotor, {})
    except TypeError:               # not weakly referenceable: no cache
        return make()
    v = d.get(key)
    if v is None:
        v = d[key] = make()
    return v


@dataclass
class BemResult:
    """Solution of :func:`solve_hover`; arrays per station (with a leading state axis for a
    batch), SI units.

    ``dT_dr_N_per_m`` and ``dQ_dr_Nm_per_m`` are per wing; ``thrust_N`` and ``torque_Nm`` are
    for all wings; ``power_W = torque_Nm omega``. ``F`` is the loss factor of the momentum
    equation. ``rotor`` is the rotor solved (its pitch as held or as it results).
    """

    rotor: Rotor
    air: Air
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
    thrust_N: float | np.ndarray
    torque_Nm: float | np.ndarray
    power_W: float | np.ndarray
    omega_rad_s: float | np.ndarray
    a_tangential: np.ndarray | None = None     # disc swirl w_t / (omega r) (0 without swirl)
    v_axial_m_s: float | np.ndarray = 0.0
    v_inflow_m_s: np.ndarray | None = None     # external axial inflow per station (a slipstream)
    iterations: int = 0
    residual: float = 0.0

    @property
    def r_m(self) -> np.ndarray:
        return self.rotor.r_m

    @property
    def dr_m(self) -> np.ndarray:
        return self.rotor.dr_m

    @property
    def n_wings(self) -> int:
        return self.rotor.n_wings

    @property
    def mean_v_i_m_s(self):
        """Annulus-area-weighted mean induced velocity over the wing annulus, m/s."""
        w = self.r_m * self.dr_m
        out = np.sum(w * self.v_i_m_s, axis=-1) / np.sum(w)
        return float(out) if np.ndim(out) == 0 else out

    def momentum_dT_dr(self) -> np.ndarray:
        """Momentum-theory thrust per unit radius of the annulus (all wings), N/m."""
        va = np.asarray(self.v_axial_m_s, float)
        U = (va[..., None] if va.ndim else va) + self.v_i_m_s
        if self.v_inflow_m_s is not None:
            U = U + self.v_inflow_m_s
        return 4.0 * np.pi * self.air.rho_kg_m3 * self.r_m * self.F * np.abs(U) * self.v_i_m_s


@dataclass
class _Problem:
    """Everything the residual needs, fixed through the iteration; arrays (m states, n stations)."""

    rotor: Rotor
    air: Air
    section: Callable
    held: np.ndarray        # alpha (alpha held) or pitch (pitch held), rad
    hold_alpha: bool
    re_speed: str
    swirl: bool
    tip: bool
    root: bool
    average: bool
    omr: np.ndarray         # omega r
    va: np.ndarray          # v_axial, (m, 1)
    turning: np.ndarray
    lam: np.ndarray
    four_pi_r: np.ndarray
    half_bc: np.ndarray
    re_fixed: np.ndarray
    const: tuple | None = None


def _coeffs(section, re, alpha):
    cl, cd = section(np.maximum(re, 1.0), alpha)  # Re < 1 (a still wing in still air) asks for Re = 1
    shape = np.shape(re)
    if (isinstance(cl, np.ndarray) and isinstance(cd, np.ndarray) and cl.shape == shape == cd.shape
            and cl.dtype == cd.dtype == np.float64):
        return cl, cd
    return (np.broadcast_to(np.asarray(cl, float), shape), np.broadcast_to(np.asarray(cd, float), shape))


def swirl_ratio(rotor: Rotor, phi_rad, F, cl, cd) -> np.ndarray:
    """The tangential induced velocity over the relative wind, ``x = w_t / W``, from angular momentum.

    Per annulus, ``dQ = 4 pi rho r^2 F U w_t dr`` (the far wake turns at twice the disc's swirl ``w_t``)
    equals the blade element's ``B 1/2 rho W^2 c Ct r dr``, ``Ct = Cl sin(phi) + Cd cos(phi)``; with
    ``U = W sin(phi)`` this is ``x = B c Ct / (8 pi r F sin(phi))``. Where the through-flow vanishes the
    momentum balance cannot carry the torque (x grows without bound), so the disc swirl is held at
    :data:`SWIRL_MAX` of ``omega r`` (``|x| <= cos(phi) SWIRL_MAX / (1 - SWIRL_MAX)``).
    """
    phi = np.asarray(phi_rad, float)
    return _swirl_ratio(rotor, np.sin(phi), np.cos(phi), F, cl, cd)


def _swirl_ratio(rotor: Rotor, s, co, F, cl, cd):
    """:func:`swirl_ratio` from ``s = sin(phi)``, ``co = cos(phi)``."""
    ct = cl * s + cd * co
    kappa = rotor.n_wings * rotor.chord_m / (8.0 * np.pi * rotor.r_m * np.maximum(F, 1e-12))
    x = kappa * ct / np.where(np.abs(s) > _SIN_MIN, s, _SIN_MIN)   # (never 0 below)
    lim = np.abs(co) * (SWIRL_MAX / (1.0 - SWIRL_MAX))
    x = np.where(np.isnan(x), 0.0, x)
    return np.minimum(np.maximum(x, -lim), lim)


def hover_inflow_rad(cl, cd, solidity):
    """The inflow angle [rad] of a blade element in hover without loss or swirl, from its section
    coefficients alone.

    With ``v_axial = 0``, ``F = 1`` and no swirl the residual's root obeys
    ``sin^2 phi = (sigma / 4) (Cl cos phi - Cd sin phi)``, ``sigma = B c / (2 pi r)`` the local
    solidity; the left side grows and the right side falls with ``phi`` on ``(0, pi/2)``, so for
    ``Cl > 0`` the root is unique there (found by bisection to 1e-13 rad). NaN where ``Cl <= 0`` or
    ``solidity <= 0``. Arrays broadcast.
    """
    cl, cd, sig = np.broadcast_arrays(np.asarray(cl, float), np.asarray(cd, float),
                                      np.asarray(solidity, float))
    ok = (cl > 0) & (sig > 0) & np.isfinite(cl) & np.isfinite(cd)
    lo, hi = np.zeros(cl.shape), np.full(cl.shape, 0.5 * np.pi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = np.sin(mid) ** 2 - 0.25 * sig * (cl * np.cos(mid) - cd * np.sin(mid))
        lo, hi = np.where(g < 0, mid, lo), np.where(g < 0, hi, mid)
    return np.where(ok, 0.5 * (lo + hi), np.nan)


def lift_to_torque_merit(cl, cd, solidity):
    """``r dL/dQ`` [-] of a blade element in hover at its own inflow angle (:func:`hover_inflow_rad`):
    ``(Cl cos phi - Cd sin phi) / (Cl sin phi + Cd cos phi)``.

    On a vehicle whose yaw torque comes from canted motors the wings' share of the weight at trim
    grows with the rotor's lift-to-torque ratio (``L/W = rho_LQ g / (1 + rho_LQ g)``, docs/trim.md),
    so this is a section's merit for that vehicle, where Cl/Cd is the merit of a wing in translation.
    It falls as Cl rises (a larger Cl tilts the wind by a larger inflow angle). NaN where the
    inflow angle is.
    """
    phi = hover_inflow_rad(cl, cd, solidity)
    s, c = np.sin(phi), np.cos(phi)
    return (cl * c - cd * s) / (cl * s + cd * c)


def residual(phi_rad, prob: _Problem, F=None):
    """``(g, F, cl, cd, alpha, x)`` at inflow angles ``phi_rad`` (shape (..., m, n)); see the module
    docstring for ``g``; ``x`` is the swirl ratio (0 without swirl). ``F``: the loss factor at
    ``phi_rad`` when known already (:func:`annulus_loss` of the same angles, broadcastable)."""
    phi = np.asarray(phi_rad, dtype=float)
    s, co = np.sin(phi), np.cos(phi)
    alpha = prob.held if prob.hold_alpha else prob.held - phi
    if F is None:
        F = annulus_loss(prob.rotor, phi, tip=prob.tip, root=prob.root, average=prob.average)
    alpha_b = alpha if np.shape(alpha) == phi.shape else np.broadcast_to(alpha, phi.shape)

    def reynolds(tangential):
        return prob.air.rho_kg_m3 * prob.omr / np.maximum(np.abs(tangential), 1e-12) \
            * prob.rotor.chord_m / prob.air.mu_Pa_s

    if prob.const is not None:
        cl, cd = prob.const
    elif prob.re_speed == "W":
        cl, cd = _coeffs(prob.section, reynolds(co), alpha_b)
    else:
        cl, cd = _coeffs(prob.section, np.broadcast_to(prob.re_fixed, phi.shape), alpha_b)
    x = np.zeros(phi.shape)
    if prob.swirl:
        x = _swirl_ratio(prob.rotor, s, co, F, cl, cd)
        if prob.const is None and prob.re_speed == "W":   # Re of the swirled wind W = omega r / (cos + x)
            cl, cd = _coeffs(prob.section, reynolds(co + x), alpha_b)
            x = _swirl_ratio(prob.rotor, s, co, F, cl, cd)
    g = prob.four_pi_r * F * np.abs(s) * (s - prob.lam * (co + x)) - prob.half_bc * (cl * co - cd * s)
    return g, F, cl, cd, alpha, x


def bracket(prob: _Problem, phi0: np.ndarray, g0: np.ndarray, skip: np.ndarray | None = None,
            scanned=None):
    """A bracket ``[a, b]`` of the root per (state, station), the previous point and residual
    for the secant, and a first guess. ``g(a)`` has the sign of ``g0 = g(phi0)``, ``g(b)`` the
    opposite one (at ``+-pi/2`` only the sign is known a priori, ``|g| >= 4 pi r F``).

    Alpha held: ``[phi0, +-pi/2]`` with the hover closed form (``F = 1``, ``Cd = 0``) as first
    guess. Pitch held: the cell of the scan grid (:func:`scan_grid`, :data:`BRANCH_SCAN_POINTS`
    points on ``[0, +-pi/2)``, those beyond ``phi0``) that holds the sign change nearest ``+-pi/2``
    (the attached-flow root); ``[phi0, first point]`` when no point beyond ``phi0`` is on ``g0``'s
    side. In hover the scan evaluates only the points whose sign the polars leave open
    (:func:`_hover_scan`); the cell is the one the whole scan gives. ``skip``: elements whose bracket is not needed
    (solved already); their output is some valid cell. ``scanned``: the scan's points evaluated
    already with ``g0`` (:func:`_hover_first`)."""
    sign = np.where(g0 <= 0.0, 1.0, -1.0)   # positive loading (g0 < 0): root above phi0
    a, b = phi0.copy(), sign * (0.5 * np.pi)
    if prob.hold_alpha:
        # 4 pi r s^2 = (B c / 2) |Cn| sqrt(1 - s^2)  ->  s^2 = (sqrt(k^4 + 4 k^2) - k^2) / 2
        k = np.abs(g0) / prob.four_pi_r
        s2 = 0.5 * (np.sqrt(k ** 4 + 4.0 * k ** 2) - k ** 2)
        guess = phi0 + sign * np.arcsin(np.sqrt(np.clip(s2, 0.0, 1.0)))
        return a, b, phi0, g0, guess
    K = BRANCH_SCAN_POINTS
    skip = np.zeros(g0.shape, bool) if skip is None else skip
    if scanned is None and not (_hover_applies(prob) and np.all(np.isfinite(g0))):
        grid = scan_grid(prob)
        k_last = _last_on_side(prob, phi0, g0, skip, sign, grid)
        return _scan_cell(prob, phi0, g0, sign, k_last, grid[0])
    if scanned is not None:
        X, same, rows, G = scanned
    else:
        code, X, F = _hover_signs(prob, sign, skip)
        same, rows = _scan_rows(code, sign, skip)
        G = np.zeros((0,) + g0.shape)
        if np.any(rows):
            G = residual(X[rows], prob, F=F[rows])[0]
    if G.shape[0]:
        same[rows] = np.sign(G) == np.sign(g0)[None]
    k_last = np.where(skip, 0, K - 1 - np.argmax(same[::-1], axis=0))  # last index on g0's side
    a = np.take_along_axis(X, k_last[None], 0)[0]
    at = np.cumsum(rows)[k_last] - 1
    g_a = g0 if G.shape[0] == 0 else np.where(k_last == 0, g0, np.take_along_axis(G, np.maximum(at, 0)[None], 0)[0])
    nxt = np.minimum(k_last + 1, K - 1)
    b = np.where(k_last == K - 1, b, np.take_along_axis(X, nxt[None], 0)[0])
    return a, b, a, g_a, 0.5 * (a + b)


def scan_grid(prob: _Problem) -> tuple[np.ndarray, np.ndarray]:
    """The branch scan's grid ``Xp`` (K,), ``Xp[k] = (pi/2) k / K``, and the loss factor ``F`` there
    (K, n_stations), cached per rotor. The scan towards ``+-pi/2`` visits ``+-Xp``; ``F`` depends on
    ``|sin phi|`` only, so it serves both ways and every state. In hover (``phi0 = 0``) these are
    the points of :func:`_hover_scan`."""
    def make():
        K = BRANCH_SCAN_POINTS
        Xp = (0.5 * np.pi) * np.linspace(0.0, 1.0, K + 1)[:-1]
        X = np.broadcast_to(Xp[:, None], (K, prob.rotor.n_stations))
        return Xp, annulus_loss(prob.rotor, X, tip=prob.tip, root=prob.root, average=prob.average)

    return _cached(prob.rotor, ("scan grid", prob.tip, prob.root, prob.average), make)


def scan_bounds(prob: _Problem) -> tuple[np.ndarray, ...]:
    """The least and greatest ``Cn = Cl cos phi - Cd sin phi`` over all Re at the scan grid's points
    (:func:`scan_grid`) for the held pitch: ``(lo_up, hi_up, lo_down, hi_down)``, each (K, n), for
    ``phi = +Xp`` and ``-Xp`` (:meth:`~airfoil_tool.polars.section.SectionPolars.re_envelope`),
    cached per rotor and section. With the loss factor known there, they bound the residual at any
    spin rate, climb speed and swirl (``|x| <= SWIRL_MAX / (1 - SWIRL_MAX) |cos phi|``), which lets
    the compiled scan skip the points whose sign they decide."""
    def make():
        Xp = scan_grid(prob)[0][:, None]
        s, co = np.sin(Xp), np.cos(Xp)
        up = prob.section.re_envelope(prob.held - Xp, co, -s)
        down = prob.section.re_envelope(prob.held + Xp, co, s)
        return prob.section, up[0], up[1], down[0], down[1]

    key = ("scan bounds", id(prob.section), prob.tip, prob.root, prob.average,
           np.asarray(prob.held).tobytes())
    entry = _cached(prob.rotor, key, make)
    if entry[0] is not prob.section:     # (the entry holds its section, so its id is not reused)
        entry = make()
    return entry[1:]


def _last_on_side(prob: _Problem, phi0, g0, skip, sign, grid) -> np.ndarray:
    """Per (state, station) the last index ``k`` of the scan grid (:func:`scan_grid`) whose point
    ``sign Xp[k]`` lies strictly beyond ``phi0`` (towards ``sign pi/2``) and whose residual has the
    sign of ``g0``; -1 when none has, or where ``skip``. (The compiled twin is
    :func:`compiled_last_on_side`.)"""
    Xp, F = grid
    K = Xp.size
    beyond = Xp.reshape((-1,) + (1,) * phi0.ndim) > (sign * phi0)[None]       # (K, m, n)
    rows = np.any(beyond & ~skip[None], axis=tuple(range(1, beyond.ndim)))
    same = np.zeros(beyond.shape, bool)
    if np.any(rows):
        X = sign[None] * Xp[rows].reshape((-1,) + (1,) * phi0.ndim)
        G = residual(X, prob, F=F[rows][:, None, :])[0]
        same[rows] = beyond[rows] & (np.sign(G) == np.sign(g0)[None])
    k_last = np.where(np.any(same, axis=0), K - 1 - np.argmax(same[::-1], axis=0), -1)
    return np.where(skip, -1, k_last)


def _scan_cell(prob: _Problem, phi0, g0, sign, k_last, Xp):
    """:func:`bracket`'s output from the scan's last index on ``g0``'s side (-1: ``phi0`` itself)."""
    K = Xp.size
    none = k_last < 0
    a = np.where(none, phi0, sign * Xp[np.maximum(k_last, 0)])
    first = np.searchsorted(Xp, sign * phi0, side="right")           # the first point beyond phi0
    nxt = np.where(none, first, k_last + 1)
    b = np.where(nxt >= K, sign * (0.5 * np.pi), sign * Xp[np.minimum(nxt, K - 1)])
    g_a = np.where(none, g0, residual(a, prob)[0]) if not np.all(none) else g0
    return a, b, a, g_a, 0.5 * (a + b)


def _scan_rows(code, sign, skip):
    """What the scan knows and which of its rows to evaluate: ``same[k]`` where ``g(X[k])`` surely
    has the sign of ``g0`` (``code`` +1 / -1 / 0 unknown; X[0] = phi0 is on g0's side by definition),
    and the rows holding the unknown points that could be the last on g0's side, and the last sure
    one (its g may start the secant)."""
    K = code.shape[0]
    same = (code != 0) & (code == -sign[None])          # g0's sign is -sign (g0 = 0: skipped)
    same[0] = True
    k_sure = K - 1 - np.argmax(same[::-1], axis=0)
    kk = np.arange(K).reshape((-1,) + (1,) * sign.ndim)
    rows = np.any((code == 0) & (kk > k_sure[None]) & ~skip[None], axis=tuple(range(1, code.ndim)))
    rows[k_sure[~skip & (k_sure > 0)]] = True
    rows[0] = False
    return same, rows


def _hover_applies(prob: _Problem) -> bool:
    """The hover scan's shortcut applies: pitch held, every station turning, no climb, a section
    with an Re envelope."""
    return (not prob.hold_alpha and bool(np.all(prob.turning)) and not np.any(prob.va)
            and callable(getattr(prob.section, "re_envelope", None)))


def _hover_first(prob: _Problem, phi0: np.ndarray):
    """``residual(phi0)`` and the scan's rows in one evaluation, where the envelope knows the sign
    of every ``g0`` (so which way each scan runs) in advance: ``(last, scanned)`` for
    :func:`bracket`, or ``(None, None)``."""
    if not _hover_applies(prob):
        return None, None
    up = _hover_scan(prob, 1.0)
    c0 = up[2][0]                                       # the sign of g at phi = 0, any Re
    if np.any(c0 == 0):
        return None, None
    sign = np.where(c0 < 0, 1.0, -1.0) * np.ones(phi0.shape)
    code, X, F = _hover_signs(prob, sign, np.zeros(phi0.shape, bool))
    same, rows = _scan_rows(code, sign, np.zeros(phi0.shape, bool))
    at = np.flatnonzero(rows)
    out = residual(np.concatenate([phi0[None], X[at]]), prob, F=F[np.concatenate([[0], at])])
    last = tuple(np.ascontiguousarray(np.broadcast_to(o[0], phi0.shape)) for o in out)
    if not np.array_equal(np.sign(last[0]), -sign):     # (the envelope's margin makes this impossible)
        return last, None
    return last, (X, same, rows, out[0][1:])


def _hover_scan(prob: _Problem, sign: float):
    """The branch scan in hover (``v_axial = 0``, so ``phi0 = 0`` and ``lam = 0``) towards
    ``sign pi/2``: its points ``X`` (K, n), the loss ``F`` there and what the signs of ``g`` there
    are at any spin rate (+1, -1; 0 where it depends on Re), cached per rotor and section.

    In hover ``g = 4 pi r F |s| s - B c / 2 (Cl cos phi - Cd sin phi)`` depends on the spin rate only
    through the Re of the coefficients (swirl changes ``W`` only), so the bounds of ``Cl cos phi -
    Cd sin phi`` over all Re (:meth:`~airfoil_tool.polars.section.SectionPolars.re_envelope`) bound
    ``g`` at every spin rate; a sign is taken as known when the bound clears zero by far more than
    the rounding of either side.
    """
    def make():
        K, n = BRANCH_SCAN_POINTS, prob.rotor.n_stations
        t = np.linspace(0.0, 1.0, K + 1)[:-1][:, None]
        phi0 = np.zeros(n)
        X = phi0[None] + (sign * (0.5 * np.pi) - phi0)[None] * t        # as the full scan's X
        F = annulus_loss(prob.rotor, X, tip=prob.tip, root=prob.root, average=prob.average)
        s, co = np.sin(X), np.cos(X)
        lo, hi = prob.section.re_envelope(prob.held - X, co, -s)
        mom = prob.four_pi_r * F * np.abs(s) * s
        g_lo, g_hi = mom - prob.half_bc * hi, mom - prob.half_bc * lo
        margin = 1e-9 * (np.abs(mom) + prob.half_bc * np.maximum(np.abs(lo), np.abs(hi))) + 1e-300
        known = np.where(g_lo > margin, 1.0, np.where(g_hi < -margin, -1.0, 0.0))
        return prob.section, X, F, known

    key = ("hover scan", id(prob.section), float(sign), prob.tip, prob.root, prob.average,
           np.asarray(prob.held).tobytes())
    entry = _cached(prob.rotor, key, make)
    if entry[0] is not prob.section:     # (the entry holds its section, so its id is not reused)
        entry = make()
    return entry[1:]


def _hover_signs(prob: _Problem, sign: np.ndarray, skip: np.ndarray):
    """The hover scan's points (K, m, n), the signs of ``g`` known there and ``F`` (K, 1 or m, n)."""
    up = _hover_scan(prob, 1.0)
    down = _hover_scan(prob, -1.0) if np.any((sign < 0) & ~skip) else up
    if down is up:
        X = np.where(sign[None] > 0, up[0][:, None, :], -up[0][:, None, :])
        return up[2][:, None, :] * np.ones(sign.shape), X, up[1][:, None, :]
    pos = sign[None] > 0
    X = np.where(pos, up[0][:, None, :], down[0][:, None, :])
    known = np.where(pos, up[2][:, None, :], down[2][:, None, :])
    return known, X, up[1][:, None, :]


def solve_hover(rotor: Rotor, air: Air, section: Callable, omega_rad_s, *, alpha_rad=None,
                v_axial_m_s=0.0, tip_loss: bool = True, root_loss: bool = True,
                loss_average: bool = True, re_speed: str = "W", swirl: bool = False,
                v_inflow_m_s=None, tol: float = 1e-10, max_iter: int = 200,
                scan: str = "auto") -> BemResult:
    """Solve the BEM of ``rotor`` spinning at ``omega_rad_s`` (see the module docstring).

    section: ``section(re, alpha_rad) -> (cl, cd)`` over arrays whose last axis is the station
        axis (a :class:`~airfoil_tool.polars.section.SectionPolars`); finite with ``cd >= 0`` for any
        alpha in [-pi, pi] the iteration visits (pitch held) and any Re.
    alpha_rad: hold this angle of attack (scalar or per station; the planform: pitch = alpha + phi);
        None holds the rotor's geometric pitch (``rotor.pitch_rad``; alpha = pitch - phi).
    omega_rad_s, v_axial_m_s: spin rate (the magnitude is used) and climb speed (+ up), scalars or
        1-D arrays of states.
    tip_loss, root_loss: include Prandtl's tip / root factor; loss_average: F as the annulus mean
        (default) or the point value. re_speed: ``"W"`` or ``"omega_r"``.
    swirl: include the tangential induction (angular momentum; :func:`swirl_ratio`).
    v_inflow_m_s: an external axial inflow per station [m/s, + from above, like a climb], a
        propeller's slipstream (:mod:`airfoil_tool.slipstream`); added to ``v_axial_m_s``.
    tol: converge ``|g| <= tol 4 pi r`` (g = residual / (0.5 rho W^2), metres).
    scan: how the pitch-held solve runs: ``"numpy"`` (:func:`bracket`, then the vectorized secant),
        ``"compiled"`` (:mod:`airfoil_tool.bemscan`, the same scan and secant per element; needs numba
        and a :class:`~airfoil_tool.polars.section.SectionPolars`) or ``"auto"``: compiled when numba
        is loaded in the process already (so a one-off solve never pays its import) and the section
        allows it. Both find the same cell and agree to rounding.
    """
    if re_speed not in ("W", "omega_r"):
        raise InputError(f"must be 'W' or 'omega_r', not '{re_speed}'", field="re_speed")
    hold_alpha = alpha_rad is not None
    if not hold_alpha and rotor.pitch_rad is None:
        raise InputError("the rotor has no pitch to hold; give alpha_rad to design it", field="pitch_rad")
    om_in = np.asarray(omega_rad_s, dtype=float)
    va_in = np.asarray(v_axial_m_s, dtype=float)
    batch = om_in.ndim > 0 or va_in.ndim > 0
    om_b, va_b = np.broadcast_arrays(np.atleast_1d(np.abs(om_in)), np.atleast_1d(va_in))
    if om_b.ndim != 1:
        raise InputError("spin rates must be a scalar or a 1-D array of states", field="omega_rad_s")
    if not (np.all(np.isfinite(om_b)) and np.all(np.isfinite(va_b))):
        raise InputError("spin rate and climb speed must be finite", field="omega_rad_s")
    n = rotor.n_stations
    om = om_b[:, None]
    va = va_b[:, None]
    if v_inflow_m_s is not None:
        inflow = np.asarray(v_inflow_m_s, dtype=float)
        if inflow.shape != (n,) or not np.all(np.isfinite(inflow)):
            raise InputError(f"must be {n} finite values, one per station", field="v_inflow_m_s")
        va = va + inflow[None, :]
    r, c = rotor.r_m, rotor.chord_m
    held = np.broadcast_to(np.asarray(alpha_rad if hold_alpha else rotor.pitch_rad, dtype=float),
                           (n,)).astype(float)
    omr = om * r                                                         # (m, n)
    turning = omr > _OMEGA_R_MIN
    re_fixed = air.rho_kg_m3 * np.where(turning, omr, np.abs(va)) * c / air.mu_Pa_s
    prob = _Problem(rotor=rotor, air=air, section=section, held=held, hold_alpha=hold_alpha,
                    re_speed=re_speed, swirl=bool(swirl), tip=tip_loss, root=root_loss, average=loss_average,
                    omr=omr, va=va, turning=turning,
                    lam=np.where(turning, va / np.where(turning, omr, 1.0), 0.0),
                    four_pi_r=4.0 * np.pi * r, half_bc=0.5 * rotor.n_wings * c, re_fixed=re_fixed)
    if hold_alpha and re_speed == "omega_r":
        prob.const = _coeffs(section, re_fixed, np.broadcast_to(held, omr.shape))

    phi0 = np.arctan2(np.broadcast_to(va, omr.shape), np.where(turning, omr, 1.0))
    scale = tol * prob.four_pi_r
    if _compiled_scan(scan, prob):
        phi, it = compiled_solve(prob, phi0, scale, max_iter)
        res = _assemble(prob, phi, residual(phi, prob), it, batch, om_b, va_b)
        if v_inflow_m_s is not None:
            res.v_inflow_m_s = inflow
        return res
    last, scanned = _hover_first(prob, phi0)
    if last is None:
        last = residual(phi0, prob)
    g0 = last[0]
    done = (np.abs(g0) <= scale) | ~turning
    phi = phi0
    it = 0
    if not np.all(done):
        a, b, x_prev, g_prev, x_cur = bracket(prob, phi0, g0, skip=done, scanned=scanned)
        x_cur = np.where(done, phi0, np.clip(x_cur, np.minimum(a, b) + 1e-9, np.maximum(a, b) - 1e-9))
        last = residual(x_cur, prob)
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
                raise SolverError("BEM: the section polars gave a non-finite value "
                                  "(they must cover every alpha in [-180, 180] deg)")
            it += 1
            with np.errstate(divide="ignore", invalid="ignore"):
                cand = x_cur - g_cur * (x_cur - x_prev) / (g_cur - g_prev)   # secant step
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            bad = ~np.isfinite(cand) | (cand <= lo) | (cand >= hi)
            if it % 12 == 0:  # a plain bisection now and then guarantees progress
                bad = np.ones(bad.shape, dtype=bool)
            cand = np.where(bad, 0.5 * (lo + hi), cand)
            cand = np.where(done, phi, cand)
            x_prev, g_prev = x_cur, g_cur
            x_cur = cand
            last = residual(x_cur, prob)
            g_cur = last[0]
    res = _assemble(prob, phi, last, it, batch, om_b, va_b)
    if v_inflow_m_s is not None:
        res.v_inflow_m_s = inflow
    return res


def _kernel_input(x, shape=None, dtype=float) -> np.ndarray:
    """``x`` (broadcast to ``shape``) as the compiled kernels take it: C-ordered and writeable, so
    that every call has the argument types the JIT cache holds (a read-only array is another type)."""
    x = np.asarray(x, dtype)
    if shape is not None:
        x = np.broadcast_to(x, shape)
    return np.require(x, dtype, ["C", "W"])


def _kernel_arrays(prob: _Problem, shape) -> tuple:
    """The compiled kernels' views of the pitch-held ``prob`` (:mod:`airfoil_tool.bemscan`):
    ``(rho omega r, lam, re_fixed, grid, st, opts, sec)``."""
    from airfoil_tool import bemscan as K

    rotor = prob.rotor

    def make():                      # what depends on the rotor, its held pitch and the section only
        n = rotor.n_stations
        st = np.empty((n, 6))
        st[:, K.HELD] = np.broadcast_to(prob.held, (n,))
        st[:, K.FOUR_PI_R] = prob.four_pi_r
        st[:, K.HALF_BC] = prob.half_bc
        st[:, K.BC] = rotor.n_wings * rotor.chord_m
        st[:, K.EIGHT_PI_R] = 8.0 * np.pi * rotor.r_m
        st[:, K.CHORD] = rotor.chord_m
        Xp, F = scan_grid(prob)
        grid = (_kernel_input(Xp), np.sin(Xp), np.cos(Xp), _kernel_input(F), np.stack(scan_bounds(prob)))
        group, row0, base, R, dR, nR, cl, cd, ng, grid0, step = prob.section.flat_tables()
        sec = (*(_kernel_input(a, dtype=a.dtype) for a in (group, row0, base, R, dR, nR, cl, cd)), int(ng),
               float(grid0), float(step))
        return prob.section, grid, st, sec

    key = ("kernel arrays", id(prob.section), prob.tip, prob.root, prob.average,
           np.asarray(prob.held).tobytes())
    entry = _cached(rotor, key, make)
    if entry[0] is not prob.section:     # (the entry holds its section, so its id is not reused)
        entry = make()
    _, grid, st, sec = entry
    opts = (float(prob.air.mu_Pa_s), prob.re_speed == "W", bool(prob.swirl), SWIRL_MAX / (1.0 - SWIRL_MAX))
    rho_omr = _kernel_input(float(prob.air.rho_kg_m3) * np.asarray(prob.omr, float), shape)
    return rho_omr, _kernel_input(prob.lam, shape), _kernel_input(prob.re_fixed, shape), grid, st, opts, sec


def _kernel_loss(prob: _Problem) -> tuple:
    """What :func:`annulus_loss` evaluates, for the kernels: ``(tip_num, r_den, root_num, r_root_m,
    has_tip, has_root, weights)`` on (n_stations, P) points (the 6 Gauss points of each annulus, or
    the station itself with ``average=False``)."""
    rotor = prob.rotor
    if prob.average:
        tip_num, r_den, root_num, r_root, _ = _gauss_terms(rotor, prob.tip, prob.root)
        weights = _GL_W
    else:
        tip_num, r_den, root_num, r_root, _ = _prandtl_terms(
            rotor.r_m[:, None], rotor.r_root_m, rotor.tip_loss_radius_m, rotor.n_wings, prob.tip, prob.root)
        weights = np.ones(1)
    shape = (rotor.n_stations, weights.size)
    zero = np.zeros(shape)
    return (zero if tip_num is None else _kernel_input(tip_num, shape), _kernel_input(r_den, shape),
            zero if root_num is None else _kernel_input(root_num, shape), float(r_root),
            tip_num is not None, root_num is not None, _kernel_input(weights))


def compiled_last_on_side(prob: _Problem, phi0: np.ndarray, g0: np.ndarray, skip: np.ndarray) -> np.ndarray:
    """:func:`_last_on_side` by the compiled scan (:mod:`airfoil_tool.bemscan`): the scan's last
    index on ``g0``'s side per (state, station), -1 for none or where ``skip``; ``prob``'s section
    is a :class:`~airfoil_tool.polars.section.SectionPolars`."""
    from airfoil_tool.bemscan import _last_on_side as kernel

    shape = np.shape(phi0)
    rho_omr, lam, re_fixed, grid, st, opts, sec = _kernel_arrays(prob, shape)
    k_last = np.empty(shape, np.intp)
    kernel(_kernel_input(phi0), _kernel_input(g0), _kernel_input(skip, shape, bool), rho_omr, lam, re_fixed,
           grid, st, opts, sec, k_last)
    return k_last


def compiled_solve(prob: _Problem, phi0: np.ndarray, scale: np.ndarray,
                   max_iter: int) -> tuple[np.ndarray, int]:
    """The inflow angle per (state, station) of the pitch-held ``prob`` from ``phi0`` by the compiled
    solve (:mod:`airfoil_tool.bemscan`: the scan's cell, then the safeguarded secant to
    ``|g| <= scale``), and the most iterations any element took; raises :class:`SolverError` as
    :func:`solve_hover` does."""
    from airfoil_tool import bemscan as K

    shape = np.shape(phi0)
    rho_omr, lam, re_fixed, grid, st, opts, sec = _kernel_arrays(prob, shape)
    phi = np.empty(shape)
    iters = np.empty(shape, np.intp)
    status = np.empty(shape, np.intp)
    K._solve(_kernel_input(phi0), _kernel_input(prob.turning, shape, bool), rho_omr, lam, re_fixed,
             _kernel_input(scale, (shape[-1],)), int(max_iter), grid, st, opts, sec, _kernel_loss(prob),
             phi, iters, status)
    if np.any(status == K.NOT_CONVERGED):
        raise SolverError(f"BEM did not converge in {max_iter} iterations")
    if np.any(status != K.OK):
        raise SolverError("BEM: the section polars gave a non-finite value "
                          "(they must cover every alpha in [-180, 180] deg)")
    return phi, int(iters.max(initial=0))


def _compiled_scan(scan: str, prob: _Problem) -> bool:
    """Whether :func:`solve_hover`'s ``scan`` option runs the compiled solve for ``prob``."""
    if scan not in ("auto", "numpy", "compiled"):
        raise InputError(f"must be 'auto', 'numpy' or 'compiled', not '{scan}'", field="scan")
    if scan == "numpy" or prob.hold_alpha:
        return False
    fits = callable(getattr(prob.section, "flat_tables", None))
    if scan == "auto":
        import sys

        return fits and "numba" in sys.modules
    if not fits:
        raise InputError("the compiled scan needs a SectionPolars section", field="section")
    import importlib.util

    if importlib.util.find_spec("numba") is None:
        from airfoil_tool.errors import EnvironmentProblem

        raise EnvironmentProblem("the compiled scan needs numba (pip install 'airfoil-tool[fast]')",
                                 field="scan")
    return True


def _assemble(prob: _Problem, phi, last, it, batch, om_b, va_b) -> BemResult:
    g, F, cl, cd, _, x = last
    rotor, air, va, omr, turning = prob.rotor, prob.air, prob.va, prob.omr, prob.turning
    x = np.where(turning, x, 0.0)
    if np.all(turning):
        U = omr * np.sin(phi) / (np.cos(phi) + x)
        v_i = U - va
    else:  # stations that do not turn: no induced velocity, axial wind only
        axial = np.where(va > 0, 0.5 * np.pi, np.where(va < 0, -0.5 * np.pi, 0.0))
        phi = np.where(turning, phi, axial)
        U = np.where(turning, omr * np.sin(phi) / (np.cos(phi) + x), va)
        v_i = np.where(turning, U - va, 0.0)
        cl_nt, cd_nt = _coeffs(prob.section, np.where(turning, 1.0, prob.re_fixed),
                               (prob.held if prob.hold_alpha else prob.held - phi) * np.ones(phi.shape))
        cl = np.where(turning, cl, cl_nt)
        cd = np.where(turning, cd, cd_nt)
    if prob.hold_alpha:
        alpha = np.broadcast_to(prob.held, phi.shape).copy()
        pitch = alpha + phi
    else:
        pitch = np.broadcast_to(prob.held, phi.shape).copy()
        alpha = pitch - phi
    V_t = omr / (1.0 + x / np.cos(phi))            # = W cos(phi); omega r without swirl
    W = np.sqrt(V_t ** 2 + U ** 2)
    re = air.rho_kg_m3 * (W if prob.re_speed == "W" else np.where(turning, omr, np.abs(va))) \
        * rotor.chord_m / air.mu_Pa_s
    q = 0.5 * air.rho_kg_m3 * W ** 2 * rotor.chord_m
    s, co = np.sin(phi), np.cos(phi)
    dT = np.where(q > 0, q * (cl * co - cd * s), 0.0)
    dQ = np.where(q > 0, q * (cl * s + cd * co) * rotor.r_m, 0.0)
    B, dr = rotor.n_wings, rotor.dr_m
    thrust = B * np.sum(dT * dr, axis=-1)
    torque = B * np.sum(dQ * dr, axis=-1)
    res = float(np.max(np.abs(np.where(turning, g, 0.0))))
    out = dict(v_i_m_s=v_i, phi_rad=phi, alpha_rad=alpha, pitch_rad=pitch, W_m_s=W, re=re,
               cl=np.asarray(cl, float), cd=np.asarray(cd, float), F=np.asarray(F, float),
               dT_dr_N_per_m=dT, dQ_dr_Nm_per_m=dQ,
               a_tangential=np.where(omr > 0, 1.0 - V_t / np.where(omr > 0, omr, 1.0), 0.0))
    if not batch:
        out = {k: v[0] for k, v in out.items()}
        return BemResult(rotor=rotor, air=air, **out, thrust_N=float(thrust[0]),
                         torque_Nm=float(torque[0]), power_W=float(torque[0] * om_b[0]),
                         omega_rad_s=float(om_b[0]), v_axial_m_s=float(va_b[0]), iterations=it,
                         residual=res)
    return BemResult(rotor=rotor, air=air, **out, thrust_N=thrust, torque_Nm=torque,
                     power_W=torque * om_b, omega_rad_s=om_b, v_axial_m_s=va_b, iterations=it,
                     residual=res)
