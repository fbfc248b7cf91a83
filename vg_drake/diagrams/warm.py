"""Loading a diagram's compiled kernels before a timed run."""

from pydrake.systems.framework import Diagram

from vg_drake.warming import warming_up


def _leaves(diagram: Diagram):
    for system in diagram.GetSystems():
        if isinstance(system, Diagram):
            yield from _leaves(system)
        else:
            yield system


def load_compiled_kernels(diagram: Diagram, context) -> None:
    """Evaluates every output port and every periodic discrete update of every leaf system of ``diagram``
    once (the package's systems: Drake's own have no kernels), on a copy of ``context`` (each leaf at its
    own period, so a diagram of several rates is covered): each compiled kernel of the control path is then
    loaded from numba's cache (or compiled) for the argument types it meets, which costs about 0.1 s once
    per process. Run commands call this before they start the clock, so that a real-time factor measures
    the simulation, and a real-time controller's first tick is not late; ``context`` is left as it is,
    nothing is published, and the systems' Python-side bookkeeping is skipped
    (:func:`vg_drake.warming.warming_up`).
    """
    evaluate_leaves(diagram, context)


def evaluate_leaves(
    diagram: Diagram, context, output=lambda leaf, name: True, update=lambda leaf: True
) -> None:
    """:func:`load_compiled_kernels` for the output ports of the package's leaves for which
    ``output(leaf, name)`` is true and the periodic updates of those for which ``update(leaf)`` is (how the
    parallel warm-up, :mod:`vg_drake.warm_up`, splits the work); the outputs of other leaves that these read
    are evaluated too."""
    clone = context.Clone()
    with warming_up():
        for leaf in _leaves(diagram):
            if not type(leaf).__module__.startswith("vg_drake."):  # (Drake's own leaves have no kernels)
                continue
            leaf_context = leaf.GetMyContextFromRoot(clone)
            for index in range(leaf.num_output_ports()):
                if output(leaf, leaf.get_output_port(index).get_name()):
                    leaf.get_output_port(index).Eval(leaf_context)
            if update(leaf) and leaf.GetUniquePeriodicDiscreteUpdateAttribute() is not None:
                leaf.EvalUniquePeriodicDiscreteUpdate(leaf_context)
