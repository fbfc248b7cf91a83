"""A person's hand from a gamepad or the keyboard (vg_drake.human.teleop, TeleopHand, the Buzz-Wire play):
each law against its closed form, the page's own messages (Meshcat's websocket input, as the browser sends
them) reaching the hand's force, and a scripted person doing the whole task through them."""

import math

import msgpack
import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.systems.analysis import Simulator

from vg_drake.human.teleop import (
    KEYS,
    KeyHold,
    TeleopConfig,
    gamepad_force,
    key_button,
    lagged,
    limit_force,
    stick_deflection,
)
from vg_drake.systems.interactive_hand import TeleopHand

CONFIG = TeleopConfig()


def press(meshcat, button: str) -> None:
    """One keydown of a key bound to ``button``, as the page sends it."""
    meshcat._InjectWebsocketMessage(msgpack.packb({"type": "button", "name": button}))


def stick(meshcat, axes) -> None:
    """A gamepad's state, as the page sends it (a standard pad: 4 axes, 16 buttons)."""
    state = {"index": 0, "button_values": [0.0] * 16, "axes": [float(a) for a in axes]}
    meshcat._InjectWebsocketMessage(msgpack.packb({"type": "gamepad", "name": "", "gamepad": state}))


def test_a_tap_holds_for_the_first_window_and_a_held_key_until_its_repeats_stop():
    """A single keydown counts as held for first_hold_s; a key held for 1.5 s (a keydown, then after the
    autorepeat delay of 0.5 s one every 33 ms) counts as held throughout and released repeat_hold_s after
    its last keydown."""
    tap = KeyHold(CONFIG)
    assert tap.update(1, 0.0)
    assert tap.update(1, CONFIG.first_hold_s - 0.01) and not tap.update(1, CONFIG.first_hold_s + 0.01)
    held = KeyHold(CONFIG)
    keydowns = [0.0, *np.arange(0.5, 1.5 + 1e-9, 0.033)]
    states, count = [], 0
    for t in np.arange(0.0, 2.5, 0.01):
        count += sum(1 for k in keydowns if t - 0.01 < k <= t + 1e-12) if t > 0 else 1
        states.append((t, held.update(count, t)))
    last = keydowns[-1]
    assert all(down for t, down in states if t <= last + CONFIG.repeat_hold_s - 0.011)
    assert not any(down for t, down in states if t >= last + CONFIG.repeat_hold_s + 0.011)


def test_sticks_push_past_their_dead_zone_and_the_force_is_limited_and_lagged():
    """Deflections below the dead zone give nothing, full ones force_N (browser y is down); a push along
    all three axes is scaled to max_force_N in its own direction; the lag reaches 1 - 1/e of a step in one
    time constant."""
    assert stick_deflection(0.1, 0.12) == 0.0 and stick_deflection(-1.0, 0.12) == -1.0
    assert stick_deflection(0.56, 0.12) == pytest.approx(0.5)
    np.testing.assert_allclose(gamepad_force([1.0, -1.0, 0.0, 0.5], CONFIG), [3.0, 3.0, -3.0 * 0.38 / 0.88])
    force = limit_force(np.array([3.0, 3.0, 3.0]), CONFIG.max_force_N)
    np.testing.assert_allclose(force, np.full(3, CONFIG.max_force_N / math.sqrt(3)))
    step = lagged(
        np.zeros(3), np.array([1.0, 0.0, 0.0]), CONFIG.force_time_constant_s, CONFIG.force_time_constant_s
    )
    np.testing.assert_allclose(step, [1 - math.exp(-1), 0, 0])


def test_bad_teleop_settings_name_the_field():
    with pytest.raises(ValueError, match=r"teleop\.force_N must be a positive number, got -1"):
        TeleopConfig(force_N=-1.0).validate()
    with pytest.raises(ValueError, match=r"teleop\.stick_dead_zone must be below 1"):
        TeleopConfig(stick_dead_zone=1.0).validate()
    with pytest.raises(ValueError, match="R_W_task must be a 3x3 rotation"):
        TeleopHand(Meshcat(), np.ones((3, 3)))


def _hand_force(meshcat, hand, t_end: float, simulator=None) -> tuple[np.ndarray, Simulator]:
    simulator = simulator or Simulator(hand)
    simulator.AdvanceTo(t_end)
    return hand.GetOutputPort("applied_wrench").Eval(simulator.get_context()), simulator


def test_the_page_messages_push_the_tool_in_the_task_frame():
    """The gamepad's left stick right pushes force_N along the task frame's x (in W: R_W_task's first
    column), after the lag; a keydown of W pushes along the task's y for first_hold_s, then nothing."""
    meshcat = Meshcat()
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # task x = W y, task y = -W x
    hand = TeleopHand(meshcat, R)
    hand.GetInputPort("tool_motion").FixValue(hand.CreateDefaultContext(), np.zeros(18))
    simulator = Simulator(hand)
    hand.GetInputPort("tool_motion").FixValue(simulator.get_mutable_context(), np.zeros(18))
    stick(meshcat, [1.0, 0.0, 0.0, 0.0])
    wrench, _ = _hand_force(meshcat, hand, 1.0, simulator)
    np.testing.assert_allclose(wrench, [0, 0, 0, 0.0, CONFIG.force_N, 0.0], atol=1e-3)
    assert hand.device == "gamepad"
    stick(meshcat, [0.0, 0.0, 0.0, 0.0])
    press(meshcat, key_button(*KEYS[2]))  # W: +y
    t0 = simulator.get_context().get_time()
    wrench, _ = _hand_force(meshcat, hand, t0 + CONFIG.first_hold_s - 0.02, simulator)
    np.testing.assert_allclose(wrench[3:], [-CONFIG.force_N, 0.0, 0.0], atol=0.02)
    assert hand.device == "keyboard"
    wrench, _ = _hand_force(meshcat, hand, t0 + CONFIG.first_hold_s + 1.5, simulator)
    np.testing.assert_allclose(wrench[3:], 0.0, atol=1e-3)


class ScriptedPerson:
    """A person at the page, scripted: every chunk it reads where the ring is and moves the gamepad's sticks
    (through the page's own messages) towards its next target in the wire's frame: p_A, onto the wire,
    along it to the far end, back to its start, and off it past p_A."""

    def __init__(self, meshcat, setup, gain_per_m: float = 60.0, lead_m: float = 0.02):
        self.meshcat, self.setup, self.gain, self.lead = meshcat, setup, gain_per_m, lead_m
        self.R_FW = setup.scenario.wire.X_WF().rotation().matrix().T
        self.phase = "to p_A"
        self.phases = [self.phase]

    def _point(self, s: float) -> np.ndarray:
        return self.setup.path.point(min(max(s, 0.0), self.setup.path.length)).X_WP.translation()

    def _target(self, p, s: float, zone: int) -> np.ndarray:
        policy, end = self.setup.policy, self.setup.path.length
        steps = {
            "to p_A": (np.linalg.norm(p - policy.p_A) < 0.004, "onto the wire", policy.p_A),
            "onto the wire": (zone == 2, "along", self._point(0.01)),
            "along": (s >= end - 0.002, "back", self._point(s + self.lead)),
            "back": (zone != 2, "off", self._point(s - self.lead)),
            "off": (False, "off", policy.p_A - 0.03 * policy.t_0),
        }
        done, following, target = steps[self.phase]
        if done:
            self.phase = following
            self.phases.append(following)
        return target

    def __call__(self, t: float, record) -> None:
        if not record.p_T:
            return
        p = np.asarray(record.p_T[-1])
        e_F = self.R_FW @ (self._target(p, record.s[-1], record.zone[-1]) - p)
        push = np.clip(self.gain * e_F, -1.0, 1.0)
        stick(self.meshcat, [push[0], -push[1], 0.0, -push[2]])


@pytest.mark.parametrize("guides", ["proxy", "admittance"])
def test_a_person_does_the_whole_task_through_the_page(guides):
    """A scripted person, through the page's gamepad messages only, takes the ring through A, B, C, B, A to
    completion: the run ends by itself when it is done, the page shows the metrics, and the commanded
    motion stays within the joint-speed bound."""
    from vg_drake.tasks.buzzwire.play import play_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario
    from vg_drake.tasks.buzzwire.setup import buzzwire_setup

    meshcat = Meshcat()
    scenario = load_scenario(guides=guides, duration_s=40.0)
    person = ScriptedPerson(meshcat, buzzwire_setup(scenario))
    metrics, record, _ = play_buzzwire(scenario, meshcat, realtime_rate=100.0, person=person)
    assert person.phases == ["to p_A", "onto the wire", "along", "back", "off"]
    assert metrics["completed"] and metrics["ended_by"] == "complete"
    assert metrics["zone_sequence"] == ["A", "B", "C", "B", "A"]
    assert record["t"][-1] < 40.0 and metrics["completion_time_s"] <= record["t"][-1] + 1e-9
    assert record["s"].max() >= buzzwire_setup(scenario).path.length - 0.005
    assert metrics["max_joint_speed_rad_s"] <= 1.0 + 1e-9
    assert any(name.startswith("done in") for name in meshcat.GetButtonNames())


def test_finish_ends_a_persons_run_and_says_so():
    """Finish (its button, as the page sends it) ends a run the person has not completed: ended_by finish,
    not completed, well before the scenario's duration."""
    from vg_drake.diagrams.visualization import FINISH_BUTTON
    from vg_drake.tasks.buzzwire.play import play_buzzwire
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    meshcat = Meshcat()

    def finish_at_half_a_second(t: float, record) -> None:
        if t >= 0.5:
            press(meshcat, FINISH_BUTTON)

    metrics, record, _ = play_buzzwire(
        load_scenario(duration_s=30.0), meshcat, realtime_rate=100.0, person=finish_at_half_a_second
    )
    assert metrics["ended_by"] == "finish" and not metrics["completed"]
    assert 0.5 <= record["t"][-1] <= 0.7
    assert "not completed (finish)" in meshcat.GetButtonNames()


def test_the_interactive_command_says_how_to_play_and_writes_its_run(tmp_path, capsys):
    """`vg-drake buzzwire --interactive` prints how to play (the keys, the sticks, the colours, how to end),
    runs at real time until its --duration when nobody plays, and writes the run's JSON as a simulated
    run's, with how it ended."""
    import json

    from vg_drake import cli

    out = tmp_path / "run.json"
    argv = ["buzzwire", "--interactive", "--duration", "0.5", "--browser-timeout", "0", "--no-keep-open"]
    assert cli.main([*argv, "--json", str(out)]) == 0
    err = capsys.readouterr().err
    for words in ("D / A: +x / -x", "left stick", "green arrow", "Finish (F)", "Ctrl-C"):
        assert words in err
    (run,) = json.loads(out.read_text())
    assert run["ended_by"] == "time" and not run["completed"] and run["sim_time_s"] == pytest.approx(0.5)
    assert run["wall_time_s"] >= 0.5 * 0.95 and run["scenario"]["duration_s"] == 0.5
