"""The compiled core's decorator: every per-tick law of the 1 kHz path is a numba kernel made with
:func:`kernel`.

Kernels are compiled on their first call and cached on disk (``cache=True``): next to the package's
sources in ``__pycache__`` when that folder is writable, else in numba's user-wide cache directory (for
example ``~/.cache/numba`` on Linux); ``NUMBA_CACHE_DIR`` overrides both. ``python -m vg_drake.warm_up``
(which ``scripts/bootstrap`` runs) compiles them all once, so a first run spends no time compiling.

A cached kernel is stale as soon as any source file of the package changes, not only its own: numba
stamps a cache with the hash of the kernel's own file, but kernels inline kernels and layout constants of
other modules (a packed command's offsets, for one), so an edit there would leave a cached kernel running
the old code. The cache locators here stamp every kernel of the package with one hash of all its sources.

One kernel, one specialization: numba compiles a kernel anew for every combination of argument types it
meets, and a read-only array is another type than a writable one. A context's discrete state is read-only
in pydrake (``get_discrete_state(i).value()``), a port's value writable; a caller that passes its own
buffer where the kernel's other callers pass a state passes it through :func:`read_only`, so a cold start
compiles each kernel once (``tests/test_kernels.py`` checks it for what the commands run).

``error_model="numpy"``: a division by zero gives inf or NaN, as NumPy does, instead of raising; the
controllers' fail-safe then sees a non-finite value and holds. No ``fastmath``: the kernels give the same
numbers as the equations written in NumPy, to rounding.
"""

import functools
import hashlib
from pathlib import Path

import numba
from numba.core import caching

PACKAGE_DIR = Path(__file__).resolve().parent


@functools.lru_cache(maxsize=1)
def package_fingerprint() -> str:
    """The SHA-256 of every Python source of the package (paths and contents): the stamp of every cached
    kernel."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        digest.update(str(path.relative_to(PACKAGE_DIR)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


class _PackageStamp:
    """Locates the package's kernels as the numba locator it is mixed into does, stamped with
    :func:`package_fingerprint` instead of their own file's hash; declines every other function."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if not Path(py_file).resolve().is_relative_to(PACKAGE_DIR):
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):
        return package_fingerprint()


class PackageUserProvidedLocator(_PackageStamp, caching.UserProvidedCacheLocator):
    """``NUMBA_CACHE_DIR``, when set."""


class PackageInTreeLocator(_PackageStamp, caching.InTreeCacheLocator):
    """The package's own ``__pycache__`` folders, when writable."""


class PackageUserWideLocator(_PackageStamp, caching.UserWideCacheLocator):
    """numba's user-wide cache directory (a read-only install)."""


PACKAGE_LOCATORS = (PackageUserProvidedLocator, PackageInTreeLocator, PackageUserWideLocator)
if not set(PACKAGE_LOCATORS) <= set(caching.CacheImpl._locator_classes):
    caching.CacheImpl._locator_classes[:0] = PACKAGE_LOCATORS


def kernel(function):
    """``function`` compiled by numba: single-threaded, cached on disk, NumPy's floating-point errors."""
    return numba.njit(cache=True, error_model="numpy", nogil=True)(function)


def inlined_kernel(function):
    """A part of one kernel's law that only that kernel calls (the virtual robot's step's rates, null-space
    motion, hold, force filter, ...): inlined into its caller at numba's IR level instead of compiled, cached
    and LLVM-optimized as a kernel of its own, then again inside the caller (about 10 of the 40 s the
    virtual robot's step took to compile cold, for its twelve parts). Called from Python (as tests do), it
    is compiled as a kernel of its own."""
    return numba.njit(cache=True, error_model="numpy", nogil=True, inline="always")(function)


@kernel
def copy_into(dst, start, src) -> None:
    """``dst[start : start + len(src)] = src`` as a loop: numba compiles a slice assignment from an array
    with a formatted shape-mismatch error (string formatting, 1-3 s of a cold compile per process), so the
    kernels copy with this."""
    for i in range(src.shape[0]):
        dst[start + i] = src[i]


def read_only(array):
    """A read-only view of ``array`` (the same memory): what a kernel is given where its other callers pass
    a context's (read-only) state, so that it is compiled for one type (module doc)."""
    view = array.view()
    view.flags.writeable = False
    return view
