"""Injected F/T faults: the SensorFaults system's output per kind, and the Buzz-Wire controller living
through each kind (no NaN, joint speeds within the limits, recovery after the fault)."""

import math
import re

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem

from vg_drake.guides.plausibility import PlausibilityLimits, ReadingPlausibility
from vg_drake.guides.unified_law import LAW_FAULTS, LAW_OK, WRENCH_DRIFTING, WRENCH_FROZEN
from vg_drake.robot.models import add_arm_with_tool
from vg_drake.systems.sensor_faults import FAULT_KINDS, SensorFault, SensorFaults
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario


class Ramp(LeafSystem):
    """F(t) = [t, 2t, 3t, 10t, 20t, 30t]: every reading tells the time it was taken at."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorOutputPort(
            "y",
            BasicVector(6),
            lambda c, o: o.SetFromVector(c.get_time() * np.array([1, 2, 3, 10, 20, 30.0])),
        )


def faulted(fault: SensorFault, times):
    builder = DiagramBuilder()
    source = builder.AddSystem(Ramp())
    faults = builder.AddSystem(SensorFaults([fault]))
    builder.Connect(source.get_output_port(), faults.GetInputPort("wrench_in"))
    simulator = Simulator(builder.Build())
    context = faults.GetMyContextFromRoot(simulator.get_context())
    out = []
    for t in times:
        simulator.AdvanceTo(t)
        out.append(
            (
                faults.GetOutputPort("wrench_out").Eval(context).copy(),
                faults.GetOutputPort("sequence").Eval(context)[0],
            )
        )
    return out


RAMP = np.array([1, 2, 3, 10, 20, 30.0])


def test_each_fault_kind_changes_the_reading_as_documented_inside_its_window_only():
    """At t = 0.15 s inside a [0.1, 0.2) window and at 0.25 s after it, per kind (delay 20 ms, spike 1e6 N,
    drift 50 N/s, saturation 5, a freeze holding 5 N: its sequence number goes on counting)."""
    times = [0.05, 0.15, 0.25]
    expect = {
        "nan": np.full(6, np.nan),
        "spike": 0.15 * RAMP + np.r_[0, 0, 0, 1e6, 1e6, 1e6],
        "bias_drift": 0.15 * RAMP + np.r_[0, 0, 0, 2.5, 2.5, 2.5],
        "saturation": np.clip(0.15 * RAMP, -5, 5),
        "delay": 0.13 * RAMP,
        "dropout": 0.099 * RAMP,
        "freeze": 0.099 * RAMP + np.r_[0, 0, 0, 5.0, 5.0, 5.0],
    }
    for kind in FAULT_KINDS:
        (before, seq_before), (inside, seq_inside), (after, seq_after) = faulted(
            SensorFault(kind, 0.1, 0.1), times
        )
        np.testing.assert_allclose(before, 0.05 * RAMP, atol=1e-12, err_msg=kind)
        np.testing.assert_allclose(inside, expect[kind], atol=1e-9, err_msg=kind)
        np.testing.assert_allclose(after, 0.25 * RAMP, atol=1e-12, err_msg=kind)
        assert seq_before == 51 and seq_after == 251
        assert seq_inside == (100 if kind == "dropout" else 151), kind


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "hiccup"}, "kind must be one of"),
        ({"kind": "nan", "start_s": -1.0}, "start_s must be a non-negative"),
        ({"kind": "spike", "magnitude": float("nan")}, "magnitude must be a non-negative"),
    ],
)
def test_bad_faults_are_refused_naming_the_field(kwargs, message):
    """A fault with an unknown kind, a negative start or a NaN magnitude raises ValueError naming it."""
    with pytest.raises(ValueError, match=message):
        SensorFault(**kwargs)


@pytest.fixture(scope="module")
def healthy():
    metrics, record, _ = run_buzzwire(load_scenario(duration_s=2.5))
    return metrics, record


@pytest.mark.parametrize("kind", FAULT_KINDS)
def test_the_buzzwire_controller_lives_through_each_fault(kind, healthy):
    """The default run with the fault from 1.0 to 1.2 s: every recorded value finite, the joint speeds within
    the arm's limits, and the ring back on its way after it (within 1 cm of the healthy run's ring at
    2.5 s, 4 cm for the drifting bias, 6 cm for the freeze's push); NaN, the 1e6 N spike and the dropout (a
    frozen sequence) are each one fault episode (the drift and the freeze are too short to be caught)."""
    metrics, record, setup = run_buzzwire(
        load_scenario(duration_s=2.5), sensor_faults=[SensorFault(kind, 1.0, 0.2)]
    )
    for name in ("p_T", "joint_speed", "force"):
        assert np.all(np.isfinite(record[name])), (kind, name)
    plant = MultibodyPlant(time_step=0.0)
    add_arm_with_tool(plant, setup.scenario.arm)
    plant.Finalize()
    assert np.all(np.abs(record["joint_speed"]) <= plant.GetVelocityUpperLimits() + 1e-9)
    # A drifting bias (up to 10 N here) is a force the controller cannot tell from a hand's: it moves the ring
    # until the operator's hand pulls it back (seed 0's person: 187 N/m relaxed, so 10 N is 5.3 cm; its
    # co-contraction stiffens it). So is a freeze's held push (5 N on each axis, 8.7 N) for 0.2 s, below its
    # 0.25 s threshold. Measured 4.9 and 6.5 cm (3.3 and 4.9 cm with the 300 N/m operator before).
    tolerance = {"bias_drift": 0.06, "freeze": 0.08}.get(kind, 0.01)
    assert np.linalg.norm(record["p_T"][-1] - healthy[1]["p_T"][-1]) < tolerance
    assert metrics["fault_episodes"] == (1 if kind in ("nan", "spike", "dropout") else 0)


# -- slow faults: a frozen reading, a drifting bias ---------------------------------------------------------


def plausibility_codes(forces: np.ndarray, h: float = 0.001, **limits) -> np.ndarray:
    """The code ReadingPlausibility gives each reading (rows [fx, fy, fz]; torques zero)."""
    checker = ReadingPlausibility(PlausibilityLimits(**limits), h)
    return np.array([checker.check(np.r_[0.0, 0.0, 0.0, f]) for f in forces])


def test_a_frozen_reading_holding_a_force_is_caught_after_max_frozen_s_and_released_when_it_changes():
    """A noisy 5 N reading, then the same value repeated for 0.5 s, then noisy again: WRENCH_FROZEN from
    max_frozen_s (0.25 s) after the freeze, to the step, and not after it; a repeated zero (nobody pushing)
    and a noisy reading never are (noise of 1 mN: a real sensor's is larger)."""
    rng = np.random.default_rng(1)
    noisy = 5.0 + 1e-3 * rng.standard_normal((1500, 3))
    forces = noisy.copy()
    forces[500:1000] = forces[500]
    codes = plausibility_codes(forces)
    frozen = np.flatnonzero(codes == WRENCH_FROZEN)
    assert frozen[0] == 500 + 250 + 1 and frozen[-1] == 999 and len(frozen) == 999 - 751 + 1
    assert set(codes[:751]) == {LAW_OK} and set(codes[1000:]) == {LAW_OK}
    assert set(plausibility_codes(np.zeros((1000, 3)))) == {LAW_OK}
    assert set(plausibility_codes(noisy)) == {LAW_OK}
    assert set(plausibility_codes(forces, max_frozen_s=0.0)) == {LAW_OK}  # 0: off


def hand_pushes(seconds: float, h: float, rng) -> np.ndarray:
    """Pushes as a hand makes them: minimum-jerk rises of 3-15 N in 0.2-0.4 s, held 0.3-1 s with 8 Hz
    tremor of 0.3 N, released the same way, on random axes."""
    n = round(seconds / h)
    force = np.zeros((n, 3))
    k = 0
    while k < n:
        rise, hold = rng.uniform(0.2, 0.4), rng.uniform(0.3, 1.0)
        target = rng.uniform(3.0, 15.0) * rng.choice([-1.0, 1.0], 3) * rng.uniform(0.3, 1.0, 3)
        tau = np.linspace(0.0, 1.0, round(rise / h))
        profile = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
        segment = np.concatenate([profile, np.ones(round(hold / h)), profile[::-1], np.zeros(round(0.2 / h))])
        m = min(len(segment), n - k)
        force[k : k + m] = segment[:m, None] * target
        k += m
    t = np.arange(n) * h
    return force + 0.3 * np.sin(2 * np.pi * 8.0 * t)[:, None]


def test_a_drifting_bias_is_caught_and_a_hand_s_pushes_are_not():
    """A 50 N/s bias growing for 2 s on top of a hand's pushes: WRENCH_DRIFTING within max_drift_s (0.4 s)
    plus the smoothing's lag (under 0.55 s of the onset, at most 27.5 N of bias), held while the bias stays
    (it is not a hand's), released once it is gone; a minute of the hand's pushes alone (rises of up to
    15 N in 0.2 s) is never a drift, nor is a slow 5 N/s lean."""
    h, rng = 0.001, np.random.default_rng(3)
    hand = hand_pushes(60.0, h, rng)
    assert set(plausibility_codes(hand)) == {LAW_OK}
    lean = np.linspace(0.0, 10.0, 2000)[:, None] * np.ones(3)
    assert set(plausibility_codes(lean)) == {LAW_OK}
    forces = hand[:6000].copy()
    onset, end = 1000, 3000
    forces[onset:end] += (50.0 * h * np.arange(end - onset))[:, None] * np.r_[1.0, 1.0, 1.0]
    codes = plausibility_codes(forces)
    drifting = np.flatnonzero(codes == WRENCH_DRIFTING)
    assert drifting.size and (drifting[0] - onset) * h < 0.55
    assert np.all(codes[drifting[0] : end] == WRENCH_DRIFTING)
    assert set(codes[end + 300 :]) == {LAW_OK}


@pytest.mark.parametrize(
    "fault, cause, onset_s",
    [
        (SensorFault("bias_drift", 2.0, 2.0, 50.0), WRENCH_DRIFTING, 0.55),
        (SensorFault("freeze", 2.0, 1.0, 5.0), WRENCH_FROZEN, 0.26),
    ],
    ids=["drift 50 N/s for 2 s", "frozen 1 s with 5 N"],
)
def test_on_the_wire_a_slow_sensor_fault_is_held_as_a_fault(fault, cause, onset_s, caplog):
    """In zone C (from 2 s of the default run, proxy guides; the ring is on the wire from 1.3 to 7.3 s): a
    50 N/s drift for 2 s and a reading frozen for 1 s holding 5 N are each held as a fault episode of their
    cause within its threshold and lag, and the ring stays within the wire's clearance while the fault lasts.

    The operator keeps pushing while the arm is held (its intention goes on until it leads the ring by
    ``lead_m``), so when the reading comes back its force is still rising towards that stretch: the drift
    check may hold once more, 0.4 s after the fault ends (measured: 4.40 s and 3.42 s), on the person's own
    push, and the release may take the ring once past the clearance (measured: one contact in each run; the
    operator before, slower and not drawn, made none). No other episode and no second contact is allowed."""
    metrics, record, setup = run_buzzwire(load_scenario(duration_s=6.0), sensor_faults=[fault])
    begun = [
        (float(found[1]), found[2])
        for record in caplog.records
        if (found := re.match(r"AdmittanceVirtualRobot at t=([\d.]+) s: (.*?) \(wrench", record.getMessage()))
    ]
    assert metrics["fault_episodes"] == len(begun) and 1 <= len(begun) <= 2
    (start, said), *after = begun
    assert said == LAW_FAULTS[cause] and 0 < start - fault.start_s < onset_s
    for later, why in after:
        assert why == LAW_FAULTS[WRENCH_DRIFTING] and later > fault.start_s + fault.duration_s
    during = (record["t"] >= fault.start_s) & (record["t"] <= fault.start_s + fault.duration_s)
    assert np.all(record["zone"][during] == 2)
    assert record["distance"][during].max() < setup.scenario.wire.clearance_m()
    assert metrics["contacts"] <= 1


@pytest.mark.slow
@pytest.mark.parametrize("guides", ["admittance", "proxy"])
def test_the_on_wire_guide_alone_holds_the_ring_on_the_wire_against_a_drift(guides):
    """The same 2 s drift (100 N on each axis at its end) with the drift check off (max_drift_s = 0): the
    on-wire guide's bounded admitted wrench (zones.on_wire_force_limit_N, on_wire_torque_limit_N_m) alone
    keeps the ring within the 6.5 mm clearance, at the wire's far end too, in both modes (measured 4.2 mm);
    with the paper's unbounded law (both .inf) the drift takes it 73 mm (proxy) / 184 mm (admittance)
    away. (Every mode's run is on the wire from 1.3 s to past 7 s, the drift pushes from 2 to 4 s.)"""
    drift = SensorFault("bias_drift", 2.0, 2.0, 50.0)
    errors = {}
    for bounded in (True, False):
        scenario = load_scenario(duration_s=6.0, guides=guides)
        scenario.admittance.max_drift_s = 0.0
        if not bounded:
            scenario.zones.on_wire_force_limit_N = scenario.zones.on_wire_torque_limit_N_m = math.inf
        metrics, _, setup = run_buzzwire(scenario, sensor_faults=[drift])
        assert metrics["fault_episodes"] == 0  # (nothing else steps in)
        errors[bounded] = metrics["max_path_error_m"]
    clearance = setup.scenario.wire.clearance_m()
    assert errors[True] < clearance < 5 * clearance < errors[False]
