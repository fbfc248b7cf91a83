"""Loading a diagram's compiled kernels before a timed run."""

from pydrake.systems.framework import Diagram


def load_compiled_kernels(diagram: Diagram, context) -> None:
    """Evaluates every periodic discrete update and every exported output of ``diagram`` once, on a copy of
    ``context``: each compiled kernel on the 1 kHz path is then loaded from numba's cache (or compiled) for
    the argument types it meets, which costs about 0.1 s once per process. Run commands call this before
    they start the clock, so that a real-time factor measures the simulation; ``context`` is left as it is.
    """
    clone = context.Clone()
    for index in range(diagram.num_output_ports()):
        diagram.get_output_port(index).Eval(clone)
    diagram.EvalUniquePeriodicDiscreteUpdate(clone)
