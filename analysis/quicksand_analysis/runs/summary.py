"""Per-run analysis (RF onset + q-curve class) and the onset table (onsets.csv).

``analyze_run`` is the single place where a run is turned into numbers;
the onsets CSV, the claims and the report all use its result, so they cannot
disagree. The CSV records the smoothing window, so the report can recompute
and check that a given CSV still matches the run files.
"""

import dataclasses
import math

import numpy as np
import pandas as pd

from quicksand_analysis.runs.classify import Classification, classify
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.onsets import RFSummary, format_intervals, rf_summary
from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW, moving_average

TABLE_COLUMNS = (
    "path", "porosity", "sample", "onset_eps_dev", "crosses_RF1", "starts_below_RF1", "min_RF",
    "min_RF_eps_dev", "regains_RF1", "rf_below_intervals", "Z_at_onset", "class",
    "peak_q", "peak_eps_dev", "min_q_after_peak", "min_q_eps_dev", "end_q",
    "recovery", "p0", "p_rise", "p_rises", "eps_dev_end", "smooth_window",
    "wall_seconds", "threads", "engine_version", "file")
"""onsets.csv columns, in order. Stresses (peak_q, min_q_after_peak, end_q,
p0) are in Pa; an empty onset_eps_dev / Z_at_onset means RF never went below 1;
starts_below_RF1 means RF < 1 already at the first output (onset = that eps_dev)."""

ANALYSIS_SERIES = ("eps_dev", "q", "p", "RF", "Z")


@dataclasses.dataclass
class RunAnalysis:
    """One run with its numbers and its smoothed curves."""

    run: object                # io.Run
    rf: RFSummary
    cls: Classification
    eps_dev: np.ndarray        # finite samples used
    RF_smooth: np.ndarray

    @property
    def meta(self):
        return self.run.meta

    @property
    def path(self):
        return self.run.meta.path

    @property
    def porosity(self):
        return self.run.meta.porosity


def analyze_run(run, window=DEFAULT_WINDOW):
    """Onset and classification of one ``io.Run`` with smoothing ``window``."""
    df = run.data
    finite = np.logical_and.reduce([np.isfinite(df[c].to_numpy(dtype=float))
                                    for c in ANALYSIS_SERIES])
    if finite.sum() < 2:
        raise AnalysisError(f"{run.meta.file}: fewer than 2 outputs with finite "
                            f"{', '.join(ANALYSIS_SERIES)}")
    x = df["eps_dev"].to_numpy(dtype=float)[finite]
    if np.any(np.diff(x) < 0):
        raise AnalysisError(f"{run.meta.file}: /series/eps_dev decreases; the analysis "
                            "needs a monotonic loading")
    col = {c: df[c].to_numpy(dtype=float)[finite] for c in ANALYSIS_SERIES}
    rf = rf_summary(x, col["RF"], col["Z"], window)
    cls = classify(x, col["q"], col["p"], window)
    return RunAnalysis(run=run, rf=rf, cls=cls, eps_dev=x,
                       RF_smooth=moving_average(x, col["RF"], window))


def analyze_runs(runs, window=DEFAULT_WINDOW):
    return [analyze_run(r, window) for r in runs]


def _none_to_nan(v):
    return float("nan") if v is None else v


def analysis_table(analyses):
    """The onset table: one row per run, columns ``TABLE_COLUMNS``."""
    rows = []
    for a in analyses:
        m, rf, c = a.meta, a.rf, a.cls
        rows.append({
            "path": m.path, "porosity": m.porosity, "sample": m.sample,
            "onset_eps_dev": _none_to_nan(rf.onset_eps_dev), "crosses_RF1": rf.crosses,
            "starts_below_RF1": rf.starts_below,
            "min_RF": rf.min_RF, "min_RF_eps_dev": rf.min_RF_eps_dev,
            "regains_RF1": rf.regains_RF1,
            "rf_below_intervals": format_intervals(rf.intervals, digits=6),
            "Z_at_onset": _none_to_nan(rf.Z_at_onset), "class": c.label,
            "peak_q": c.peak_q, "peak_eps_dev": c.peak_eps_dev,
            "min_q_after_peak": _none_to_nan(c.min_q), "min_q_eps_dev": _none_to_nan(c.min_eps_dev),
            "end_q": c.end_q, "recovery": _none_to_nan(c.recovery), "p0": c.p0,
            "p_rise": c.p_rise, "p_rises": c.p_rises, "eps_dev_end": float(a.eps_dev[-1]),
            "smooth_window": rf.window, "wall_seconds": _none_to_nan(m.wall_seconds),
            "threads": m.threads, "engine_version": m.engine_version, "file": m.file,
        })
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def table_to_csv(table):
    """CSV text of the onset table (shortest round-trip float repr)."""
    return table.to_csv(index=False)


INTERVAL_COLUMNS = ("run", "porosity", "path", "start", "end")
"""rf_intervals.csv columns: one row per eps_dev interval where the smoothed
RF is below 1 (the onset table's rf_below_intervals, one row each); ``run``
is the run file's name without .h5; a run that never goes below 1 has no row;
an interval still open when the run ends has ``end`` = the run's last eps_dev."""


def intervals_table(analyses):
    """The RF < 1 intervals, long: one row per interval, columns ``INTERVAL_COLUMNS``,
    in the onset table's run order."""
    import os

    rows = []
    for a in analyses:
        run = os.path.splitext(os.path.basename(a.meta.file))[0]
        for start, end in a.rf.intervals:
            rows.append({"run": run, "porosity": a.meta.porosity, "path": a.meta.path,
                         "start": start, "end": end})
    return pd.DataFrame(rows, columns=list(INTERVAL_COLUMNS))


REQUIRED_TABLE_COLUMNS = ("path", "porosity", "onset_eps_dev")


def read_table(file, required=REQUIRED_TABLE_COLUMNS):
    """Read an onsets CSV; raises ``AnalysisError`` for a missing file or column."""
    try:
        table = pd.read_csv(file, dtype={"path": str, "sample": str})
    except FileNotFoundError:
        raise AnalysisError(f"{file}: no such file") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise AnalysisError(f"{file}: not a readable CSV ({str(exc).splitlines()[0]})") from None
    missing = [c for c in required if c not in table.columns]
    if missing:
        raise AnalysisError(f"{file}: missing column(s) {', '.join(missing)}")
    for c in ("porosity", "onset_eps_dev"):
        if c in table.columns:
            try:
                table[c] = pd.to_numeric(table[c], errors="raise")
            except (ValueError, TypeError):
                raise AnalysisError(f"{file}: column {c} is not numeric") from None
    return table


def table_smoothing(table, file):
    """The smoothing window a table was made with (must be one value)."""
    if "smooth_window" not in table.columns:
        return DEFAULT_WINDOW
    values = pd.to_numeric(table["smooth_window"], errors="coerce").dropna().unique()
    if len(values) != 1:
        raise AnalysisError(f"{file}: column smooth_window must hold one value, has {list(values)}")
    return float(values[0])


def _rows_by_run(table):
    return {(str(r["path"]), round(float(r["porosity"]), 6)): r for _, r in table.iterrows()}


def compare_tables(expected, given, file, rel_tol=1e-9):
    """Raise ``AnalysisError`` if ``given`` (a CSV) disagrees with ``expected`` (recomputed)."""
    exp, giv = _rows_by_run(expected), _rows_by_run(given)
    if exp.keys() != giv.keys():
        raise AnalysisError(f"{file}: runs differ from the run files given "
                            f"(only in CSV: {sorted(giv.keys() - exp.keys())}, "
                            f"only in run files: {sorted(exp.keys() - giv.keys())}); regenerate it")
    for (path, n), row in exp.items():
        other = giv[(path, n)]
        for col in ("onset_eps_dev", "peak_q", "min_RF", "class"):
            if col not in other.index:
                continue
            a, b = row[col], other[col]
            if col == "class":
                same = str(a) == str(b)
            else:
                a, b = float(a), float(b)
                same = (math.isnan(a) and math.isnan(b)) or math.isclose(
                    a, b, rel_tol=rel_tol, abs_tol=1e-12)
            if not same:
                raise AnalysisError(f"{file}: {path} n={n:.3f} {col} is {b!r} in the CSV but "
                                    f"{a!r} from the run files; regenerate it")
