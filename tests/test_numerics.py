"""airfoil_tool.numerics against independent answers: scipy's CubicSpline, brentq and fminbound as
second methods, analytic cubics, roots and minima; and the guarantee that blending, measuring and
trimming never import scipy."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import DATA
from airfoil_tool.errors import InputError, SolverError
from airfoil_tool.numerics import EPS, NotAKnotSpline, find_root, minimize_bounded

REPO = DATA.parent


def _knots(n: int, rng) -> np.ndarray:
    """Strictly increasing, unevenly spaced knots (neighbouring widths within a factor 5)."""
    return np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 1.0, n - 1))]) - 0.3


def _queries(x: np.ndarray, rng) -> np.ndarray:
    """The knots, the interval midpoints, random inner points and points beyond both ends."""
    span = x[-1] - x[0]
    return np.concatenate([x, 0.5 * (x[1:] + x[:-1]), rng.uniform(x[0], x[-1], 200),
                           x[0] - span * np.array([0.3, 0.05, 1e-9]),
                           x[-1] + span * np.array([1e-9, 0.05, 0.3])])


# --------------------------------------------------------------------------------- spline

@pytest.mark.parametrize("n", [2, 3, 4, 5, 11, 57, 400])
@pytest.mark.parametrize("data", ["random", "smooth"])
@pytest.mark.parametrize("vector", [False, True])
def test_spline_matches_scipy_cubicspline_not_a_knot(n, data, vector):
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(n + 7 * vector + (data == "smooth"))
    x = _knots(n, rng)
    if data == "random":
        y = rng.normal(size=(n, 2) if vector else n)
    else:
        y = np.column_stack([np.sin(x), np.exp(0.3 * x)]) if vector else np.cos(1.3 * x)
    ref = CubicSpline(x, y, axis=0, bc_type="not-a-knot")
    sp = NotAKnotSpline(x, y)
    xq = _queries(x, rng)
    for nu in (0, 1, 2, 3):
        want, got = ref(xq, nu), sp(xq, nu)
        assert got.shape == want.shape
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.max(np.abs(got - want)) <= 1e-12 * scale, f"derivative {nu}"
    d1, d2 = sp.derivative(1), sp.derivative(2)
    assert np.max(np.abs(d1(xq) - ref(xq, 1))) <= 1e-12 * max(1.0, np.max(np.abs(ref(xq, 1))))
    assert np.max(np.abs(d2(xq) - ref(xq, 2))) <= 1e-12 * max(1.0, np.max(np.abs(ref(xq, 2))))


@pytest.mark.parametrize("n", [2, 3, 5, 57])
def test_spline_components_and_value_with_slope_match_scipy_per_component(n):
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(100 + n)
    x = _knots(n, rng)
    y = np.column_stack([np.sin(x), np.exp(0.3 * x), rng.normal(size=n)])
    sp, xq = NotAKnotSpline(x, y), _queries(x, rng)
    for k in range(3):
        ref = CubicSpline(x, y[:, k], bc_type="not-a-knot")
        comp = sp.component(k)
        v, d = comp.value_and_slope(xq)
        for got, want in ((comp(xq), ref(xq)), (v, ref(xq)), (d, ref(xq, 1)), (comp(xq, 2), ref(xq, 2))):
            assert got.shape == want.shape
            assert np.max(np.abs(got - want)) <= 1e-12 * max(1.0, float(np.max(np.abs(want))))
        assert np.array_equal(comp(xq), sp(xq)[:, k])          # the same numbers as the whole spline's
        assert np.array_equal(d, sp(xq, 1)[:, k])
    with pytest.raises(InputError):
        NotAKnotSpline(x, y[:, 0]).component(0)


def test_spline_interpolates_its_knots_exactly_enough():
    rng = np.random.default_rng(3)
    x = _knots(300, rng)
    y = rng.normal(size=(300, 2))
    assert np.max(np.abs(NotAKnotSpline(x, y)(x) - y)) <= 1e-14


def test_spline_shapes_follow_cubicspline():
    from scipy.interpolate import CubicSpline

    rng = np.random.default_rng(4)
    x = _knots(9, rng)
    for y in (rng.normal(size=9), rng.normal(size=(9, 2)), rng.normal(size=(9, 2, 3))):
        ref, sp = CubicSpline(x, y, axis=0), NotAKnotSpline(x, y)
        for q in (0.4, np.float64(0.4), np.array(0.4), np.array([0.1, 2.0]), np.full((3, 4), 1.1)):
            assert sp(q).shape == ref(q).shape
            assert sp(q, 2).shape == ref(q, 2).shape
    assert np.all(np.isnan(NotAKnotSpline(x, rng.normal(size=(9, 2)))(np.nan)))


@pytest.mark.parametrize("n", [4, 5, 8, 60])
def test_spline_reproduces_a_cubic_exactly_inside_and_beyond(n):
    # not-a-knot is exact on cubics: the interpolant of a cubic is that cubic, everywhere
    def p(t, nu=0):
        return [1.0 - 2.0 * t + 0.5 * t ** 2 + 0.3 * t ** 3, -2.0 + t + 0.9 * t ** 2,
                1.0 + 1.8 * t, 1.8 + 0.0 * t][nu]

    rng = np.random.default_rng(n)
    x = _knots(n, rng)
    sp = NotAKnotSpline(x, np.column_stack([p(x), -3.0 * p(x)]))
    h0, h1 = x[1] - x[0], x[-1] - x[-2]       # beyond the ends by up to two end intervals
    xq = np.concatenate([_queries(x, rng)[:-6], x[0] - h0 * np.array([2.0, 0.5]),
                         x[-1] + h1 * np.array([0.5, 2.0])])
    size = float(np.max(np.abs(p(xq))))
    for nu in (0, 1, 2, 3):
        # rounding of the values, amplified 1/h per derivative
        tol = 1e-13 * size / np.min(np.diff(x)) ** nu
        want = p(xq, nu)
        assert np.max(np.abs(sp(xq, nu)[:, 0] - want)) <= tol, f"derivative {nu}"
        assert np.max(np.abs(sp(xq, nu)[:, 1] + 3.0 * want)) <= 3.0 * tol, f"derivative {nu}"


def test_spline_of_three_points_is_their_parabola_and_of_two_their_line():
    x = np.array([-0.5, 0.2, 1.7])
    sp = NotAKnotSpline(x, 2.0 - x + 0.75 * x ** 2)
    t = np.linspace(-2.0, 3.0, 41)
    assert np.max(np.abs(sp(t) - (2.0 - t + 0.75 * t ** 2))) <= 1e-13
    assert np.max(np.abs(sp(t, 2) - 1.5)) <= 1e-13
    line = NotAKnotSpline([1.0, 3.0], [[0.0, 5.0], [4.0, 1.0]])
    assert np.allclose(line(np.array([0.0, 2.0, 5.0])), [[-2.0, 7.0], [2.0, 3.0], [8.0, -3.0]],
                       rtol=0, atol=1e-14)


def test_spline_rejects_unordered_or_short_knots():
    with pytest.raises(InputError, match="strictly increasing"):
        NotAKnotSpline([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="at least 2"):
        NotAKnotSpline([0.0], [1.0])
    with pytest.raises(InputError, match="do not match"):
        NotAKnotSpline([0.0, 1.0, 2.0], [0.0, 1.0])


def test_outline_le_matches_the_scipy_spline_and_bounded_search():
    from scipy.interpolate import CubicSpline
    from scipy.optimize import minimize_scalar

    from airfoil_tool.geometry import read_airfoil

    for path in sorted((DATA / "coordinates").glob("*.dat")):
        sp = read_airfoil(path)._spline
        ref = CubicSpline(sp.s, sp.xy, axis=0, bc_type="not-a-knot")
        te = 0.5 * (sp.xy[0] + sp.xy[-1])
        i = int(np.argmax(np.sum((sp.xy - te) ** 2, axis=1)))
        r = minimize_scalar(lambda s: -float(np.sum((ref(s) - te) ** 2)),
                            bounds=(sp.s[i - 1], sp.s[i + 1]), method="bounded",
                            options={"xatol": 1e-12})
        assert sp.s_le == pytest.approx(r.x, abs=1e-8), path.name


# --------------------------------------------------------------------------------- roots

class Counted:
    def __init__(self, f):
        self.f, self.n = f, 0

    def __call__(self, x):
        self.n += 1
        return self.f(x)


def test_root_of_x_cubed_minus_2_is_the_cube_root_of_2():
    root = 2.0 ** (1.0 / 3.0)
    f = Counted(lambda x: x ** 3 - 2.0)
    r = find_root(f, 0.0, 2.0)
    assert abs(r - root) <= 2e-12 + 4 * EPS * root
    assert f.n <= 15                      # superlinear: bisection would take about 40


def test_root_of_cos_x_minus_x_is_the_dottie_number():
    f = Counted(lambda x: math.cos(x) - x)
    r = find_root(f, 0.0, 1.0, xtol=1e-15)
    assert r == pytest.approx(0.73908513321516064166, abs=1e-15)
    assert f.n <= 12


@pytest.mark.parametrize("xtol", [1e-2, 1e-5, 1e-9, 1e-13])
def test_root_tolerance_is_honoured(xtol):
    root = 2.0 ** (1.0 / 3.0)
    for lo, hi in ((0.0, 2.0), (1.25, 40.0), (-3.0, 1.27)):
        r = find_root(lambda x: x ** 3 - 2.0, lo, hi, xtol=xtol, rtol=1e-14)
        assert abs(r - root) <= xtol + 1e-14 * abs(r), (lo, hi)


def test_root_of_a_step_is_its_jump_by_bisection_fallback():
    # no root, a sign change: the bracket shrinks onto the jump (interpolation steps fail)
    c = 1.0 / 3.0
    f = Counted(lambda x: -1.0 if x < c else 1.0)
    r = find_root(f, -2.0, 5.0, xtol=1e-10, rtol=4 * EPS)
    assert abs(r - c) <= 1e-10 + 4 * EPS * c
    assert f.n <= 80


def test_root_at_a_bracket_end_is_that_end():
    assert find_root(lambda x: x - 1.0, 1.0, 3.0) == 1.0
    assert find_root(lambda x: x - 1.0, -1.0, 1.0) == 1.0


def test_root_with_an_infinite_end_value_counts_its_sign():
    f = lambda x: math.inf if x == 0.0 else 1.0 / x - 2.0     # noqa: E731
    assert find_root(f, 0.0, 1.0, xtol=1e-12) == pytest.approx(0.5, abs=1e-11)


ROOT_CASES = {
    "cube": (lambda x: x ** 3 - 2.0, 0.0, 2.0),
    "dottie": (lambda x: math.cos(x) - x, 0.0, 1.0),
    "step": (lambda x: -1.0 if x < 1.0 / 3.0 else 1.0, -2.0, 5.0),
    "wiggly": (lambda x: math.sin(3.0 * x) + 0.4 * x - 0.2, 0.9, 1.5),
    "exp": (lambda x: math.exp(x) - 5.0, -3.0, 4.0),
}


@pytest.mark.parametrize("case", sorted(ROOT_CASES))
def test_root_and_its_cost_match_scipy_brentq(case):
    # the same method: the same root (to the tolerance) in as many evaluations (to one)
    from scipy.optimize import brentq

    f, a, b = ROOT_CASES[case]
    g = Counted(f)
    r = find_root(g, a, b, xtol=1e-12)
    want, res = brentq(f, a, b, xtol=1e-12, full_output=True)
    assert abs(r - want) <= 2e-12 + 8 * EPS * abs(want)
    assert abs(g.n - res.function_calls) <= 1


def test_root_without_a_sign_change_raises_naming_the_field():
    with pytest.raises(InputError, match="no sign change") as e:
        find_root(lambda x: x * x + 1.0, -1.0, 1.0, field="omega_rad_s")
    assert e.value.field == "omega_rad_s"
    with pytest.raises(InputError, match="NaN"):
        find_root(lambda x: math.nan, -1.0, 1.0)


def test_root_that_does_not_converge_raises_solver_error():
    with pytest.raises(SolverError, match="did not converge") as e:
        find_root(lambda x: math.cos(x) - x, 0.0, 1.0, xtol=1e-15, maxiter=3, field="cant_deg")
    assert e.value.field == "cant_deg"
    with pytest.raises(SolverError, match="NaN"):
        find_root(lambda x: math.nan if 0.0 < x < 1.0 else x - 0.5, 0.0, 1.0)


# --------------------------------------------------------------------------------- minima

def _tol(x: float, xatol: float) -> float:
    """The bound FMIN guarantees at its stop: 2 (sqrt(eps) |x| + xatol / 3)."""
    return 2.0 * (math.sqrt(EPS) * abs(x) + xatol / 3.0)


def test_minimum_of_a_parabola_is_its_vertex_in_few_steps():
    f = Counted(lambda x: (x - 0.7) ** 2 + 3.0)
    x = minimize_bounded(f, -1.0, 2.5, xatol=1e-10)
    assert abs(x - 0.7) <= _tol(x, 1e-10)
    assert f.n <= 12                      # parabolic steps: golden section alone takes ~40


def test_minimum_of_abs_x_minus_c_is_c_by_golden_section():
    c = 0.3141
    f = Counted(lambda x: abs(x - c))
    x = minimize_bounded(f, -1.0, 2.0, xatol=1e-9)
    assert abs(x - c) <= _tol(x, 1e-9)
    assert f.n <= 100


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_minimum_at_a_bound_is_approached_to_the_tolerance(sign):
    x = minimize_bounded(lambda x: sign * x, 1.0, 2.0, xatol=1e-8)
    end = 1.0 if sign > 0 else 2.0
    assert 1.0 < x < 2.0
    assert abs(x - end) <= _tol(x, 1e-8)


MIN_CASES = {
    "parabola": (lambda x: (x - 0.7) ** 2 + 3.0, -1.0, 2.5),
    "abs": (lambda x: abs(x - 0.3141), -1.0, 2.0),
    "cos-left": (lambda x: math.cos(2.0 * x) + 0.3 * x ** 2, -2.0, 0.5),
    "cos-right": (lambda x: math.cos(2.0 * x) + 0.3 * x ** 2, 0.5, 2.5),
    "at-bound": (lambda x: x, 1.0, 2.0),
    "quartic": (lambda x: (x - 1.3) ** 4 + 0.1 * x, 0.0, 3.0),
}


@pytest.mark.parametrize("case", sorted(MIN_CASES))
def test_minimum_and_its_cost_match_scipy_fminbound(case):
    # the same method: the same point (to the tolerance) in as many evaluations (to one)
    from scipy.optimize import fminbound

    f, a, b = MIN_CASES[case]
    g = Counted(f)
    x = minimize_bounded(g, a, b, xatol=1e-10)
    want, _, _, n = fminbound(f, a, b, xtol=1e-10, full_output=True)
    assert abs(x - want) <= _tol(want, 1e-10)
    assert abs(g.n - n) <= 1


def test_minimum_rejects_a_reversed_interval():
    with pytest.raises(InputError, match="not finite and ordered") as e:
        minimize_bounded(lambda x: x, 2.0, 1.0, field="s")
    assert e.value.field == "s"
    with pytest.raises(SolverError, match="did not converge"):
        minimize_bounded(lambda x: abs(x), -1.0, 2.0, xatol=1e-12, maxiter=5)


# --------------------------------------------------------------------------------- imports

def test_invariant_blend_measure_and_trim_import_no_scipy():
    code = (
        "import sys\n"
        "import numpy as np\n"
        "from airfoil_tool.geometry import blend, load_foil\n"
        "from airfoil_tool.sim import load_vehicle\n"
        "from airfoil_tool.trim import trim\n"
        "f = blend(load_foil('s1223'), load_foil('sd7037'), 0.26).repanel(160).normalize()\n"
        "f.max_thickness, f.max_camber, f.le_radius, f.s_le\n"
        "class Wing:\n"
        "    model = 'analytic'\n"
        "    def solve(self, w, v=0.0):\n"
        "        return type('E', (), {'lift_N': 0.06 * w * w, 'torque_Nm': 0.015 * w * w})()\n"
        "    def solve_many(self, ws, vs):\n"
        "        ws = np.asarray(ws, float)\n"
        "        return 0.06 * ws ** 2, 0.015 * ws ** 2, 0.0 * ws\n"
        "assert trim(load_vehicle('paper-sim'), Wing()).ok\n"
        "print(','.join(sorted({'.'.join(m.split('.')[:2]) for m in sys.modules\n"
        "                       if m.split('.')[0] == 'scipy'})))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "", f"scipy modules imported: {r.stdout.strip()}"
