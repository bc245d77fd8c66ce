"""Classification of made-up q(eps_dev) curves."""

import numpy as np
import pytest

from quicksand_analysis.runs import classify as C
from synthetic_runs import bump, eps_grid

EPS = eps_grid()
P_FLAT = np.full_like(EPS, 100e3)


def test_monotone_rising_is_no_flow():
    q = 300e3 * (1 - np.exp(-EPS / 0.02)) + 1e5 * EPS
    c = C.classify(EPS, q, P_FLAT)
    assert c.label == C.NO_FLOW and not c.reversal
    assert c.peak_q == pytest.approx(q[-1]) and c.peak_eps_dev == pytest.approx(0.3)
    assert c.min_q is None and c.recovery is None


def test_peak_then_collapse_is_liquefaction():
    q = 40e3 * bump(EPS, 0.004) + 1e3
    c = C.classify(EPS, q, P_FLAT)
    assert c.label == C.LIQUEFACTION and not c.reversal
    assert c.peak_q == pytest.approx(41e3, rel=1e-3)
    assert c.peak_eps_dev == pytest.approx(0.004, abs=2e-5)
    assert c.min_q == pytest.approx(1e3, rel=1e-3) and c.recovery < C.RECOVERY_MIN


def test_peak_dip_recovery_is_temporary():
    q = 60e3 * bump(EPS, 0.01) + 180e3 * (EPS / 0.3) ** 2
    c = C.classify(EPS, q, P_FLAT)
    assert c.label == C.TEMPORARY and c.reversal
    assert c.peak_eps_dev == pytest.approx(0.01, abs=1e-3)
    assert 0.01 < c.min_eps_dev < 0.1 and c.recovery > 1.0
    assert c.end_q == pytest.approx(q[-1])


def test_small_recovery_after_collapse_is_still_liquefaction():
    q = 40e3 * bump(EPS, 0.004) + 1e3 + 4e3 * (EPS / 0.3)   # creeps up by 10 % of the peak
    assert C.classify(EPS, q, P_FLAT).label == C.LIQUEFACTION


def test_drop_to_large_residual_is_strain_softening():
    q = 50e3 * (1 - np.exp(-EPS / 0.003)) - 20e3 * np.clip((EPS - 0.01) / 0.05, 0, 1)
    assert C.classify(EPS, q, P_FLAT).label == C.SOFTENING


def test_start_up_wiggle_below_noise_floor_is_not_a_peak():
    """q starts at 2 kPa, dips to 0 (initial anisotropy), then hardens: no flow."""
    q = np.abs(2e3 - 4e5 * EPS) * (EPS < 0.005) + (EPS >= 0.005) * (2e6 * (EPS - 0.005))
    q = q + 1e3 * (EPS >= 0.005)
    assert C.classify(EPS, q, P_FLAT).label == C.NO_FLOW


def test_p_rise_threshold():
    q = 300e3 * (1 - np.exp(-EPS / 0.02))
    rising = 100e3 * (1 + 0.05 * bump(EPS, 0.003))
    falling = 100e3 * np.exp(-EPS / 0.05)
    barely = 100e3 * (1 + 0.005 * bump(EPS, 0.003))
    late = 100e3 * (1 + 0.5 * np.clip(EPS - 0.05, 0, None))   # rises only after 0.02
    assert C.classify(EPS, q, rising).p_rises
    assert C.classify(EPS, q, rising).p_rise == pytest.approx(0.05, rel=1e-3)
    assert not C.classify(EPS, q, falling).p_rises
    assert not C.classify(EPS, q, barely).p_rises
    assert not C.classify(EPS, q, late).p_rises
