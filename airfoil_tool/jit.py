"""numba for the compiled kernels (:mod:`airfoil_tool.sim.fastloop`, :mod:`airfoil_tool.bemscan`;
numba is the optional ``fast`` extra): the decorator they share and the set-up of numba's CPU
target.

numba sets its CPU target up when a process first compiles a kernel or loads one from the JIT
cache. That set-up imports scipy.linalg, to offer BLAS to kernels (``np.dot``, ``np.linalg``):
0.3-0.45 s of CPU with scipy 1.17, whose array-API layer walks numpy's namespace and so imports
numpy.f2py and numpy.testing. The toolkit's kernels are scalar loops without BLAS, so
:func:`setup` sets the target up with that import refused. numba catches the ImportError; only its
``np.correlate`` and ``np.convolve`` then take their own inner-product loop instead of BLAS's dot,
and every kernel that needs BLAS imports scipy.linalg when it is compiled, as it would anyway. A
process that has imported scipy.linalg already sets the target up as usual.
"""

from __future__ import annotations

import contextlib
import sys

import numba

#: the module whose import :func:`setup` refuses while numba's CPU target is set up
BLAS_PROVIDER = "scipy.linalg"


def njit(**options):
    """``numba.njit`` with the kernels' settings: compiled code cached on disk (``cache=True``:
    numba's ``__pycache__`` beside the module, or its per-user cache folder when that is read-only,
    or ``NUMBA_CACHE_DIR``) and released GIL (``nogil=True``); ``options`` add to them."""
    return numba.njit(cache=True, nogil=True, **options)


@njit()
def _identity(x):
    return x


_READY = False
_ABSENT = object()


@contextlib.contextmanager
def _refused(module: str):
    """``import module`` raises ImportError inside the block (``sys.modules[module] = None``); the
    entry it had before (or none) is back after it."""
    before = sys.modules.get(module, _ABSENT)
    sys.modules[module] = None
    try:
        yield
    finally:
        if sys.modules.get(module, _ABSENT) is None:
            if before is _ABSENT:
                del sys.modules[module]
            else:
                sys.modules[module] = before


def setup() -> None:
    """Set numba's CPU target up in this process, once, without importing :data:`BLAS_PROVIDER`
    (see the module docstring), by loading a trivial kernel. Later calls do nothing."""
    global _READY
    if _READY:
        return
    if BLAS_PROVIDER in sys.modules:
        _identity(0.0)
    else:
        try:
            with _refused(BLAS_PROVIDER):
                _identity(0.0)
        except ImportError:       # a numba whose set-up cannot do without it
            _identity(0.0)
    _READY = True
