"""The Buzz-Wire run's metrics (:func:`buzzwire_metrics`, the metrics table of docs/buzzwire.md) from a
recorded run, and the commanded tool acceleration over the run and around the zone switches."""

import numpy as np

from vg_drake.diagrams.simulation import END_TOLERANCE_M
from vg_drake.tasks.buzzwire.recorder import RECORD_PERIOD_S
from vg_drake.tasks.buzzwire.setup import BuzzWireSetup
from vg_drake.tasks.buzzwire.zones import Zone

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


def count_contacts(zone, distance, clearance_m: float) -> int:
    """How many times the ring touched the wire: the runs of samples on the wire (zone C) with the ring's
    centre farther than the clearance from the wire's axis."""
    zone, distance = np.asarray(zone), np.asarray(distance)
    touching = (zone == int(Zone.C)) & (distance > clearance_m)
    return int(np.sum(touching[1:] & ~touching[:-1]) + (touching[0] if len(touching) else 0))


def entry_windows(record: dict) -> np.ndarray:
    """Per record sample, whether it lies within ENTRY_TRANSIENT_S after the ring last came onto the wire
    (the zone turned C): the entry transient, reported apart from the tracking on the wire."""
    t, on_wire = record["t"], record["zone"] == int(Zone.C)
    entries = t[np.flatnonzero(on_wire & ~np.concatenate([[False], on_wire[:-1]]))]
    if not entries.size:
        return np.zeros(len(t), dtype=bool)
    last_entry = entries[np.clip(np.searchsorted(entries, t, side="right") - 1, 0, None)]
    return on_wire & (t >= last_entry) & (t - last_entry < ENTRY_TRANSIENT_S - 1e-9)


def buzzwire_metrics(
    record: dict, setup: BuzzWireSetup, sim_time_s: float, wall_time_s: float, by_ring: bool = False
) -> dict:
    """The metrics of a recorded run (the metrics table of docs/buzzwire.md), and the commanded tool
    acceleration over the run and around the zone switches. The run is complete when the simulated operator's
    route is (:func:`task_done`), or, ``by_ring`` (a person's run: no route), when the ring went along the
    whole wire and is back in zone A (:func:`ring_done`)."""
    t, zone, distance = record["t"], record["zone"], record["distance"]
    dt = RECORD_PERIOD_S
    on_wire = zone == int(Zone.C)
    entering = entry_windows(record)
    tracking = on_wire & ~entering
    contacts = count_contacts(zone, distance, setup.scenario.wire.clearance_m())
    finished = ring_done(zone, record["s"], setup) if by_ring else task_done(record["progress"], zone, setup)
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


def ring_done(zone: np.ndarray, s: np.ndarray, setup: BuzzWireSetup) -> np.ndarray:
    """Per sample, whether a person's run is done: the ring has been on the wire within END_TOLERANCE_M of
    its end and is back in zone A since."""
    zone, s = np.asarray(zone), np.asarray(s)
    at_end = (zone == int(Zone.C)) & (s >= setup.path.length - END_TOLERANCE_M)
    reached = np.maximum.accumulate(at_end) if at_end.size else at_end
    return reached & (zone == int(Zone.A))


class RingProgress:
    """A person's run as it goes: what :func:`ring_done` and :func:`count_contacts` say of the record's
    last sample, kept up sample by sample (:meth:`update` reads only the samples added since its last call,
    so a run of an hour is not read again at every chunk)."""

    def __init__(self, setup: BuzzWireSetup):
        self._end = setup.path.length - END_TOLERANCE_M
        self._clearance = setup.scenario.wire.clearance_m()
        self._seen, self._touching = 0, False
        self.reached_end, self.contacts, self.done = False, 0, False

    def update(self, record) -> None:
        """Reads the samples the live :class:`~vg_drake.tasks.buzzwire.recorder.Record` gained."""
        new = slice(self._seen, None)
        for zone, s, distance in zip(record.zone[new], record.s[new], record.distance[new], strict=True):
            on_wire = zone == int(Zone.C)
            touching = on_wire and distance > self._clearance
            self.contacts += touching and not self._touching
            self._touching = touching
            self.reached_end = self.reached_end or (on_wire and s >= self._end)
            self.done = self.reached_end and zone == int(Zone.A)
        self._seen = len(record.zone)


def task_done(progress: np.ndarray, zone: np.ndarray, setup: BuzzWireSetup) -> np.ndarray:
    """Per sample, whether the task is done: the operator's route is complete and the ring is back in
    zone A."""
    return (np.asarray(progress) >= setup.route.length - 1e-3) & (np.asarray(zone) == int(Zone.A))
