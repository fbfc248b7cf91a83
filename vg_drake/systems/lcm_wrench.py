"""The F/T reading as an LCM message, ``drake.lcmt_force_torque`` (fx, fy, fz [N], tx, ty, tz [N m], and
``timestamp`` [us]): what an F/T sensor's driver publishes, in the sensor frame S.

:class:`ForceTorqueSender` makes the message from a wrench ``[tau; f]`` (Drake's order), stamped with the
context's time (the controller reads the stamp as the reading's sequence: it holds when it stands still).

.. pydrake_system::

    name: ForceTorqueSender
    input_ports:
    - wrench
    output_ports:
    - lcmt_force_torque
"""

import numpy as np
from drake import lcmt_force_torque
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem


class ForceTorqueSender(LeafSystem):
    """``wrench`` [tau; f] -> lcmt_force_torque stamped with the context's time [us]."""

    def __init__(self):
        super().__init__()
        self._wrench = self.DeclareVectorInputPort("wrench", 6)
        self.DeclareAbstractOutputPort(
            "lcmt_force_torque", lambda: AbstractValue.Make(lcmt_force_torque()), self._calc
        )

    def _calc(self, context, output) -> None:
        tx, ty, tz, fx, fy, fz = np.asarray(self._wrench.Eval(context), dtype=float)
        message = lcmt_force_torque()
        message.timestamp = round(context.get_time() * 1e6)
        message.fx, message.fy, message.fz, message.tx, message.ty, message.tz = fx, fy, fz, tx, ty, tz
        output.set_value(message)
