"""The porosity-ordering gate on RF < 1 onsets."""

import math

import pandas as pd

from quicksand_analysis.runs.order_check import order_violations

NAN = math.nan


def table(rows):
    return pd.DataFrame(rows, columns=["path", "porosity", "onset_eps_dev"])


def test_ordered_with_ties_and_never_crossers_passes():
    t = table([("UTC", 0.425, 0.001), ("UTC", 0.419, 0.001), ("UTC", 0.414, 0.004),
               ("UTC", 0.405, NAN), ("UTC", 0.400, NAN),
               ("UPS", 0.425, 0.5), ("UPS", 0.405, NAN)])
    assert order_violations(t) == []


def test_looser_later_fails_naming_the_pair():
    t = table([("UTC", 0.425, 0.001), ("UTC", 0.419, 0.006), ("UTC", 0.414, 0.004)])
    v = order_violations(t)
    assert len(v) == 1
    assert "UTC" in v[0] and "n=0.419" in v[0] and "n=0.414" in v[0]


def test_looser_never_crossing_with_denser_crossing_fails():
    t = table([("UPS", 0.425, NAN), ("UPS", 0.405, 0.2)])
    v = order_violations(t)
    assert v and "never" in v[0]


def test_paths_are_independent():
    t = table([("UTC", 0.425, 0.001), ("UTC", 0.405, 0.06),
               ("UPS", 0.425, 0.01), ("UPS", 0.405, 0.002)])
    v = order_violations(t)
    assert len(v) == 1 and v[0].startswith("UPS")
    assert order_violations(t, tol=0.01) == []
