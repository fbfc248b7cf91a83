"""The controller on a cell over LCM (issue #18): the controller diagram is the simulation's; the simulated
cell behind drake-iiwa-driver's protocol; in-process over memq:// and as two processes over loopback
udpm://; the watchdogs (a status that stops, an arm that does not follow), the start-posture check, the
tool-load compensation of a raw reading, and the coupled-loop check that decides the gains at 5 ms."""

import json
import os
import re
import socket
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from drake import lcmt_iiwa_command
from pydrake.lcm import DrakeLcm
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource
from scipy.integrate import solve_ivp

from vg_drake.analysis.coupled import (
    CoupledAxis,
    HandImpedance,
    UnstableLoopError,
    sampled_loop,
    stability_margin,
)
from vg_drake.diagrams.controller import ControllerConfig, make_controller, operator_hand
from vg_drake.diagrams.lcm_cell import (
    ArmRestartedError,
    CellController,
    CellRun,
    NoStatusError,
    StartPostureError,
    cell_controller_config,
    check_start_posture,
    run_cell_in_process,
    run_controller,
    status_at_rest,
    wrench_at_rest,
)
from vg_drake.diagrams.station import StationConfig, make_arm_station
from vg_drake.guides.unified_law import (
    ARM_NOT_FOLLOWING,
    ARM_STATUS_STALE,
    LAW_FAULTS,
    LAW_OK,
    WRENCH_STALE,
)
from vg_drake.robot.models import add_arm_with_tool
from vg_drake.scenarios import scenario_yaml
from vg_drake.systems.ft_sensor import ToolLoadCompensation
from vg_drake.tasks.buzzwire.cell import buzzwire_cell
from vg_drake.tasks.buzzwire.diagram import controller_part, make_buzzwire, run_buzzwire
from vg_drake.tasks.buzzwire.scenario import CELL_SCENARIO, load_scenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup

from .conftest import FunctionSource

SEGMENT_S = 6.0  # zones A, B and the first second and a half on the wire
START_TIMEOUT = ("--set", "driver.start_timeout_s=120")  # however slowly the cell starts on a loaded VM


def free_udpm_url() -> str:
    """A loopback multicast URL on a port no other test uses (ttl=0: this host only)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("", 0))
        port = probe.getsockname()[1]
    return f"udpm://239.255.76.67:{port}?ttl=0"


def launch(role: str, url: str, duration: float, json_file, *extra: str) -> subprocess.Popen:
    """`vg-drake ROLE --lcm URL --duration D --quiet --json FILE [extra]` as its own process (stderr kept)."""
    arguments = [sys.executable, "-m", "vg_drake.cli", role, "--lcm", url, "--duration", str(duration)]
    arguments += ["--quiet", "--json", str(json_file), *extra]
    environment = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen(
        arguments, env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )


def exit_figures(process: subprocess.Popen, json_file: Path, timeout_s: float) -> dict:
    """Waits up to ``timeout_s`` for a process from :func:`launch` to end, asserts it exited 0 (its stderr
    the message) and returns the figures it wrote to its ``--json`` file."""
    error = process.communicate(timeout=timeout_s)[1]
    assert process.returncode == 0, error
    return json.loads(json_file.read_text())


# -- pieces ---------------------------------------------------------------------------------------------


def test_tool_load_compensation_of_a_raw_reading_equals_the_sensors_own():
    """At four postures with a hand wrench applied: the raw reading (station "none") minus the tool's weight
    at the measured posture (ToolLoadCompensation) equals the station sensor's own "gravity" compensation
    to 1e-9 N, and differs from the raw reading by the tool's 2.94 N weight."""
    plant = MultibodyPlant(time_step=0.0)
    model = add_arm_with_tool(plant, "iiwa14")
    plant.Finalize()
    hand = np.array([0.1, -0.2, 0.05, 3.0, -2.0, 1.0])
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0]) + rng.uniform(-0.4, 0.4, 7)
        readings = {}
        for compensation in ("none", "gravity"):
            builder = DiagramBuilder()
            station = builder.AddSystem(
                make_arm_station(StationConfig(arm="iiwa14", q0=list(q), ft_compensation=compensation))
            )
            hold = builder.AddSystem(ConstantVectorSource(np.r_[q, np.zeros(7)]))
            push = builder.AddSystem(ConstantVectorSource(hand))
            builder.Connect(hold.get_output_port(), station.GetInputPort("desired_state"))
            builder.Connect(push.get_output_port(), station.GetInputPort("applied_wrench"))
            if compensation == "none":
                compensator = builder.AddSystem(ToolLoadCompensation(plant, model.sensor))
                builder.Connect(
                    station.GetOutputPort("measured_wrench"), compensator.GetInputPort("raw_wrench")
                )
                q_source = builder.AddSystem(ConstantVectorSource(q))
                builder.Connect(q_source.get_output_port(), compensator.GetInputPort("position_measured"))
            diagram = builder.Build()
            context = diagram.CreateDefaultContext()
            readings[compensation] = station.GetOutputPort("measured_wrench").Eval(
                station.GetMyContextFromRoot(context)
            )
            if compensation == "none":
                readings["compensated"] = compensator.GetOutputPort("wrench").Eval(
                    compensator.GetMyContextFromRoot(context)
                )
        np.testing.assert_allclose(readings["compensated"], readings["gravity"], atol=1e-9)
        assert np.linalg.norm(readings["none"][3:] - readings["gravity"][3:]) == pytest.approx(
            0.3 * 9.81, rel=1e-6
        )


WATCHED_Q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])


def watchdog_run(status_time, q_offset, v_measured, duration=0.2, config=None):
    """The virtual robot at 5 ms with its arm watchdog (the LWR's model speed limits), at rest at WATCHED_Q0
    with no wrench, against an arm measured at ``WATCHED_Q0 + q_offset(t)`` with ``v_measured(t)``; returns
    the robot and the watchdog's verdict per tick (what the next tick holds for)."""
    from vg_drake.guides.arm_watchdog import WatchdogConfig
    from vg_drake.guides.command import GuideCommand
    from vg_drake.robot.models import tool_pose
    from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

    builder = DiagramBuilder()
    robot_config = VirtualRobotConfig(time_step=0.005, arm_watchdog=config or WatchdogConfig())
    command = GuideCommand(X_WD=tool_pose("lwr4", WATCHED_Q0))
    robot = builder.AddSystem(AdmittanceVirtualRobot(robot_config, q0=WATCHED_Q0, command=command))
    for port, size, function in (
        ("status_time", 1, lambda t: [status_time(t)]),
        ("position_measured", 7, lambda t: WATCHED_Q0 + q_offset(t)),
        ("velocity_estimated", 7, v_measured),
        ("measured_wrench", 6, lambda t: np.zeros(6)),
    ):
        source = builder.AddSystem(FunctionSource(size, function))
        builder.Connect(source.get_output_port(), robot.GetInputPort(port))
    simulator = Simulator(builder.Build())
    context = robot.GetMyContextFromRoot(simulator.get_context())
    codes = []
    for k in range(1, round(duration / 0.005) + 1):
        simulator.AdvanceTo(k * 0.005)
        codes.append((k * 0.005, robot.arm_hold_code(context)))
    return robot, codes


def test_the_watchdog_holds_on_a_status_that_stands_still_and_on_none():
    """A status whose time stops at 0.1 s: no hold before 0.1 + max_status_age_s (50 ms), ARM_STATUS_STALE
    after (within one tick of it); before the first status (NaN) it holds too; the hold is logged once with
    its start, and the robot holds for each verdict one tick after it (its fault episodes)."""
    zero = lambda t: np.zeros(7)  # noqa: E731
    robot, codes = watchdog_run(lambda t: min(t, 0.1) if t >= 0.02 else np.nan, zero, zero)
    first = [t for t, code in codes if code == ARM_STATUS_STALE]
    assert first[0] == pytest.approx(0.005, abs=1e-9)  # no status yet
    resumed = [t for t, code in codes if t >= 0.03 and code == LAW_OK]
    assert resumed and resumed[0] <= 0.035 + 1e-9
    stale_again = [t for t, code in codes if t > 0.1 and code == ARM_STATUS_STALE]
    assert 0.15 <= stale_again[0] <= 0.16 + 1e-9
    assert robot.arm_holds[-1][2] == LAW_FAULTS[ARM_STATUS_STALE] and robot.arm_holds[-1][1] is None
    # The verdict read at t (the update at t - h found it) is held for by the update at t.
    episodes = [(start, cause) for start, _, cause in robot.faults]
    assert episodes[0] == (pytest.approx(first[0]), LAW_FAULTS[ARM_STATUS_STALE])
    assert episodes[-1] == (pytest.approx(stale_again[0]), LAW_FAULTS[ARM_STATUS_STALE])


def test_the_watchdog_holds_on_an_arm_that_does_not_follow():
    """A measured position 0.25 rad from the command (above max_tracking_error_rad, 0.2), and a measured
    speed of 1.3 times the joint's speed limit (above 1.25 times it): ARM_NOT_FOLLOWING; within both (0.15
    rad, 1.2 times the limit): no hold."""
    plant = MultibodyPlant(time_step=0.0)
    add_arm_with_tool(plant, "lwr4")
    plant.Finalize()
    limit = plant.GetVelocityUpperLimits()[1]
    fresh = lambda t: t  # noqa: E731
    zero = lambda t: np.zeros(7)  # noqa: E731
    for q, v, expected in (
        (lambda t: np.r_[0.25, np.zeros(6)], zero, ARM_NOT_FOLLOWING),
        (zero, lambda t: np.r_[0.0, 1.3 * limit, np.zeros(5)], ARM_NOT_FOLLOWING),
        (lambda t: np.r_[0.15, np.zeros(6)], lambda t: np.r_[0.0, 1.2 * limit, np.zeros(5)], LAW_OK),
    ):
        _, codes = watchdog_run(fresh, q, v, duration=0.05)
        assert {code for _, code in codes[1:]} == {expected}


def test_the_arm_watchdog_is_refused_in_continuous_time():
    from vg_drake.guides.arm_watchdog import WatchdogConfig
    from vg_drake.systems.virtual_robot import VirtualRobotConfig

    with pytest.raises(ValueError, match="arm_watchdog needs a discrete robot"):
        VirtualRobotConfig(time_step=0.0, arm_watchdog=WatchdogConfig()).validate()
    with pytest.raises(ValueError, match="max_status_age_s"):
        VirtualRobotConfig(arm_watchdog=WatchdogConfig(max_status_age_s=-1.0)).validate()


def test_a_far_posture_is_refused_naming_the_joints():
    """check_start_posture names every joint beyond the tolerance, with both positions."""
    start = np.zeros(7)
    check_start_posture(start + 0.09, start, 0.1)
    with pytest.raises(
        StartPostureError, match=r"joint 2: \+0\.300 rad, start \+0\.000 rad, joint 7: -0\.200"
    ):
        check_start_posture(np.r_[0.0, 0.3, 0.0, 0.0, 0.0, 0.0, -0.2], start, 0.1)


def _publish_status(url: str, q, stop: threading.Event) -> None:
    lcm = DrakeLcm(url)
    message = status_at_rest(q)
    while not stop.is_set():
        message.utime += 5000
        lcm.Publish("IIWA_STATUS", message.encode())
        time.sleep(0.005)


def test_the_controller_refuses_a_cell_far_from_the_start_and_a_silent_one():
    """Over loopback udpm: a status 0.3 rad off the start on joint 4 is refused before anything is commanded;
    with nobody publishing, the controller gives up after start_timeout_s with a message naming the
    channel and the URL."""
    scenario = load_scenario(CELL_SCENARIO)
    scenario.driver.lcm_url = free_udpm_url()
    scenario.driver.start_timeout_s = 1.0
    q = buzzwire_setup(scenario).q0 + np.r_[0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0]
    stop = threading.Event()
    commands = []
    listener = DrakeLcm(scenario.driver.lcm_url)
    listener.Subscribe("IIWA_COMMAND", lambda data: commands.append(data))
    publisher = threading.Thread(target=_publish_status, args=(scenario.driver.lcm_url, q, stop))
    publisher.start()
    try:
        with pytest.raises(StartPostureError, match="joint 4: "):
            run_controller(buzzwire_cell(scenario), duration_s=1.0)
    finally:
        stop.set()
        publisher.join()
    listener.HandleSubscriptions(50)
    assert commands == []
    start = time.monotonic()
    with pytest.raises(NoStatusError, match=r"no IIWA_STATUS status on udpm://.* within 1\.0 s"):
        run_controller(buzzwire_cell(scenario), duration_s=1.0)
    assert 0.9 < time.monotonic() - start < 5.0


def test_the_controller_waits_for_the_first_ft_reading_as_for_the_first_status():
    """A cell that sends statuses at the start posture but no F/T reading (Drake's own iiwa driver parts,
    no FT_SENSOR): the controller commands nothing and gives up after start_timeout_s, naming the F/T
    channel and the URL (it used to start and read an all-zero reading less the tool's weight as a push)."""
    scenario = load_scenario(CELL_SCENARIO)
    scenario.driver.lcm_url = free_udpm_url()
    scenario.driver.start_timeout_s = 1.0
    stop = threading.Event()
    commands = []
    listener = DrakeLcm(scenario.driver.lcm_url)
    listener.Subscribe("IIWA_COMMAND", lambda data: commands.append(data))
    q0 = buzzwire_setup(scenario).q0
    publisher = threading.Thread(target=_publish_status, args=(scenario.driver.lcm_url, q0, stop))
    publisher.start()
    start = time.monotonic()
    try:
        with pytest.raises(NoStatusError, match=r"no FT_SENSOR F/T reading on udpm://.* within 1\.0 s"):
            run_controller(buzzwire_cell(scenario), duration_s=1.0)
    finally:
        stop.set()
        publisher.join()
    assert 0.9 < time.monotonic() - start < 5.0
    listener.HandleSubscriptions(50)
    assert commands == []


def test_a_bad_status_is_named_and_held_for(caplog):
    """A status whose joint positions are not finite is ignored with a warning naming the field (the
    watchdog then holds for a stale status: ARM_STATUS_STALE, not "the measured wrench is not finite"), and
    every command stays finite; a status for six joints ends the run naming the message and the counts."""
    cell = buzzwire_cell(load_scenario(CELL_SCENARIO, duration_s=1.0))
    q0 = cell.control.q0
    controller = CellController(cell.control, cell.driver, DrakeLcm("memq://"), q0, cell.control_period_s)
    controller.wrench = wrench_at_rest(cell.control.arm, q0)
    good, bad = status_at_rest(q0), status_at_rest(np.full(7, np.nan))
    for k in range(1, 60):
        status = good if k <= 20 else bad
        status.utime = controller.wrench.timestamp = 5000 * k
        controller.status = status
        assert np.all(np.isfinite(controller.tick()))
    warnings = [record.getMessage() for record in caplog.records if record.levelname == "WARNING"]
    assert sum("IIWA_STATUS joint_position_measured" in w and "not finite" in w for w in warnings) == 1
    (start, _, cause), *_ = controller.holds()
    assert cause == LAW_FAULTS[ARM_STATUS_STALE] and 0.1 < start <= 0.1 + 0.05 + 0.011
    robot = controller.diagram.GetSubsystemByName("virtual_robot")
    assert {cause for _, _, cause in robot.faults} == {LAW_FAULTS[ARM_STATUS_STALE]}  # no "wrench not finite"
    controller.status = status_at_rest(q0[:6])
    with pytest.raises(
        ValueError, match=r"IIWA_STATUS \(lcmt_iiwa_status\) at utime 0 has \{'num_joints': 6"
    ):
        controller.tick()


# -- the gains at the cell's rate ------------------------------------------------------------------------


def test_the_delayed_sampled_loop_matches_a_step_by_step_simulation():
    """The one-tick map with a link delay of 1 and 2 ticks (5 ms, the hand carrying 0.3 kg) against a direct
    simulation: the arm and the hand integrated by solve_ivp (RK45, rtol 1e-10) between ticks under the
    command of tick k - d, the virtual robot's velocity-level step with the exact filter, the sensor's force
    at each tick from the arm's acceleration under the command then held. 40 ticks from a random state
    agree to 1e-7 (relative)."""
    hand = HandImpedance(mass=0.3, damping=15.0, stiffness=300.0)
    for delay in (1, 2):
        axis = CoupledAxis(
            mass=0.2, damping=20.0, stiffness=2000.0, time_step=0.005, command_delay_ticks=delay
        )
        Phi = sampled_loop(axis, hand)
        rng = np.random.default_rng(delay)
        state = rng.normal(size=Phi.shape[0]) * 1e-3
        kp, kd = (2 * np.pi * 40.0) ** 2, 2 * 2 * np.pi * 40.0
        x_v, v_v, F_hat, x, xd = state[:5]
        past = [tuple(state[5 + 2 * j : 7 + 2 * j]) for j in range(delay + 1)]  # ticks k-1 .. k-1-d
        by_map = state.copy()
        for _ in range(40):
            by_map = Phi @ by_map
            held_before = past[delay]
            F = (
                -hand.stiffness * x
                - hand.damping * xd
                - hand.mass * (kp * (held_before[0] - x) + kd * (held_before[1] - xd))
            )
            applied = (x_v, v_v) if delay == 0 else past[delay - 1]
            F_hat_next = F_hat + (-np.expm1(-0.005 * 20.0 / 0.2)) * (F - F_hat)
            v_next = (F_hat - 2000.0 * x_v) / 20.0
            x_v_next = x_v + 0.005 * v_next
            arm = solve_ivp(
                lambda t, z, held=applied, kp=kp, kd=kd: [
                    z[1],
                    kp * (held[0] - z[0]) + kd * (held[1] - z[1]),
                ],
                (0.0, 0.005),
                [x, xd],
                rtol=1e-10,
                atol=1e-14,
            )
            past = [(x_v, v_v), *past[:-1]]
            x, xd = arm.y[:, -1]
            x_v, v_v, F_hat = x_v_next, v_next, F_hat_next
        direct = np.r_[x_v, v_v, F_hat, x, xd, np.ravel(past)]
        np.testing.assert_allclose(by_map, direct, rtol=1e-7, atol=1e-12 * np.abs(direct).max())


def test_the_paper_gains_are_refused_at_5_ms_and_the_cell_gains_pass():
    """The default scenario's gains (filter 400 1/s) on the cell path at 5 ms: refused, naming the guide, the
    gains, the period and the smallest stable damping, which is stable while 5 % below it is not; 1 ms
    in-process (the tool's inertia removed) passes; cell.yaml (100 1/s) passes at 5 ms and at 1 ms."""
    scenario = load_scenario(arm="iiwa14")
    setup = buzzwire_setup(scenario)
    config = cell_controller_config(scenario.driver, 0.005, setup.q0)
    with pytest.raises(UnstableLoopError) as refused:
        make_controller(setup.control_task(), config)
    message = str(refused.value)
    # The first zone refused with the seed's person at full co-contraction (the stiffest hand it becomes):
    # for seed 0 (375 N/m, 24.9 N s/m) the free zone A; with the relaxed 300 N/m hand it was 'far'.
    found = re.search(r"guide '(\w+)' \(K = ([\d.]+) N/m, D = ([\d.]+) N s/m, M = ([\d.]+) kg\)", message)
    assert found and found[1] in setup.policy.templates() and "sampled at 0.005 s" in message, message
    stiffness, damping, mass = (float(found[k]) for k in (2, 3, 4))
    smallest = float(message.split("smallest stable damping is ")[1].split(" ")[0])
    hand = replace(operator_hand(scenario.operator), mass=0.3)
    assert f"K_h = {hand.stiffness:g} N/m" in message
    axis = CoupledAxis(stiffness=stiffness, time_step=0.005, command_delay_ticks=1)
    for candidate, stable in ((smallest * 1.01, True), (smallest * 0.95, False)):
        margin = stability_margin(replace(axis, damping=candidate, mass=candidate * mass / damping), hand)
        assert (margin < 0) == stable
    make_controller(setup.control_task(), ControllerConfig(control_period_s=0.001))
    make_controller(setup.control_task(), replace(config, allow_unstable_gains=True))
    cell = load_scenario(CELL_SCENARIO)
    cell_setup = buzzwire_setup(cell)
    make_controller(
        cell_setup.control_task(), cell_controller_config(cell.driver, cell.control_period_s, cell_setup.q0)
    )
    make_controller(
        cell_setup.control_task(),
        replace(
            cell_controller_config(cell.driver, cell.control_period_s, cell_setup.q0), control_period_s=0.001
        ),
    )


def test_the_controller_command_refuses_unstable_gains_before_it_connects(capsys, tmp_path):
    """`vg-drake controller` on the default scenario at 5 ms (the paper's filter) ends at once with exit 2
    and the refusal's message, before it waits for any status."""
    from vg_drake.cli import main

    start = time.monotonic()
    with pytest.raises(SystemExit) as exited:
        default = tmp_path / "default.yaml"
        default.write_text(scenario_yaml(load_scenario()))
        main(
            [
                "controller",
                "--scenario",
                str(default),
                "--set",
                "arm=iiwa14",
                "--set",
                "control_period_s=0.005",
            ]
        )
    assert exited.value.code == 2
    assert "is unstable sampled at 0.005 s" in capsys.readouterr().err and time.monotonic() - start < 8.0


def test_the_simulation_runs_the_controller_diagram():
    """make_buzzwire wires the one controller factory's Diagram: its blocks sit inside "controller"."""
    diagram, _, _ = make_buzzwire(load_scenario(duration_s=1.0))
    assert diagram.GetSubsystemByName("controller").get_name() == "controller"
    for name in ("virtual_robot", "guide_selector", "path_proxy"):
        assert controller_part(diagram, name).get_name() == name


# -- the link ----------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def memq_cell() -> CellRun:
    return run_cell_in_process(buzzwire_cell(load_scenario(CELL_SCENARIO, duration_s=SEGMENT_S)), SEGMENT_S)


@pytest.fixture(scope="module")
def reference_path() -> tuple[np.ndarray, dict, float]:
    """The in-process simulation of the same controller (5 ms, raw reading) with the link's delay: the
    desired state reaches the station one status period later. Also the time the ring entered zone C."""
    scenario = load_scenario(CELL_SCENARIO, duration_s=SEGMENT_S)
    setup = buzzwire_setup(scenario)
    metrics, record, _ = run_buzzwire(
        scenario,
        controller_config=cell_controller_config(scenario.driver, scenario.control_period_s, setup.q0),
        command_delay_s=scenario.control_period_s,
    )
    on_wire = record["t"][np.flatnonzero(record["zone"] == 2)[0]]
    return record["p_T"], metrics, on_wire


def wire_distances(p_T: np.ndarray) -> np.ndarray:
    """The ring centre's distance from the cell scenario's wire at each sample [m]."""
    path = buzzwire_setup(load_scenario(CELL_SCENARIO)).path
    s, distances = 0.0, []
    for p in p_T:
        projection = path.project(p, s)
        s = projection.s
        distances.append(projection.distance_m)
    return np.array(distances)


@pytest.mark.slow
def test_over_memq_the_cell_does_the_segment_as_the_in_process_simulation(memq_cell, reference_path):
    """6 s over memq:// (zones A, B and onto the wire): no hold, tracking within 3 mrad, the commands within
    the joint speed and acceleration bounds; the ring's path agrees with the in-process simulation with the
    link's one-period delay within 15 mm (largest) and 7 mm (RMS): measured 10 and 4.9 mm. (Not to 1e-6:
    the cell commands positions only, so the station's desired velocity is the command's difference, and
    the human model's zone decisions magnify the rounding of that; the link's delay itself is the
    simulation's.)"""
    figures = memq_cell.figures()
    assert memq_cell.holds == [] and memq_cell.fault_episodes == 0
    assert figures["tracking_error_rad"]["max"] < 3e-3
    assert figures["max_joint_speed_rad_s"] <= 1.0 + 1e-9
    assert figures["max_joint_acceleration_rad_s2"] <= 30.0 * (1 + 1e-6)
    reference, metrics, _ = reference_path
    assert metrics["zone_sequence"] == ["A", "B", "C"] and metrics["contacts"] == 0
    cell_path = memq_cell.tool_positions()
    k = min(len(cell_path), len(reference))
    error = np.linalg.norm(cell_path[:k] - reference[:k], axis=1)
    assert error.max() < 0.015 and np.sqrt(np.mean(error**2)) < 0.007


@pytest.mark.slow
def test_a_status_that_stops_makes_the_controller_hold():
    """The cell's statuses stop at 2.0 s (on the way to the wire): the controller holds with
    ARM_STATUS_STALE from within max_status_age_s plus two ticks, its command comes to rest within the
    acceleration bound (braking, no step) and stays there."""
    scenario = load_scenario(CELL_SCENARIO, duration_s=3.0)
    run = run_cell_in_process(buzzwire_cell(scenario), 3.0, status_stops_at=2.0)
    (start, end, cause), *_ = run.holds
    assert cause == LAW_FAULTS[ARM_STATUS_STALE] and end is None
    assert 2.0 < start <= 2.0 + scenario.driver.max_status_age_s + 2 * scenario.control_period_s + 1e-9
    after = run.command_q[run.command_t >= start + 0.05]
    assert len(after) > 100 and np.abs(np.diff(after, axis=0)).max() == 0.0
    peaks = run.figures()
    assert peaks["max_joint_acceleration_rad_s2"] <= 30.0 * (1 + 1e-6)


def distance_from_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Each point's distance from the polyline through ``polyline``'s rows (the nearest of its segments)
    [m]: a path's deviation from another that ignores when each was where."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    lengths = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    distances = []
    for p in points:
        u = np.clip(np.einsum("ij,ij->i", p - a, ab) / lengths, 0.0, 1.0)
        distances.append(np.linalg.norm(a + u[:, None] * ab - p, axis=1).min())
    return np.array(distances)


def test_distance_from_polyline_is_the_distance_to_the_nearest_segment():
    """Against the closed form on an L: a point beside a leg, beyond its end, and at the corner."""
    polyline = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    points = np.array([[0.5, -0.2, 0.0], [-0.3, 0.0, 0.4], [1.1, 0.5, 0.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(distance_from_polyline(points, polyline), [0.2, 0.5, 0.1, 0.0], atol=1e-15)


@pytest.mark.slow
def test_two_processes_over_udpm_do_the_segment(tmp_path, memq_cell, reference_path):
    """`vg-drake robot-sim` and `vg-drake controller` as two OS processes on a loopback udpm URL, the
    controller started second, both bounded by timeouts: both exit 0.

    The protocol: every command answered a status the cell sent, none an older status than the command
    before it, and the controller answered at least 75 % of the statuses (it answers the newest status when
    it falls behind; measured 98.4-99.8 % alone, 91.6-98.6 % with a CPU hog on one of the VM's two cores,
    84-92 % with two).

    The arm is at most one command gap behind: the 1 rad/s bound times the largest gap between commands,
    plus 5 mrad (measured 2.3-12 mrad, with gaps of up to 120 ms; with two hogs, one run in about seventeen
    was above it, 102 mrad: docs/real_cell.md, "An overloaded host").

    The controller held only when the cell stopped, or, mid-run, briefly for an overloaded link: a stale
    status or F/T reading, or an arm above 1.25 x its speed limits catching up a command that ran ahead
    while the cell's statuses stood still. Each such hold ends within ten ticks, and all of them take at
    most 2 % of the run. With two hogs most runs held for 5-25 ms; alone and with one hog none of the runs
    I looked at did, and one of about twenty failed the older, strict check for a reason not recorded.

    The ring took the memq run's path: over the first 5.5 s every point within 15 mm of that path
    (measured 2.4-3.9 mm alone, 2.5-6.2 mm with one hog, 2.4-5.7 mm with two). This is the distance to
    the path, not to the memq ring at the same time, since the link's jitter changes the tempo of an
    operator whose corrections are closed loop. Once on the wire (0.5 s after the simulation's ring
    entered zone C) it stays within the wire's clearance.

    The link's timing (period jitter, delay) is a benchmark's figure (benchmarks/lcm_link.py), not
    asserted here: a loaded CI machine saw a 15 ms 99th-percentile period."""
    url = free_udpm_url()
    robot = launch(
        "robot-sim", url, SEGMENT_S, tmp_path / "robot.json", "--record", str(tmp_path / "robot.npz")
    )
    try:
        controller = launch("controller", url, SEGMENT_S + 0.5, tmp_path / "controller.json", *START_TIMEOUT)
        control = exit_figures(controller, tmp_path / "controller.json", 120)
        cell = exit_figures(robot, tmp_path / "robot.json", 60)
    finally:
        robot.kill()
        controller.kill()
    assert cell["statuses"] >= 0.95 * SEGMENT_S / 0.005
    assert cell["statuses_answered"] >= 0.75 * cell["statuses"]
    assert cell["unanswerable_commands"] == 0 and cell["out_of_order_commands"] == 0
    # the arm is at most one command gap behind: the speed bound times the largest gap, plus 5 mrad
    assert cell["tracking_error_rad"]["max"] < 1.0 * cell["command_period_ms"]["max"] * 1e-3 + 5e-3
    # Before the cell's stop, a hold is the watchdog's brief answer to an overloaded link (statuses that
    # stand still, or two commands taken in one period so that the arm runs above 1.25 x its limits): each
    # ends within ten ticks, and together they take at most 2 % of the run.
    early = [hold for hold in control["holds"] if hold[0] <= SEGMENT_S - 0.5]
    link_faults = {LAW_FAULTS[code] for code in (ARM_STATUS_STALE, WRENCH_STALE, ARM_NOT_FOLLOWING)}
    assert all(end is not None and end - start <= 0.05 for start, end, _ in early), early
    assert {cause for _, _, cause in early} <= link_faults, early
    assert sum(end - start for start, end, _ in early) <= 0.02 * SEGMENT_S, early
    recorded = np.load(tmp_path / "robot.npz")
    within = recorded["t"] <= SEGMENT_S - 0.5  # not ahead of the memq path's end
    deviation = distance_from_polyline(recorded["p_T"][within], memq_cell.tool_positions())
    assert deviation.max() < 0.015
    _, _, on_wire = reference_path
    settled = recorded["t"] > on_wire + 0.5
    clearance = load_scenario(CELL_SCENARIO).wire.clearance_m()
    assert settled.sum() > 100 and wire_distances(recorded["p_T"][settled]).max() < clearance


# -- who can move the arm ---------------------------------------------------------------------------------


def test_the_slider_hand_is_refused_on_the_real_path_unless_enabled(capsys):
    """`vg-drake controller --interactive` exits 2 naming --allow-slider-hand before anything connects;
    --allow-slider-hand alone is an error too."""
    from vg_drake.cli import main

    for argv, message in (
        (["controller", "--interactive"], "--interactive is refused on the real path"),
        (["controller", "--allow-slider-hand"], "give --interactive too"),
    ):
        with pytest.raises(SystemExit) as exited:
            main(argv)
        assert exited.value.code == 2 and message in capsys.readouterr().err


def test_a_reading_made_from_a_tool_wrench_is_read_back_as_that_wrench():
    """sensor_reading_of inverts the virtual robot's reading-to-tool-wrench map: at random orientations a
    wrench at T made into a sensor reading is read back as itself (1e-12)."""
    from pydrake.math import RotationMatrix

    from vg_drake.guides.command import GuideCommand
    from vg_drake.robot.models import tool_pose
    from vg_drake.robot.spatial import sensor_wrench_in_world
    from vg_drake.systems.virtual_robot import AdmittanceVirtualRobot, VirtualRobotConfig

    q0 = np.array([0.0, 0.6, 0.0, -1.4, 0.0, -0.6, 0.0])
    command = GuideCommand(X_WD=tool_pose("iiwa14", q0))
    robot = AdmittanceVirtualRobot(VirtualRobotConfig(arm="iiwa14"), q0=q0, command=command)
    rng = np.random.default_rng(5)
    for _ in range(5):
        R = RotationMatrix.MakeFromOneVector(rng.normal(size=3), 2).matrix()
        F = rng.normal(size=6)
        reading = robot.sensor_reading_of(F, R)
        np.testing.assert_allclose(
            sensor_wrench_in_world(reading, R, robot._R_TS, robot._p_ST), F, atol=1e-12
        )


@pytest.mark.slow
def test_an_enabled_slider_hand_pushes_the_arm():
    """Explicitly enabled, the slider hand's pull adds to the reading: with its "hand x" slider at +5 cm the
    ring ends 1.5 s later farther along +x than with it at 0 (by more than 5 mm), over memq://."""
    from pydrake.geometry import Meshcat, MeshcatParams

    from vg_drake.systems.interactive_hand import SliderHand

    scenario = load_scenario(CELL_SCENARIO, duration_s=1.5)
    p_start = buzzwire_setup(scenario).p_start
    ends = {}
    for offset in (0.0, 0.05):
        params = MeshcatParams()
        with socket.socket() as probe:
            probe.bind(("localhost", 0))
            params.host, params.port = "localhost", probe.getsockname()[1]
        meshcat = Meshcat(params)
        hand = SliderHand(meshcat, p_start)
        meshcat.SetSliderValue("hand x [m]", offset)
        run = run_cell_in_process(buzzwire_cell(scenario), 1.5, slider_hand=hand)
        ends[offset] = run.tool_positions()[-1]
    assert ends[0.05][0] - ends[0.0][0] > 0.005


@pytest.mark.slow
def test_the_controller_may_start_first_and_ctrl_c_stops_the_cell_cleanly(tmp_path):
    """The other start-up order over loopback udpm: the controller first (it waits for a status), the cell
    1 s later; 3 s after the first command (the test listens on the link) the cell gets SIGINT (Ctrl-C): it
    stops cleanly (exit 0, its figures written, about 3 s of commands), and the controller holds on the stale
    status (ARM_STATUS_STALE) until its end, exit 0, never commanding a step above the bounds."""
    import signal

    url = free_udpm_url()
    listener, commanded = DrakeLcm(url), []
    listener.Subscribe("IIWA_COMMAND", lambda data: commanded.append(time.monotonic()))
    controller = launch("controller", url, 5.0, tmp_path / "c.json", *START_TIMEOUT)
    time.sleep(1.0)
    robot = launch("robot-sim", url, 20.0, tmp_path / "r.json")
    try:
        deadline = time.monotonic() + 120
        while not commanded and time.monotonic() < deadline and robot.poll() is None:
            listener.HandleSubscriptions(100)
        assert commanded, "no command came within 120 s of the cell's launch"
        time.sleep(max(0.0, 3.0 - (time.monotonic() - commanded[0])))  # about 3 s of the cell's run
        robot.send_signal(signal.SIGINT)
        cell = exit_figures(robot, tmp_path / "r.json", 30)
        control = exit_figures(controller, tmp_path / "c.json", 60)
    finally:
        robot.kill()
        controller.kill()
    assert 0.3 * 3.0 / 0.005 < cell["commands"] < 1.5 * 4.0 / 0.005
    stale = [hold for hold in control["holds"] if hold[2] == LAW_FAULTS[ARM_STATUS_STALE]]
    assert stale and stale[-1][1] is None  # held from the cell's stop to the end
    assert control["max_joint_speed_rad_s"] <= 1.0 + 1e-9
    assert control["max_joint_acceleration_rad_s2"] <= 30.0 * (1 + 1e-6)


# -- a robot that restarts, a driver at another rate -------------------------------------------------------


def _controller_at_rest(duration_s: float = 2.0):
    """A CellController on memq:// at the start posture with an at-rest F/T reading, and a log of the
    commands it publishes (their utimes)."""
    cell = buzzwire_cell(load_scenario(CELL_SCENARIO, duration_s=duration_s))
    lcm = DrakeLcm("memq://")
    published = []
    lcm.Subscribe("IIWA_COMMAND", lambda data: published.append(lcmt_iiwa_command.decode(data).utime))
    controller = CellController(cell.control, cell.driver, lcm, cell.control.q0, cell.control_period_s)
    controller.wrench = wrench_at_rest(cell.control.arm, cell.control.q0)
    return cell, lcm, controller, published


def _answer(controller: CellController, lcm, status, utime: int) -> np.ndarray:
    status.utime = controller.wrench.timestamp = utime
    controller.status, controller.new_status = status, True
    q = controller.tick()
    lcm.HandleSubscriptions(0)
    return q


@pytest.mark.parametrize("interval_us", [1000, 2500, 5000, 10000, 20000])
def test_the_controller_runs_on_the_statuses_clock_at_any_status_rate(interval_us, caplog):
    """Statuses at 1, 2.5, 5, 10 and 20 ms under the 5 ms controller for 0.6 s of the driver's time: the
    controller's clock is the driver's (one tick per 5 ms of it, within one), every status is answered
    with a command echoing its utime, a new command is computed only when the status clock reached the
    next period (every fifth status at 1 ms; two periods per status at 10 ms), and a rate that is not the
    control period's is said once."""
    cell, lcm, controller, published = _controller_at_rest()
    # the first status is the controller's first tick; from it on, one tick per 5 ms of the driver's time
    status = status_at_rest(cell.control.q0)
    statuses = round(0.6e6 / interval_us)
    for k in range(1, statuses + 1):
        _answer(controller, lcm, status, k * interval_us)
    assert abs(controller.ticks - (1 + (statuses - 1) * interval_us / 5000)) <= 1
    assert published == [k * interval_us for k in range(1, statuses + 1)]
    assert len(controller.command_t) == min(statuses, controller.ticks)
    assert controller.status_interval_s() == pytest.approx(interval_us * 1e-6)
    told = [r.getMessage() for r in caplog.records if "runs on the statuses' clock" in r.getMessage()]
    assert len(told) == (interval_us != 5000)


def test_a_status_whose_utime_goes_back_or_that_finds_the_arm_moved_is_a_new_session():
    """A status whose utime went back (a restarted driver) raises ArmRestartedError naming both times, and
    nothing is published for it. After 0.1 s without a status (silent ticks), a status with the arm where
    it was continues the session; one with joint 2 moved 0.3 rad (more than start_tolerance_rad) is a new
    session, naming the silence and the distance."""
    cell, lcm, controller, published = _controller_at_rest()
    q0 = np.asarray(cell.control.q0)
    status = status_at_rest(q0)
    for k in range(1, 41):
        _answer(controller, lcm, status, 5000 * k)
    count = len(published)
    with pytest.raises(ArmRestartedError, match=r"IIWA_STATUS utime went back from 0\.200 s to 0\.005 s"):
        _answer(controller, lcm, status, 5000)
    assert len(published) == count
    for moved, raises in ((0.0, False), (0.3, True)):
        cell, lcm, controller, published = _controller_at_rest()
        for k in range(1, 21):
            _answer(controller, lcm, status_at_rest(q0), 5000 * k)
        for _ in range(20):  # 0.1 s of silent ticks
            controller.tick()
        back = status_at_rest(q0 + np.r_[0.0, moved, 0, 0, 0, 0, 0])
        if raises:
            with pytest.raises(
                ArmRestartedError,
                match=r"came back after 0\.10\d s without a status with the arm 0\.3\d\d rad",
            ):
                _answer(controller, lcm, back, 5000 * 21)
        else:
            _answer(controller, lcm, back, 5000 * 21)
            assert controller.max_command_from_measured < 0.05  # (zone A's guide moves the ring a little)


def _publish_phases(url: str, phases, stop: threading.Event) -> None:
    """A driver and an F/T sensor at rest: for each (duration [s], q) a session whose utime starts at 0 (a
    restart), statuses every 5 ms."""
    lcm = DrakeLcm(url)
    for duration_s, q in phases:
        message, reading = status_at_rest(q), wrench_at_rest("iiwa14", q)
        for k in range(round(duration_s / 0.005)):
            if stop.is_set():
                return
            message.utime = reading.timestamp = 5000 * k
            lcm.Publish("IIWA_STATUS", message.encode())
            lcm.Publish("FT_SENSOR", reading.encode())
            time.sleep(0.005)


def _listen(lcm: DrakeLcm, stop: threading.Event) -> None:
    while not stop.is_set():
        lcm.HandleSubscriptions(10)


def test_a_robot_that_restarts_away_from_the_start_ends_the_controller_saying_why():
    """Over loopback udpm, a driver at the start posture for 6 s (the controller's start-up, a few seconds
    on a loaded machine, falls within it), then restarted (utime from 0) with joint
    4 0.3 rad off the start: the controller stops its session at the restart, runs its start checks again
    and ends with StartPostureError saying the arm came back as a new session and naming joint 4; no
    command is published after the restart."""
    scenario = load_scenario(CELL_SCENARIO)
    scenario.driver.lcm_url = url = free_udpm_url()
    q0 = buzzwire_setup(scenario).q0
    far = q0 + np.r_[0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0]
    commands = []
    listener = DrakeLcm(url)
    listener.Subscribe("IIWA_COMMAND", lambda data: commands.append(lcmt_iiwa_command.decode(data)))
    stop = threading.Event()
    publisher = threading.Thread(target=_publish_phases, args=(url, [(6.0, q0), (5.0, far)], stop))
    listening = threading.Thread(target=_listen, args=(listener, stop))
    publisher.start()
    listening.start()
    try:
        with pytest.raises(
            StartPostureError, match=r"came back as a new session, and the arm is not at .* joint 4"
        ):
            run_controller(buzzwire_cell(scenario), duration_s=10.0)
        time.sleep(0.2)
    finally:
        stop.set()
        publisher.join()
        listening.join()
    utimes = [command.utime for command in commands]
    # none answers the restarted driver's statuses (their utimes start again from 0)
    assert len(utimes) > 20 and utimes == sorted(utimes) and utimes[-1] <= 6.0e6


def _wait_for_command(listener: DrakeLcm, commanded: list, process: subprocess.Popen, timeout_s: float = 120):
    deadline = time.monotonic() + timeout_s
    while not commanded and time.monotonic() < deadline and process.poll() is None:
        listener.HandleSubscriptions(100)
    assert commanded, f"no command came within {timeout_s} s"


@pytest.mark.slow
def test_a_robot_sim_killed_and_restarted_is_a_new_session_from_its_measured_posture(tmp_path):
    """Two processes over loopback udpm: robot-sim runs 2 s under the controller and is SIGKILLed; a new
    robot-sim starts (its utime from 0 again, the arm at the start). The controller holds through the
    silence, takes the restart as a new session (sessions: the start and one restart saying the utime went
    back), starts again from the measured posture, and drives the new cell: no command is ever more than
    100 mrad (half the watchdog's not-following threshold) from the latest measured posture (on both ends:
    the controller's own largest distance, and the new cell's received-minus-measured), and the new cell's
    commands stay within the joint speed bound. (Before: the new cell took the old session's command as
    its start, 0.76-0.83 rad away; and while a silent controller still published, a new cell could take
    one of those as its first.)"""
    import signal

    url = free_udpm_url()
    listener, commanded = DrakeLcm(url), []
    listener.Subscribe("IIWA_COMMAND", lambda data: commanded.append(time.monotonic()))
    first = launch("robot-sim", url, 30.0, tmp_path / "a.json")
    controller = launch("controller", url, 60.0, tmp_path / "c.json", *START_TIMEOUT)
    second = None
    try:
        _wait_for_command(listener, commanded, first)
        time.sleep(2.0)
        first.send_signal(signal.SIGKILL)
        first.wait(10)
        time.sleep(0.3)
        second = launch("robot-sim", url, 3.0, tmp_path / "b.json", "--record", str(tmp_path / "b.npz"))
        cell = exit_figures(second, tmp_path / "b.json", 120)
        controller.send_signal(signal.SIGINT)
        control = exit_figures(controller, tmp_path / "c.json", 60)
    finally:
        for process in (first, second, controller):
            if process is not None:
                process.kill()
    names = ("sessions", "holds", "max_command_from_measured_rad", "max_command_from_measured_at_s")
    summary = {name: control[name] for name in names}
    assert len(control["sessions"]) == 2 and "utime went back" in control["sessions"][1][1], summary
    assert control["max_command_from_measured_rad"] < 0.1, summary
    assert cell["commands"] > 0.5 * 3.0 / 0.005
    assert cell["tracking_error_rad"]["max"] < 0.1, cell
    recorded = np.load(tmp_path / "b.npz")
    assert _wall_clock_joint_speed(recorded["t"], recorded["q"]) <= 1.1


def _wall_clock_joint_speed(t: np.ndarray, q: np.ndarray, window_s: float = 0.1) -> float:
    """The largest joint speed of a recorded arm over windows of ``window_s`` [rad/s]."""
    later = np.searchsorted(t, t + window_s)
    first = np.flatnonzero(later < len(t))
    motion = np.abs(q[later[first]] - q[first]).max(axis=1)
    return float((motion / (t[later[first]] - t[first])).max())


@pytest.mark.slow
@pytest.mark.parametrize("status_period_s", [0.001, 0.01])
def test_a_driver_at_1_khz_or_100_hz_moves_the_arm_within_the_speed_bound_in_wall_clock_time(
    tmp_path, status_period_s
):
    """robot-sim publishing its status every 1 ms (FRI at 1 kHz) or every 10 ms, under the 5 ms controller,
    for 5 s of the Buzz-Wire segment (its joints reach 0.3-1 rad/s, with the link's timing): the controller
    runs on the statuses' clock, so the commands the cell received (robot-sim at real time: its record is
    wall-clock) move within the 1 rad/s bound over every 100 ms (10 % more for jitter), the controller's own
    wall-clock figure over 50 ms agrees (20 % more: the jitter weighs twice in half the window), and no
    command is more than 100 mrad from the latest measured posture, on either end (measured up to 61 mrad on
    a loaded VM: the command leads the arm by the link's delay).
    (Before, at 1 kHz the controller took one 5 ms tick per status and commanded the arm at up to
    2.2 rad/s; at 100 Hz one tick per status, its clock at half the cell's: now a status at 10 ms advances
    it two periods, so it computes fewer commands than periods.) The simulated arm itself overshoots a
    little at 1 kHz (its driver differentiates the 5 ms staircase of commands at 1 ms: up to 1.5 rad/s
    over 50 ms measured), which the tracking bound covers."""
    url = free_udpm_url()
    period = ("--set", f"control_period_s={status_period_s}")
    robot = launch("robot-sim", url, 5.0, tmp_path / "r.json", "--record", str(tmp_path / "r.npz"), *period)
    try:
        controller = launch("controller", url, 5.5, tmp_path / "c.json", *START_TIMEOUT)
        control = exit_figures(controller, tmp_path / "c.json", 120)
        cell = exit_figures(robot, tmp_path / "r.json", 60)
    finally:
        robot.kill()
        controller.kill()
    recorded = np.load(tmp_path / "r.npz")
    commanded = _wall_clock_joint_speed(recorded["t"], recorded["received_q"])
    summary = {name: control[name] for name in ("holds", "status_clock_reanchors", "ticks")}
    assert 0.2 < commanded <= 1.1, (commanded, summary)  # (0.2: the arm did move)
    if status_period_s > 0.005:  # two periods per status: half as many commands as periods (+ silent ticks)
        assert control["ticks"] < 0.75 * 5.5 / 0.005, summary
    # The controller's own wall-clock figure is over 50 ms windows, so a command published 7 ms late (the
    # link's tick period reaches 8.5 ms at its 99th percentile, docs/real_cell.md) reads as 14 % too fast:
    # it measured 1.13 and 1.15 on a loaded VM. 20 % covers that and still sees the old 2.2 rad/s.
    assert control["max_joint_speed_wall_clock_rad_s"] <= 1.2
    assert control["max_joint_speed_rad_s"] <= 1.0 + 1e-9
    assert control["max_command_from_measured_rad"] < 0.1
    assert cell["tracking_error_rad"]["max"] < 0.1


def test_statuses_whose_utime_stands_still_tick_the_controller_on_the_wall_clock():
    """A driver that keeps sending one utime (waiting, or its clock stopped): the controller still ticks,
    once per 1.5 control periods of wall time, and the watchdog holds for a stale status; its commands stay
    finite and at rest."""
    cell, lcm, controller, published = _controller_at_rest()
    status = status_at_rest(cell.control.q0)
    start, answered = time.perf_counter(), 0
    while time.perf_counter() - start < 0.3:
        _answer(controller, lcm, status, 5000)
        answered += 1
        time.sleep(0.001)
    assert len(published) == answered  # every status answered
    assert 0.3 / 0.0075 * 0.5 < controller.ticks <= 0.3 / 0.0075 + 2
    (_, _, cause), *_ = controller.holds()
    assert cause == LAW_FAULTS[ARM_STATUS_STALE]
    assert np.all(np.isfinite(controller.last_q))
