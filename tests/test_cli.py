"""The command line as a user meets it: help with descriptions, defaults and examples; --version; every bad
input a one-line error before anything runs; one JSON layout; --compare file names; Ctrl-C keeps what
finished; --until-complete; and --interactive driving the ring from Meshcat's sliders."""

import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Meshcat

import vg_drake.tasks.approach as approach_module
import vg_drake.tasks.buzzwire.diagram as buzzwire_module
import vg_drake.tasks.buzzwire.play as play_module
from vg_drake import __version__, cli
from vg_drake.systems.interactive_hand import SLIDERS, InteractiveHand

ROOT = Path(__file__).resolve().parents[1]


def test_help_describes_options_with_defaults_and_examples(capsys):
    """`vg-drake --help` lists the commands and examples; `buzzwire --help` describes every option and
    shows the defaults worth showing (no "default: None" noise)."""
    with pytest.raises(SystemExit) as leave:
        cli.main(["--help"])
    assert leave.value.code == 0
    top = capsys.readouterr().out
    assert "examples:" in top and "vg-drake buzzwire --interactive" in top
    for command in ("buzzwire", "push", "passivity"):
        assert command in top
    with pytest.raises(SystemExit):
        cli.main(["buzzwire", "--help"])
    text = capsys.readouterr().out
    for option in ("--guides", "--scenario", "--set FIELD=VALUE", "--until-complete", "--realtime-rate"):
        assert option in text
    assert "(default: True)" in text and "default: None" not in text


def test_version(capsys):
    with pytest.raises(SystemExit) as leave:
        cli.main(["--version"])
    assert leave.value.code == 0 and capsys.readouterr().out.strip() == f"vg-drake {__version__}"


@pytest.fixture
def no_simulation(monkeypatch):
    """run_buzzwire and run_push replaced by a call that fails the test: a bad input must be refused
    before anything is simulated."""

    def refuse(*args, **kwargs):
        raise AssertionError("simulated although the input was bad")

    monkeypatch.setattr(buzzwire_module, "run_buzzwire", refuse)
    monkeypatch.setattr(play_module, "run_buzzwire", refuse)
    monkeypatch.setattr(approach_module, "run_approach", refuse)
    monkeypatch.setattr(cli, "run_push", refuse)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["buzzwire", "--scenario", "nowhere.yaml"], "scenario file 'nowhere.yaml' does not exist"),
        (["buzzwire", "--scenario", "{bad}"], "scenario file '.*bad.yaml'"),
        (["buzzwire", "--json", "/no/such/folder/x.json"], "--json '/no/such/folder/x.json': the folder"),
        (["buzzwire", "--html", "{dir}"], "--html '.*' is a directory"),
        (["buzzwire", "--plot", "{file}"], "--plot '.*' is a file, not a folder"),
        (["buzzwire", "--set", "operator.speed=1"], "unknown scenario field 'operator.speed'"),
        (["buzzwire", "--set", "duration_s=-1"], "scenario.duration_s must be a positive number"),
        (["buzzwire", "--wire", "{csv}"], "row 3: expected three numbers"),
        (["buzzwire", "--interactive", "--compare"], "--interactive runs one mode"),
        (["buzzwire", "--hand", "sliders"], "--hand chooses --interactive's hand"),
        (["buzzwire", "--interactive", "--fault", "nan:1"], "--fault is for the simulated operator"),
        (["push", "--level", "acceleration", "--force-filter"], "--force-filter is Eq. 18 of the velocity"),
        (["run", "nosuch"], "unknown task 'nosuch': the tasks are buzzwire, approach"),
        (["run", "approach", "--set", "walls=[]"], "walls must be the three planes of Fig. 5, got 0"),
        (
            ["run", "approach", "--set", "zones.damping_away=5"],
            "Eq. 50 needs damping_towards < damping_across",
        ),
        (["run", "approach", "--scenario", "nowhere.yaml"], "scenario file 'nowhere.yaml' does not exist"),
        (["buzzwire", "--scenario", "{yaml:operator: 5}"], r"operator is a section of fields, got 5"),
        (["buzzwire", "--scenario", "{yaml:duration_s: fast}"], r"duration_s must be a number, got 'fast'"),
        (["buzzwire", "--scenario", "{yaml:operator: {seed: abc}}"], r"operator\.seed must be an integer"),
        (["buzzwire", "--scenario", "{yaml:guides: proxy\n  x: [1}"], r"YAML syntax error \(line 2, column"),
        (["buzzwire", "--scenario", "{yaml:}"], r"is empty: give the fields to change"),
        (
            ["buzzwire", "--scenario", "{yaml:arm: kuka}"],
            r"arm must be one of \['iiwa14', 'lwr4'\], got 'kuka'",
        ),
        (["run", "approach", "--scenario", "{yaml:arm: kuka}"], r"arm must be one of"),
        (["buzzwire", "--set", "operator=3"], r"setting 'operator' is a section: set one of its fields"),
        (["buzzwire", "--wire", "{csv:2}"], r"has 2 points, too few for num_kernels=40"),
        (["buzzwire", "--wire", "{csv:repeat}"], r"row 11 repeats the point of row 10"),
        (
            ["buzzwire", "--wire", "{csv:mm}"],
            r"the wire reaches .* m from the arm's base .* must be in metres",
        ),
        (["buzzwire", "--json", "/proc/x.json"], r"--json '/proc/x\.json': cannot write in '/proc'"),
        (
            ["buzzwire", "--fault", "nan:5", "--duration", "0.5"],
            r"--fault 'nan:5' starts at 5 s, at or after",
        ),
        (
            ["run", "approach", "--json", "/no/such/folder/x.json"],
            "--json '/no/such/folder/x.json': the folder",
        ),
    ],
)
def test_bad_inputs_are_one_line_errors_before_any_run(argv, message, tmp_path, capsys, no_simulation):
    """Each bad input exits with status 2 and one line on stderr naming the option, field, file or row."""
    (tmp_path / "bad.yaml").write_text("guides: [proxy\n")
    wire = (ROOT / "models" / "buzzwire" / "wire_default.csv").read_text().splitlines()
    (tmp_path / "2.csv").write_text("\n".join(wire[:3]) + "\n")
    (tmp_path / "repeat.csv").write_text("\n".join([*wire[:10], wire[9], *wire[10:]]) + "\n")
    in_mm = [",".join(str(1000 * float(v)) for v in line.split(",")) for line in wire[1:]]
    (tmp_path / "mm.csv").write_text("\n".join([wire[0], *in_mm]) + "\n")
    for k, arg in enumerate(argv):
        if arg.startswith("{yaml:"):
            (tmp_path / f"s{k}.yaml").write_text(arg[len("{yaml:") : -1].replace("\\n", "\n"))
            argv[k] = str(tmp_path / f"s{k}.yaml")
        elif arg.startswith("{csv:"):
            argv[k] = str(tmp_path / f"{arg[len('{csv:') : -1]}.csv")
    (tmp_path / "w.csv").write_text("x,y,z\n0,0,0\n0.1,zero,0\n")
    (tmp_path / "f.txt").write_text("")
    values = {"{bad}": tmp_path / "bad.yaml", "{dir}": tmp_path, "{file}": tmp_path / "f.txt"}
    values["{csv}"] = tmp_path / "w.csv"
    argv = [str(values.get(a, a)) for a in argv]
    with pytest.raises(SystemExit) as leave:
        cli.main(argv)
    assert leave.value.code == 2
    error = capsys.readouterr().err.strip()
    assert len(error.splitlines()) == 1, error
    assert re.search(message, error), error


@pytest.mark.parametrize(
    "argv, message",
    [
        (["buzzwire", "--seed", "-1"], "argument --seed: must be an integer >= 0, got '-1'"),
        (["buzzwire", "--duration", "-1"], "argument --duration: must be a positive number, got '-1'"),
        (["buzzwire", "--realtime-rate", "nan"], "argument --realtime-rate: must be a finite number"),
        (["run", "approach", "--seed", "x"], "argument --seed: must be an integer >= 0, got 'x'"),
        (["study", "x.yaml", "--workers", "0"], "argument --workers: must be an integer >= 1, got '0'"),
        (
            ["buzzwire", "--duraton", "3"],
            r"unrecognized arguments: --duraton 3 \(did you mean --duration\?\)",
        ),
        (["push", "--lvl", "velocity"], r"unrecognized arguments: --lvl velocity \(did you mean --level\?\)"),
    ],
)
def test_option_errors_name_the_option_with_the_subcommands_usage(argv, message, capsys, no_simulation):
    """A bad option value or a misspelt option: exit 2, the subcommand's usage (not the top level's), the
    option named, and the option meant suggested."""
    with pytest.raises(SystemExit) as leave:
        cli.main(argv)
    assert leave.value.code == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert error[0].startswith(f"usage: vg-drake {argv[0]} "), error
    assert error[-1].startswith(f"vg-drake {argv[0]}: error: ") and re.search(message, error[-1]), error


def test_json_is_a_list_of_runs_with_scenario_and_version_and_compare_names_files(tmp_path, capsys):
    """--compare of three 0.3 s runs: one JSON list of three runs, each with its metrics, the scenario it
    ran (its guide mode among them) and the package version; the replay files are named from the --html
    path's stem, beside it, even in a folder with a dot in its name."""
    folder = tmp_path / "out.d"
    folder.mkdir()
    outputs = ["--json", str(folder / "runs.json"), "--html", str(folder / "replay.htm")]
    status = cli.main(["buzzwire", "--compare", "--duration", "0.3", *outputs])
    assert status == 0
    runs = json.loads((folder / "runs.json").read_text())
    assert [run["guides"] for run in runs] == ["none", "admittance", "proxy"]
    for run in runs:
        assert run["scenario"]["guides"] == run["guides"] and run["vg_drake_version"] == __version__
        assert run["sim_time_s"] == pytest.approx(0.3) and "contacts" in run
    for mode in ("none", "admittance", "proxy"):
        assert (folder / f"replay_{mode}.htm").stat().st_size > 100_000
    assert sorted(p.name for p in folder.iterdir()) == sorted(
        ["runs.json", "replay_none.htm", "replay_admittance.htm", "replay_proxy.htm"]
    )
    single = tmp_path / "one.json"
    assert cli.main(["buzzwire", "--duration", "0.2", "--json", str(single)]) == 0
    (run,) = json.loads(single.read_text())
    assert run["guides"] == "proxy"


def test_ctrl_c_keeps_the_runs_that_finished_and_exits_130(tmp_path, monkeypatch, capsys):
    """An interrupt during the second run of --compare: exit status 130, and the JSON holds the first run
    (written whole: no temporary file is left beside it)."""
    real = buzzwire_module.run_buzzwire
    calls = []

    def interrupted_second(scenario, **kwargs):
        calls.append(scenario.guides)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(scenario, **kwargs)

    monkeypatch.setattr(buzzwire_module, "run_buzzwire", interrupted_second)
    out = tmp_path / "runs.json"
    assert cli.main(["buzzwire", "--compare", "--duration", "0.2", "--json", str(out)]) == 130
    (run,) = json.loads(out.read_text())
    assert run["guides"] == "none"
    assert [p.name for p in tmp_path.iterdir()] == ["runs.json"]
    assert "interrupted; 1 of 3 runs finished" in capsys.readouterr().err


@pytest.mark.slow
def test_run_approach_takes_its_options_and_writes_its_json(tmp_path, capsys):
    """`vg-drake run approach`: --seed and --set reach the scenario the run used (its JSON says so), the run
    ends when the proxy reaches the path's end; --no-until-complete with --duration 2 runs 2 s, captured."""
    out = tmp_path / "a.json"
    argv = [
        "run",
        "approach",
        "--seed",
        "3",
        "--set",
        "operator.preferred_speed_m_per_s=0.1",
        "--json",
        str(out),
    ]
    assert cli.main(argv) == 0
    run = json.loads(out.read_text())
    assert run["scenario"]["operator"]["seed"] == 3
    assert run["scenario"]["operator"]["preferred_speed_m_per_s"] == 0.1
    assert run["completed"] and run["zone_sequence"] == ["approach", "track"]
    assert run["sim_time_s"] == pytest.approx(run["completion_time_s"], abs=0.11)
    assert "max_wall_penetration_m" in capsys.readouterr().out
    assert cli.main(["run", "approach", "--duration", "2", "--no-until-complete", "--json", str(out)]) == 0
    short = json.loads(out.read_text())
    assert short["sim_time_s"] == pytest.approx(2.0, abs=0.011) and not short["completed"]


@pytest.mark.slow
def test_until_complete_ends_the_run_when_the_task_is_done(tmp_path):
    """A 0.3 m/s operator: by default the run ends at completion, well before the 25 s; with
    --no-until-complete it runs the whole duration; both complete."""
    fast = ["--set", "operator.preferred_speed_m_per_s=0.3", "--duration", "12"]
    out = tmp_path / "a.json"
    assert cli.main(["buzzwire", *fast, "--json", str(out)]) == 0
    (early,) = json.loads(out.read_text())
    assert early["completed"] and early["sim_time_s"] < 12.0
    assert early["sim_time_s"] == pytest.approx(early["completion_time_s"], abs=0.11)
    assert cli.main(["buzzwire", *fast, "--no-until-complete", "--json", str(out)]) == 0
    (full,) = json.loads(out.read_text())
    assert full["completed"] and full["sim_time_s"] == 12.0
    assert full["completion_time_s"] == early["completion_time_s"]


def test_interactive_sliders_move_the_ring_through_the_cli(monkeypatch):
    """`vg-drake buzzwire --interactive --hand sliders` with the hand's x slider set to +5 cm (as a person
    would drag it) and the y slider to -2 cm: the ring follows the hand to within 5 mm of the offset in 1.5 s
    (zone A leaves x and y free), paced at the requested 3x real time (the wall time is at least a third of
    the simulated time)."""
    captured = {}

    class DraggedHand(InteractiveHand):
        def __init__(self, meshcat, p_start_W, **kwargs):
            super().__init__(meshcat, p_start_W, **kwargs)
            meshcat.SetSliderValue(SLIDERS[0], 0.05)
            meshcat.SetSliderValue(SLIDERS[1], -0.02)

    real = play_module.run_buzzwire

    def spy(scenario, **kwargs):
        captured["kwargs"] = kwargs
        captured["result"] = real(scenario, **kwargs)
        return captured["result"]

    monkeypatch.setattr(buzzwire_module, "InteractiveHand", DraggedHand)
    monkeypatch.setattr(play_module, "run_buzzwire", spy)
    argv = ["buzzwire", "--interactive", "--hand", "sliders", "--duration", "1.5", "--realtime-rate", "3"]
    assert cli.main([*argv, "--browser-timeout", "0", "--no-keep-open"]) == 0
    kwargs = captured["kwargs"]
    assert kwargs["interactive"] and kwargs["realtime_rate"] == 3.0 and kwargs["hand"] == "sliders"
    metrics, record, setup = captured["result"]
    moved = record["p_T"][-1] - setup.p_start
    np.testing.assert_allclose(moved[:2], [0.05, -0.02], atol=0.005)
    assert metrics["wall_time_s"] >= 1.5 / 3.0 * 0.95


def test_a_browser_that_connects_ends_the_wait():
    """_wait_for_browser returns once a real (headless Chromium) page has connected to Meshcat, and after
    its timeout when none does."""
    meshcat = Meshcat()
    start = time.monotonic()
    cli._wait_for_browser(meshcat, 0.3)
    assert 0.3 <= time.monotonic() - start < 2.0
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("Chromium is not installed (.ci/run installs Debian's chromium)")
    browser = subprocess.Popen(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", meshcat.web_url()],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        start = time.monotonic()
        cli._wait_for_browser(meshcat, 60.0)
        assert meshcat.GetNumActiveConnections() >= 1 and time.monotonic() - start < 60.0
    finally:
        browser.kill()
        browser.wait(timeout=30)
    assert sys.platform.startswith("linux")


def test_meshcat_live_run_is_paced_and_a_replay_alone_keeps_off_port_7000(tmp_path):
    """--meshcat paces the run (2x real time asked: the wall time is at least half the simulated time);
    a Meshcat made only to record a replay listens on localhost on a free port, not on Meshcat's 7000."""
    out = tmp_path / "live.json"
    argv = ["buzzwire", "--meshcat", "--duration", "0.6", "--realtime-rate", "2", "--json", str(out)]
    assert cli.main([*argv, "--browser-timeout", "0", "--no-keep-open"]) == 0
    (run,) = json.loads(out.read_text())
    assert run["wall_time_s"] >= 0.6 / 2 * 0.95
    replay_only = cli._start_meshcat(live=False)
    assert replay_only.port() != 7000 and replay_only.web_url().startswith("http://localhost:")
