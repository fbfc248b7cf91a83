"""Studies at scale: a study file (a base scenario and the factors to vary) run on a Dask cluster into a
tidy Parquet table, one row per run, and its statistical summary."""

from vg_drake.study.runner import read_results, run_cell, run_study
from vg_drake.study.spec import Study, StudyRun, load_study, scenario_key
from vg_drake.study.summary import compare_modes, group_statistics, mode_table, write_summary

__all__ = [
    "Study",
    "StudyRun",
    "compare_modes",
    "group_statistics",
    "load_study",
    "mode_table",
    "read_results",
    "run_cell",
    "run_study",
    "scenario_key",
    "write_summary",
]
