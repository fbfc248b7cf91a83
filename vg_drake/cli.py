"""The ``vg-drake`` command line: the Buzz-Wire experiment, the Fig. 1 push, and the passivity table."""

import argparse
import dataclasses
import difflib
import json
import logging
import math
import os
import socket
import sys
import tempfile
import time
from pathlib import Path

from vg_drake import __version__
from vg_drake.catalog import TASK_NAMES, task
from vg_drake.diagrams.push import run_push
from vg_drake.files import replaced_atomically
from vg_drake.realtime import use_single_threaded_blas
from vg_drake.robot.models import ARM_URLS
from vg_drake.systems.sensor_faults import FAULT_KINDS, SensorFault
from vg_drake.systems.virtual_robot import LEVELS

# Keys of a --json run that are not metrics (the metrics print in buzzwire_metrics' own order).
RUN_CONTEXT_KEYS = ("scenario", "sensor_faults", "vg_drake_version")


def _shown(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return ",".join(str(v) for v in value)
    return str(value)


def _progress(duration_s: float):
    def report(t: float) -> None:
        if sys.stderr.isatty():
            done = int(30 * t / duration_s)
            print(
                f"\r  [{'#' * done}{'.' * (30 - done)}] {t:5.1f} / {duration_s:.1f} s",
                end="",
                file=sys.stderr,
            )
        else:
            print(f"  simulated {t:.0f} / {duration_s:.0f} s", file=sys.stderr, flush=True)

    return report


class CommandError(Exception):
    """A user's mistake the command line reports in one line (exit status 2)."""


def _writable_file(option: str, name: str | None) -> Path | None:
    """The path of an output file, checked before anything runs: its folder exists and is writable."""
    if name is None:
        return None
    path = Path(name)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise CommandError(f"{option} {name!r} is a directory, not a file")
    if not folder.is_dir():
        raise CommandError(f"{option} {name!r}: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise CommandError(f"{option} {name!r}: the folder {str(folder)!r} is not writable")
    try:  # a folder that says it is writable may still refuse a file (/proc, a read-only mount)
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".vg-drake-check-"):
            pass
    except OSError as error:
        raise CommandError(f"{option} {name!r}: cannot write in {str(folder)!r}: {error.strerror}") from error
    return path


def _writable_folder(option: str, name: str | None) -> Path | None:
    if name is None:
        return None
    path = Path(name)
    if path.exists() and not path.is_dir():
        raise CommandError(f"{option} {name!r} is a file, not a folder")
    existing = next(p for p in (path, *path.parents) if p.exists() or str(p) in (".", ""))
    if existing.exists() and not os.access(existing, os.W_OK):
        raise CommandError(f"{option} {name!r}: {str(existing)!r} is not writable")
    return path


def per_mode(path: Path, mode: str, modes: list[str]) -> Path:
    """``x.html`` for one run; ``x_<mode>.html`` beside it for each run of --compare."""
    return path if len(modes) == 1 else path.with_name(f"{path.stem}_{mode}{path.suffix}")


def write_atomically(path: Path, text: str) -> None:
    """Writes ``text`` to ``path`` whole (see :func:`vg_drake.files.replaced_atomically`)."""
    with replaced_atomically(path) as temporary:
        temporary.write_text(text)


def run_record(metrics: dict, scenario, sensor_faults: list[SensorFault] = ()) -> dict:
    """One run as --json writes it: the metrics' keys, the scenario that was run, the F/T faults injected
    (--fault), the package version."""
    return {
        **metrics,
        "scenario": dataclasses.asdict(scenario),
        "sensor_faults": [dataclasses.asdict(fault) for fault in sensor_faults],
        "vg_drake_version": __version__,
    }


def _start_meshcat(live: bool, host: str = "localhost"):
    """Meshcat for a live view (the usual port, 7000 and up) or only for recording a replay (a free port,
    so that a replay does not take 7000); on localhost unless ``host`` opens it."""
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = host
    if live:
        return Meshcat(params)
    with socket.socket() as probe:
        probe.bind(("localhost", 0))
        params.port = probe.getsockname()[1]
    drake_log = logging.getLogger("drake")
    level = drake_log.level
    drake_log.setLevel(logging.WARNING)  # no "Meshcat listening at ...": nothing live was asked for
    try:
        return Meshcat(params)
    finally:
        drake_log.setLevel(level)


def _wait_for_browser(meshcat, timeout_s: float | None) -> None:
    print(f"\n  Meshcat: open {meshcat.web_url()} in a browser\n", file=sys.stderr, flush=True)
    deadline = math.inf if timeout_s is None else time.monotonic() + timeout_s
    while meshcat.GetNumActiveConnections() == 0 and time.monotonic() < deadline:
        time.sleep(0.1)


def _scenario(args):
    """The Buzz-Wire scenario of `vg-drake buzzwire` (see :func:`_task_scenario`)."""
    from vg_drake.tasks.buzzwire.scenario import load_scenario

    return _task_scenario(load_scenario, args)


def _sensor_fault(text: str) -> SensorFault:
    """A --fault value, KIND[:START[:DURATION[:MAGNITUDE]]], as a SensorFault (CommandError naming it)."""
    kind, *numbers = text.split(":")
    if len(numbers) > 3:
        raise CommandError(f"--fault {text!r}: at most KIND:START:DURATION:MAGNITUDE")
    try:
        values = [float(number) for number in numbers]
        return SensorFault(kind, *values)
    except ValueError as error:
        raise CommandError(f"--fault {text!r}: {error}") from error


def run_buzzwire_command(args) -> int:
    """`vg-drake buzzwire`: one run (or --compare: all three guide modes, same operator and seed)."""
    from vg_drake.tasks.buzzwire.diagram import run_buzzwire

    if args.interactive and args.compare:
        raise CommandError("--interactive runs one mode: drop --compare")
    if args.hand is not None and not args.interactive:
        raise CommandError("--hand chooses --interactive's hand: give --interactive too")
    json_path = _writable_file("--json", args.json)
    html_path = _writable_file("--html", args.html)
    plot_dir = _writable_folder("--plot", args.plot)
    scenario = _scenario(args)
    faults = [_sensor_fault(text) for text in args.fault or []]
    if args.guides is not None:
        scenario.guides = args.guides
    _check_fault_times(args.fault or [], faults, scenario.duration_s)
    if args.interactive:
        if faults:
            raise CommandError("--fault is for the simulated operator's runs: drop it with --interactive")
        return run_play(args, scenario, json_path, html_path, plot_dir)
    modes = ["none", "admittance", "proxy"] if args.compare else [scenario.guides]
    live = args.meshcat
    meshcat = _start_meshcat(live) if (live or html_path) else None
    interactive_tty = sys.stdin.isatty() and sys.stderr.isatty()
    if live:
        timeout = (
            args.browser_timeout if args.browser_timeout is not None else (None if interactive_tty else 0)
        )
        _wait_for_browser(meshcat, timeout)
    realtime_rate = args.realtime_rate if args.realtime_rate is not None else (1.0 if live else None)
    results = []
    try:
        for mode in modes:
            scenario.guides = mode
            until = " (or until the task is done)" if args.until_complete else ""
            print(
                f"vg-drake buzzwire: guides={mode}, seed={scenario.operator.seed}, "
                f"{scenario.duration_s:g} s{until}",
                file=sys.stderr,
            )
            if meshcat is not None:
                meshcat.Delete()
            metrics, record, setup = run_buzzwire(
                scenario,
                meshcat=meshcat,
                progress=_progress(scenario.duration_s),
                until_complete=args.until_complete,
                realtime_rate=realtime_rate,
                sensor_faults=faults,
            )
            if sys.stderr.isatty():
                print(file=sys.stderr)
            results.append(run_record(metrics, scenario, faults))
            html = per_mode(html_path, mode, modes) if html_path is not None else None
            _write_run_outputs(meshcat, record, setup, html, plot_dir, f"_{mode}" if len(modes) > 1 else "")
    except KeyboardInterrupt:
        print(
            f"\nvg-drake buzzwire: interrupted; {len(results)} of {len(modes)} runs finished", file=sys.stderr
        )
        if json_path is not None and results:
            write_atomically(json_path, json.dumps(results, indent=2))
            print(f"wrote {json_path}", file=sys.stderr)
        return 130
    _print_metrics(results)
    if json_path is not None:
        write_atomically(json_path, json.dumps(results, indent=2))
    keep_open = args.keep_open if args.keep_open is not None else (live and interactive_tty)
    if live:
        _keep_open(meshcat, keep_open)
    return 0


PLAY_LIMIT_S = 3600.0  # a person's run lasts at most this long unless --duration says otherwise [s]


def run_play(args, scenario, json_path: Path | None, html_path: Path | None, plot_dir: Path | None) -> int:
    """`vg-drake buzzwire --interactive`: a person's run at the Meshcat page (vg_drake.tasks.buzzwire.play),
    until the task is done, Finish or Ctrl-C; its metrics printed and written as a simulated run's."""
    from vg_drake.tasks.buzzwire.play import HOW_TO_PLAY, SLIDERS_HOW_TO_PLAY, play_buzzwire

    if args.duration is None:
        scenario.duration_s = PLAY_LIMIT_S
    hand = args.hand or "gamepad"
    meshcat = _start_meshcat(True)
    print(HOW_TO_PLAY if hand == "gamepad" else SLIDERS_HOW_TO_PLAY, file=sys.stderr)
    interactive_tty = sys.stdin.isatty() and sys.stderr.isatty()
    timeout = args.browser_timeout if args.browser_timeout is not None else (None if interactive_tty else 0)
    _wait_for_browser(meshcat, timeout)
    print(f"vg-drake buzzwire: you are the operator; guides={scenario.guides}", file=sys.stderr)
    announced = []

    def announce(t: float, record) -> None:  # the first chunk: the simulation runs, the controls act
        if not announced:
            announced.append(t)
            print("vg-drake buzzwire: the run is on: push the ring", file=sys.stderr, flush=True)

    metrics, record, setup = play_buzzwire(
        scenario, meshcat, hand=hand, realtime_rate=args.realtime_rate, person=announce
    )
    results = [run_record(metrics, scenario)]
    print(f"vg-drake buzzwire: the run ended ({metrics['ended_by']})", file=sys.stderr)
    _print_metrics(results)
    if json_path is not None:
        write_atomically(json_path, json.dumps(results, indent=2))
    _write_run_outputs(meshcat, record, setup, html_path, plot_dir)
    if metrics["ended_by"] == "interrupted":
        return 130
    _keep_open(meshcat, args.keep_open if args.keep_open is not None else interactive_tty)
    return 0


def _write_run_outputs(meshcat, record, setup, html: Path | None, plot_dir: Path | None, suffix: str = ""):
    """A run's --html replay and --plot figures, where asked for."""
    if html is not None:
        write_atomically(html, meshcat.StaticHtml())
        print(f"wrote {html}", file=sys.stderr)
    if plot_dir is not None:
        from vg_drake.tasks.buzzwire.figures import save_buzzwire_figures

        for path in save_buzzwire_figures(record, setup, plot_dir, suffix=suffix):
            print(f"wrote {path}", file=sys.stderr)


def _check_fault_times(texts: list[str], faults: list[SensorFault], duration_s: float) -> None:
    """Refuses a --fault that starts at or after the run's end (it would never act)."""
    for text, fault in zip(texts, faults, strict=True):
        if fault.start_s >= duration_s:
            raise CommandError(
                f"--fault {text!r} starts at {fault.start_s:g} s, at or after the run's end "
                f"({duration_s:g} s): it would never act"
            )


def _keep_open(meshcat, keep_open: bool) -> None:
    """Keeps Meshcat up until Ctrl-C when asked."""
    if not keep_open:
        return
    print(f"  Meshcat stays at {meshcat.web_url()}: Ctrl-C to end", file=sys.stderr, flush=True)
    try:
        while True:
            time.sleep(0.5)
    except KeyboardInterrupt:
        print(file=sys.stderr)


def _print_metrics(results: list[dict]) -> None:
    keys = [key for key in results[0] if key not in RUN_CONTEXT_KEYS]
    width = max(len(key) for key in keys)
    if len(results) == 1:
        for key in keys:
            print(f"{key:<{width}}  {_shown(results[0][key])}")
        return
    print(f"{'metric':<{width}}  " + "  ".join(f"{r['guides']:>12}" for r in results))
    for key in keys[1:]:
        print(f"{key:<{width}}  " + "  ".join(f"{_shown(r[key]):>12}" for r in results))


def _task_scenario(load, args, default_file: str | None = None):
    """A task's scenario from the command line: ``load(file, **overrides)`` (a task's ``load_scenario``) of
    --scenario (else ``default_file``: None, the built-in scenario) with --duration, then --seed, --wire,
    --set and --lcm where the command has them; validated."""
    from vg_drake.scenarios import apply_setting

    overrides = {} if args.duration is None else {"duration_s": args.duration}
    scenario = load(args.scenario if args.scenario is not None else default_file, **overrides)
    if getattr(args, "seed", None) is not None:
        scenario.operator.seed = args.seed
    if getattr(args, "wire", None) is not None:
        scenario.wire.csv = str(Path(args.wire).resolve())
    for setting in args.set or []:
        apply_setting(scenario, setting)
    if getattr(args, "lcm", None) is not None:
        scenario.driver.lcm_url = args.lcm
    scenario.validate()
    return scenario


def run_scenario_command(args) -> int:
    """`vg-drake scenario TASK`: the task's scenario, every field, as YAML on stdout."""
    from vg_drake.scenarios import scenario_yaml

    print(scenario_yaml(_task_scenario(task(args.task).load_scenario, args)), end="")
    return 0


def run_task_command(args) -> int:
    """`vg-drake run TASK`: one run of a catalog task."""
    entry = task(args.task)
    json_path = _writable_file("--json", args.json)
    scenario = _task_scenario(entry.load_scenario, args)
    until = " (or until the task is done)" if args.until_complete else ""
    print(
        f"vg-drake run {args.task}: seed={scenario.operator.seed}, {scenario.duration_s:g} s{until}",
        file=sys.stderr,
    )
    result = run_record(entry.run(scenario, args.until_complete), scenario)
    _print_metrics([result])
    if json_path is not None:
        write_atomically(json_path, json.dumps(result, indent=2))
    return 0


def run_passivity_command(args) -> int:
    """`vg-drake passivity`: the passivity table, a progress line per model on stderr; the analysis runs in
    a child process, so that Ctrl-C ends it at once even inside a solver (exit 130)."""
    from vg_drake.tasks.buzzwire.passivity_report import markdown_table, plain_table

    json_path = _writable_file("--json", args.json)
    print("vg-drake passivity: linearising and testing each model (a few minutes)", file=sys.stderr)
    rows = in_child_process(_passivity_rows, not args.no_arm, args.verbose)
    print(markdown_table(rows) if args.markdown else plain_table(rows))
    if json_path is not None:
        write_atomically(json_path, json.dumps([row.as_dict() for row in rows], indent=2))
    return 0


def _passivity_rows(include_arm: bool, verbose: bool) -> list:
    """The table's rows (in the child process), a line per model on stderr; the solvers' own messages
    (Clarabel's NumericalError, SCS's inaccurate solutions: answers the certificate check then verifies
    or refuses) only when ``verbose``."""
    from vg_drake.tasks.buzzwire.passivity_report import table_rows

    if not verbose:
        logging.getLogger("drake").setLevel(logging.WARNING)
    start, count = time.monotonic(), [0]

    def progress(name: str, rows: list) -> None:
        count[0] += 1
        verdicts = ", ".join(f"{row.port} {row.report.verdict}" for row in rows)
        elapsed = time.monotonic() - start
        print(f"  [{count[0]}] {name}: {verdicts} ({elapsed:.0f} s)", file=sys.stderr, flush=True)

    return table_rows(include_arm, progress)


def in_child_process(function, *args):
    """``function(*args)`` run in a forked child process, its result returned. A Ctrl-C here kills the
    child at once and raises KeyboardInterrupt: a solver deep in C++ sees Python's KeyboardInterrupt only
    when it returns (and Drake then logs it as an error and goes on), so the parent, which only waits,
    takes the signal instead (the child ignores it). An exception in the child is raised here as a
    CommandError with its message."""
    import multiprocessing

    from vg_drake.realtime import ignoring_interrupts

    context = multiprocessing.get_context("fork")
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(sender, function, args), daemon=True)
    with ignoring_interrupts():
        child.start()
    sender.close()
    try:
        while not receiver.poll(0.1):
            if not child.is_alive():
                break
        ok, value = (
            receiver.recv() if receiver.poll() else (False, f"the child process ended ({child.exitcode})")
        )
    except KeyboardInterrupt:
        child.kill()
        child.join()
        raise
    child.join()
    if not ok:
        raise CommandError(value)
    return value


def _child(sender, function, args) -> None:
    try:
        sender.send((True, function(*args)))
    except Exception as error:  # (any error: the parent reports it)
        sender.send((False, f"{type(error).__name__}: {error}"))


EXAMPLES = """examples:
  vg-drake buzzwire                                   the built-in scenario (proxy guides): its metrics
  vg-drake buzzwire --compare --json runs.json        none, admittance and proxy on the same operator
  vg-drake buzzwire --set operator.preferred_speed_m_per_s=0.3 --guides admittance
  vg-drake buzzwire --scenario my.yaml --html replay.html --plot figures/
  vg-drake buzzwire --meshcat                         watch it live (paced at real time)
  vg-drake buzzwire --interactive                     be the operator: a gamepad or the keyboard pushes
  vg-drake run approach                               the paper's Sec. 3.2 task: three walls, then the path
  vg-drake scenario buzzwire > my.yaml                every field of the scenario, to edit and pass back
  vg-drake push --arm iiwa14 --level acceleration
  vg-drake passivity --markdown
  vg-drake robot-sim & vg-drake controller            the controller against a simulated cell over LCM
  vg-drake study models/studies/ten_operators.yaml --out out/ten --workers 2
"""


def positive_number(text: str) -> float:
    """An option's value that must be a finite positive number (argparse names the option)."""
    value = _number(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def non_negative_number(text: str) -> float:
    value = _number(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be a number >= 0, got {text!r}")
    return value


def non_negative_integer(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def positive_integer(text: str) -> int:
    value = non_negative_integer(text)
    if value == 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse's parser that suggests the option meant when one is misspelt (Python 3.11's does not)."""

    def error(self, message: str):
        if message.startswith("unrecognized arguments:"):
            known = [option for action in self._actions for option in action.option_strings]
            for word in message.split(":", 1)[1].split():
                close = difflib.get_close_matches(word.split("=")[0], known, n=1, cutoff=0.6)
                if close:
                    message += f" (did you mean {close[0]}?)"
                    break
        super().error(message)


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows an option's default where it has one worth showing (not None, not a plain flag's False)."""

    def _get_help_string(self, action) -> str:
        if action.default in (None, False) or "default:" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="vg-drake",
        description="Unified virtual guides (Zlajpah & Petric, Robotica 2020) as Drake systems.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"vg-drake {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    parser.subcommands = commands.choices
    adders = (
        _add_buzzwire,
        _add_run,
        _add_scenario,
        _add_push,
        _add_passivity,
        _add_cell_commands,
        _add_study,
    )
    for add in adders:
        add(commands, _Formatter)
    return parser


def _add_scenario_options(parser, until_complete: bool = True) -> None:
    """A task run's scenario options: --seed, --scenario, --duration, --set and, for a run,
    --until-complete."""
    parser.add_argument(
        "--seed", type=non_negative_integer, help="the operator's seed (default: the scenario's)"
    )
    parser.add_argument(
        "--scenario", metavar="FILE", help="scenario YAML: any subset of fields, over the built-in scenario"
    )
    parser.add_argument("--duration", type=positive_number, metavar="S", help="longest simulated time [s]")
    parser.add_argument(
        "--set",
        action="append",
        metavar="FIELD=VALUE",
        help="set one scenario field, e.g. operator.preferred_speed_m_per_s=0.3 (repeatable)",
    )
    if not until_complete:
        return
    parser.add_argument(
        "--until-complete",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="end a run when the task is done (--no-until-complete: run the whole duration)",
    )


def _add_buzzwire(commands, formatter) -> None:
    buzzwire = commands.add_parser(
        "buzzwire",
        help="the paper's Buzz-Wire experiment (Sec. 4) with a simulated operator; prints its metrics",
        description="Runs the Buzz-Wire experiment (the paper's Sec. 4) and prints the metrics that the "
        "metrics table of docs/buzzwire.md defines. The scenario is the built-in one (the paper's values), "
        "overlaid by --scenario, then --seed, --wire, --duration and --set.",
        formatter_class=formatter,
    )
    buzzwire.add_argument(
        "--guides", choices=["none", "admittance", "proxy"], help="guide mode (default: the scenario's)"
    )
    buzzwire.add_argument("--compare", action="store_true", help="run none, admittance and proxy; one table")
    buzzwire.add_argument("--wire", metavar="FILE", help="wire CSV (x,y,z in the wire's plane frame)")
    _add_scenario_options(buzzwire)
    buzzwire.add_argument(
        "--fault",
        action="append",
        metavar="KIND[:START[:DURATION[:MAGNITUDE]]]",
        help="inject an F/T sensor fault between the sensor and the controller (repeatable): KIND one of "
        f"{', '.join(FAULT_KINDS)}; START and DURATION in s (default 1 and 0.2), MAGNITUDE per kind "
        "(spike N, bias_drift N/s, saturation N, delay s, freeze: a push N held in the frozen reading)",
    )
    _add_buzzwire_outputs(buzzwire)


def _add_buzzwire_outputs(parser) -> None:
    """`vg-drake buzzwire`'s outputs and its live view."""
    parser.add_argument("--json", metavar="FILE", help="write the runs (a list) with their scenarios")
    parser.add_argument("--html", metavar="FILE", help="write a self-contained Meshcat replay")
    parser.add_argument("--plot", metavar="DIR", help="write the figures (PNG) to DIR")
    parser.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    parser.add_argument(
        "--interactive",
        action="store_true",
        help="you are the operator: push the ring with a gamepad or the keyboard at the Meshcat page (paced "
        "at real time; until the task is done, Finish or Ctrl-C)",
    )
    parser.add_argument(
        "--hand",
        choices=("gamepad", "sliders"),
        help="--interactive's hand: gamepad (a gamepad or the keyboard: a force; the default) or sliders "
        "(Meshcat's sliders move a hand that pulls the ring through a hand impedance)",
    )
    parser.add_argument(
        "--realtime-rate",
        type=positive_number,
        metavar="R",
        help="pace the simulation at R x real time (default: 1 with --meshcat or --interactive, else "
        "as fast as it goes)",
    )
    parser.add_argument(
        "--browser-timeout",
        type=non_negative_number,
        metavar="S",
        help="with --meshcat / --interactive, wait this long for a browser (default: until one connects "
        "when run from a terminal, else not at all)",
    )
    parser.add_argument(
        "--keep-open",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="keep Meshcat up after the run until Ctrl-C (default: yes from a terminal with --meshcat / "
        "--interactive)",
    )


def _add_run(commands, formatter) -> None:
    run = commands.add_parser(
        "run",
        help="run a task of the catalog with its simulated operator; prints its metrics",
        description="Runs one task of the catalog (vg_drake.catalog) with its simulated operator and "
        "prints its metrics. The scenario is the task's built-in one, overlaid by --scenario, then "
        "--seed, --duration and --set.",
        formatter_class=formatter,
    )
    run.add_argument("task", help=f"the task: {', '.join(TASK_NAMES)}")
    _add_scenario_options(run)
    run.add_argument("--json", metavar="FILE", help="write the run with its scenario")


def _add_scenario(commands, formatter) -> None:
    scenario = commands.add_parser(
        "scenario",
        help="print a task's scenario, every field, as YAML (a file to start your own from)",
        description="Prints the task's scenario as YAML: the built-in values (each field's default is "
        "documented in the task's scenario dataclass) overlaid by --scenario, then --seed, --duration and "
        "--set. Save it, edit it and pass it back with --scenario.",
        formatter_class=formatter,
    )
    scenario.add_argument("task", help=f"the task: {', '.join(TASK_NAMES)}")
    _add_scenario_options(scenario, until_complete=False)


def _add_push(commands, formatter) -> None:
    push = commands.add_parser(
        "push",
        help="Fig. 1 without guides: a scripted hand pushes the arm through the admittance virtual robot",
        description="A scripted hand pushes the ring tool towards the base, sideways, twists it and lets "
        "go; prints the tracking error between the real and the virtual tool, the displacement, the peak "
        "joint speed and the real-time factor.",
        formatter_class=formatter,
    )
    push.add_argument("--arm", choices=sorted(ARM_URLS), default="lwr4", help="the arm model")
    push.add_argument("--level", choices=LEVELS, default="velocity", help="admittance level")
    push.add_argument("--force-filter", action="store_true", help="Eq. 18 (velocity level only)")
    push.add_argument("--duration", type=positive_number, default=3.5, metavar="S", help="simulated time [s]")
    push.add_argument("--json", metavar="FILE", help="also write the metrics to FILE")


def _add_passivity(commands, formatter) -> None:
    passivity = commands.add_parser(
        "passivity",
        help="the passivity table: each sub-system model at the hand port (translation, 6-port), both tests",
        description="Linearises each standard sub-system at rest and tests its passivity at the hand port "
        "by the frequency test and a verified KYP certificate; prints verdicts, onsets and bands.",
        formatter_class=formatter,
    )
    passivity.add_argument("--markdown", action="store_true", help="print it as a Markdown table")
    passivity.add_argument(
        "--no-arm", action="store_true", help="leave out the 1 kHz loops with the arm (the slowest models)"
    )
    passivity.add_argument("--json", metavar="FILE", help="also write the rows to FILE")
    passivity.add_argument(
        "--verbose", action="store_true", help="also print the solvers' own messages (Drake's INFO log)"
    )


def _add_cell_commands(commands, formatter) -> None:
    for name, text, description in (
        (
            "controller",
            "the Buzz-Wire controller on an iiwa cell over LCM (drake-iiwa-driver, an F/T driver)",
            "Runs the Buzz-Wire controller (virtual robot, guide selector, path proxy: the same diagram as "
            "the simulation's) at real time against IIWA_STATUS and the F/T channel, publishing "
            "IIWA_COMMAND, at the status period. It waits for the first status, refuses a posture farther "
            "than driver.start_tolerance_rad from the scenario's start, and holds on a stale status or F/T "
            "reading or an arm that does not follow. See docs/real_cell.md.",
        ),
        (
            "robot-sim",
            "a simulated iiwa14 cell with the simulated operator behind the same LCM protocol",
            "Simulates the iiwa14 station (MultibodyPlant) and the operator at real time behind "
            "drake-iiwa-driver's protocol: IIWA_STATUS at the status period, the F/T reading from the "
            "simulated physics, positions from IIWA_COMMAND. It publishes its status at rest until the "
            "first command arrives, then starts. Prints the link's figures at the end.",
        ),
    ):
        cell = commands.add_parser(name, help=text, description=description, formatter_class=formatter)
        cell.add_argument("--lcm", metavar="URL", help="LCM URL (default: the scenario's driver.lcm_url)")
        cell.add_argument(
            "--scenario",
            metavar="FILE",
            help="scenario YAML: any subset of fields, over the built-in scenario",
        )
        cell.add_argument(
            "--set", action="append", metavar="FIELD=VALUE", help="set one scenario field (repeatable)"
        )
        cell.add_argument(
            "--duration",
            type=positive_number,
            metavar="S",
            help="run this long [s] (the scenario's duration_s: the operator's imperfections are drawn for "
            "it)",
        )
        cell.add_argument("--json", metavar="FILE", help="write the run's figures to FILE")
        cell.add_argument(
            "--quiet", action="store_true", help="log warnings only (default: holds and start-up)"
        )
        if name == "robot-sim":
            cell.add_argument(
                "--record", metavar="FILE", help="write the measured motion (t, q, p_T) as a NumPy .npz"
            )
        else:
            cell.add_argument(
                "--interactive",
                action="store_true",
                help="a slider hand in Meshcat that pushes the arm: refused on the real path unless "
                "--allow-slider-hand is given too",
            )
            cell.add_argument(
                "--allow-slider-hand",
                action="store_true",
                help="let --interactive's sliders push the real arm (their force adds to the F/T reading)",
            )
            cell.add_argument(
                "--meshcat-host",
                default="localhost",
                metavar="HOST",
                help="where --interactive's Meshcat listens (another host than localhost opens it to the "
                "network)",
            )


def _add_study(commands, formatter) -> None:
    study = commands.add_parser(
        "study",
        help="a simulated-operator study (a study YAML) on a Dask cluster; a Parquet table and its summary",
        description="Runs every run of a study file (a base scenario and the factors to vary) on Dask: a "
        "LocalCluster with one worker process per core, or an existing scheduler. Results go to "
        "DIR/runs (one Parquet row per run, written as it finishes; a rerun skips the rows already "
        "there) and the summary (statistics, mode comparisons, figures) to DIR/summary.",
        formatter_class=formatter,
    )
    study.add_argument("file", nargs="?", metavar="FILE", help="the study YAML")
    study.add_argument("--out", metavar="DIR", help="where the results and the summary go")
    study.add_argument(
        "--workers", type=positive_integer, metavar="N", help="LocalCluster worker processes (default: cores)"
    )
    study.add_argument("--scheduler", metavar="ADDRESS", help="use this Dask scheduler (tcp://host:8786)")
    study.add_argument("--summary", metavar="DIR", help="only redraw the summary of the results in DIR")


def run_study_command(args) -> int:
    """`vg-drake study FILE --out DIR`: the study's runs on Dask, then its summary; or `--summary DIR`."""
    from vg_drake.study.runner import print_progress, read_results, run_study
    from vg_drake.study.spec import load_study
    from vg_drake.study.summary import mode_table, write_summary

    if (args.file is None) == (args.summary is None):
        raise CommandError("give a study FILE with --out DIR, or --summary DIR")
    if args.summary is not None:
        table = read_results(args.summary)
        if table.empty:
            raise CommandError(f"--summary {args.summary!r}: no results under {args.summary!r}/runs")
        factors = json.loads((Path(args.summary) / "factors.json").read_text())
        out = Path(args.summary)
    else:
        if args.out is None:
            raise CommandError("--out DIR is needed with a study FILE")
        study = load_study(args.file)
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        factors = study.factors
        write_atomically(out / "factors.json", json.dumps(factors))
        print(f"vg-drake study {study.name}: {len(study.runs)} runs into {out}", file=sys.stderr)
        table = run_study(study, out, workers=args.workers, scheduler=args.scheduler, progress=print_progress)
    written = write_summary(table, factors, out / "summary")
    print(mode_table(table))
    failed = int((table["error"].fillna("") != "").sum()) if "error" in table else 0
    print(f"\n{len(table)} runs ({failed} failed); summary in {written['groups'].parent}", file=sys.stderr)
    if failed:
        print(
            f"vg-drake study: {failed} of {len(table)} runs failed (their rows hold the error; running the "
            "study again retries them)",
            file=sys.stderr,
        )
    return 1 if failed else 0


def _simulated(t: float, duration_s: float) -> None:
    if sys.stderr.isatty():
        print(
            f"\r  simulated {t:5.2f} / {duration_s:.2f} s",
            end="\n" if t >= duration_s else "",
            file=sys.stderr,
        )


def run_push_command(args) -> int:
    if args.force_filter and args.level != "velocity":
        raise CommandError("--force-filter is Eq. 18 of the velocity level: drop it or use --level velocity")
    json_path = _writable_file("--json", args.json)
    metrics = run_push(args.arm, args.level, args.duration, args.force_filter, _simulated)
    width = max(len(key) for key in metrics)
    for key, value in metrics.items():
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        print(f"{key:<{width}}  {shown}")
    if json_path is not None:
        write_atomically(json_path, json.dumps(metrics, indent=2))
    return 0


def _cell_scenario(args):
    """The scenario of `vg-drake controller` / `robot-sim`: models/buzzwire/cell.yaml (the iiwa14, the
    protocol's arm, at 5 ms with gains stable there) or --scenario over the default scenario, then --set and
    --lcm."""
    from vg_drake.tasks.buzzwire.scenario import CELL_SCENARIO, load_scenario

    return _task_scenario(load_scenario, args, CELL_SCENARIO)


def run_cell_command(args) -> int:
    """`vg-drake controller` / `vg-drake robot-sim`: one end of the LCM link at real time."""
    from vg_drake.diagrams.lcm_cell import NoStatusError, StartPostureError, run_controller, run_robot_sim

    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(message)s")
    json_path = _writable_file("--json", args.json)
    record_path = _writable_file("--record", getattr(args, "record", None))
    slider = getattr(args, "interactive", False)
    if slider and not args.allow_slider_hand:
        raise CommandError(
            "--interactive is refused on the real path: Meshcat's sliders would push the real arm; add "
            "--allow-slider-hand to enable it"
        )
    if not slider and getattr(args, "allow_slider_hand", False):
        raise CommandError("--allow-slider-hand enables --interactive's sliders: give --interactive too")
    from vg_drake.tasks.buzzwire.cell import buzzwire_cell

    scenario = _cell_scenario(args)
    print(f"vg-drake {args.command}: LCM {scenario.driver.lcm_url}", file=sys.stderr, flush=True)
    cell = buzzwire_cell(scenario)
    try:
        if args.command == "controller":
            hand = None
            if slider:
                from vg_drake.systems.interactive_hand import SliderHand

                meshcat = _start_meshcat(True, args.meshcat_host)
                print(f"  slider hand ENABLED: Meshcat at {meshcat.web_url()}", file=sys.stderr, flush=True)
                hand = SliderHand(meshcat, cell.control.X_WT0.translation())
            run = run_controller(cell, slider_hand=hand)
        else:
            run = run_robot_sim(cell)
    except (NoStatusError, StartPostureError) as error:
        raise CommandError(str(error)) from error
    figures = run.figures()
    if record_path is not None:
        run.save(record_path)
    print(json.dumps(figures, indent=2))
    if json_path is not None:
        write_atomically(json_path, json.dumps(figures, indent=2))
    return 0


COMMANDS = {
    "buzzwire": run_buzzwire_command,
    "run": run_task_command,
    "scenario": run_scenario_command,
    "controller": run_cell_command,
    "robot-sim": run_cell_command,
    "push": run_push_command,
    "passivity": run_passivity_command,
    "study": run_study_command,
}


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:  # the subcommand's parser says it, with its usage and the option meant
        parser.subcommands[args.command].error(f"unrecognized arguments: {' '.join(unknown)}")
    use_single_threaded_blas()
    try:
        return COMMANDS[args.command](args)
    except (CommandError, ValueError, OSError) as error:
        message = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        parser.exit(2, f"vg-drake {args.command}: {message}\n")
    except KeyboardInterrupt:
        print(f"\nvg-drake {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
