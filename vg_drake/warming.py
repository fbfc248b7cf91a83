"""Whether the package's systems are being evaluated only to load their compiled kernels.

:func:`vg_drake.diagrams.warm.load_compiled_kernels` evaluates every system's outputs and periodic updates
once on a copy of the context before a run. Those evaluations must not count as the run's: a system that
keeps Python-side bookkeeping in an update (the virtual robot's fault episodes, F/T watchdog and arm
watchdog's holds) skips it while :func:`is_warming_up` is true.
"""

import contextlib

_depth = 0


@contextlib.contextmanager
def warming_up():
    """Marks the evaluations inside the ``with`` block as a warm-up (re-entrant)."""
    global _depth
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1


def is_warming_up() -> bool:
    return _depth > 0
