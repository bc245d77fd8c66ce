"""The RF < 1 intervals as a long CSV of their own (rf_intervals.csv, beside
onsets.csv): one row per interval, the same intervals as onsets.csv's packed
rf_below_intervals column, whose columns stay as they were.

    /usr/bin/python3 -m pytest tests/python/test_rf_intervals.py -q
"""

import math

import pandas as pd
import pytest

import synthetic_runs as S
from quicksand_analysis.__main__ import main
from quicksand_analysis.runs.summary import INTERVAL_COLUMNS, TABLE_COLUMNS

ONSET_COLUMNS_1_0 = (
    "path", "porosity", "sample", "onset_eps_dev", "crosses_RF1", "starts_below_RF1", "min_RF",
    "min_RF_eps_dev", "regains_RF1", "rf_below_intervals", "Z_at_onset", "class",
    "peak_q", "peak_eps_dev", "min_q_after_peak", "min_q_eps_dev", "end_q",
    "recovery", "p0", "p_rise", "p_rises", "eps_dev_end", "smooth_window",
    "wall_seconds", "threads", "engine_version", "file")


def test_onsets_csv_keeps_its_columns():
    assert TABLE_COLUMNS[:len(ONSET_COLUMNS_1_0)] == ONSET_COLUMNS_1_0


def test_intervals_csv_has_one_row_per_interval(paper_files, tmp_path):
    onsets = tmp_path / "onsets.csv"
    assert main(["onsets", *paper_files, "-o", str(onsets), "--smooth", "0"]) == 0
    intervals = pd.read_csv(tmp_path / "rf_intervals.csv")  # (beside -o by default)
    assert tuple(intervals.columns) == INTERVAL_COLUMNS == ("run", "porosity", "path", "start", "end")
    table = pd.read_csv(onsets, dtype={"rf_below_intervals": str})
    packed = []
    for _, row in table.iterrows():
        run = row["file"].rsplit("/", 1)[-1][:-len(".h5")]
        for part in (row["rf_below_intervals"] if isinstance(row["rf_below_intervals"], str) else "").split(";"):
            if part:
                start, end = map(float, part.split("-"))
                packed.append((run, row["porosity"], row["path"], start, end))
    rows = list(intervals.itertuples(index=False, name=None))
    assert len(rows) == len(packed) and len(rows) >= 11
    for got, want in zip(rows, packed):
        assert got[:3] == want[:3] and got[3:] == pytest.approx(want[3:], abs=1e-6)
    # The constructed answers: a medium-loose UTC dip below 1 on c -/+ w sqrt(ln 2) ...
    c, w = S.DIP[0.411]
    dip = intervals[(intervals["run"] == "UTC_n0.411")]
    assert len(dip) == 1
    assert dip["start"].iloc[0] == pytest.approx(c - w * math.sqrt(math.log(2)), abs=2e-4)
    assert dip["end"].iloc[0] == pytest.approx(c + w * math.sqrt(math.log(2)), abs=2e-3)
    # ... a very loose one stays below 1 to the run's end; UPS n = 0.405 never goes below: no row.
    loose = intervals[intervals["run"] == "UTC_n0.425"]
    assert len(loose) == 1 and loose["end"].iloc[0] == pytest.approx(0.30)
    assert (intervals["run"] == "UPS_n0.405").sum() == 0


def test_intervals_csv_can_be_named(paper_files, tmp_path):
    out = tmp_path / "elsewhere.csv"
    assert main(["onsets", *paper_files[:2], "-o", str(tmp_path / "o.csv"), "--intervals", str(out)]) == 0
    assert out.exists() and not (tmp_path / "rf_intervals.csv").exists()
