"""Runs a study's runs on a Dask cluster and keeps the results as a tidy Parquet table, one row per run.

Each finished run is written at once as its own Parquet file ``DIR/runs/<key>.parquet`` (a temporary
file renamed, so a stopped study leaves only whole rows), and :func:`read_results` reads them all as one
table. A rerun skips the keys already there, so a study that stopped resumes where it was. A run that raises
is recorded with its error (and no metrics) and does not stop the study; a worker that dies is replaced and
its run started again by Dask (``retries``).

A row holds: ``key``, ``study``, every setting of the study's factors (dotted field names), ``repetition``,
``task``, ``guides`` (the scenario's guide mode), ``seed``, every metric of the task (for Buzz-Wire, the
metrics table of docs/buzzwire.md; ``zone_sequence`` joined by commas),
``error`` (empty when the run succeeded), ``worker_wall_time_s``, ``vg_drake_version`` and the full
scenario as JSON (``scenario_json``).
"""

import json
import logging
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from vg_drake import __version__
from vg_drake.files import replaced_atomically
from vg_drake.realtime import ignoring_interrupts
from vg_drake.scenarios import scenario_yaml
from vg_drake.study.spec import Study, StudyRun, scenario_json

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
    """All rows written so far under ``out_dir`` (empty table if none)."""
    files = sorted((Path(out_dir) / "runs").glob("*.parquet"))
    if not files:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(file) for file in files], ignore_index=True)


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
    finished run. ``cell`` is the function a worker runs (``run_cell``)."""
    from distributed import Client, as_completed

    out = Path(out_dir)
    folder = out / "runs"
    done = set(read_results(out)["key"]) if folder.is_dir() and any(folder.glob("*.parquet")) else set()
    pending = [run for run in study.runs if run.key not in done]
    total, finished, failed = len(study.runs), len(study.runs) - len(pending), 0
    if not pending:
        return read_results(out)
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"workers must be a positive integer, got {workers!r}")
    cluster = None
    if scheduler is None:
        with ignoring_interrupts():  # a Ctrl-C ends this process (and so the workers), not each worker
            cluster = _local_cluster(workers)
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
            result = future.result()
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
    return read_results(out)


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
