"""The record-and-replay method of benchmarks/buzzwire_ceiling.py: its replay is the same run as the one it
recorded, and its check of that fails when the replay is not. Each case runs in a subprocess, since the
method patches Drake's LeafSystem for the whole process."""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        cwd=BENCHMARKS,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_the_replay_reads_the_recorded_values(tmp_path):
    """A short default run replays with every checked value (the plant's among them) equal bitwise."""
    report = tmp_path / "ceiling.json"
    result = _run(
        f"""
        import sys
        sys.argv = ["buzzwire_ceiling.py", "--duration", "0.3", "--json", {str(report)!r}]
        import buzzwire_ceiling
        buzzwire_ceiling.main()
        """
    )
    assert result.returncode == 0, result.stderr
    values = json.loads(report.read_text())
    # 300 steps, a check on every 50th call of each of the ~20 callbacks of a step, several reads each.
    assert values["values_compared"] > 100
    assert values["wrapped_callbacks"] > 20


def test_a_replay_that_departs_from_the_recording_is_caught(tmp_path):
    """Moving the replayed joint state of the virtual robot by 1e-9 rad makes the benchmark fail."""
    result = _run(
        f"""
        import sys
        sys.argv = ["buzzwire_ceiling.py", "--duration", "0.3", "--json", {str(tmp_path / "c.json")!r}]
        import buzzwire_ceiling as benchmark
        restore, start = benchmark._RESTORE["discrete"], benchmark.RecordReplay.start
        phases = []  # False while recording, then True

        def perturbed(out, values):
            if phases[-1] and len(values[0]) == 14:  # [q_v; v_v] of the virtual robot
                values = [values[0] + 1e-9, *values[1:]]
            restore(out, values)

        def started(self, replaying):
            phases.append(replaying)
            start(self, replaying)

        benchmark._RESTORE["discrete"] = perturbed
        benchmark.RecordReplay.start = started
        benchmark.main()
        """
    )
    assert result.returncode != 0
    assert "read another value" in result.stdout + result.stderr
