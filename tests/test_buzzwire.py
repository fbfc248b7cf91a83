"""The Buzz-Wire experiment end to end (paper Sec. 4): with guides the simulated operator completes the task
without touching the wire, without them the same operator touches it; the zones run A, B, C, B, A; a fast
operator stays within the Eq. 42 bound; another wire works from its CSV alone; bad scenario files fail
naming the field; the HTML replay renders in a headless browser."""

import functools
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from vg_drake.scenarios import scenario_yaml
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.metrics import (
    SWITCH_SETTLING_S,
    commanded_accelerations,
    switch_accelerations,
    switch_energies,
    switch_windows,
)
from vg_drake.tasks.buzzwire.recorder import RECORD_PERIOD_S
from vg_drake.tasks.buzzwire.scenario import load_scenario

SWITCH_ACCELERATION_BOUND = 8.0  # m/s^2
S_BEND = str(Path(__file__).resolve().parents[1] / "models" / "buzzwire" / "wire_s_bend.csv")


@functools.cache
def run(
    guides: str, seed: int = 0, speed: float | None = None, wire: str | None = None, duration: float = 20.0
):
    scenario = load_scenario(guides=guides, duration_s=duration)
    scenario.operator.seed = seed
    if speed is not None:
        scenario.operator.preferred_speed_m_per_s = speed
    if wire is not None:
        scenario.wire.csv = wire
    return run_buzzwire(scenario)


@pytest.mark.slow
@pytest.mark.parametrize("guides", ["admittance", "proxy"])
def test_with_guides_the_task_is_done_without_contact(guides):
    """Seed 0, both on-wire guides: completed, zero contacts, path error below the 6.5 mm clearance, and the
    zone sequence is exactly A, B, C, B, A (no chattering)."""
    metrics, _, setup = run(guides)
    assert metrics["completed"]
    assert metrics["contacts"] == 0
    assert metrics["max_path_error_m"] < setup.scenario.wire.clearance_m()
    assert metrics["zone_sequence"] == ["A", "B", "C", "B", "A"]


@pytest.mark.slow
@pytest.mark.parametrize("guides", ["admittance", "proxy"])
def test_zone_switches_do_not_jerk_the_commanded_tool(guides):
    """Around each of the four zone switches the commanded tool acceleration (1 kHz differences of V_WV)
    stays below SWITCH_ACCELERATION_BOUND, 8 m/s^2, and within 4 times the 99th percentile of the whole
    run, which the hand's tremor and tracking error drive (measured: 1.0-1.1 m/s^2; at the switches at most
    3.5 m/s^2; before the tracking error had a rate, 3.7 and 6.1). Before the proxy braked when made
    inactive, leaving the wire gave 70 m/s^2."""
    metrics, record, _ = run(guides)
    peaks = switch_accelerations(record)
    assert len(peaks) == 4
    assert max(peaks) == metrics["max_switch_acceleration_mps2"] < SWITCH_ACCELERATION_BOUND
    _, accelerations = commanded_accelerations(record)
    assert max(peaks) < 4.0 * np.percentile(accelerations, 99)


@pytest.mark.slow
@pytest.mark.parametrize(
    "guides, wire, seed",
    [("proxy", None, 16), ("admittance", None, 8), ("proxy", S_BEND, 0), ("admittance", S_BEND, 0)],
)
def test_zone_switches_do_not_jerk_a_fast_operator(guides, wire, seed):
    """A 0.4 m/s operator (five times the default) on the default and the S-bend wire, seeds outside the
    ones first tuned on (16 and 8: the two largest A-to-B switches of seeds 0-19): the commanded
    acceleration at all four switches stays below SWITCH_ACCELERATION_BOUND too. With the proxy this needs
    its braking into the wire's start (PathProxyConfig.end_deceleration): without it the proxy arrived at
    s = 0 at 0.17 m/s and stopped at end_gain times that speed (9.4 m/s^2 as the ring left the wire). At
    the A-to-B switch it needs an operator that slows into the corner at p_A (corner_acceleration_m_per_s2)
    and whose tracking error has a rate (tracking_error_smoothing_s): before, seeds 7-19 reached up to
    12.6 m/s^2 there, the hand turning 110 degrees at 0.4 m/s within 40 ms and its Ornstein-Uhlenbeck error
    stepping its force at the 1 kHz rate, through zone A's lower damping towards p_A (Eq. 50, 14 N s/m).
    benchmarks/switch_survey.py runs seeds 0-19 (docs/buzzwire.md)."""
    scenario = load_scenario(guides=guides, duration_s=14.0)
    scenario.operator.seed, scenario.operator.preferred_speed_m_per_s = seed, 0.4
    if wire is not None:
        scenario.wire.csv = wire
    metrics, record, _ = run_buzzwire(scenario)
    assert metrics["completed"] and metrics["zone_sequence"] == ["A", "B", "C", "B", "A"]
    peaks = switch_accelerations(record)
    assert len(peaks) == 4 and max(peaks) < SWITCH_ACCELERATION_BOUND


@pytest.mark.slow
@pytest.mark.parametrize("guides", ["admittance", "proxy"])
def test_zone_switches_draw_on_the_energy_tank(guides):
    """The zone switches put into the guide springs no more than the virtual damping has dissipated plus
    the tank's capacity (switch_energy_max_J, 5 mJ), at every sample, and the tank stays within
    [0, capacity]; the hand's port energy never goes negative (the passivity observer: the robot gives back
    no more than it received). Measured: the A->B switch puts in 15.6 mJ, all of it covered by dissipation."""
    metrics, record, setup = run(guides)
    capacity = setup.scenario.zones.switch_energy_max_J
    assert np.all(record["switch_energy"] <= capacity + record["tank_credit"] + 1e-9)
    assert np.all(record["energy_tank"] >= -1e-12) and np.all(record["energy_tank"] <= capacity + 1e-12)
    assert len(switch_energies(record)) == 4 and max(switch_energies(record)) > 0  # switches do inject
    assert metrics["min_port_energy_J"] >= 0.0 and metrics["operator_work_J"] > 0.5


@pytest.mark.slow
def test_an_empty_tank_slows_the_blend():
    """With a 0.1 mJ tank the first switch (A->B, which puts energy into the springs) blends slower than
    blend_time, as the dissipation refills the tank, and the bound holds all along."""
    scenario = load_scenario(guides="proxy", duration_s=3.0)
    scenario.zones.switch_energy_max_J = 1e-4
    _, record, setup = run_buzzwire(scenario)
    assert np.all(record["switch_energy"] <= 1e-4 + record["tank_credit"] + 1e-9)
    (start, end), *_ = switch_windows(record)
    blend = end - start - RECORD_PERIOD_S - SWITCH_SETTLING_S
    assert blend > 1.5 * setup.scenario.zones.blend_time_s


def test_switch_acceleration_metric_on_a_known_record():
    """A commanded velocity step of 0.02 m/s in one 1 ms step is 20 m/s^2; it counts at a switch only
    inside the switch's window (one record period before it to blend + settling after)."""
    t = np.arange(0.0, 2.0, 0.001)
    V = np.zeros((len(t), 6))
    V[t >= 0.5, 3] += 0.02  # at the switch
    V[t >= 1.5, 4] += 0.05  # far from any switch: 50 m/s^2
    zone_t = np.arange(0.0, 2.0, RECORD_PERIOD_S)
    weight = np.where((zone_t >= 0.5) & (zone_t < 0.65), 0.5, 1.0)  # a blend of 0.15 s
    record = {"commanded_t": t, "commanded_V_WV": V, "t": zone_t, "zone": np.where(zone_t < 0.5, 0, 1)}
    record["blend_weight"] = weight
    assert switch_accelerations(record) == [pytest.approx(20.0)]
    _, accelerations = commanded_accelerations(record)
    assert accelerations.max() == pytest.approx(50.0)


@pytest.mark.slow
def test_without_guides_the_same_operator_touches_the_wire():
    """Seed 0 without guides: the operator's few millimetres of tracking error make the ring touch."""
    metrics, _, setup = run("none")
    assert metrics["contacts"] > 0
    assert metrics["max_path_error_m"] > setup.scenario.wire.clearance_m()


@pytest.mark.slow
def test_fast_operator_never_exceeds_the_path_speed_bound():
    """An operator who means to go at 0.4 m/s: on the wire the proxy's s_dot never exceeds the Eq. 42 bound
    and reaches it. The tolerance, 1 %, is one control step's change of the bound: s_dot is bounded by the
    bound at the previous step, sampled here against the bound at the current one (measured: 0.5 %)."""
    metrics, record, _ = run("proxy", speed=0.4, duration=12.0)
    on_wire = record["zone"] == 2
    bound = record["path_speed_bound"][on_wire]
    s_dot = np.abs(record["proxy_speed"][on_wire])
    assert np.all(s_dot <= 1.01 * bound)
    assert np.max(s_dot / bound) > 0.99  # the operator did push against it
    assert metrics["contacts"] == 0


@pytest.mark.slow
@pytest.mark.parametrize(
    "guides, seed, held",
    [("proxy", 13, True), ("admittance", 8, True), ("admittance", 8, False)],
    ids=["proxy seed 13", "admittance seed 8", "admittance seed 8, the paper's law"],
)
def test_a_fast_operator_s_ring_keeps_its_own_path_speed_bound(guides, seed, held):
    """0.4 m/s operators of seeds outside 0-3: the ring's own path rate on the wire, which the virtual robot
    holds to the local Eq. 42 bound (zones.on_wire_path_speed_limit), stays within 6 % of that bound at the
    ring's s and reaches it. The 6 % is the arm: it follows the virtual robot some 5-10 ms behind, and where
    the joint bound falls steeply along the wire (up to 5 % in 10 ms at these speeds) the ring still moves at
    the speed its command had a few ms before (over seeds 0-19, benchmarks/switch_survey.py: at most 4.3 %).
    With the paper's law (the bound on the proxy only) the hand pushes the admittance ring 25-30 % past it."""
    scenario = load_scenario(guides=guides, duration_s=8.0)
    scenario.operator.seed, scenario.operator.preferred_speed_m_per_s = seed, 0.4
    scenario.zones.on_wire_path_speed_limit = held
    metrics, _, _ = run_buzzwire(scenario)
    assert metrics["contacts"] == 0
    if held:
        assert 0.99 < metrics["max_path_speed_ratio"] < 1.06
    else:
        assert metrics["max_path_speed_ratio"] > 1.15


@pytest.mark.slow
def test_a_second_wire_works_from_its_csv():
    """The S-bend wire, given only as a CSV, is done without contact and with the same zone sequence."""
    metrics, _, setup = run("proxy", wire=S_BEND)
    assert setup.path.length == pytest.approx(0.30, rel=0.05)
    assert metrics["completed"] and metrics["contacts"] == 0
    assert metrics["zone_sequence"] == ["A", "B", "C", "B", "A"]


@pytest.mark.slow
@pytest.mark.parametrize("guides", ["admittance", "proxy"])
def test_joint_speeds_stay_within_the_bound_on_a_hard_wire_with_a_fast_operator(guides):
    """The S-bend wire with a 0.4 m/s operator: the virtual robot's joint speeds stay within the 1 rad/s of
    Eq. 39 by default (the whole joint velocity is capped), and exceed it with the paper's task-only bound
    (enforce_joint_speed false, and the on-wire path-speed limit off, which holds the ring's path rate to
    Eq. 42 and so its joint speeds too), so the cap is what keeps them there."""
    wire = S_BEND
    peaks = {}
    for enforce in (True, False):
        scenario = load_scenario(guides=guides, duration_s=8.0)
        scenario.wire.csv, scenario.operator.preferred_speed_m_per_s = wire, 0.4
        scenario.admittance.enforce_joint_speed = enforce
        scenario.zones.on_wire_path_speed_limit = enforce
        metrics, _, _ = run_buzzwire(scenario)
        peaks[enforce] = metrics["max_joint_speed_rad_s"]
    assert peaks[True] <= 1.0 + 1e-9
    assert peaks[False] > 1.0


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("  wall_stiffness: 2000.0\n", "  wall_stiffnes: 2000.0\n", "wall_stiffnes"),
        ("guides: proxy", "guides: [proxy", "scenario file .*broken.yaml"),
        ("start_W: [0.55, -0.2, 0.35]", "start_W: [0.55, -0.2]", "wire.start_W must be three finite numbers"),
        ("ring_inner_radius_m: 0.008", "ring_inner_radius_m: 0.001", "wire clearance must be positive"),
        (
            "  damping: 20.0\n",
            "  damping: -20.0\n",
            "admittance.damping must be a positive number, got -20.0",
        ),
        ("guides: proxy", "guides: magnet", "guides must be one of .*'magnet'"),
        ("num_kernels: 40", "num_kernels: 400", "has 401 points, too few for num_kernels=400"),
        ("  hysteresis_m: 0.003", "  hysteresis_m: 0.05", "zones.hysteresis_m must be in \\[0, approach"),
    ],
)
def test_bad_scenario_files_name_the_field(tmp_path, old, new, message):
    """Each broken scenario file raises ValueError naming the field."""
    text = scenario_yaml(load_scenario())  # every field, as `vg-drake scenario buzzwire` prints it
    assert old in text
    broken = tmp_path / "broken.yaml"
    broken.write_text(text.replace(old, new))
    scenario_error = pytest.raises(ValueError, match=message)
    with scenario_error:
        scenario = load_scenario(str(broken))
        scenario.wire.make_path()


def test_missing_scenario_file_and_unknown_override():
    """A scenario path that does not exist, and an override of no field, are refused."""
    with pytest.raises(ValueError, match=r"scenario file 'nowhere\.yaml' does not exist"):
        load_scenario("nowhere.yaml")
    with pytest.raises(ValueError, match="unknown scenario field 'speed'"):
        load_scenario(speed=1.0)


def test_replay_renders_in_a_headless_browser(tmp_path):
    """A short run recorded in Meshcat writes a self-contained HTML replay; headless Chromium renders it,
    the screenshot is a scene, not a blank page (many distinct colours), and the task is in view: the wire
    and the ring beside its start are visible by their colours."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed (.ci/run installs Debian's chromium)")
    from pydrake.geometry import StartMeshcat

    meshcat = StartMeshcat()
    # 0.3 s: the operator's reach (7.8 cm in its Fitts time, 0.75 s for seed 0) is under way, the ring
    # face-on near its start; once at p_A the ring turns edge-on to thread onto the wire.
    scenario = replace(load_scenario(guides="proxy"), duration_s=0.3)
    run_buzzwire(scenario, meshcat=meshcat)
    html = tmp_path / "replay.html"
    html.write_text(meshcat.StaticHtml())
    assert html.stat().st_size > 100_000
    png = tmp_path / "replay.png"
    # Headless Chromium renders this page in about 5 s; once in a while it hangs instead (a 300 s time-out
    # was hit once here), so a hung attempt is ended and the page loaded again, three times at most.
    outcomes = []
    for attempt in range(3):
        try:
            browser = subprocess.run(
                [
                    chromium,
                    "--headless",
                    "--no-sandbox",
                    "--disable-gpu",
                    "--enable-unsafe-swiftshader",
                    "--no-first-run",
                    "--disable-background-networking",
                    "--disable-component-update",
                    "--disable-sync",
                    f"--user-data-dir={tmp_path / f'profile{attempt}'}",
                    "--window-size=800,600",
                    "--virtual-time-budget=8000",
                    f"--screenshot={png}",
                    html.as_uri(),
                ],
                capture_output=True,
                text=True,
                timeout=90,
            )
        except subprocess.TimeoutExpired:
            outcomes.append("hung for 90 s")
            continue
        outcomes.append((browser.returncode, browser.stderr[-2000:]))
        break
    assert png.is_file() and outcomes[-1][0] == 0, outcomes
    from matplotlib.image import imread

    image = imread(png)[..., :3]
    colours = np.unique((image * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 50
    # The camera is framed on the task: the magenta wire runs across a good part of the view, and the
    # brass ring (told apart from the orange arm by its green-to-red ratio) is a small cluster of pixels
    # where the operator starts, at the wire's start. Measured: 1284 wire pixels over 304 px, 45 ring
    # pixels within 17 px.
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    wire = (r > 0.45) & (b > 0.3) & (g < 0.6 * np.minimum(r, b))
    ring = (r > 0.4) & (g > 0.68 * r) & (g < 0.85 * r) & (b < 0.35 * r)
    wire_y, wire_x = np.nonzero(wire)
    ring_y, ring_x = np.nonzero(ring)
    assert wire.sum() > 500 and np.ptp(wire_x) > 150, (wire.sum(), np.ptp(wire_x))
    assert ring.sum() >= 8, ring.sum()
    assert np.ptp(ring_x) < 40 and np.ptp(ring_y) < 40, (np.ptp(ring_x), np.ptp(ring_y))
    start = np.argmin(np.hypot(wire_x - ring_x.mean(), wire_y - ring_y.mean()))
    assert np.hypot(wire_x[start] - ring_x.mean(), wire_y[start] - ring_y.mean()) < 60
