"""Scenario files as overlays on the default: any subset of fields, relative wire paths from the file's
folder, unknown fields and bad values named; FIELD=VALUE settings; CSV errors name the row."""

import math

import numpy as np
import pytest

from vg_drake.scenarios import apply_setting
from vg_drake.tasks.buzzwire.scenario import CELL_SCENARIO, BuzzWireScenario, load_scenario, read_points_csv


def test_a_file_with_one_field_overlays_the_default(tmp_path):
    """A YAML giving only the operator's speed loads as the default scenario with that one change."""
    overlay = tmp_path / "fast.yaml"
    overlay.write_text("operator:\n  preferred_speed_m_per_s: 0.3\n")
    fast, default = load_scenario(str(overlay)), load_scenario()
    assert fast.operator.preferred_speed_m_per_s == 0.3
    fast.operator.preferred_speed_m_per_s = default.operator.preferred_speed_m_per_s
    assert fast == default


def test_a_relative_wire_csv_is_read_from_the_yaml_folder(tmp_path, monkeypatch):
    """wire.csv: wire.csv in a YAML elsewhere is that folder's file, whatever the working directory."""
    folder = tmp_path / "study"
    folder.mkdir()
    default = load_scenario()
    (folder / "wire.csv").write_text(open(default.wire.csv.replace("package://vg_drake", "models")).read())
    (folder / "s.yaml").write_text("wire:\n  csv: wire.csv\n")
    monkeypatch.chdir(tmp_path)
    scenario = load_scenario(str(folder / "s.yaml"))
    assert scenario.wire.csv == str((folder / "wire.csv").resolve())
    assert scenario.wire.make_path().length == pytest.approx(default.wire.make_path().length)


@pytest.mark.parametrize(
    "text, message",
    [
        ("operator:\n  speed_mps: 0.3\n", "speed_mps"),
        (
            "operator:\n  preferred_speed_m_per_s: -0.3\n",
            "operator.preferred_speed_m_per_s must be a positive",
        ),
        ("guides: [proxy\n", "scenario file '.*bad.yaml'"),
        ("wire:\n  csv: nowhere.csv\n", "wire.csv '.*nowhere.csv' is not a file"),
    ],
)
def test_bad_overlays_name_the_field_or_file(tmp_path, text, message):
    """Unknown fields, bad values, malformed YAML and a missing CSV: one ValueError naming it."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(ValueError, match=message) as raised:
        load_scenario(str(bad))
    assert "\n" not in str(raised.value)


def test_settings_change_nested_fields_with_their_types():
    """FIELD=VALUE settings: a float (an integer is taken as a float), a list, a string; the wrong type,
    an unknown field or no '=' is refused naming the field."""
    scenario = BuzzWireScenario()
    apply_setting(scenario, "operator.preferred_speed_m_per_s=0.3")
    apply_setting(scenario, "duration_s=10")
    apply_setting(scenario, "wire.start_W=[0.5, -0.1, 0.3]")
    apply_setting(scenario, "guides=admittance")
    assert scenario.operator.preferred_speed_m_per_s == 0.3 and scenario.duration_s == 10.0
    assert isinstance(scenario.duration_s, float)
    assert scenario.wire.start_W == [0.5, -0.1, 0.3] and scenario.guides == "admittance"
    with pytest.raises(ValueError, match=r"unknown scenario field 'operator\.speed': operator has"):
        apply_setting(scenario, "operator.speed=1")
    with pytest.raises(ValueError, match=r"setting 'operator\.seed' must be an integer like 0, got 'fast'"):
        apply_setting(scenario, "operator.seed=fast")
    with pytest.raises(
        ValueError, match=r"setting 'operator' is a section: set one of its fields \(operator\.seed"
    ):
        apply_setting(scenario, "operator=1")
    with pytest.raises(ValueError, match="a setting must be FIELD=VALUE, got 'seed'"):
        apply_setting(scenario, "seed")


def test_csv_errors_name_the_row(tmp_path):
    """A CSV row that is not three numbers is reported with its 1-based row number (the header is 1)."""
    csv = tmp_path / "w.csv"
    csv.write_text("x,y,z\n0,0,0\n0.01,0,0\n0.02,abc,0\n")
    with pytest.raises(ValueError, match=r"wire.csv '.*w.csv' row 4: expected three numbers x,y,z"):
        read_points_csv(str(csv))
    csv.write_text("x,y,z\n0,0,0\n0.01,0\n")
    with pytest.raises(ValueError, match="row 3"):
        read_points_csv(str(csv))
    csv.write_text(f"x,y,z\n0,0,0\n{math.nan},0,0\n")
    with pytest.raises(ValueError, match="row 3"):
        read_points_csv(str(csv))


@pytest.mark.parametrize("name", ["buzzwire", "approach"])
def test_the_scenario_command_prints_every_field_and_reads_back_equal(name, tmp_path, capsys):
    """`vg-drake scenario TASK` prints the whole built-in scenario as YAML (each default written once, in the
    dataclasses): saved and passed back with --scenario it loads as the built-in scenario, and --set, --seed
    and --duration reach the printed file."""
    from vg_drake.catalog import task
    from vg_drake.cli import main

    entry = task(name)
    assert main(["scenario", name]) == 0
    printed = tmp_path / "printed.yaml"
    printed.write_text(capsys.readouterr().out)
    assert "control_period_s: 0.001" in printed.read_text()
    assert entry.load_scenario(str(printed)) == entry.load_scenario()
    argv = ["scenario", name, "--seed", "7", "--duration", "3", "--set", "control_period_s=0.002"]
    assert main(argv) == 0
    printed.write_text(capsys.readouterr().out)
    changed = entry.load_scenario(str(printed))
    assert (changed.operator.seed, changed.duration_s, changed.control_period_s) == (7, 3.0, 0.002)


def test_the_control_period_is_one_field_the_simulation_and_the_cell_read():
    """The scenario's control_period_s sets the simulated controller's blocks (virtual robot, proxy,
    selector) and the cell's (its controller's period and robot-sim's status period); a driver whose status
    ages are shorter than it is refused naming the field."""
    from drake import lcmt_iiwa_status
    from pydrake.lcm import DrakeLcm
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from vg_drake.diagrams.lcm_cell import CellController, add_cell_robot_sim
    from vg_drake.tasks.buzzwire.cell import buzzwire_cell
    from vg_drake.tasks.buzzwire.diagram import controller_part, make_buzzwire

    def period(system) -> float:
        return system.GetUniquePeriodicDiscreteUpdateAttribute().period_sec()

    # (cell.yaml's gains: the default's are unstable at 4 ms, and the controller refuses them)
    diagram, _, _ = make_buzzwire(load_scenario(CELL_SCENARIO, duration_s=0.5, control_period_s=0.004))
    for block in ("virtual_robot", "path_proxy", "guide_selector"):
        assert period(controller_part(diagram, block)) == 0.004, block
    cell = buzzwire_cell(load_scenario(CELL_SCENARIO, control_period_s=0.004))
    lcm, builder = DrakeLcm("memq://"), DiagramBuilder()
    add_cell_robot_sim(builder, cell, lcm)
    utimes = []
    lcm.Subscribe(cell.driver.status_channel, lambda data: utimes.append(lcmt_iiwa_status.decode(data).utime))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.04)
    while lcm.HandleSubscriptions(0) > 0:
        pass
    assert set(np.diff(utimes)) == {4000}  # robot-sim's statuses, every 4 ms
    controller = CellController(cell.control, cell.driver, lcm, cell.control.q0, cell.control_period_s)
    assert controller.period == 0.004
    assert period(controller.diagram.GetSubsystemByName("virtual_robot")) == 0.004
    with pytest.raises(ValueError, match=r"driver.max_status_age_s must be at least the control period 0.1"):
        load_scenario(control_period_s=0.1)


def test_output_files_get_the_users_umask(tmp_path):
    """A file written whole (replaced_atomically: JSON, HTML, Parquet rows, factors.json) gets the mode of
    any new file of the user's, 0666 less the umask, not the temporary file's 0600."""
    import os
    import stat

    from vg_drake.files import replaced_atomically

    previous = os.umask(0o022)
    try:
        for mask, mode in ((0o022, 0o644), (0o077, 0o600), (0o002, 0o664)):
            os.umask(mask)
            target = tmp_path / f"out{mask:o}.json"
            with replaced_atomically(target) as temporary:
                temporary.write_text("{}")
            assert stat.S_IMODE(target.stat().st_mode) == mode
    finally:
        os.umask(previous)
