"""The Buzz-Wire experiment (paper Sec. 4) as one Diagram: the simulated operator pushes the ring tool of
the stiff arm, the F/T sensor measures it, the guide selector picks the zone's guide, the path proxy runs
along the wire, and the admittance virtual robot drives the arm (the paper's Fig. 1).

:func:`make_buzzwire` builds it (named "buzzwire") with its recorder (:mod:`.recorder`) from a setup
(:mod:`.setup`); :func:`run_buzzwire` simulates it and returns the metrics (:mod:`.metrics`, the README's
metrics table) and the recorded signals.
"""

import time

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    LogVectorOutput,
)

from vg_drake.diagrams.controller import ControllerConfig, controller_systems, make_controller
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.diagrams.visualization import draw_frame
from vg_drake.diagrams.warm import load_compiled_kernels
from vg_drake.diagrams.wiring import connect_operator, connect_station
from vg_drake.guides.energy import port_energy
from vg_drake.systems.human import HumanOperator
from vg_drake.systems.interactive_hand import InteractiveHand, TeleopHand
from vg_drake.systems.sensor_faults import SensorFault
from vg_drake.tasks.buzzwire.metrics import RingProgress, buzzwire_metrics, task_done
from vg_drake.tasks.buzzwire.recorder import BuzzWireRecorder
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.setup import BuzzWireSetup, buzzwire_setup

# The hand port's loggers sample at the station's step (the plant's 1 ms) [s].
PORT_LOG_PERIOD_S = StationConfig.time_step
COMMANDED_MOTION_LOG = "commanded_motion"
HAND_WRENCH_LOG, TOOL_VELOCITY_LOG = "hand_port_wrench", "hand_port_velocity"
PERSON_HANDS = ("gamepad", "sliders")  # a person's hand: a gamepad or the keyboard, or Meshcat's sliders


def make_buzzwire(
    scenario: BuzzWireScenario,
    meshcat=None,
    interactive: bool = False,
    sensor_faults: list[SensorFault] | None = None,
    controller_config: ControllerConfig | None = None,
    command_delay_s: float = 0.0,
    hand: str = "gamepad",
) -> tuple[Diagram, BuzzWireSetup, BuzzWireRecorder]:
    """The Buzz-Wire Diagram, what it was built from, and its recorder: the controller
    (:func:`vg_drake.diagrams.controller.make_controller`, subsystem "controller", with ``controller_config``:
    by default at the scenario's ``control_period_s``) wired to the simulated station ("station") and operator
    ("operator"). With ``meshcat`` the scene is drawn there (see :mod:`vg_drake.diagrams.visualization`); with
    ``interactive`` a person's hand replaces the simulated operator: ``hand`` "gamepad" (a gamepad or the
    keyboard, :class:`TeleopHand`, pushing in the wire's frame F) or "sliders" (:class:`InteractiveHand`);
    with ``sensor_faults`` a :class:`SensorFaults` system (named "sensor_faults") sits between the F/T sensor
    and the controller, whose virtual robot's watchdog reads its sequence number. ``command_delay_s`` delays
    the desired state on its way to the station (in the station's steps: a model of a link's delay). With a
    ``controller_config`` of ``ft_compensation="gravity"`` the station's sensor reads raw, as a cell's
    does."""
    if interactive and meshcat is None:
        raise ValueError("interactive=True needs a meshcat to put the person's controls in")
    if hand not in PERSON_HANDS:
        raise ValueError(f"hand must be one of {PERSON_HANDS}, got {hand!r}")
    setup = buzzwire_setup(scenario)
    builder = DiagramBuilder()
    controller_config = controller_config if controller_config is not None else scenario.controller_config()
    station_config = StationConfig(arm=scenario.arm, q0=list(setup.q0))
    if controller_config.ft_compensation == "gravity":  # the controller removes the load: a raw sensor
        station_config.ft_compensation = "none"
    station = builder.AddNamedSystem("station", make_arm_station(station_config))
    task = setup.control_task()
    controller = builder.AddNamedSystem("controller", make_controller(task, controller_config))
    _, proxy_config = controller_systems(task, controller_config)
    period = controller_config.control_period_s
    if interactive:
        human = builder.AddNamedSystem("operator", _person_hand(meshcat, setup, hand))
        progress = builder.AddNamedSystem("no_progress", ConstantVectorSource([0.0])).get_output_port()
    else:
        human = builder.AddNamedSystem(
            "operator", HumanOperator(setup.route, scenario.operator, duration_s=scenario.duration_s)
        )
        progress = human.GetOutputPort("progress")

    connect_operator(builder, station, human)
    connect_station(builder, station, controller, period, sensor_faults, command_delay_s)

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
        LogVectorOutput(
            port, builder, period if name == COMMANDED_MOTION_LOG else PORT_LOG_PERIOD_S
        ).set_name(name)

    if meshcat is not None:
        from vg_drake.tasks.buzzwire.visuals import add_buzzwire_visuals

        add_buzzwire_visuals(builder, station, human, setup, meshcat)
    diagram = builder.Build()
    diagram.set_name("buzzwire")
    return diagram, setup, recorder


def _person_hand(meshcat, setup: BuzzWireSetup, hand: str):
    """The person's hand of ``hand`` (PERSON_HANDS); the teleop hand pushes along the wire frame F, which
    is drawn at the ring's start (x red, y green, z blue)."""
    if hand == "sliders":
        return InteractiveHand(meshcat, setup.p_start)
    X_WF = setup.scenario.wire.X_WF()
    draw_frame(meshcat, "buzzwire/push_axes", RigidTransform(X_WF.rotation(), setup.p_start), 0.04)
    return TeleopHand(meshcat, X_WF.rotation().matrix())


def controller_part(diagram: Diagram, name: str):
    """The system ``name`` ("virtual_robot", "guide_selector", "path_proxy") of the controller
    inside a Buzz-Wire diagram."""
    return diagram.GetSubsystemByName("controller").GetSubsystemByName(name)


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
    hand: str = "gamepad",
    on_chunk=None,
) -> tuple[dict, dict, BuzzWireSetup]:
    """Simulates a scenario; returns its metrics, the recorded signals and the setup. ``progress(t)`` is
    called every simulated second. ``interactive`` runs with a person's ``hand`` (see :func:`make_buzzwire`),
    at real-time pace at most; its run is complete when the ring went along the whole wire and is back in zone
    A (:func:`~vg_drake.tasks.buzzwire.metrics.ring_done`). ``until_complete`` ends the run within CHUNK_S
    (0.1 s) after the first record sample where the task is done (else it runs for ``scenario.duration_s``).
    ``on_chunk(t, record, ring)``, called after every chunk with the live
    :class:`~vg_drake.tasks.buzzwire.recorder.Record` and, for a person's run, its
    :class:`~vg_drake.tasks.buzzwire.metrics.RingProgress` (else None), ends the run by returning True (a
    person's Finish). ``realtime_rate`` paces the simulation (1.0: real time; default: as fast as it goes, or
    1.0 when interactive). ``controller_config`` and ``command_delay_s``: see :func:`make_buzzwire`."""
    if realtime_rate is not None and not (np.isfinite(realtime_rate) and realtime_rate > 0):
        raise ValueError(f"realtime_rate must be positive, got {realtime_rate!r}")
    diagram, setup, recorder = make_buzzwire(
        scenario, meshcat, interactive, sensor_faults, controller_config, command_delay_s, hand
    )
    simulator = _simulator(
        diagram, setup, command_delay_s, 1.0 if realtime_rate is None and interactive else realtime_rate
    )
    if meshcat is not None:
        meshcat.StartRecording()
    start = time.perf_counter()
    chunks = int(np.ceil(scenario.duration_s / CHUNK_S - 1e-9))
    per_second = round(1.0 / CHUNK_S)
    ring = RingProgress(setup) if interactive else None
    for k in range(1, chunks + 1):
        simulator.AdvanceTo(min(k * CHUNK_S, scenario.duration_s))
        if progress is not None and (k % per_second == 0 or k == chunks):
            progress(simulator.get_context().get_time())
        samples = recorder.record
        if ring is not None:
            ring.update(samples)
        if until_complete and samples.zone and _done_now(samples, setup, ring):
            break
        if on_chunk is not None and on_chunk(simulator.get_context().get_time(), samples, ring):
            break
    wall = time.perf_counter() - start
    if meshcat is not None:
        meshcat.StopRecording()
        meshcat.PublishRecording()
    record = _full_record(diagram, simulator, recorder)
    metrics = buzzwire_metrics(record, setup, simulator.get_context().get_time(), wall, by_ring=interactive)
    metrics["fault_episodes"] = controller_part(diagram, "virtual_robot").fault_episodes
    return metrics, record, setup


def _done_now(samples, setup: BuzzWireSetup, ring: RingProgress | None) -> bool:
    """Whether the task is done at the record's last sample (a person's run, with ``ring``: by the ring's
    own path, kept up to date by the caller)."""
    if ring is not None:
        return ring.done
    return bool(task_done(samples.progress[-1], samples.zone[-1], setup))


def _simulator(diagram: Diagram, setup: BuzzWireSetup, command_delay_s: float, realtime_rate) -> Simulator:
    """The run's Simulator, initialized (the command delay line full of the start posture at rest, as the
    arm is), paced at ``realtime_rate`` if given, its kernels loaded."""
    simulator = Simulator(diagram)
    if command_delay_s > 0:
        delay = diagram.GetSubsystemByName("command_delay")
        context = delay.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        state = context.get_mutable_discrete_state(0)
        at_rest = np.concatenate([setup.q0, np.zeros(len(setup.q0))])
        state.SetFromVector(np.tile(at_rest, state.size() // len(at_rest)))
    if realtime_rate is not None:
        simulator.set_target_realtime_rate(realtime_rate)
    simulator.Initialize()
    load_compiled_kernels(diagram, simulator.get_context())
    simulator.ResetStatistics()  # real-time pacing counts from here, not from before the kernels loaded
    return simulator


def _full_record(diagram: Diagram, simulator: Simulator, recorder: BuzzWireRecorder) -> dict:
    """The recorder's signals with the C++ loggers' (the commanded V_WV, the hand port's energy)."""
    record = recorder.record.arrays()
    logs = {
        name: diagram.GetSubsystemByName(name).FindLog(simulator.get_context())
        for name in (COMMANDED_MOTION_LOG, HAND_WRENCH_LOG, TOOL_VELOCITY_LOG)
    }
    log = logs[COMMANDED_MOTION_LOG]
    record["commanded_t"] = log.sample_times().copy()
    record["commanded_V_WV"] = controller_part(diagram, "virtual_robot").tool_velocities(log.data().T)
    energy = port_energy(logs[HAND_WRENCH_LOG].data().T, logs[TOOL_VELOCITY_LOG].data().T, PORT_LOG_PERIOD_S)
    # At a record time t the energy holds the samples before t (as an observer's state at t would); the
    # half period keeps a sample at t itself out whatever its rounding.
    samples_before = np.searchsorted(
        logs[HAND_WRENCH_LOG].sample_times(), record["t"] - 0.5 * PORT_LOG_PERIOD_S
    )
    record["port_energy"] = energy[samples_before]
    return record
