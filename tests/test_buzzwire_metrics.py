"""The Buzz-Wire metrics mean what their names say: the tracking error leaves out the entry transient
(reported apart), the path speed is compared with the local Eq. 42 bound, the start transient is apart from
the run's commanded acceleration, sim_time_s is exact; and the tracking error tells the guides apart."""

import functools

import numpy as np
import pytest

from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.metrics import (
    ENTRY_TRANSIENT_S,
    START_TRANSIENT_S,
    buzzwire_metrics,
    entry_windows,
)
from vg_drake.tasks.buzzwire.recorder import RECORD_PERIOD_S
from vg_drake.tasks.buzzwire.scenario import load_scenario
from vg_drake.tasks.buzzwire.setup import buzzwire_setup
from vg_drake.tasks.buzzwire.zones import Zone


@functools.cache
def setup():
    return buzzwire_setup(load_scenario())


def synthetic_record() -> dict:
    """4 s at the record period: zone A, then C from 1.0 s to 3.0 s, B, and C again from 3.5 s to 3.8 s.
    The distance is 5 mm just after each entry and 1 mm (first visit) / 2 mm (second) otherwise; the
    ring's path rate is half the local bound, 0.9 of it at one sample; the commanded velocity steps by
    0.03 m/s at 2 ms (the start: 30 m/s^2) and by 0.004 m/s at 2 s (4 m/s^2)."""
    t = np.arange(0.0, 4.0, RECORD_PERIOD_S)
    zone = np.full(len(t), int(Zone.A))
    zone[(t >= 1.0 - 1e-9) & (t < 3.0 - 1e-9)] = int(Zone.C)
    zone[(t >= 3.0 - 1e-9) & (t < 3.5 - 1e-9)] = int(Zone.B)
    zone[(t >= 3.5 - 1e-9) & (t < 3.8 - 1e-9)] = int(Zone.C)
    distance = np.where(t < 3.0, 0.001, 0.002)
    distance[(t >= 1.0 - 1e-9) & (t < 1.05)] = 0.005
    bound = np.full(len(t), 0.2)
    rate = 0.5 * bound
    rate[150] = 0.9 * bound[150]
    commanded_t = np.arange(0.0, 4.0, 0.001)
    V = np.zeros((len(commanded_t), 6))
    V[commanded_t >= 0.002 - 1e-9, 3] += 0.03
    V[commanded_t >= 2.0 - 1e-9, 3] += 0.004
    n = len(t)
    return {
        "t": t,
        "zone": zone,
        "distance": distance,
        "progress": np.zeros(n),
        "force": np.zeros((n, 3)),
        "port_energy": np.zeros(n),
        "switch_energy": np.zeros(n),
        "blend_weight": np.ones(n),
        "path_speed": rate,
        "path_rate": rate,
        "local_path_speed_bound": bound,
        "joint_speed": np.zeros((n, 7)),
        "commanded_t": commanded_t,
        "commanded_V_WV": V,
    }


def test_entry_windows_cover_the_first_half_second_of_each_visit():
    """Samples within ENTRY_TRANSIENT_S of the latest entry into zone C: 1.0-1.49 s, and the whole of the
    second, 0.3 s visit; nothing in zones A and B."""
    record = synthetic_record()
    t, window = record["t"], entry_windows(record)
    expected = ((t >= 1.0 - 1e-9) & (t < 1.0 + ENTRY_TRANSIENT_S - 1e-9)) | (
        (t >= 3.5 - 1e-9) & (t < 3.8 - 1e-9)
    )
    np.testing.assert_array_equal(window, expected)


def test_metrics_of_a_known_record():
    """On the synthetic record: the second visit is all entry, so the tracking samples are the first
    visit's after 1.5 s (1 mm); the entry error is the 5 mm spike; the path-speed ratio is 0.9; the
    start's 30 m/s^2 is reported apart from the run's 4 m/s^2; sim_time_s is what it is given."""
    metrics = buzzwire_metrics(synthetic_record(), setup(), 4.0, 2.0)
    assert metrics["max_path_error_m"] == pytest.approx(0.001)
    assert metrics["rms_path_error_m"] == pytest.approx(0.001)
    assert metrics["entry_path_error_m"] == pytest.approx(0.005)
    assert metrics["max_path_speed_ratio"] == pytest.approx(0.9)
    assert metrics["start_commanded_acceleration_mps2"] == pytest.approx(30.0)
    assert metrics["max_commanded_acceleration_mps2"] == pytest.approx(4.0)
    assert START_TRANSIENT_S > 0.002
    assert metrics["sim_time_s"] == 4.0 and metrics["realtime_factor"] == 2.0


@pytest.mark.slow
def test_tracking_error_tells_the_on_wire_guides_apart():
    """Seed 0, 20 s: the entry error is the same in both guided modes to 0.1 % (the ring comes onto the
    wire the same way, through zones A and B; its largest error falls a few ms into zone C, where the guides
    begin to differ: 4.127 and 4.130 mm), but the tracking error after the entry is not: the proxy's stiff
    tracking keeps the ring nearer the wire than the tangent guide (measured: 1.27 mm and 3.10 mm); both
    stay below the clearance; the path rate stays within the local Eq. 42 bound; sim_time_s is exactly
    the duration."""
    results = {}
    for guides in ("admittance", "proxy"):
        results[guides], _, run_setup = run_buzzwire(load_scenario(guides=guides, duration_s=20.0))
    admittance, proxy = results["admittance"], results["proxy"]
    assert admittance["entry_path_error_m"] == pytest.approx(proxy["entry_path_error_m"], rel=1e-3)
    assert proxy["max_path_error_m"] < 0.8 * admittance["max_path_error_m"]
    assert admittance["max_path_error_m"] < run_setup.scenario.wire.clearance_m()
    for metrics in results.values():
        assert metrics["max_path_error_m"] < metrics["entry_path_error_m"]
        assert metrics["max_path_speed_ratio"] <= 1.0
        assert metrics["sim_time_s"] == 20.0
        assert metrics["max_commanded_acceleration_mps2"] < metrics["start_commanded_acceleration_mps2"]


def test_the_live_ring_progress_agrees_with_the_whole_record():
    """RingProgress fed a record in chunks of every size (as a person's run feeds it every 0.1 s) says at
    each chunk's end what ring_done and count_contacts say of the record so far: random zones, path
    positions and distances, seeded."""
    from types import SimpleNamespace

    from vg_drake.tasks.buzzwire.metrics import RingProgress, count_contacts, ring_done
    from vg_drake.tasks.buzzwire.scenario import load_scenario
    from vg_drake.tasks.buzzwire.setup import buzzwire_setup

    setup = buzzwire_setup(load_scenario())
    rng = np.random.default_rng(7)
    n = 3000
    zone = rng.choice([0, 1, 2], size=n, p=[0.3, 0.2, 0.5]).tolist()
    s = rng.uniform(0.0, setup.path.length, size=n).tolist()
    distance = rng.uniform(0.0, 2 * setup.scenario.wire.clearance_m(), size=n).tolist()
    progress, end = RingProgress(setup), 0
    for size in rng.integers(1, 60, size=200):
        end = min(n, end + int(size))
        progress.update(SimpleNamespace(zone=zone[:end], s=s[:end], distance=distance[:end]))
        assert progress.done == bool(ring_done(zone[:end], s[:end], setup)[-1])
        clearance = setup.scenario.wire.clearance_m()
        assert progress.contacts == count_contacts(zone[:end], distance[:end], clearance)
    assert end == n and progress.reached_end
