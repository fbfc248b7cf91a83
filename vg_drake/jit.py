"""The compiled core's decorator: every per-tick law of the 1 kHz path is a numba kernel made with
:func:`kernel`.

Kernels are compiled on their first call and cached on disk (``cache=True``): next to the package's
sources in ``__pycache__`` when that folder is writable, else in numba's user-wide cache directory (for
example ``~/.cache/numba`` on Linux; ``NUMBA_CACHE_DIR`` overrides both). ``python -m vg_drake.warm_up``
(which ``scripts/bootstrap`` runs) compiles them all once, so a first run spends no time compiling.

``error_model="numpy"``: a division by zero gives inf or NaN, as NumPy does, instead of raising; the
controllers' fail-safe then sees a non-finite value and holds. No ``fastmath``: the kernels give the same
numbers as the equations written in NumPy, to rounding.
"""

import numba


def kernel(function):
    """``function`` compiled by numba: single-threaded, cached on disk, NumPy's floating-point errors."""
    return numba.njit(cache=True, error_model="numpy", nogil=True)(function)
