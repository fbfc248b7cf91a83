"""Ctrl-C as a person presses it at a terminal (SIGINT to the command's whole process group): the long
commands stop at once with exit 130 and one line, keep what they finished, and print no worker's or
solver's traceback."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _as_a_terminal_starts_it() -> None:
    """A terminal's foreground job starts with Ctrl-C at its default disposition. Where pytest itself runs
    with SIGINT ignored (a background job of a script: ``cmd &`` in a shell without job control), its
    children would inherit the ignored signal and Python would leave it ignored."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def interrupt(argv: list[str], ready, log: Path, timeout_s: float = 240.0) -> tuple[int, str, float]:
    """Runs ``vg-drake argv`` in its own session (as a terminal's foreground job: Ctrl-C at its default),
    its stderr into ``log``, sends SIGINT to its process group once ``ready(stderr so far)`` is true, and
    returns the exit status, stderr and how long it took to end after the signal [s]."""
    command = [sys.executable, "-m", "vg_drake.cli", *argv]
    with open(log, "w") as stream:
        process = subprocess.Popen(
            command,
            cwd=ROOT,
            stdout=subprocess.DEVNULL,
            stderr=stream,
            text=True,
            start_new_session=True,
            preexec_fn=_as_a_terminal_starts_it,
        )
        deadline = time.monotonic() + timeout_s
        while not ready(log.read_text()) and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.2)
        assert process.poll() is None, "the command ended before it could be interrupted"
        os.killpg(process.pid, signal.SIGINT)
        sent = time.monotonic()
        process.wait(timeout=60)
    return process.returncode, log.read_text(), time.monotonic() - sent


def test_ctrl_c_stops_a_study_with_one_line_and_keeps_its_rows(tmp_path):
    """A study interrupted after its first row: exit 130 within 15 s, "interrupted" its last line, no
    traceback from the workers (they ignore the terminal's Ctrl-C; the command ends them), the rows written
    kept."""
    study = tmp_path / "study.yaml"
    study.write_text("task: approach\ngrid:\n  guides: [none, guided]\n  operator.seed: {range: [0, 10]}\n")
    out = tmp_path / "out"

    def rows() -> list:
        return list((out / "runs").glob("*.parquet")) if (out / "runs").is_dir() else []

    argv = ["study", str(study), "--out", str(out), "--workers", "2"]
    code, err, took = interrupt(argv, lambda _: bool(rows()), tmp_path / "err.log")
    assert code == 130 and took < 15.0
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "vg-drake study: interrupted"
    assert 1 <= len(rows()) < 20


def test_ctrl_c_stops_the_passivity_analysis_at_once(tmp_path):
    """`vg-drake passivity` interrupted while it solves (after its first progress line): exit 130 within
    2 s, no traceback, no solver chatter (no --verbose), and --json's file not touched."""
    json_file = tmp_path / "rows.json"
    json_file.write_text("kept")
    argv = ["passivity", "--json", str(json_file)]
    code, err, took = interrupt(argv, lambda text: "[1]" in text, tmp_path / "err.log")
    assert code == 130 and took < 2.0
    assert "Traceback" not in err and "LOG ERROR" not in err and "Clarabel" not in err
    assert err.strip().splitlines()[-1] == "vg-drake passivity: interrupted"
    assert json_file.read_text() == "kept"


def test_ctrl_c_ends_a_persons_run_and_keeps_it(tmp_path):
    """Ctrl-C during `vg-drake buzzwire --interactive` ends the person's run at the next 0.1 s chunk: exit
    130, and the run is written (ended_by "interrupted") as Finish would write it."""
    import json

    out = tmp_path / "run.json"
    argv = ["buzzwire", "--interactive", "--browser-timeout", "0", "--no-keep-open", "--json", str(out)]
    started = []

    def playing(text: str) -> bool:  # a second into the run
        if "the run is on" in text and not started:
            started.append(time.monotonic())
        return bool(started) and time.monotonic() - started[0] > 1.0

    code, err, took = interrupt(argv, playing, tmp_path / "err.log")
    assert code == 130 and took < 5.0 and "Traceback" not in err
    (run,) = json.loads(out.read_text())
    assert run["ended_by"] == "interrupted" and not run["completed"] and run["sim_time_s"] > 0.5
