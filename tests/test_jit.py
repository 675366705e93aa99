"""Invariants of numba's set-up for the compiled kernels (:mod:`airfoil_tool.jit`): the kernels load
without scipy.linalg, and a kernel that needs BLAS still gets it."""

import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("numba")


def _run(code: str) -> str:
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.slow
def test_invariant_kernels_load_without_scipy_linalg_and_blas_kernels_still_work():
    got = _run("""
        import sys
        import numpy as np
        import airfoil_tool.sim.fastloop as F
        import airfoil_tool.bemscan as B
        F.warm(); B.warm()
        print("before", "scipy.linalg" in sys.modules)
        import numba
        @numba.njit
        def mm(a, b):
            return np.dot(a, b)
        a = np.arange(6.0).reshape(2, 3); b = np.arange(12.0).reshape(3, 4)
        print("dot", bool(np.array_equal(mm(a, b), a @ b)))
        print("after", "scipy.linalg" in sys.modules)
    """)
    assert got.split("\n") == ["before False", "dot True", "after True"]


@pytest.mark.slow
def test_invariant_setup_after_scipy_linalg_keeps_numba_blas():
    got = _run("""
        import scipy.linalg
        import airfoil_tool.jit as J
        J.setup()
        import numba.np.arraymath as A
        print(A._HAVE_BLAS)
    """)
    assert got == "True"


def test_invariant_refused_import_raises_inside_and_is_undone_after():
    from airfoil_tool.jit import _refused

    name = "airfoil_tool._not_a_module_for_jit_test"
    with _refused(name):
        with pytest.raises(ImportError):
            __import__(name)
    assert name not in sys.modules
    import json

    with _refused("json"):
        with pytest.raises(ImportError):
            __import__("json")
    assert sys.modules["json"] is json
