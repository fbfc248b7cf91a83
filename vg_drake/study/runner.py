"""Runs a study's runs on a Dask cluster and keeps the results as a tidy Parquet table, one row per run.

Each finished run is written at once as its own Parquet file ``DIR/runs/<key>.parquet`` (a temporary
file renamed, so a stopped study leaves only whole rows), and :func:`read_results` reads them all as one
table. A rerun skips the keys that succeeded, so a study that stopped resumes where it was, and it runs the
failed rows again (a row's key covers its scenario, the files it names and the package's version: a changed
wire CSV or another version is a new run). A run that raises is recorded with its error (and no metrics) and
does not stop the study; a worker that dies is replaced and its run started again by Dask (``retries``), and
a run that kills its worker every time becomes a failed row naming that.

A study holds a lock on its folder (``DIR/runs/.lock``) while it runs: a second study into the same folder is
refused. At its start it removes the temporary files a killed study left, and a row file that cannot be read
(a disk that filled, a copy cut short) is moved aside into ``DIR/runs/damaged/`` with a warning and run again.

A row holds: ``key``, ``study``, every setting of the study's factors (dotted field names), ``repetition``,
``task``, ``guides`` (the scenario's guide mode), ``seed``, the person that seed drew (each trait of
:data:`vg_drake.human.population.TRAITS` as ``operator.<field>``, and ``operator.stiffest_hand_stiffness``
and ``_damping``: :func:`~vg_drake.human.population.traits_of`), every metric of the task (for Buzz-Wire, the
metrics table of docs/buzzwire.md; ``zone_sequence`` joined by commas),
``error`` (empty when the run succeeded), ``worker_wall_time_s``, ``vg_drake_version`` and the full
scenario as JSON (``scenario_json``).
"""

import fcntl
import json
import logging
import os
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import dask
import pandas as pd

from vg_drake import __version__
from vg_drake.files import replaced_atomically
from vg_drake.human.population import traits_of
from vg_drake.realtime import ignoring_interrupts
from vg_drake.scenarios import scenario_yaml
from vg_drake.study.spec import Study, StudyRun, scenario_json

# The scheduler sends a worker a run only when it is free: a run that kills its worker then takes no other
# run queued there with it (Dask counts every run on a dead worker as suspect).
ONE_RUN_PER_WORKER = {"distributed.scheduler.worker-saturation": 1.0}

# The environment of every worker process: one BLAS thread (a 6x7 product is slower with two).
WORKER_ENVIRONMENT = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def run_cell(task_name: str, scenario_yaml: str, until_complete: bool) -> dict:
    """Runs one scenario of the catalog's task ``task_name`` (given as its YAML) and returns its metrics,
    or ``{"error": ...}``. This is what a worker executes; it uses one BLAS thread."""
    from pydrake.common.yaml import yaml_load_typed

    from vg_drake.catalog import task
    from vg_drake.realtime import use_single_threaded_blas

    use_single_threaded_blas()
    started = time.perf_counter()
    try:
        entry = task(task_name)
        scenario = yaml_load_typed(schema=entry.schema, data=scenario_yaml)
        metrics = entry.run(scenario, until_complete)
    except Exception as error:  # a failing run is a result: recorded, not raised
        return {
            "error": f"{type(error).__name__}: {error}",
            "worker_wall_time_s": time.perf_counter() - started,
        }
    metrics["zone_sequence"] = ",".join(metrics["zone_sequence"])
    return {**metrics, "error": "", "worker_wall_time_s": time.perf_counter() - started}


def _row(study: Study, run: StudyRun, result: dict) -> dict:
    settings = {name: run.settings.get(name) for name in study.factors}
    return {
        "key": run.key,
        "study": study.name,
        **{name: _cell(value) for name, value in settings.items()},
        "repetition": run.repetition,
        "task": study.task,
        "guides": run.scenario.guides,
        "seed": run.scenario.operator.seed,
        **traits_of(run.scenario.operator),
        **{name: value for name, value in result.items() if name not in ("guides", "seed")},
        "vg_drake_version": __version__,
        "scenario_json": scenario_json(run.scenario),
    }


def _cell(value):
    return json.dumps(value) if isinstance(value, list | dict) else value


def _write_row(folder: Path, row: dict) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with replaced_atomically(folder / f"{row['key']}.parquet") as temporary:
        pd.DataFrame([row]).to_parquet(temporary, index=False)


def read_results(out_dir: str | Path) -> pd.DataFrame:
    """All rows written so far under ``out_dir`` (empty table if none). A row file that cannot be read is
    moved into ``runs/damaged/`` with a warning naming it (a rerun of the study runs it again)."""
    rows = []
    for file in sorted((Path(out_dir) / "runs").glob("*.parquet")):
        try:
            rows.append(pd.read_parquet(file))
        except Exception as error:  # pyarrow raises several kinds for a cut or garbled file
            damaged = file.parent / "damaged"
            damaged.mkdir(exist_ok=True)
            os.replace(file, damaged / file.name)
            warnings.warn(
                f"study row {file} cannot be read ({type(error).__name__}: {error}); moved to {damaged} "
                "(run the study again to redo it)",
                stacklevel=2,
            )
    return pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()


def succeeded_keys(table: pd.DataFrame) -> set[str]:
    """The keys of the rows of ``table`` whose run succeeded (an empty ``error``)."""
    if table.empty:
        return set()
    return set(table.loc[table["error"].fillna("") == "", "key"])


@contextmanager
def study_folder(folder: Path) -> Iterator[Path]:
    """Holds the lock of a study's ``runs`` folder (refusing a second study into it) and removes the
    temporary files a killed study left there."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            message = f"another study is running into {folder.parent}: wait for it, or give another --out"
            raise ValueError(message) from None
        for stale in folder.glob("*.tmp"):
            stale.unlink(missing_ok=True)
        yield folder


def _lost_run(error: BaseException) -> dict:
    """The result of a run whose worker died every time (or that Dask could not run at all)."""
    if type(error).__name__ == "KilledWorker":
        deaths = int(dask.config.get("distributed.scheduler.allowed-failures")) + 1
        cause = (
            f"KilledWorker: the run's worker process died {deaths} times (a crash, or out of memory); Dask "
            "gave up on it"
        )
    else:
        cause = f"{type(error).__name__}: {error}"
    return {"error": cause}


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Callable[[int, int, int, float], None] | None = None,
    cell: Callable[[str, str, bool], dict] = run_cell,
    retries: int = 2,
) -> pd.DataFrame:
    """Runs the runs of ``study`` not yet in ``out_dir`` and returns the whole table. ``workers``: worker
    processes of a LocalCluster (default: one per core); ``scheduler``: the address of an existing Dask
    scheduler instead (``tcp://host:8786``). ``progress(done, failed, total, eta_s)`` is called after each
    finished run. ``cell`` is the function a worker runs (``run_cell``). Rows that failed are run again;
    a run whose worker dies more often than Dask allows (``distributed.scheduler.allowed-failures``, 3) is
    a failed row; ``retries``: how often Dask runs again a run that raised in Dask itself."""
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    out = Path(out_dir)
    with study_folder(out / "runs") as folder:
        done = succeeded_keys(read_results(out))
        pending = [run for run in study.runs if run.key not in done]
        if pending:
            _run_pending(study, pending, folder, workers, scheduler, progress, cell, retries)
    return read_results(out)


def _run_pending(study, pending, folder, workers, scheduler, progress, cell, retries) -> None:
    """Runs ``pending`` on a cluster, writing each row into ``folder`` as it finishes."""
    from distributed import Client, as_completed

    total = len(study.runs)
    finished, failed = total - len(pending), 0
    cluster = None
    if scheduler is None:
        with ignoring_interrupts(), dask.config.set(ONE_RUN_PER_WORKER):
            cluster = _local_cluster(workers)  # (a Ctrl-C ends this process, and so the workers)
    client = Client(cluster if cluster is not None else scheduler)
    started = time.monotonic()
    try:
        futures = {
            client.submit(
                cell,
                study.task,
                scenario_yaml(run.scenario),
                study.until_complete,
                key=f"run-{run.key}",
                retries=retries,
                pure=False,
            ): run
            for run in pending
        }
        for future in as_completed(futures):
            run = futures[future]
            try:
                result = future.result()
            except Exception as error:  # the worker died every time (KilledWorker), or Dask failed the run
                result = _lost_run(error)
            failed += bool(result.get("error"))
            _write_row(folder, _row(study, run, result))
            finished += 1
            if progress is not None:
                elapsed = time.monotonic() - started
                ran = finished - (total - len(pending))
                eta = elapsed / ran * (total - finished) if ran else float("nan")
                progress(finished, failed, total, eta)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _local_cluster(workers: int | None):
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers or os.cpu_count() or 1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        env=WORKER_ENVIRONMENT,
        silence_logs=logging.ERROR,
    )


def print_progress(done: int, failed: int, total: int, eta_s: float) -> None:
    """A one-line progress bar on stderr: runs done, failures and the estimated time left."""
    width = 30
    bar = "#" * int(width * done / total) + "." * (width - int(width * done / total))
    eta = f"{eta_s / 60:.1f} min" if eta_s == eta_s else "?"
    end = "\n" if done == total or not sys.stderr.isatty() else ""
    print(
        f"\r  [{bar}] {done}/{total} runs, {failed} failed, ETA {eta}", end=end, file=sys.stderr, flush=True
    )
