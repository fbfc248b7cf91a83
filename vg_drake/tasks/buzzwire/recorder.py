"""The Buzz-Wire run's recorder (:class:`BuzzWireRecorder`): what the metrics and the figures read, sampled
every RECORD_PERIOD_S."""

from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from vg_drake.robot.speed_bounds import path_speed_bound
from vg_drake.systems.path_proxy import PathProxyConfig
from vg_drake.tasks.buzzwire.setup import BuzzWireSetup

RECORD_PERIOD_S = 0.01


@dataclass
class Record:
    """Signals sampled every RECORD_PERIOD_S (one row per sample). :func:`run_buzzwire` adds the commanded
    tool velocity at the control rate, ``commanded_t`` [s] and ``commanded_V_WV`` (rows [w; v]), and the
    hand port's energy ``port_energy`` [J] at the record times (from the 1 kHz logs of the hand wrench and
    the tool velocity, :func:`~vg_drake.guides.energy.port_energy`)."""

    t: list = field(default_factory=list)
    p_T: list = field(default_factory=list)
    v_T: list = field(default_factory=list)
    force: list = field(default_factory=list)
    zone: list = field(default_factory=list)
    s: list = field(default_factory=list)
    distance: list = field(default_factory=list)
    path_speed: list = field(default_factory=list)
    path_speed_bound: list = field(default_factory=list)
    local_path_speed_bound: list = field(default_factory=list)
    path_rate: list = field(default_factory=list)
    proxy_speed: list = field(default_factory=list)
    joint_speed: list = field(default_factory=list)
    progress: list = field(default_factory=list)
    switch_energy: list = field(default_factory=list)
    energy_tank: list = field(default_factory=list)
    tank_credit: list = field(default_factory=list)
    blend_weight: list = field(default_factory=list)

    def arrays(self) -> dict:
        return {name: np.asarray(value) for name, value in self.__dict__.items()}


class BuzzWireRecorder(LeafSystem):
    """Samples the run for the metrics and the figures (a monitor: it changes nothing).

    Per sample: the ring's projection s on the wire and its distance from it; its speed along the wire's
    tangent (``path_speed`` [m/s]) and its path rate ``path_rate`` = ds/dt [m/s of s]; the proxy's Eq. 42
    bound at the proxy's s (``path_speed_bound``) and the same bound at the ring's s with the virtual robot's
    J^# (``local_path_speed_bound``, what the ring's path rate is held to)."""

    def __init__(self, setup: BuzzWireSetup, proxy_config: PathProxyConfig):
        super().__init__()
        self._path = setup.path
        self._proxy_config = proxy_config
        self._joint_speed = np.asarray(proxy_config.joint_speed_limit, dtype=float)
        self.record = Record()
        self._s = 0.0
        self._pose = self.DeclareAbstractInputPort("X_WT", AbstractValue.Make(RigidTransform()))
        self._velocity = self.DeclareVectorInputPort("V_WT", 6)
        self._wrench = self.DeclareVectorInputPort("applied_wrench", 6)
        self._zone = self.DeclareVectorInputPort("zone", 1)
        self._desired = self.DeclareVectorInputPort("desired_state", 14)
        self._bound = self.DeclareVectorInputPort("s_dot_max", 1)
        self._proxy_speed = self.DeclareVectorInputPort("s_dot", 1)
        self._progress = self.DeclareVectorInputPort("progress", 1)
        self._switch_energy = self.DeclareVectorInputPort("switch_energy", 3)
        self._blend_weight = self.DeclareVectorInputPort("blend_weight", 1)
        self._pinv = self.DeclareVectorInputPort("J_pinv", 6 * len(self._joint_speed))
        self.DeclarePeriodicPublishEvent(RECORD_PERIOD_S, 0.0, self._sample)

    def _sample(self, context) -> None:
        record = self.record
        p = self._pose.Eval(context).translation()
        v = self._velocity.Eval(context)[3:]
        projection = self._path.project(p, self._s)
        self._s = projection.s
        J_s = self._path.point(projection.s).J_s
        tangent = J_s[3:]
        config = self._proxy_config
        J_pinv = self._pinv.Eval(context).reshape(len(self._joint_speed), 6)
        record.t.append(context.get_time())
        record.p_T.append(p.copy())
        record.v_T.append(v.copy())
        record.force.append(self._wrench.Eval(context)[3:].copy())
        record.zone.append(int(self._zone.Eval(context)[0]))
        record.s.append(projection.s)
        record.distance.append(projection.distance_m)
        record.path_speed.append(float(v @ tangent / np.linalg.norm(tangent)))
        record.path_speed_bound.append(float(self._bound.Eval(context)[0]))
        record.path_rate.append(float(v @ tangent / (tangent @ tangent)))
        record.local_path_speed_bound.append(
            path_speed_bound(
                J_s, config.path_speed_max_m_per_s, config.angular_speed_max, J_pinv, self._joint_speed
            )
        )
        record.proxy_speed.append(float(self._proxy_speed.Eval(context)[0]))
        record.joint_speed.append(self._desired.Eval(context)[7:].copy())
        record.progress.append(float(self._progress.Eval(context)[0]))
        injected, tank, credit = self._switch_energy.Eval(context)
        record.switch_energy.append(float(injected))
        record.energy_tank.append(float(tank))
        record.tank_credit.append(float(credit))
        record.blend_weight.append(float(self._blend_weight.Eval(context)[0]))
