"""A person does the Buzz-Wire task at the Meshcat page (``vg-drake buzzwire --interactive``): a gamepad or
the keyboard pushes the ring (:class:`vg_drake.systems.interactive_hand.TeleopHand`), the guides do what
they do for the simulated operator, and the run lasts until the task is done (the ring went along the whole
wire and is back in zone A), the person presses Finish (F), or Ctrl-C. The page shows the zone, the time
and the contacts so far and, at the end, the metrics (:class:`vg_drake.diagrams.visualization.PlayPage`).
"""

from vg_drake.diagrams.visualization import PlayPage
from vg_drake.human.teleop import TeleopConfig
from vg_drake.realtime import Stop
from vg_drake.tasks.buzzwire.diagram import CHUNK_S, run_buzzwire
from vg_drake.tasks.buzzwire.metrics import RingProgress
from vg_drake.tasks.buzzwire.scenario import BuzzWireScenario
from vg_drake.tasks.buzzwire.zones import Zone

_TELEOP = TeleopConfig()
HOW_TO_PLAY = f"""How to play: take the ring from where it starts onto the wire, along it to the far end,
back, and off the wire again, touching the wire as little as you can.
  Push the ring (a force: let go and it stops) along the axes drawn at the start, x red, y green, z blue:
    keyboard  D / A: +x / -x    W / S: +y / -y    E / Q: +z / -z (towards you / away, across the wire's plane)
    gamepad   left stick: x and y    right stick up / down: +z / -z (press a button first to wake it)
  A key or a full stick pushes {_TELEOP.force_N:g} N; together at most {_TELEOP.max_force_N:g} N.
  The scene: the wire magenta, zone B (the guide pulls the ring onto the wire) the blue sphere at its start,
  zone A's wall the red plane, your push the green arrow at the ring.
  The panel (Open Controls) shows the zone, the time and the contacts; the run ends when you are back in
  zone A after the far end, or when you press Finish (F) or Ctrl-C here."""
SLIDERS_HOW_TO_PLAY = """How to play with the sliders: under Open Controls, "hand x/y/z [m]" move your hand
from the ring's start (the wire's frame is not theirs: they are W's x, y, z); the hand pulls the ring
through the simulated operator's hand impedance. Finish (F) or Ctrl-C here ends the run."""
ZONE_HINTS = {
    Zone.A: "A (free: bring the ring to the blue sphere)",
    Zone.B: "B (the guide pulls the ring onto the wire)",
    Zone.C: "C (on the wire: push along it)",
}
STATUS_PERIOD_S = 0.5  # how often the page's status lines are renewed [s of simulated time]


def status_lines(t: float, record, progress: RingProgress) -> list[str]:
    """The page's status during a run: the zone, the time and the contacts so far (``progress``, the run's,
    at the record's last sample)."""
    zone = Zone(record.zone[-1]) if record.zone else Zone.A
    return [f"zone {ZONE_HINTS[zone]}", f"time {t:.1f} s", f"contacts {progress.contacts}"]


def final_lines(metrics: dict, ended_by: str) -> list[str]:
    """The page's lines at the end: how it ended and the metrics."""
    done = f"done in {metrics['completion_time_s']:.1f} s" if metrics["completed"] else "not completed"
    error = metrics["max_path_error_m"]
    return [
        f"{done} ({ended_by})",
        f"contacts {metrics['contacts']}",
        f"largest path error {1e3 * error:.1f} mm" if error is not None else "never on the wire",
        f"zones {' '.join(metrics['zone_sequence'])}",
    ]


def play_buzzwire(
    scenario: BuzzWireScenario,
    meshcat,
    *,
    hand: str = "gamepad",
    realtime_rate: float | None = None,
    person=None,
) -> tuple[dict, dict, object]:
    """A person's run (module doc) of ``scenario`` (its ``duration_s`` the longest it may last) at
    ``meshcat``'s page; returns the metrics (with ``ended_by``: "complete", "finish", "interrupted" or
    "time"), the record and the setup. ``person(t, record)``, when given, is called after every chunk: a
    scripted person (tests drive the page's own controls with it)."""
    page = PlayPage(meshcat)
    every = max(1, round(STATUS_PERIOD_S / CHUNK_S))
    chunks = [0]
    with Stop() as stop:

        def on_chunk(t: float, record, progress) -> bool:
            if person is not None:
                person(t, record)
            chunks[0] += 1
            if chunks[0] % every == 0:
                page.show(status_lines(t, record, progress))
            return stop.requested or page.finish_requested()

        metrics, record, setup = run_buzzwire(
            scenario,
            meshcat=meshcat,
            interactive=True,
            until_complete=True,
            realtime_rate=realtime_rate,
            hand=hand,
            on_chunk=on_chunk,
        )
    if metrics["completed"]:
        ended_by = "complete"
    elif stop.requested:
        ended_by = "interrupted"
    else:
        ended_by = "finish" if page.finish_requested() else "time"
    metrics["ended_by"] = ended_by
    page.show(final_lines(metrics, ended_by))
    return metrics, record, setup
