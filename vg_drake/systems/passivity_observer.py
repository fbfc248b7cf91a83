"""A passivity observer (Hannaford & Ryu 2002) at a power port: the energy that has flowed in.

Law (periodic, period ``time_step``)::

    E[k+1] = E[k] + h F[k] . V[k]

F is the effort (the hand's wrench on the tool, ``[tau; f]`` [N m; N]) and V the flow (the tool's spatial
velocity ``[w; v]`` [rad/s; m/s]) at the port, so E [J] is the work the hand has done on the robot. A
robot that is passive at the port, starting with no stored energy, keeps E >= 0: a negative E is energy
the robot has put out that it never received. :func:`vg_drake.guides.energy.port_energy` is the same sum
over recorded samples.

.. pydrake_system::

    name: PassivityObserver
    input_ports:
    - wrench
    - velocity
    output_ports:
    - energy
"""

import numpy as np
from pydrake.systems.framework import LeafSystem


class PassivityObserver(LeafSystem):
    """Integrates the power F . V flowing in through one port (see the module doc)."""

    def __init__(self, time_step: float = 0.001, size: int = 6):
        super().__init__()
        if not (np.isfinite(time_step) and time_step > 0):
            raise ValueError(f"time_step must be positive, got {time_step!r}")
        self._h = time_step
        self._wrench = self.DeclareVectorInputPort("wrench", size)
        self._velocity = self.DeclareVectorInputPort("velocity", size)
        self._state = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("energy", self._state)

    def _update(self, context, discrete_state) -> None:
        power = float(self._wrench.Eval(context) @ self._velocity.Eval(context))
        energy = context.get_discrete_state(self._state).value()[0]
        discrete_state.set_value(self._state, [energy + self._h * power])
