"""Small numerical methods on numpy and the standard library alone.

The outline spline of every foil, the leading-edge search and the trim's root finding run on
these, so a command that only blends, scores or trims never loads a large numerical library.

* :class:`NotAKnotSpline`: the cubic interpolating spline with the not-a-knot end condition,
  for values of any trailing shape along axis 0 (de Boor, *A Practical Guide to Splines*,
  Springer 1978, ch. IV, routine CUBSPL). The knot slopes solve a tridiagonal system by the
  Thomas sweep (Gaussian elimination without pivoting, O(n)); each interval holds its cubic in
  Hermite form, evaluated by Horner's rule.
* :func:`find_root`: Brent's root finding on a sign-changing bracket (inverse quadratic
  interpolation, secant and bisection; R. P. Brent, *Algorithms for Minimization without
  Derivatives*, Prentice-Hall 1973, ch. 4; Forsythe, Malcolm and Moler, *Computer Methods for
  Mathematical Computations*, Prentice-Hall 1977, routine ZEROIN).
* :func:`minimize_bounded`: Brent's minimization of a function of one variable on an interval
  (golden section and parabolic interpolation; Brent 1973, ch. 5; Forsythe, Malcolm and Moler
  1977, routine FMIN).

* :func:`maximize_on_chord`: the maximum of a vectorized function on [0, 1] by grids refined
  around the best point (one array call per pass).

Errors: a bad argument raises :class:`~airfoil_tool.errors.InputError`, a search that does not
converge :class:`~airfoil_tool.errors.SolverError`; both name the ``field`` the caller passes.
"""

from __future__ import annotations

import bisect
import functools
import math
from typing import Callable

import numpy as np

from airfoil_tool.errors import InputError, SolverError

__all__ = ["NotAKnotSpline", "find_root", "maximize_on_chord", "minimize_bounded", "solve_tridiagonal"]

#: the machine epsilon of a float (2**-52)
EPS = float(np.finfo(float).eps)


# --------------------------------------------------------------------------------------------
# cubic spline
# --------------------------------------------------------------------------------------------

def solve_tridiagonal(lower, diag, upper, rhs) -> np.ndarray:
    """Solve the tridiagonal system ``lower[i] u[i-1] + diag[i] u[i] + upper[i] u[i+1] = rhs[i]``
    (``lower[0]`` and ``upper[-1]`` unused) by the Thomas sweep: forward elimination without
    pivoting, then back substitution (Golub and Van Loan, *Matrix Computations*, Sec. 4.3, banded
    systems).

    Stable when the matrix is diagonally dominant after the first elimination step (the spline
    systems here are). ``rhs`` has shape (n,) or (n, k); the solution has the same shape.
    """
    d = np.asarray(diag, dtype=float).tolist()
    lo = np.asarray(lower, dtype=float).tolist()
    up = np.asarray(upper, dtype=float).tolist()
    r = np.asarray(rhs, dtype=float)
    n = len(d)
    w = [0.0] * n                              # the elimination multipliers
    for i in range(1, n):
        w[i] = wi = lo[i] / d[i - 1]
        d[i] -= wi * up[i - 1]
    cols = r.reshape(n, -1).T.tolist()         # one list per right-hand side
    for b in cols:
        for i in range(1, n):
            b[i] -= w[i] * b[i - 1]
        b[-1] /= d[-1]
        for i in range(n - 2, -1, -1):
            b[i] = (b[i] - up[i] * b[i + 1]) / d[i]
    return np.array(cols, dtype=float).T.reshape(r.shape)


def _not_a_knot_slopes(h: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """Knot slopes ``m`` of the not-a-knot cubic spline, from the interval widths ``h`` (n-1,)
    and the divided differences ``delta`` (n-1, k); n >= 4.

    Interior knots (continuity of the second derivative; de Boor ch. IV)::

        h[i] m[i-1] + 2 (h[i-1] + h[i]) m[i] + h[i-1] m[i+1] = 3 (h[i] delta[i-1] + h[i-1] delta[i])

    Not-a-knot at x[1] (the third derivative continuous there, m[2] eliminated with the first
    interior row; de Boor's CUBSPL), and its mirror image at x[n-2]::

        h[1] m[0] + (h[0] + h[1]) m[1] = ((h[0] + 2 (h[0] + h[1])) h[1] delta[0] + h[0]^2 delta[1]) / (h[0] + h[1])
        (h[-1] + h[-2]) m[-2] + h[-2] m[-1] = (h[-1]^2 delta[-2] + (2 (h[-1] + h[-2]) + h[-1]) h[-2] delta[-1]) / (h[-1] + h[-2])
    """
    n = len(h) + 1
    hc = h.reshape((-1,) + (1,) * (delta.ndim - 1))
    lower = np.empty(n)
    diag = np.empty(n)
    upper = np.empty(n)
    rhs = np.empty((n,) + delta.shape[1:])
    lower[1:-1] = h[1:]
    diag[1:-1] = 2.0 * (h[:-1] + h[1:])
    upper[1:-1] = h[:-1]
    rhs[1:-1] = 3.0 * (hc[1:] * delta[:-1] + hc[:-1] * delta[1:])
    s0 = h[0] + h[1]
    diag[0], upper[0] = h[1], s0
    rhs[0] = ((h[0] + 2.0 * s0) * h[1] * delta[0] + h[0] ** 2 * delta[1]) / s0
    s1 = h[-1] + h[-2]
    lower[-1], diag[-1] = s1, h[-2]
    rhs[-1] = (h[-1] ** 2 * delta[-2] + (2.0 * s1 + h[-1]) * h[-2] * delta[-1]) / s1
    lower[0] = upper[-1] = 0.0
    return solve_tridiagonal(lower, diag, upper, rhs)


class NotAKnotSpline:
    """The cubic spline through ``(x[i], y[i])`` with the not-a-knot end condition: the first two
    and the last two intervals are each one cubic (the third derivative is continuous at
    ``x[1]`` and ``x[n-2]``); de Boor (1978) ch. IV. It reproduces any cubic exactly.

    ``x``: strictly increasing knots, shape (n,), n >= 2. ``y``: values, shape (n,) or
    (n, ...) (vector values along axis 0). With n = 2 the spline is the straight line through
    both points; with n = 3 the parabola through the three (the two not-a-knot conditions are
    one and the same there); with n = 4 the cubic through the four.

    On interval ``[x[i], x[i+1]]`` (width ``h``, divided difference ``delta``, knot slopes
    ``m[i]``, ``m[i+1]``) the cubic is held in powers of ``t = x - x[i]``::

        p(t) = y[i] + m[i] t + c2 t^2 + c3 t^3
        c2 = (3 delta - 2 m[i] - m[i+1]) / h,   c3 = (m[i] + m[i+1] - 2 delta) / h^2

    Evaluation (:meth:`__call__`) finds the interval with :func:`numpy.searchsorted` (a point
    on a knot belongs to the interval it starts; the last knot to the last interval) and applies
    Horner's rule; beyond the ends the end cubics are extended. A NaN point gives NaN.
    """

    def __init__(self, x, y, *, field: str = "x"):
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or len(x) < 2:
            raise InputError(f"a spline needs at least 2 knots in a 1-d array, got shape {x.shape}",
                             field=field)
        if y.shape[:1] != x.shape:
            raise InputError(f"spline values of shape {y.shape} do not match {len(x)} knots",
                             field=field)
        h = np.diff(x)
        if not (np.all(np.isfinite(x)) and np.all(h > 0)):
            raise InputError("spline knots must be finite and strictly increasing", field=field)
        if not np.all(np.isfinite(y)):
            raise InputError("spline values must be finite", field=field)
        hc = h.reshape((-1,) + (1,) * (y.ndim - 1))
        delta = np.diff(y, axis=0) / hc
        n = len(x)
        if n == 2:
            m = np.concatenate([delta, delta])
        elif n == 3:
            # the parabola y0 + delta0 t + a t (t - h0): slope delta0 + a (2 t - h0)
            a = (delta[1] - delta[0]) / (h[0] + h[1])
            m = np.stack([delta[0] - a * h[0], delta[0] + a * h[0], delta[0] + a * (h[0] + 2.0 * h[1])])
        else:
            m = _not_a_knot_slopes(h, delta)
        self.x = x
        #: coefficients of t^0..t^3 per interval, shape (4, n-1) + y.shape[1:]
        self.coeffs = np.stack([
            y[:-1],
            m[:-1],
            (3.0 * delta - 2.0 * m[:-1] - m[1:]) / hc,
            (m[:-1] + m[1:] - 2.0 * delta) / hc ** 2,
        ])
        # the same, value axes first and intervals last (gathers and products run along the
        # points, not along a short value axis)
        self._c = np.ascontiguousarray(np.moveaxis(self.coeffs, 1, -1))
        self._knots = x.tolist()
        self._inner = self._knots[1:-1]

    @property
    def value_shape(self) -> tuple[int, ...]:
        """Shape of one value (``()`` for scalar values, ``(k,)`` for k-vectors)."""
        return self.coeffs.shape[2:]

    def __call__(self, x, nu: int = 0) -> np.ndarray:
        """The spline (``nu`` = 0) or its ``nu``-th derivative (1, 2, 3) at ``x`` (scalar or
        array); the result has shape ``np.shape(x) + value_shape``."""
        if nu not in (0, 1, 2, 3):
            raise InputError(f"derivative order {nu!r} is not 0, 1, 2 or 3", field="nu")
        xq = np.asarray(x, dtype=float)
        if xq.ndim == 0:                           # one point: the interval by bisection
            xv = float(xq)
            i = bisect.bisect_right(self._inner, xv)
            t = xv - self._knots[i]
            c = self._c[..., i]
        else:                                      # the count of inner knots <= x
            i = np.searchsorted(self.x[1:-1], xq, side="right")
            t = xq - self.x[:-1].take(i)
            c = self._c.take(i, axis=-1)
        if nu == 0:
            r = ((c[3] * t + c[2]) * t + c[1]) * t + c[0]
        elif nu == 1:
            r = (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1]
        elif nu == 2:
            r = 6.0 * c[3] * t + 2.0 * c[2]
        else:
            r = 6.0 * c[3] + 0.0 * t
        nv = r.ndim - xq.ndim
        if nv and xq.ndim:                         # value axes last
            r = np.ascontiguousarray(r.transpose(tuple(range(nv, r.ndim)) + tuple(range(nv))))
        return r

    def value_and_slope(self, x) -> tuple[np.ndarray, np.ndarray]:
        """``(self(x), self(x, 1))`` for an array ``x`` of a scalar-valued spline, from one interval
        search (the same numbers as the two calls)."""
        xq = np.asarray(x, dtype=float)
        i = np.searchsorted(self.x[1:-1], xq, side="right")
        t = xq - self.x[:-1].take(i)
        c = self._c.take(i, axis=-1)
        return ((c[3] * t + c[2]) * t + c[1]) * t + c[0], (3.0 * c[3] * t + 2.0 * c[2]) * t + c[1]

    def component(self, k: int) -> "NotAKnotSpline":
        """The scalar spline of value component ``k`` of a vector-valued spline (its coefficients
        shared, not refitted: the same numbers as ``self(x)[..., k]``)."""
        if len(self.value_shape) != 1:
            raise InputError("only a spline of k-vectors has components", field="k")
        out = object.__new__(NotAKnotSpline)
        out.x, out._knots, out._inner = self.x, self._knots, self._inner
        out.coeffs = self.coeffs[..., k]
        out._c = np.ascontiguousarray(self._c[:, k])
        return out

    def derivative(self, nu: int = 1) -> Callable[[object], np.ndarray]:
        """The ``nu``-th derivative as a function of ``x`` (see :meth:`__call__`; picklable)."""
        if nu not in (1, 2, 3):
            raise InputError(f"derivative order {nu!r} is not 1, 2 or 3", field="nu")
        return functools.partial(self, nu=nu)


# --------------------------------------------------------------------------------------------
# Brent's root finding
# --------------------------------------------------------------------------------------------

def find_root(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
              rtol: float = 4.0 * EPS, maxiter: int = 100, field: str | None = None) -> float:
    """A root of ``f`` in ``[a, b]`` by Brent's method (Brent 1973, ch. 4; Forsythe, Malcolm and
    Moler 1977, ZEROIN).

    ``f(a)`` and ``f(b)`` must have opposite signs, or one of them be zero (that end is
    returned). The method keeps a bracket ``[b, c]`` with ``f(b) f(c) < 0`` and ``|f(b)| <=
    |f(c)|``; each step tries inverse quadratic interpolation through the last three points
    (the secant through two when only two are distinct) and falls back to bisection when the
    interpolated step would leave the bracket's inner three quarters or would not halve the step
    before last. It stops when the bracket half-width is at most ``tol = (xtol + rtol |b|) / 2``
    (steps are never shorter than ``tol``) or ``f(b) = 0``, and returns ``b``: a point within
    ``xtol + rtol |b|`` of a sign change of ``f``.

    Infinite values count by their sign. Raises :class:`InputError` (``field``) when the bracket
    has no sign change, a value at an end is NaN or the tolerances are not positive (``rtol`` at
    least 4 eps), and :class:`SolverError` (``field``) when ``f`` is NaN inside or ``maxiter``
    evaluations after the ends do not converge.
    """
    if not (xtol > 0 and rtol >= 4.0 * EPS and maxiter >= 1):
        raise InputError(f"root tolerances xtol={xtol!r}, rtol={rtol!r} (at least 4 eps), "
                         f"maxiter={maxiter!r} are not all positive", field=field)
    a, b = float(a), float(b)
    fa, fb = float(f(a)), float(f(b))
    if math.isnan(fa) or math.isnan(fb):
        raise InputError(f"the function is NaN at a bracket end ({a:.17g}: {fa!r}, "
                         f"{b:.17g}: {fb!r})", field=field)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise InputError(f"no sign change on the bracket [{a:.17g}, {b:.17g}] (values {fa:.6g} "
                         f"and {fb:.6g})", field=field)
    c, fc = a, fa
    d = e = b - a
    for _ in range(maxiter):
        if (fb > 0.0) == (fc > 0.0):          # the root lies between a (last b) and b
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):                  # b the best estimate, c the other end
            a, fa = b, fb
            b, fb = c, fc
            c, fc = a, fa
        tol = 0.5 * (xtol + rtol * abs(b))
        xm = 0.5 * (c - b)
        if abs(xm) <= tol or fb == 0.0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:                         # secant
                p = 2.0 * xm * s
                q = 1.0 - s
            else:                              # inverse quadratic interpolation
                q = fa / fc
                r = fb / fc
                p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            if 2.0 * p < 3.0 * xm * q - abs(tol * q) and p < abs(0.5 * e * q):
                e, d = d, p / q
            else:
                d = e = xm
        else:
            d = e = xm
        a, fa = b, fb
        b = b + d if abs(d) > tol else b + math.copysign(tol, xm)
        fb = float(f(b))
        if math.isnan(fb):
            raise SolverError(f"the function is NaN at {b:.17g} inside the bracket", field=field)
    lo, hi = sorted((b, c) if (fb > 0.0) != (fc > 0.0) else (a, b))
    raise SolverError(f"root search did not converge in {maxiter} iterations (bracket "
                      f"[{lo:.17g}, {hi:.17g}])", field=field)


# --------------------------------------------------------------------------------------------
# Brent's bounded minimization
# --------------------------------------------------------------------------------------------

#: the golden-section fraction (3 - sqrt 5) / 2
_GOLDEN = 0.5 * (3.0 - math.sqrt(5.0))


def minimize_bounded(f: Callable[[float], float], lo: float, hi: float, *, xatol: float = 1e-5,
                     maxiter: int = 500, field: str | None = None) -> float:
    """The abscissa of a minimum of ``f`` on ``[lo, hi]`` by Brent's method (Brent 1973, ch. 5;
    Forsythe, Malcolm and Moler 1977, FMIN).

    The first point is the golden section of the interval. Each step fits a parabola through
    the three best points ``x`` (lowest value), ``w`` and ``v`` and takes its vertex when it
    lies inside the current interval and the step is shorter than half the step before last;
    otherwise a golden-section step into the larger part of the interval. No point is closer
    than ``tol = sqrt(eps) |x| + xatol / 3`` to another one or (by ``2 tol``) to the interval
    ends. It stops when the interval ``[a, b]`` around ``x`` satisfies
    ``|x - (a + b)/2| <= 2 tol - (b - a)/2``, i.e. ``x`` is within about ``2 tol`` of a local
    minimum (of the only one when ``f`` is unimodal on ``[lo, hi]``); the ends themselves are
    never evaluated, a minimum at an end is approached to within ``2 tol``.

    Raises :class:`InputError` (``field``) when ``lo > hi``, an end is not finite or ``xatol``
    is not positive, and :class:`SolverError` (``field``) after ``maxiter`` evaluations without
    convergence.
    """
    a, b = float(lo), float(hi)
    if not (math.isfinite(a) and math.isfinite(b) and a <= b):
        raise InputError(f"the interval [{lo!r}, {hi!r}] is not finite and ordered", field=field)
    if not (xatol > 0 and maxiter >= 1):
        raise InputError(f"xatol={xatol!r} and maxiter={maxiter!r} must be positive", field=field)
    sqrt_eps = math.sqrt(EPS)
    x = w = v = a + _GOLDEN * (b - a)
    fx = fw = fv = float(f(x))
    d = e = 0.0
    for _ in range(maxiter):
        xm = 0.5 * (a + b)
        tol = sqrt_eps * abs(x) + xatol / 3.0
        tol2 = 2.0 * tol
        if abs(x - xm) <= tol2 - 0.5 * (b - a):
            return x
        parabolic = False
        if abs(e) > tol:
            r = (x - w) * (fx - fv)
            q = (x - v) * (fx - fw)
            p = (x - v) * q - (x - w) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r, e = e, d
            if abs(p) < abs(0.5 * q * r) and q * (a - x) < p < q * (b - x):
                d = p / q                      # the parabola's vertex, inside (a, b)
                u = x + d
                if u - a < tol2 or b - u < tol2:
                    d = math.copysign(tol, xm - x)
                parabolic = True
        if not parabolic:
            e = (a - x) if x >= xm else (b - x)
            d = _GOLDEN * e
        u = x + d if abs(d) >= tol else x + math.copysign(tol, d)
        fu = float(f(u))
        if fu <= fx:
            if u >= x:
                a = x
            else:
                b = x
            v, fv = w, fw
            w, fw = x, fx
            x, fx = u, fu
        else:
            if u < x:
                a = u
            else:
                b = u
            if fu <= fw or w == x:
                v, fv = w, fw
                w, fw = u, fu
            elif fu <= fv or v == x or v == w:
                v, fv = u, fu
    raise SolverError(f"bounded minimization did not converge in {maxiter} evaluations "
                      f"(interval [{a:.17g}, {b:.17g}])", field=field)


# --------------------------------------------------------------------------------------------
# the maximum of a vectorized function on the chord
# --------------------------------------------------------------------------------------------

#: points of each refining pass of :func:`maximize_on_chord` (the bracket narrows 32x per pass)
_REFINE_POINTS = 65


def maximize_on_chord(f: Callable[[np.ndarray], np.ndarray], xatol: float = 1e-10) -> tuple[float, float]:
    """Maximum of a vectorized ``f(x)`` on [0, 1] (x/c: thickness, camber): a 1001-point cosine grid, then the bracket of
    the best point (its two neighbours) searched again on a grid of :data:`_REFINE_POINTS` points,
    pass after pass, until it is narrower than ``xatol``. Each pass is one call of ``f`` on an
    array (five passes from the cosine grid to 1e-10). NaN values (outside the surface) are
    skipped. Returns (f_max, x)."""
    xg = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 1001)))
    fg = np.asarray(f(xg), dtype=float)
    if not np.any(np.isfinite(fg)):
        return float("nan"), float("nan")
    i = int(np.nanargmax(fg))
    best_f, best_x = float(fg[i]), float(xg[i])
    lo, hi = xg[max(i - 1, 0)], xg[min(i + 1, len(xg) - 1)]
    n = _REFINE_POINTS
    while hi - lo > xatol:
        x = np.linspace(lo, hi, n)
        fx = np.asarray(f(x), dtype=float)
        if not np.any(np.isfinite(fx)):
            break
        j = int(np.nanargmax(fx))
        if fx[j] >= best_f:
            best_f, best_x = float(fx[j]), float(x[j])
        lo, hi = x[max(j - 1, 0)], x[min(j + 1, n - 1)]
    return best_f, best_x
