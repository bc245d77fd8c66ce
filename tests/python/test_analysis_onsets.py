"""Smoothing and RF < 1 onsets on series with known answers."""

import math

import numpy as np
import pytest

from quicksand_analysis.runs.onsets import format_intervals, onset_sort_key, rf_summary
from quicksand_analysis.runs.smoothing import moving_average
from synthetic_runs import eps_grid


def ramp(eps, at=0.02, slope=-10.0):
    """Linear RF crossing 1 at eps_dev = at."""
    return 1.0 + slope * (eps - at)


def test_linear_ramp_onset_is_exact_without_smoothing():
    eps = np.linspace(0.0, 0.05, 37)          # 0.02 is not a sample
    assert not np.any(np.isclose(eps, 0.02))
    s = rf_summary(eps, ramp(eps), 4.0 * ramp(eps) + 0.1, window=0)
    assert abs(s.onset_eps_dev - 0.02) < 1e-12
    assert abs(s.Z_at_onset - 4.1) < 1e-12
    assert s.crosses and not s.starts_below and s.ends_below and not s.regains_RF1
    assert s.intervals == [(pytest.approx(0.02, abs=1e-12), 0.05)]


@pytest.mark.parametrize("at", [0.0052345, 0.0523, 0.2011])
def test_onset_exact_on_fine_then_coarse_grid(at):
    eps = eps_grid()
    raw = rf_summary(eps, ramp(eps, at), ramp(eps, at), window=0)
    assert abs(raw.onset_eps_dev - at) < 1e-12
    smooth = rf_summary(eps, ramp(eps, at), ramp(eps, at), window=2e-4)
    assert abs(smooth.onset_eps_dev - at) < 1e-10      # linear data survive smoothing


def test_onset_exact_on_random_nonuniform_grid():
    rng = np.random.default_rng(7)
    eps = np.sort(np.concatenate([[0.0, 0.1], rng.uniform(0.0, 0.1, 300)]))
    s = rf_summary(eps, ramp(eps, 0.0371, -3.0), np.full_like(eps, 4.2), window=0)
    assert abs(s.onset_eps_dev - 0.0371) < 1e-12


def test_never_crossing_is_none_and_latest():
    eps = eps_grid()
    s = rf_summary(eps, 1.1 + 0.05 * np.sin(50 * eps), np.full_like(eps, 4.5))
    assert s.onset_eps_dev is None and s.Z_at_onset is None
    assert s.intervals == [] and not s.regains_RF1 and not s.crosses
    assert onset_sort_key(s.onset_eps_dev) == math.inf
    assert onset_sort_key(float("nan")) == math.inf
    assert onset_sort_key(0.3) < onset_sort_key(None)


def test_starting_below_one_has_onset_at_first_sample():
    eps = np.linspace(0.0, 0.1, 11)
    s = rf_summary(eps, np.full_like(eps, 0.9), np.full_like(eps, 4.0), window=0)
    assert s.starts_below and s.onset_eps_dev == 0.0
    assert s.intervals == [(0.0, 0.1)]


def test_intervals_minimum_and_regain_on_piecewise_linear_rf():
    knots_x = [0.0, 0.01, 0.02, 0.03, 0.05]
    knots_y = [1.2, 0.9, 1.1, 0.95, 0.95]
    eps = np.linspace(0.0, 0.05, 501)
    rf = np.interp(eps, knots_x, knots_y)
    s = rf_summary(eps, rf, rf * 4.4, window=0)
    expected = [(0.01 * 2 / 3, 0.015), (0.02 + 0.01 * 2 / 3, 0.05)]
    assert len(s.intervals) == 2
    for (a, b), (c, d) in zip(s.intervals, expected):
        assert a == pytest.approx(c, abs=1e-9) and b == pytest.approx(d, abs=1e-9)
    assert s.regains_RF1 and s.ends_below
    assert s.min_RF == pytest.approx(0.9) and s.min_RF_eps_dev == pytest.approx(0.01)
    assert s.Z_at_crossings == pytest.approx([4.4, 4.4, 4.4], abs=1e-9)
    assert format_intervals(s.intervals) == "0.0067-0.0150;0.0267-0.0500"


def test_smoothing_removes_flicker_around_one():
    """Raw RF flickering across 1 gives many intervals; the stated smoothing does not."""
    eps = np.arange(0.0, 0.01, 1e-5)
    rf = 1.002 - 0.2 * eps + 0.004 * (-1.0) ** np.arange(eps.size)
    raw = rf_summary(eps, rf, rf * 4.4, window=0)
    smooth = rf_summary(eps, rf, rf * 4.4, window=2e-4)
    assert len(raw.intervals) > 10
    assert len(smooth.intervals) == 1
    assert smooth.onset_eps_dev == pytest.approx(0.01, abs=5e-4)


def test_moving_average_properties():
    x = eps_grid()
    lin = 3.0 - 2.0 * x
    assert np.allclose(moving_average(x, lin, 2e-4), lin, rtol=0, atol=1e-11)
    y = np.cos(300 * x)
    assert np.array_equal(moving_average(x, y, 0), y)
    sm = moving_average(x, y, 2e-4)
    assert sm[0] == y[0] and sm[-1] == y[-1]           # window shrinks at the ends
    noisy = (-1.0) ** np.arange(1000)
    assert np.max(np.abs(moving_average(x[:1000], noisy, 1e-3)[60:-60])) < 0.05
    with pytest.raises(ValueError):
        moving_average(x[::-1], y, 2e-4)
    with pytest.raises(ValueError):
        moving_average(x, y, -1.0)


def test_moving_average_allows_repeated_x():
    x = np.array([0.0, 0.0, 0.001, 0.002, 0.002, 0.003])
    y = 2.0 * x + 1.0
    assert np.allclose(moving_average(x, y, 0.001), y, atol=1e-14)
