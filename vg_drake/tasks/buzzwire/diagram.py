"""The Buzz-Wire experiment (paper Sec. 4) as one Diagram: the simulated operator pushes the ring tool of
the stiff arm, the F/T sensor measures it, the guide selector picks the zone's guide, the path proxy runs
along the wire, and the admittance virtual robot drives the arm (the paper's Fig. 1).

:func:`make_buzzwire` builds it (named "buzzwire") with a recorder; :func:`run_buzzwire` simulates it and
returns the metrics (defined in the README's metrics table) and the recorded signals.
"""

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
)

from vg_drake.diagrams.controller import ControllerConfig, ControlTask, controller_systems, make_controller
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.diagrams.wiring import connect_operator, connect_station
from vg_drake.guides.coupled_loop import HandImpedance
from vg_drake.guides.energy import port_energy
from vg_drake.human.route import Route
from vg_drake.paths.bounds import path_speed_bound
from vg_drake.paths.rbf_path import RbfPath
from vg_drake.robot.ik import tool_pose_configuration
from vg_drake.systems.human import HumanOperator
from vg_drake.systems.interactive_hand import InteractiveHand
from vg_drake.systems.path_proxy import PathProxyConfig
from vg_drake.systems.sensor_faults import SensorFault
from vg_drake.tasks.buzzwire.route import buzzwire_route
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.zones import BuzzWirePolicy, Zone

CONTROL_PERIOD_S = 0.001
RECORD_PERIOD_S = 0.01
COMMANDED_MOTION_LOG = "commanded_motion"
HAND_WRENCH_LOG, TOOL_VELOCITY_LOG = "hand_port_wrench", "hand_port_velocity"


@dataclass
class BuzzWireSetup:
    """What the diagram was built from: the wire path, the policy, the operator's route, the start."""

    scenario: BuzzWireScenario
    path: RbfPath
    policy: BuzzWirePolicy
    route: Route
    q0: np.ndarray
    p_start: np.ndarray

    def control_task(self) -> ControlTask:
        """What the controller needs of this setup."""
        operator = self.scenario.operator
        return ControlTask(
            arm=self.scenario.arm,
            path=self.path,
            policy=self.policy,
            q0=self.q0,
            X_WT0=RigidTransform(self.policy.R_0, self.p_start),
            admittance=self.scenario.admittance,
            hand=HandImpedance(mass=0.0, damping=operator.hand_damping, stiffness=operator.hand_stiffness),
        )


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


def buzzwire_setup(scenario: BuzzWireScenario) -> BuzzWireSetup:
    """The wire, the policy, the operator's route and the start configuration of a scenario."""
    scenario.validate()
    path = scenario.wire.make_path()
    q_opt = tool_pose_configuration(scenario.arm, path.point(path.length / 2).X_WP)
    policy = BuzzWirePolicy(scenario, path, q_opt)
    # The operator starts above p_A (on the arm's side of the wire plane) and nearer the arm's base.
    up, towards_base = scenario.operator.start_offset_m
    robot_side = -policy.wall.R_WR_translation.matrix()[:, 2]
    base = -np.array([policy.p_A[0], policy.p_A[1], 0.0]) / np.linalg.norm(policy.p_A[:2])
    p_start = policy.p_A + up * robot_side + towards_base * base
    q0 = tool_pose_configuration(scenario.arm, RigidTransform(policy.R_0, p_start), q_nominal=q_opt)
    return BuzzWireSetup(scenario, path, policy, buzzwire_route(path, p_start, policy.p_A), q0, p_start)


def make_buzzwire(
    scenario: BuzzWireScenario,
    meshcat=None,
    interactive: bool = False,
    sensor_faults: list[SensorFault] | None = None,
    controller_config: ControllerConfig | None = None,
    command_delay_s: float = 0.0,
) -> tuple[Diagram, BuzzWireSetup, BuzzWireRecorder]:
    """The Buzz-Wire Diagram, what it was built from, and its recorder: the controller
    (:func:`vg_drake.diagrams.controller.make_controller`, subsystem "controller", with ``controller_config``:
    by default at CONTROL_PERIOD_S) wired to the simulated station ("station") and operator ("operator"). With
    ``meshcat`` the scene is drawn there (see :mod:`vg_drake.diagrams.visualization`); with ``interactive`` a
    person's :class:`InteractiveHand` (Meshcat sliders) replaces the simulated operator; with
    ``sensor_faults`` a :class:`SensorFaults` system (named "sensor_faults") sits between the F/T sensor and
    the controller, whose virtual robot's watchdog reads its sequence number. ``command_delay_s`` delays the
    desired state on its way to the station (in the station's steps: a model of a link's delay). With a
    ``controller_config`` of ``ft_compensation="gravity"`` the station's sensor reads raw, as a cell's
    does."""
    if interactive and meshcat is None:
        raise ValueError("interactive=True needs a meshcat to put the hand's sliders in")
    setup = buzzwire_setup(scenario)
    builder = DiagramBuilder()
    controller_config = (
        controller_config if controller_config is not None else ControllerConfig(CONTROL_PERIOD_S)
    )
    station_config = StationConfig(arm=scenario.arm, q0=list(setup.q0))
    if controller_config.ft_compensation == "gravity":  # the controller removes the load: a raw sensor
        station_config.ft_compensation = "none"
    station = builder.AddNamedSystem("station", make_arm_station(station_config))
    task = setup.control_task()
    controller = builder.AddNamedSystem("controller", make_controller(task, controller_config))
    _, proxy_config = controller_systems(task, controller_config)
    period = controller_config.control_period_s
    if interactive:
        human = builder.AddNamedSystem("operator", InteractiveHand(meshcat, setup.p_start))
        progress = builder.AddNamedSystem("no_progress", ConstantVectorSource([0.0])).get_output_port()
    else:
        human = builder.AddNamedSystem(
            "operator", HumanOperator(setup.route, scenario.operator, duration_s=scenario.duration_s)
        )
        progress = human.GetOutputPort("progress")

    connect_operator(builder, station, human)
    connect_station(builder, station, controller, sensor_faults, period, command_delay_s)

    recorder = builder.AddNamedSystem("recorder", BuzzWireRecorder(setup, proxy_config))
    for name in ("J_pinv", "zone", "desired_state", "s_dot_max", "s_dot", "switch_energy", "blend_weight"):
        builder.Connect(controller.GetOutputPort(name), recorder.GetInputPort(name))
    builder.Connect(station.GetOutputPort("X_WT"), recorder.GetInputPort("X_WT"))
    builder.Connect(station.GetOutputPort("V_WT"), recorder.GetInputPort("V_WT"))
    builder.Connect(human.GetOutputPort("applied_wrench"), recorder.GetInputPort("applied_wrench"))
    builder.Connect(progress, recorder.GetInputPort("progress"))
    # The commanded motion [q_v; v_v] at the control rate, for the zone-switch metric: a C++ logger of a state
    # output port, so no Python call a step (run_buzzwire turns it into V_WV after the run).
    # The hand port's power, F . V, at the control rate (its energy is summed after the run: the loggers
    # sample the wrench the plant applies and the velocity it applies it at, before the plant's step; an
    # observer system updating after the step would recompute the operator's wrench once more per tick).
    # V_WT as the slice of the station's tool_motion that Drake's C++ Demultiplexer picks.
    tool_parts = builder.AddNamedSystem("tool_motion_parts", Demultiplexer([12, 6]))
    builder.Connect(station.GetOutputPort("tool_motion"), tool_parts.get_input_port())
    for port, name in (
        (controller.GetOutputPort("desired_state"), COMMANDED_MOTION_LOG),
        (human.GetOutputPort("applied_wrench"), HAND_WRENCH_LOG),
        (tool_parts.get_output_port(1), TOOL_VELOCITY_LOG),
    ):
        LogVectorOutput(port, builder, period if name == COMMANDED_MOTION_LOG else CONTROL_PERIOD_S).set_name(
            name
        )

    if meshcat is not None:
        from vg_drake.tasks.buzzwire.visuals import add_buzzwire_visuals

        add_buzzwire_visuals(builder, station, human, setup, meshcat)
    diagram = builder.Build()
    diagram.set_name("buzzwire")
    return diagram, setup, recorder


def controller_part(diagram: Diagram, name: str):
    """The system ``name`` ("virtual_robot", "guide_selector", "path_proxy", "watchdog") of the controller
    inside a Buzz-Wire diagram."""
    return diagram.GetSubsystemByName("controller").GetSubsystemByName(name)


# A zone switch's effect on the commanded motion is looked for from one recorder sample before the recorded
# switch until this long after its blend has ended [s].
SWITCH_SETTLING_S = 0.1
# The ring's entry onto the wire: for this long after the zone turns C [s], the on-wire guide is still
# fading in (at most 0.15 s) and pulling the approach's error onto the wire; the path error there is
# reported as the entry error, apart from the tracking error over the rest of the visit.
ENTRY_TRANSIENT_S = 0.5
# The start: the hand's initial force steps in over the first steps; the commanded acceleration in this
# first span [s] is reported apart from the run's.
START_TRANSIENT_S = 0.1


def commanded_accelerations(record: dict) -> tuple[np.ndarray, np.ndarray]:
    """The times and norms of the commanded tool's linear acceleration [m/s^2]: the 1 kHz differences of
    the virtual robot's V_WV, the motion the arm is told to make."""
    t, V = record["commanded_t"], record["commanded_V_WV"]
    if len(t) < 2:
        return np.zeros(0), np.zeros(0)
    return t[1:], np.linalg.norm(np.diff(V[:, 3:], axis=0), axis=1) / np.diff(t)


def switch_windows(record: dict) -> list[tuple[float, float]]:
    """Per zone switch, the time span [s] from one record period before it to SWITCH_SETTLING_S after its
    blend ended (the blend weight back at 1; the blend may be slowed by its energy budget)."""
    t, zone, weight = record["t"], record["zone"], record["blend_weight"]
    windows = []
    for k in np.flatnonzero(zone[1:] != zone[:-1]) + 1:
        done = np.flatnonzero(weight[k:] >= 1.0)
        end = t[k + done[0]] if done.size else t[-1]
        windows.append((t[k] - RECORD_PERIOD_S, end + SWITCH_SETTLING_S))
    return windows


def switch_accelerations(record: dict) -> list[float]:
    """The largest commanded linear acceleration [m/s^2] in each zone switch's window."""
    t_a, a = commanded_accelerations(record)
    peaks = []
    for start, end in switch_windows(record):
        window = (t_a >= start) & (t_a <= end)
        peaks.append(float(a[window].max()) if window.any() else 0.0)
    return peaks


def switch_energies(record: dict) -> list[float]:
    """The energy [J] each zone switch put into the guide springs (GuideSelector's account)."""
    t, energy = record["t"], record["switch_energy"]
    return [
        float(np.interp(end, t, energy) - np.interp(start, t, energy))
        for start, end in switch_windows(record)
    ]


def entry_windows(record: dict) -> np.ndarray:
    """Per record sample, whether it lies within ENTRY_TRANSIENT_S after the ring last came onto the wire
    (the zone turned C): the entry transient, reported apart from the tracking on the wire."""
    t, on_wire = record["t"], record["zone"] == int(Zone.C)
    entries = t[np.flatnonzero(on_wire & ~np.concatenate([[False], on_wire[:-1]]))]
    if not entries.size:
        return np.zeros(len(t), dtype=bool)
    last_entry = entries[np.clip(np.searchsorted(entries, t, side="right") - 1, 0, None)]
    return on_wire & (t >= last_entry) & (t - last_entry < ENTRY_TRANSIENT_S - 1e-9)


def buzzwire_metrics(record: dict, setup: BuzzWireSetup, sim_time_s: float, wall_time_s: float) -> dict:
    """The metrics of a recorded run (the README's metrics table), and the commanded tool acceleration over
    the run and around the zone switches."""
    t, zone, distance = record["t"], record["zone"], record["distance"]
    dt = RECORD_PERIOD_S
    on_wire = zone == int(Zone.C)
    entering = entry_windows(record)
    tracking = on_wire & ~entering
    clearance = setup.scenario.wire.clearance_m()
    touching = on_wire & (distance > clearance)
    contacts = int(np.sum(touching[1:] & ~touching[:-1]) + (touching[0] if len(touching) else 0))
    finished = task_done(record["progress"], zone, setup)
    completed = bool(np.any(finished))
    sequence = [Zone(int(zone[0])).name] if len(zone) else []
    for z in zone[1:]:
        if Zone(int(z)).name != sequence[-1]:
            sequence.append(Zone(int(z)).name)
    force_norm = np.linalg.norm(record["force"], axis=1) if len(t) else np.zeros(0)
    t_a, accelerations = commanded_accelerations(record)
    starting = t_a < START_TRANSIENT_S
    switches = switch_accelerations(record)
    speed_ratio = np.abs(record["path_rate"][on_wire]) / record["local_path_speed_bound"][on_wire]

    def largest(values) -> float | None:
        return float(np.max(values)) if len(values) else None

    return {
        "guides": setup.scenario.guides,
        "seed": setup.scenario.operator.seed,
        "completed": completed,
        "completion_time_s": float(t[np.argmax(finished)]) if completed else None,
        "contacts": contacts,
        "max_path_error_m": largest(distance[tracking]),
        "rms_path_error_m": float(np.sqrt(np.mean(distance[tracking] ** 2))) if tracking.any() else None,
        "entry_path_error_m": largest(distance[entering]),
        "operator_effort_Ns": float(np.sum(force_norm) * dt),
        "operator_work_J": float(record["port_energy"][-1]) if len(t) else 0.0,
        "min_port_energy_J": float(np.min(record["port_energy"])) if len(t) else 0.0,
        "switch_energy_J": float(record["switch_energy"][-1]) if len(t) else 0.0,
        "max_switch_energy_J": max(switch_energies(record), default=0.0),
        "max_path_speed_mps": largest(np.abs(record["path_speed"][on_wire])),
        "max_path_speed_ratio": largest(speed_ratio),
        "path_speed_bound_mps": setup.scenario.admittance.path_speed_max_m_per_s,
        "max_joint_speed_rad_s": float(np.max(np.abs(record["joint_speed"]))) if len(t) else 0.0,
        "zone_sequence": sequence,
        "start_commanded_acceleration_mps2": largest(accelerations[starting]) or 0.0,
        "max_commanded_acceleration_mps2": largest(accelerations[~starting]) or 0.0,
        "max_switch_acceleration_mps2": max(switches) if switches else 0.0,
        "sim_time_s": sim_time_s,
        "wall_time_s": wall_time_s,
        "realtime_factor": sim_time_s / wall_time_s if wall_time_s > 0 else None,
    }


def task_done(progress: np.ndarray, zone: np.ndarray, setup: BuzzWireSetup) -> np.ndarray:
    """Per sample, whether the task is done: the operator's route is complete and the ring is back in
    zone A."""
    return (np.asarray(progress) >= setup.route.length - 1e-3) & (np.asarray(zone) == int(Zone.A))


# How often run_buzzwire hands back control (progress, completion check, Ctrl-C) [s of simulated time].
CHUNK_S = 0.1


def run_buzzwire(
    scenario: BuzzWireScenario,
    meshcat=None,
    progress=None,
    interactive: bool = False,
    *,
    until_complete: bool = False,
    realtime_rate: float | None = None,
    sensor_faults: list[SensorFault] | None = None,
    controller_config: ControllerConfig | None = None,
    command_delay_s: float = 0.0,
) -> tuple[dict, dict, BuzzWireSetup]:
    """Simulates a scenario; returns its metrics, the recorded signals and the setup. ``progress(t)`` is
    called every simulated second. ``interactive`` runs with a person's hand, at real-time pace at most.
    ``until_complete`` ends the run within CHUNK_S (0.1 s) after the first record sample where the task is
    done (else it runs for ``scenario.duration_s``). ``realtime_rate`` paces the simulation (1.0: real
    time; default: as fast as it goes, or 1.0 when interactive). ``controller_config`` and
    ``command_delay_s``: see :func:`make_buzzwire`."""
    if realtime_rate is not None and not (np.isfinite(realtime_rate) and realtime_rate > 0):
        raise ValueError(f"realtime_rate must be positive, got {realtime_rate!r}")
    diagram, setup, recorder = make_buzzwire(
        scenario, meshcat, interactive, sensor_faults, controller_config, command_delay_s
    )
    simulator = Simulator(diagram)
    if command_delay_s > 0:  # the delay line starts full of the start posture at rest, as the arm is
        delay = diagram.GetSubsystemByName("command_delay")
        state = delay.GetMyMutableContextFromRoot(simulator.get_mutable_context()).get_mutable_discrete_state(
            0
        )
        at_rest = np.concatenate([setup.q0, np.zeros(len(setup.q0))])
        state.SetFromVector(np.tile(at_rest, state.size() // len(at_rest)))
    if realtime_rate is None and interactive:
        realtime_rate = 1.0
    if realtime_rate is not None:
        simulator.set_target_realtime_rate(realtime_rate)
    simulator.Initialize()
    load_compiled_kernels(diagram, simulator.get_context())
    if meshcat is not None:
        meshcat.StartRecording()
    start = time.perf_counter()
    chunks = int(np.ceil(scenario.duration_s / CHUNK_S - 1e-9))
    per_second = round(1.0 / CHUNK_S)
    for k in range(1, chunks + 1):
        simulator.AdvanceTo(min(k * CHUNK_S, scenario.duration_s))
        if progress is not None and (k % per_second == 0 or k == chunks):
            progress(simulator.get_context().get_time())
        samples = recorder.record
        if until_complete and samples.zone and task_done(samples.progress[-1], samples.zone[-1], setup):
            break
    wall = time.perf_counter() - start
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    record = recorder.record.arrays()
    logs = {
        name: diagram.GetSubsystemByName(name).FindLog(simulator.get_context())
        for name in (COMMANDED_MOTION_LOG, HAND_WRENCH_LOG, TOOL_VELOCITY_LOG)
    }
    log = logs[COMMANDED_MOTION_LOG]
    record["commanded_t"] = log.sample_times().copy()
    record["commanded_V_WV"] = controller_part(diagram, "virtual_robot").tool_velocities(log.data().T)
    energy = port_energy(logs[HAND_WRENCH_LOG].data().T, logs[TOOL_VELOCITY_LOG].data().T, CONTROL_PERIOD_S)
    # At a record time t the energy holds the samples before t (as an observer's state at t would); the
    # half period keeps a sample at t itself out whatever its rounding.
    samples_before = np.searchsorted(
        logs[HAND_WRENCH_LOG].sample_times(), record["t"] - 0.5 * CONTROL_PERIOD_S
    )
    record["port_energy"] = energy[samples_before]
    sim_time = simulator.get_context().get_time()
    metrics = buzzwire_metrics(record, setup, sim_time, wall)
    metrics["fault_episodes"] = controller_part(diagram, "virtual_robot").fault_episodes
    return metrics, record, setup
