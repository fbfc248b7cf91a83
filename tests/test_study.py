"""Studies: a study file expands into runs (errors name the field), the runs go to a 2-worker Dask
LocalCluster and give the same metrics bit for bit as in-process and serial runs, a study resumes where it
stopped, a killed worker's run is retried, a failing run is recorded; the summary's statistics against
scipy and numpy; the command line."""

import json
import math
import os
from pathlib import Path

import cloudpickle
import numpy as np
import pandas as pd
import pytest
import scipy.stats

from vg_drake import cli
from vg_drake.scenarios import scenario_yaml
from vg_drake.study.runner import read_results, run_cell, run_study
from vg_drake.study.spec import load_study, scenario_key
from vg_drake.study.summary import compare_modes, group_statistics, mode_table, write_summary
from vg_drake.tasks.buzzwire.diagram import run_buzzwire
from vg_drake.tasks.buzzwire.scenario import load_scenario

# The cells below run in worker processes: pickle this module's functions by value.
cloudpickle.register_pickle_by_value(__import__(__name__))

SMALL = """name: small
base:
  duration_s: 0.3
grid:
  guides: [none, proxy]
  operator.seed: {range: [0, 2]}
"""


def write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_study_file_expands_into_its_grid_with_repetitions(tmp_path):
    """2 modes x 3 speeds x a seed range of 2, twice: 24 runs, each repetition another operator (seed +
    1000), every key distinct and the same when the file is read again; a relative wire CSV is the study
    folder's."""
    csv = Path(load_scenario().wire.csv.replace("package://vg_drake", "models")).read_text()
    (tmp_path / "wire.csv").write_text(csv)
    path = write(
        tmp_path,
        "base: {duration_s: 1.0, wire: {csv: wire.csv}}\nrepetitions: 2\ngrid:\n  guides: [none, proxy]\n"
        "  operator.preferred_speed_m_per_s: [0.05, 0.08, 0.1]\n  operator.seed: {range: [3, 5]}\n",
    )
    study = load_study(path)
    assert len(study.runs) == 24 and study.name == "study"
    assert study.factors == ["guides", "operator.preferred_speed_m_per_s", "operator.seed"]
    seeds = sorted({run.scenario.operator.seed for run in study.runs})
    assert seeds == [3, 4, 1003, 1004]
    assert len({run.key for run in study.runs}) == 24
    assert [run.key for run in load_study(path).runs] == [run.key for run in study.runs]
    assert all(run.scenario.wire.csv == str((tmp_path / "wire.csv").resolve()) for run in study.runs)
    assert all(run.scenario.duration_s == 1.0 for run in study.runs)
    assert scenario_key(study.runs[0].scenario) == study.runs[0].key


@pytest.mark.parametrize(
    "text, message",
    [
        ("grids: {guides: [none]}\n", "unknown fields \\['grids'\\]"),
        ("grid: {guides: none}\n", "grid.guides must be a non-empty list"),
        ("grid: {operator.seed: {range: [0]}}\n", "grid.operator.seed: range must be"),
        ("grid: {operator.speed: [0.1]}\n", "unknown scenario field 'operator.speed'"),
        ("grid: {guides: [magnet]}\n", "guides must be one of"),
        ("repetitions: 0\n", "'repetitions' must be a positive integer"),
        ("base: {admittance: {damping: -1.0}}\ngrid: {guides: [none]}\n", "damping must be a positive"),
        ("runs: [{guides: proxy}, {guides: proxy}]\n", "same scenario twice"),
        ("", "defines no runs"),
        ("name: nothing\nbase: {duration_s: 1.0}\n", "defines no runs"),
        ("grid: {}\n", "'grid' is empty"),
        ("runs: []\n", "'runs' is empty"),
    ],
)
def test_bad_study_files_name_the_field(tmp_path, text, message):
    with pytest.raises(ValueError, match=message):
        load_study(write(tmp_path, text))


def wire_csv(points) -> str:
    return "x,y,z\n" + "".join(f"{x:.9g},{y:.9g},{z:.9g}\n" for x, y, z in points)


def straight(n: int, length: float = 0.3) -> np.ndarray:
    return np.column_stack([np.linspace(0.0, length, n), np.zeros(n), np.zeros(n)])


@pytest.mark.parametrize(
    "points, message",
    [
        (straight(10), r"has 10 points, too few"),
        (np.zeros((60, 3)), r"row 3 repeats the point of row 2"),
        (np.vstack([straight(40, 0.2), straight(40, 0.2)[::-1][1:]]), r"cannot be fitted.*turns back"),
        (straight(60) + np.array([500.0, 0.0, 0.0]), r"reaches 5\d\d m from the arm's base"),
    ],
    ids=["10 points", "all equal", "doubles back", "500 m away"],
)
def test_an_unfittable_wire_is_refused_when_the_study_is_loaded(tmp_path, points, message):
    """Each wire that no run could use fails load_study (before any cluster), naming the run and the CSV."""
    (tmp_path / "bad.csv").write_text(wire_csv(points))
    path = write(tmp_path, "grid: {guides: [none, proxy]}\nruns: [{wire.csv: bad.csv}]\n")
    with pytest.raises(ValueError, match=r"study run .*wire.csv '.*bad\.csv'.*" + message):
        load_study(path)


def test_a_run_s_key_covers_its_wire_s_content_and_the_package_version(tmp_path, monkeypatch):
    """The same study file over a wire CSV changed in place (one point moved 1 mm) gives other keys; so does
    another package version; the same content gives the same keys."""
    csv = Path(load_scenario().wire.csv.replace("package://vg_drake", "models")).read_text()
    (tmp_path / "wire.csv").write_text(csv)
    path = write(tmp_path, "runs: [{wire.csv: wire.csv}]\ngrid: {guides: [none, proxy]}\n")
    keys = [run.key for run in load_study(path).runs]
    lines = csv.splitlines()
    x, y, z = (float(value) for value in lines[50].split(","))
    lines[50] = f"{x},{y + 1e-3},{z}"
    (tmp_path / "wire.csv").write_text("\n".join(lines) + "\n")
    moved = [run.key for run in load_study(path).runs]
    assert not set(moved) & set(keys)
    (tmp_path / "wire.csv").write_text(csv)
    assert [run.key for run in load_study(path).runs] == keys
    monkeypatch.setattr("vg_drake.study.spec.__version__", "99.0")
    assert not set(run.key for run in load_study(path).runs) & set(keys)


def test_runs_on_a_two_worker_cluster_are_bitwise_the_in_process_and_serial_runs(tmp_path):
    """The small study on a 2-worker LocalCluster: four rows with the study's factors, the version and the
    scenario; every metric but the wall-clock ones equals, bit for bit, run_cell in this process and
    run_buzzwire called directly (serially)."""
    study = load_study(write(tmp_path, SMALL))
    table = run_study(study, tmp_path / "out", workers=2)
    assert len(table) == 4 and set(table["error"]) == {""}
    assert {"guides", "operator.seed", "vg_drake_version", "scenario_json", "contacts"} <= set(table)
    timing = {"wall_time_s", "realtime_factor", "worker_wall_time_s"}
    for run in study.runs:
        row = table[table["key"] == run.key].iloc[0]
        local = run_cell(study.task, scenario_yaml(run.scenario), study.until_complete)
        serial, _, _ = run_buzzwire(run.scenario, until_complete=study.until_complete)
        for name, value in local.items():
            if name in timing or name in ("error", "guides", "seed"):
                continue
            expected = ",".join(serial[name]) if name == "zone_sequence" else serial[name]
            assert value == expected, name
            cluster_value = row[name]
            assert (
                (cluster_value is None and value is None)
                or cluster_value == value
                or (isinstance(value, float) and math.isnan(value) and math.isnan(cluster_value))
            ), name


def counting_cell(marker_dir: str):
    def cell(task: str, scenario_yaml: str, until_complete: bool) -> dict:
        Path(marker_dir, f"{os.getpid()}-{len(os.listdir(marker_dir))}-{abs(hash(scenario_yaml))}").touch()
        return run_cell(task, scenario_yaml, until_complete)

    return cell


def test_a_stopped_study_resumes_with_the_runs_not_yet_there(tmp_path):
    """After the whole study, two rows are removed (as if it had stopped there): the rerun runs those two
    only, and the table is whole again."""
    study = load_study(write(tmp_path, SMALL))
    out = tmp_path / "out"
    run_study(study, out, workers=2)
    removed = sorted((out / "runs").glob("*.parquet"))[:2]
    for path in removed:
        path.unlink()
    markers = tmp_path / "markers"
    markers.mkdir()
    table = run_study(study, out, workers=2, cell=counting_cell(str(markers)))
    assert len(os.listdir(markers)) == 2
    assert sorted(table["key"]) == sorted(run.key for run in study.runs)
    assert run_study(study, out, workers=2, cell=counting_cell(str(markers))).shape[0] == 4
    assert len(os.listdir(markers)) == 2  # nothing left to run


def dying_once_cell(marker_dir: str):
    def cell(task: str, scenario_yaml: str, until_complete: bool) -> dict:
        marker = Path(marker_dir, "died")
        if not marker.exists():
            marker.touch()
            os._exit(1)  # the worker process dies mid-run
        return run_cell(task, scenario_yaml, until_complete)

    return cell


def test_a_killed_worker_s_run_is_retried(tmp_path):
    """The first run kills its worker process; Dask restarts the worker and runs it again: every row is
    there without error."""
    study = load_study(write(tmp_path, SMALL))
    table = run_study(study, tmp_path / "out", workers=2, cell=dying_once_cell(str(tmp_path)))
    assert (tmp_path / "died").exists()
    assert len(table) == 4 and set(table["error"]) == {""}


def always_dying_cell(task: str, scenario_yaml: str, until_complete: bool) -> dict:
    if "guides: proxy" in scenario_yaml and "seed: 0\n" in scenario_yaml:
        os._exit(1)  # this run kills its worker every time (a segfault, the OOM killer)
    return run_cell(task, scenario_yaml, until_complete)


def test_a_run_that_kills_its_worker_every_time_is_a_failed_row_and_the_study_finishes(
    tmp_path, monkeypatch, capsys
):
    """One of the four runs kills its worker process each time it starts: after Dask's allowed failures
    (set to 1 here) it is a row whose error names KilledWorker and the deaths; the other three succeed;
    `vg-drake study` writes the summary and exits 1, its last line counting the failure."""
    import dask

    import vg_drake.study.runner as runner

    path = write(tmp_path, SMALL)
    real_run_study = runner.run_study
    monkeypatch.setattr(runner, "run_study", lambda *a, **k: real_run_study(*a, **k, cell=always_dying_cell))
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        code = cli.main(["study", str(path), "--out", str(tmp_path / "out"), "--workers", "2"])
    assert code == 1
    table = read_results(tmp_path / "out")
    failed = table[table["error"] != ""]
    assert len(table) == 4 and len(failed) == 1
    assert failed.iloc[0]["guides"] == "proxy" and failed.iloc[0]["seed"] == 0
    assert "KilledWorker: the run's worker process died 2 times" in failed.iloc[0]["error"]
    assert (tmp_path / "out" / "summary" / "groups.csv").is_file()
    assert "1 of 4 runs failed" in capsys.readouterr().err


def failing_once_cell(marker_dir: str):
    def cell(task: str, scenario_yaml: str, until_complete: bool) -> dict:
        marker = Path(marker_dir, "failed")
        if "guides: proxy" in scenario_yaml and not marker.exists():
            marker.touch()
            raise RuntimeError("a transient failure")
        Path(marker_dir, f"ran-{abs(hash(scenario_yaml))}").touch()
        return run_cell(task, scenario_yaml, until_complete)

    return cell


def test_a_rerun_retries_the_failed_rows_only(tmp_path):
    """A run whose cell raised (a transient failure, no Dask retries) is a failed row; the rerun runs that
    run again, alone, and it succeeds."""
    study = load_study(write(tmp_path, "base: {duration_s: 0.3}\nruns: [{guides: none}, {guides: proxy}]\n"))
    markers = tmp_path / "markers"
    markers.mkdir()
    first = run_study(study, tmp_path / "out", workers=1, cell=failing_once_cell(str(markers)), retries=0)
    assert sorted(first["error"]) == ["", "RuntimeError: a transient failure"]
    assert len(list(markers.glob("ran-*"))) == 1
    second = run_study(study, tmp_path / "out", workers=1, cell=failing_once_cell(str(markers)), retries=0)
    assert set(second["error"]) == {""} and len(second) == 2
    assert len(list(markers.glob("ran-*"))) == 2  # the proxy run only


def test_a_killed_study_s_leftovers_are_cleaned_and_a_cut_row_is_redone(tmp_path):
    """After a study: an empty temporary file (a row write killed before its rename) and a row file cut to
    half its bytes. The rerun removes the temporary file, moves the cut row into runs/damaged/ with a
    warning naming it, runs that one run again and gives the whole table; a second study into the same
    folder while the first holds it is refused."""
    from vg_drake.study.runner import study_folder

    study = load_study(write(tmp_path, SMALL))
    out = tmp_path / "out"
    run_study(study, out, workers=2)
    (out / "runs" / "tmpkilled.tmp").write_bytes(b"")
    cut = sorted((out / "runs").glob("*.parquet"))[1]
    cut.write_bytes(cut.read_bytes()[: cut.stat().st_size // 2])
    markers = tmp_path / "markers"
    markers.mkdir()
    with pytest.warns(UserWarning, match=f"study row .*{cut.name} cannot be read.*moved to"):
        table = run_study(study, out, workers=2, cell=counting_cell(str(markers)))
    assert len(os.listdir(markers)) == 1 and len(table) == 4 and set(table["error"]) == {""}
    assert not list((out / "runs").glob("*.tmp")) and (out / "runs" / "damaged" / cut.name).is_file()
    with study_folder(out / "runs"):
        with pytest.raises(ValueError, match="another study is running into"):
            run_study(study, out, workers=2)


def test_a_failing_run_is_recorded_and_the_study_goes_on(tmp_path):
    """A wire placed where the arm cannot reach its start passes the scenario's checks but no joint
    configuration reaches it: its run is a row with the error and no metrics; the other run completes. (A
    wire whose points coincide no longer gets that far: the study refuses it when loading.)"""
    (tmp_path / "dot.csv").write_text("x,y,z\n" + "0,0,0\n" * 60)
    with pytest.raises(ValueError, match=r"study run .*dot\.csv.* row 3 repeats the point of row 2"):
        load_study(write(tmp_path, "runs: [{wire.csv: dot.csv}]\n", "dot.yaml"))
    runs = "runs: [{wire.start_W: [0.0, -0.2, 0.85]}, {guides: none}]"
    study = load_study(write(tmp_path, f"base: {{duration_s: 0.3}}\n{runs}\n"))
    table = run_study(study, tmp_path / "out", workers=2)
    failed = table[table["error"] != ""]
    assert len(table) == 2 and len(failed) == 1
    assert "no joint configuration of 'lwr4' reaches" in failed.iloc[0]["error"]
    assert table[table["error"] == ""].iloc[0]["sim_time_s"] == pytest.approx(0.3)


def synthetic_table() -> pd.DataFrame:
    rng = np.random.default_rng(4)
    rows = []
    for mode, shift in (("none", 0.0), ("admittance", 5.0), ("proxy", 5.2)):
        for seed in range(8):
            rows.append(
                {
                    "guides": mode,
                    "operator.seed": seed,
                    "error": "",
                    "contacts": int(shift == 0),
                    "max_path_error_m": 0.01 - shift * 1e-3 + 1e-4 * rng.normal(),
                    "operator_effort_Ns": 20 + shift + rng.normal(),
                    "completed": True,
                    "rms_path_error_m": 0.001,
                    "entry_path_error_m": 0.004,
                    "max_joint_speed_rad_s": 0.6,
                    "max_path_speed_ratio": 0.6,
                    "max_switch_acceleration_mps2": 6.0,
                    "realtime_factor": 1.0,
                }
            )
    rows.append({"guides": "proxy", "operator.seed": 9, "error": "ValueError: x"})
    return pd.DataFrame(rows)


def test_group_statistics_and_comparisons_match_numpy_and_scipy():
    """Per mode: n excludes the failed run, the mean and std are numpy's, the CI is mean +- t s/sqrt(n);
    none vs admittance on effort: U and p are scipy's Mann-Whitney, and the rank-biserial effect is -1
    (every admittance run higher), on path error +1."""
    table = synthetic_table()
    stats = group_statistics(table, ["guides"])
    row = stats[(stats["guides"] == "admittance") & (stats["metric"] == "operator_effort_Ns")].iloc[0]
    values = table.loc[table["guides"] == "admittance", "operator_effort_Ns"].to_numpy()
    assert row["n"] == 8 and row["mean"] == pytest.approx(values.mean())
    assert row["std"] == pytest.approx(values.std(ddof=1))
    half = scipy.stats.t.ppf(0.975, 7) * values.std(ddof=1) / np.sqrt(8)
    assert row["ci95_high"] - row["mean"] == pytest.approx(half)
    assert stats[(stats["guides"] == "proxy") & (stats["metric"] == "contacts")].iloc[0]["n"] == 8
    comparisons = compare_modes(table)
    effort = comparisons[(comparisons["first"] == "none") & (comparisons["second"] == "admittance")]
    effort = effort[effort["metric"] == "operator_effort_Ns"].iloc[0]
    a = table.loc[table["guides"] == "none", "operator_effort_Ns"]
    b = table.loc[table["guides"] == "admittance", "operator_effort_Ns"]
    u, p = scipy.stats.mannwhitneyu(a, b, alternative="two-sided")
    assert effort["U"] == u and effort["p_value"] == pytest.approx(p) and effort["rank_biserial"] == -1.0
    error = comparisons[(comparisons["first"] == "none") & (comparisons["metric"] == "max_path_error_m")]
    assert error.iloc[0]["rank_biserial"] == 1.0


def test_summary_writes_tables_and_figures(tmp_path):
    """write_summary: groups.csv, comparisons.csv, the mode table (the failed run left out of n) and a
    box plot per metric present."""
    written = write_summary(synthetic_table(), ["guides", "operator.seed"], tmp_path)
    assert {"groups", "comparisons", "modes", "box_operator_effort_Ns", "box_contacts"} <= set(written)
    assert "| proxy | 8/8 | 0/8 | 0 |" in written["modes"].read_text()
    assert written["box_operator_effort_Ns"].stat().st_size > 5000
    assert mode_table(synthetic_table()).count("\n") == 4


def test_study_command_runs_and_redraws_its_summary(tmp_path, capsys):
    """`vg-drake study FILE --out DIR --workers 2` prints the mode table and writes the summary;
    `vg-drake study --summary DIR` redraws it from the table alone."""
    path = write(tmp_path, SMALL)
    out = tmp_path / "out"
    assert cli.main(["study", str(path), "--out", str(out), "--workers", "2"]) == 0
    first = capsys.readouterr().out
    assert "| none | " in first and "| proxy | " in first
    assert (out / "summary" / "groups.csv").is_file() and len(read_results(out)) == 4
    (out / "summary" / "groups.csv").unlink()
    assert cli.main(["study", "--summary", str(out)]) == 0
    assert capsys.readouterr().out == first and (out / "summary" / "groups.csv").is_file()
    assert json.loads((out / "factors.json").read_text()) == ["guides", "operator.seed"]


@pytest.mark.slow
def test_a_study_of_the_approach_task_runs_its_task_and_summarizes_its_metrics(tmp_path):
    """A study file with ``task: approach``: its runs are approach scenarios (validated when loaded), they
    run on the cluster as that task (rows with its metrics), and the mode table shows its modes and its
    wall penetration; the guides keep the tool nearer the path than none does, for both operators."""
    path = write(tmp_path, "task: approach\ngrid:\n  guides: [none, guided]\n  operator.seed: [0, 1]\n")
    study = load_study(path)
    assert study.task == "approach" and len(study.runs) == 4
    assert {type(run.scenario).__name__ for run in study.runs} == {"ApproachScenario"}
    table = run_study(study, tmp_path / "out", workers=2)
    assert set(table["error"]) == {""} and set(table["task"]) == {"approach"}
    assert table["completed"].all() and (table["max_wall_penetration_m"] < 0).all()
    rms = table.pivot(index="seed", columns="guides", values="rms_path_error_m")
    assert (rms["guided"] < rms["none"]).all()
    text = mode_table(table)
    assert "| guided | 2/2 |" in text and "max wall penetration [mm]" in text and "contacts" not in text
    with pytest.raises(ValueError, match="study field 'task': unknown task 'magnet'"):
        load_study(write(tmp_path, "task: magnet\n", "bad.yaml"))


def test_an_existing_scheduler_runs_the_study(tmp_path):
    """run_study with the address of a scheduler started elsewhere (here a LocalCluster of this test) uses
    that cluster and leaves it running; the rows are the same as with run_study's own cluster."""
    from distributed import LocalCluster

    study = load_study(write(tmp_path, SMALL))
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0") as cluster:
        table = run_study(study, tmp_path / "remote", scheduler=cluster.scheduler_address)
        assert cluster.status.name == "running"
    own = run_study(study, tmp_path / "own", workers=2)
    columns = ["key", "contacts", "operator_effort_Ns", "zone_sequence"]
    pd.testing.assert_frame_equal(
        table[columns].sort_values("key").reset_index(drop=True),
        own[columns].sort_values("key").reset_index(drop=True),
    )
