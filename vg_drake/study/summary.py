"""What a study's table says: per group the mean, standard deviation and 95% confidence interval of each
metric; the guide modes compared pairwise with the Mann-Whitney U test and its effect size; the per-mode
table of docs/buzzwire.md; and figures (a box plot per metric by mode and factor, and the main metrics
against each numeric factor by mode, with confidence intervals).

The confidence interval is Student's t on the group's runs, ``mean +- t_{0.975, n-1} s / sqrt(n)``. The
comparison of two modes is two-sided Mann-Whitney U on the runs that succeeded (no normality assumed);
the effect size is the rank-biserial correlation ``r = 2 U / (n1 n2) - 1`` with U the first mode's statistic
(Cliff's delta), from -1 (every run of the second mode higher) to 1 (every run of the first higher).
"""

import itertools
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import scipy.stats

from vg_drake.files import replaced_atomically, save_figure

# The guide modes in the order the tables show them (a task's other modes follow, sorted).
MODES = ("none", "admittance", "proxy", "guided")
METRICS = (
    "contacts",
    "max_path_error_m",
    "rms_path_error_m",
    "entry_path_error_m",
    "operator_effort_Ns",
    "operator_work_J",
    "max_path_speed_ratio",
    "max_joint_speed_rad_s",
    "max_switch_acceleration_mps2",
    "max_wall_penetration_m",
    "capture_time_s",
    "completion_time_s",
)
# How a metric is shown on a figure: its name for a reader, its unit, and the factor from its stored SI value.
METRIC_LABELS = {
    "contacts": ("contacts", "per run", 1.0),
    "max_path_error_m": ("largest tracking error", "mm", 1e3),
    "rms_path_error_m": ("rms tracking error", "mm", 1e3),
    "entry_path_error_m": ("largest error entering the path", "mm", 1e3),
    "operator_effort_Ns": ("operator's effort (integral of |F|)", "N s", 1.0),
    "operator_work_J": ("operator's work at the hand port", "J", 1.0),
    "max_path_speed_ratio": ("largest path speed / Eq. 42 bound", "-", 1.0),
    "max_joint_speed_rad_s": ("largest joint speed", "rad/s", 1.0),
    "max_switch_acceleration_mps2": ("largest commanded acceleration at a switch", "m/s²", 1.0),
    "max_wall_penetration_m": ("deepest wall penetration (negative: inside)", "mm", 1e3),
    "capture_time_s": ("time to reach the path", "s", 1.0),
    "completion_time_s": ("completion time", "s", 1.0),
}


def modes_of(table: pd.DataFrame) -> list[str]:
    """The guide modes in ``table``, in MODES' order, then any others sorted."""
    present = set(table["guides"]) if "guides" in table else set()
    return [mode for mode in MODES if mode in present] + sorted(present - set(MODES))


def succeeded(table: pd.DataFrame) -> pd.DataFrame:
    """The runs without an error."""
    return table[table["error"].fillna("") == ""] if "error" in table else table


def group_statistics(table: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per group of ``by``: n, and mean, std, ci95_low, ci95_high of each metric (long form: one row per
    group and metric)."""
    rows = []
    ok = succeeded(table)
    for keys, group in ok.groupby(by, dropna=False, sort=True):
        keys = keys if isinstance(keys, tuple) else (keys,)
        for metric in METRICS:
            if metric not in group:
                continue
            values = pd.to_numeric(group[metric], errors="coerce").dropna().to_numpy(dtype=float)
            n = len(values)
            mean = float(values.mean()) if n else math.nan
            std = float(values.std(ddof=1)) if n > 1 else math.nan
            half = scipy.stats.t.ppf(0.975, n - 1) * std / math.sqrt(n) if n > 1 else math.nan
            rows.append(
                {
                    **dict(zip(by, keys, strict=True)),
                    "metric": metric,
                    "n": n,
                    "mean": mean,
                    "std": std,
                    "ci95_low": mean - half,
                    "ci95_high": mean + half,
                }
            )
    return pd.DataFrame(rows)


def compare_modes(table: pd.DataFrame) -> pd.DataFrame:
    """Every pair of guide modes for every metric: the medians, Mann-Whitney U, its two-sided p-value and
    the rank-biserial effect size (see the module doc)."""
    ok = succeeded(table)
    rows = []
    for first, second in itertools.combinations(modes_of(ok), 2):
        for metric in METRICS:
            if metric not in ok:
                continue
            a = pd.to_numeric(ok.loc[ok["guides"] == first, metric], errors="coerce").dropna().to_numpy(float)
            b = (
                pd.to_numeric(ok.loc[ok["guides"] == second, metric], errors="coerce")
                .dropna()
                .to_numpy(float)
            )
            if not len(a) or not len(b):
                continue
            if np.all(a == a[0]) and np.all(b == a[0]):
                u, p = len(a) * len(b) / 2.0, 1.0  # all equal: no difference to test
            else:
                u, p = scipy.stats.mannwhitneyu(a, b, alternative="two-sided")
            rows.append(
                {
                    "first": first,
                    "second": second,
                    "metric": metric,
                    "n_first": len(a),
                    "n_second": len(b),
                    "median_first": float(np.median(a)),
                    "median_second": float(np.median(b)),
                    "U": float(u),
                    "p_value": float(p),
                    "rank_biserial": float(2.0 * u / (len(a) * len(b)) - 1.0),
                }
            )
    return pd.DataFrame(rows)


def _mm(value: float) -> str:
    return f"{1e3 * value:.2f}" if np.isfinite(value) else UNDEFINED


UNDEFINED = "undefined"  # a metric no run of the mode defines (its ring never reached the path)


def _over_defined(rows: pd.DataFrame, metric: str, how: str) -> float:
    """The ``how`` ("max" or "mean") of a metric over the runs that define it (NaN: none does); a run whose
    ring never reached the path has no tracking error, which is not 0."""
    values = pd.to_numeric(rows[metric], errors="coerce").dropna()
    return float(getattr(values, how)()) if len(values) else float("nan")


def _number(value: float, digits: int) -> str:
    return f"{value:.{digits}f}" if np.isfinite(value) else UNDEFINED


# The per-mode table's columns: header, the metric it needs, and its cell from the mode's rows (n of them).
MODE_COLUMNS = (
    ("completed", "completed", lambda rows, n: f"{int(rows['completed'].sum())}/{n}"),
    ("runs with contact", "contacts", lambda rows, n: f"{int((rows['contacts'] > 0).sum())}/{n}"),
    ("contacts (total)", "contacts", lambda rows, n: f"{int(rows['contacts'].sum())}"),
    (
        "max tracking error [mm]",
        "max_path_error_m",
        lambda rows, n: _mm(_over_defined(rows, "max_path_error_m", "max")),
    ),
    (
        "mean rms tracking error [mm]",
        "rms_path_error_m",
        lambda rows, n: _mm(_over_defined(rows, "rms_path_error_m", "mean")),
    ),
    (
        "max entry error [mm]",
        "entry_path_error_m",
        lambda rows, n: _mm(_over_defined(rows, "entry_path_error_m", "max")),
    ),
    (
        "max wall penetration [mm]",
        "max_wall_penetration_m",
        lambda rows, n: _mm(_over_defined(rows, "max_wall_penetration_m", "max")),
    ),
    ("mean effort [N s]", "operator_effort_Ns", lambda rows, n: f"{rows['operator_effort_Ns'].mean():.1f}"),
    (
        "max joint speed [rad/s]",
        "max_joint_speed_rad_s",
        lambda rows, n: f"{rows['max_joint_speed_rad_s'].max():.2f}",
    ),
    (
        "max path-speed ratio",
        "max_path_speed_ratio",
        lambda rows, n: _number(_over_defined(rows, "max_path_speed_ratio", "max"), 2),
    ),
    (
        "max accel. at switches [m/s²]",
        "max_switch_acceleration_mps2",
        lambda rows, n: f"{rows['max_switch_acceleration_mps2'].max():.1f}",
    ),
    ("mean real-time factor", "realtime_factor", lambda rows, n: f"{rows['realtime_factor'].mean():.2f}"),
)


def mode_table(table: pd.DataFrame) -> str:
    """The per-mode table (Markdown) of the metrics the task has, of MODE_COLUMNS: for Buzz-Wire (docs/
    buzzwire.md) completed runs, runs with contact, contacts, the largest tracking and entry errors, the mean
    rms tracking error and effort, the largest joint speed, path-speed ratio and switch acceleration, the
    mean real-time factor; for the approach task also the largest wall penetration."""
    ok = succeeded(table)
    columns = [column for column in MODE_COLUMNS if column[1] in ok]
    lines = [
        "| guides | " + " | ".join(header for header, _, _ in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for mode in modes_of(ok):
        rows = ok[ok["guides"] == mode]
        lines.append(f"| {mode} | " + " | ".join(cell(rows, len(rows)) for _, _, cell in columns) + " |")
    return "\n".join(lines)


FACTOR_METRICS = ("completion_time_s", "contacts", "operator_effort_Ns")


def numeric_factors(table: pd.DataFrame, factors: list[str]) -> list[str]:
    """The study's factors other than the guide mode and the seed that take more than one number."""
    return [
        factor
        for factor in factors
        if factor not in ("guides", "operator.seed")
        and factor in table
        and table[factor].nunique() > 1
        and pd.api.types.is_numeric_dtype(table[factor])
    ]


def _by_factor(table: pd.DataFrame, factor: str, metrics) -> tuple[pd.DataFrame, list[str], pd.DataFrame]:
    """What :func:`factor_figure` and :func:`factor_table` show: the runs that succeeded, the ``metrics``
    they define, and the statistics per mode and value of ``factor``."""
    ok = succeeded(table)
    metrics = [metric for metric in metrics if metric in ok and not ok[metric].dropna().empty]
    return ok, metrics, group_statistics(ok, ["guides", factor])


def factor_figure(table: pd.DataFrame, factor: str, metrics=FACTOR_METRICS, scale: float = 1.0, label=None):
    """One panel per metric (those the table has): its mean over the runs against ``factor`` (times
    ``scale``, named ``label``), a line per guide mode, with the 95 % confidence interval of the mean
    (Student's t, :func:`group_statistics`) as error bars; returns the figure."""
    ok, metrics, statistics = _by_factor(table, factor, metrics)
    figure, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 3.6), squeeze=False)
    for axis, metric in zip(axes[0], metrics, strict=True):
        name, unit, metric_scale = METRIC_LABELS[metric]
        for mode in modes_of(ok):
            rows = statistics[(statistics["guides"] == mode) & (statistics["metric"] == metric)]
            rows = rows.sort_values(factor)
            x = rows[factor].to_numpy(float) * scale
            mean = rows["mean"].to_numpy(float) * metric_scale
            half = (rows["ci95_high"] - rows["mean"]).fillna(0.0).to_numpy(float) * metric_scale
            axis.errorbar(x, mean, yerr=half, marker="o", capsize=3, label=mode)
        axis.set_xlabel(label or factor)
        axis.set_ylabel(f"{name} [{unit}]")
        axis.set_title(name, fontsize=9)
    axes[0][0].legend(title="guides (mean, 95 % CI)", fontsize=7)
    figure.tight_layout()
    return figure


def factor_table(table: pd.DataFrame, factor: str, metrics=FACTOR_METRICS, scale: float = 1.0) -> str:
    """The numbers of :func:`factor_figure` as Markdown: a row per value of ``factor`` (times ``scale``), a
    column per mode and metric, each cell the mean with its 95 % confidence interval (and n once per row)."""
    ok, metrics, statistics = _by_factor(table, factor, metrics)
    modes = modes_of(ok)
    header = [f"{METRIC_LABELS[m][0]} [{METRIC_LABELS[m][1]}], {mode}" for m in metrics for mode in modes]
    lines = [f"| {factor} | n | " + " | ".join(header) + " |", "|---|---|" + "---|" * len(header)]
    for value in sorted(statistics[factor].unique()):
        rows = statistics[statistics[factor] == value]
        cells = []
        for metric in metrics:
            for mode in modes:
                row = rows[(rows["guides"] == mode) & (rows["metric"] == metric)]
                if row.empty:
                    cells.append("")
                    continue
                row, unit_scale = row.iloc[0], METRIC_LABELS[metric][2]
                mean, low, high = (unit_scale * row[k] for k in ("mean", "ci95_low", "ci95_high"))
                cells.append(f"{mean:.3g} [{low:.3g}, {high:.3g}]" if math.isfinite(low) else f"{mean:.3g}")
        n = int(rows["n"].min())
        lines.append(f"| {value * scale:.4g} | {n} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def save_figures(table: pd.DataFrame, factors: list[str], directory: str | Path) -> list[Path]:
    """A box plot per metric by guide mode (one box per mode and value of the first other factor, if
    any), and per numeric factor (:func:`numeric_factors`) completion time, contacts and effort against it
    by mode (:func:`factor_figure`); returns the PNG paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    ok = succeeded(table)
    modes = modes_of(ok)
    others = [f for f in factors if f not in ("guides", "operator.seed") and f in ok and ok[f].nunique() > 1]
    hue = others[0] if others else None
    paths = []
    for metric in METRICS:
        if metric not in ok or ok[metric].dropna().empty:
            continue
        name, unit, scale = METRIC_LABELS[metric]
        figure, axis = plt.subplots(figsize=(7, 3.5))
        groups, labels = [], []
        for mode in modes:
            rows = ok[ok["guides"] == mode]
            for value in sorted(rows[hue].unique(), key=str) if hue else [None]:
                selected = rows if value is None else rows[rows[hue] == value]
                values = pd.to_numeric(selected[metric], errors="coerce").dropna().to_numpy(float)
                groups.append(values * scale)
                labels.append(mode if value is None else f"{mode}\n{hue}={value}")
        axis.boxplot(groups, tick_labels=labels, showmeans=True)
        axis.set_title(f"{name} by guide mode" + (f" and {hue}" if hue else "") + " (triangle: mean)")
        axis.set_ylabel(f"{name} [{unit}]")
        axis.set_xlabel("guide mode")
        axis.tick_params(axis="x", labelsize=7)
        paths.append(save_figure(figure, out / f"box_{metric}.png"))
    for factor in numeric_factors(ok, factors):
        paths.append(save_figure(factor_figure(ok, factor), out / f"by_{factor}.png"))
    return paths


def write_summary(table: pd.DataFrame, factors: list[str], directory: str | Path) -> dict[str, Path]:
    """Writes groups.csv (statistics per mode and factor), comparisons.csv, modes.md, per numeric factor
    by_<factor>.md (:func:`factor_table`) and the figures under ``directory``; returns what it wrote."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    by = ["guides", *[f for f in factors if f not in ("guides", "operator.seed")]]
    written = {
        "groups": out / "groups.csv",
        "comparisons": out / "comparisons.csv",
        "modes": out / "modes.md",
    }
    with replaced_atomically(written["groups"]) as temporary:  # each file whole or not at all
        group_statistics(table, by).to_csv(temporary, index=False)
    with replaced_atomically(written["comparisons"]) as temporary:
        compare_modes(table).to_csv(temporary, index=False)
    with replaced_atomically(written["modes"]) as temporary:
        temporary.write_text(mode_table(table) + "\n")
    for factor in numeric_factors(succeeded(table), factors):
        written[f"by_{factor}_table"] = out / f"by_{factor}.md"
        with replaced_atomically(written[f"by_{factor}_table"]) as temporary:
            temporary.write_text(factor_table(table, factor) + "\n")
    for path in save_figures(table, factors, out / "figures"):
        written[path.stem] = path
    return written
