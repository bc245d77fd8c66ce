"""Where the redundancy factor RF goes below 1 (Gong 2015, section 3.2).

RF = Z (3 - 2f)/12 < 1 marks a structural mechanism ("liquid-like"). The
*onset* of a run is the first crossing of RF below 1, located by linear
interpolation in eps_dev between the two samples that bracket it, after the
smoothing of ``smoothing.moving_average`` (a centered moving average of
width ``window`` in eps_dev, default ``DEFAULT_WINDOW`` = 2e-4; 0 = raw).
A run whose RF starts below 1 has its onset at its first sample. A run that
never goes below 1 has no onset (``None``); when runs are ordered by onset it
counts as the latest (``onset_sort_key``).

All RF quantities here (intervals, minimum, regain, Z at crossings) come
from the same smoothed series, so they are consistent with the onset.
"""

import dataclasses
import math

import numpy as np

from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW, moving_average

RF_THRESHOLD = 1.0
"""Solid-like (RF >= 1) / liquid-like (RF < 1) boundary."""


@dataclasses.dataclass
class RFSummary:
    """RF < 1 behaviour of one run (all from the smoothed RF)."""

    window: float
    onset_eps_dev: float | None            # first crossing below 1; None = never
    starts_below: bool                     # RF < 1 already at the first sample
    intervals: list                        # [(start, end), ...] eps_dev where RF < 1
    ends_below: bool                       # last interval still open at the end of the run
    regains_RF1: bool                      # RF >= 1 again after the first crossing
    min_RF: float
    min_RF_eps_dev: float
    Z_at_onset: float | None
    Z_at_crossings: list                   # Z at every crossing of RF = 1, down and up

    @property
    def crosses(self):
        return self.onset_eps_dev is not None


def onset_sort_key(onset):
    """Sort key that puts runs that never cross (None/NaN) last."""
    if onset is None or (isinstance(onset, float) and math.isnan(onset)):
        return math.inf
    return float(onset)


def _crossing_points(x, y, level):
    """Interpolated x where y goes below ``level`` (down) and back to >= level (up).

    A down-crossing is between samples i, i+1 with y_i >= level > y_{i+1}; an
    up-crossing with y_i < level <= y_{i+1}. Returns (down, up) as lists of
    (x, i, fraction) with x = x_i + fraction (x_{i+1} - x_i).
    """
    below = y < level
    down_idx = np.nonzero(~below[:-1] & below[1:])[0]
    up_idx = np.nonzero(below[:-1] & ~below[1:])[0]

    def at(indices):
        out = []
        for i in indices:
            frac = (level - y[i]) / (y[i + 1] - y[i])
            out.append((x[i] + frac * (x[i + 1] - x[i]), int(i), float(frac)))
        return out

    return at(down_idx), at(up_idx)


def _interpolate(values, i, frac):
    return float(values[i] + frac * (values[i + 1] - values[i]))


def rf_summary(eps_dev, rf, z, window=DEFAULT_WINDOW):
    """RF < 1 onset, intervals, minimum and regain for one run.

    ``eps_dev`` must be non-decreasing; samples may be unevenly spaced.
    ``z`` (coordination number) is smoothed the same way and read at the
    crossings. Non-finite samples must be removed by the caller.
    """
    x = np.asarray(eps_dev, dtype=float)
    rf_s = moving_average(x, rf, window)
    z_s = moving_average(x, z, window)
    down, up = _crossing_points(x, rf_s, RF_THRESHOLD)
    starts_below = bool(rf_s[0] < RF_THRESHOLD)

    starts = ([float(x[0])] if starts_below else []) + [d[0] for d in down]
    ends = [u[0] for u in up]
    ends_below = bool(rf_s[-1] < RF_THRESHOLD)
    if ends_below:
        ends.append(float(x[-1]))
    intervals = [(float(s), float(e)) for s, e in zip(starts, ends)]

    if starts_below:
        onset, z_onset = float(x[0]), float(z_s[0])
    elif down:
        onset, _, _ = down[0]
        onset = float(onset)
        z_onset = _interpolate(z_s, down[0][1], down[0][2])
    else:
        onset, z_onset = None, None
    regains = bool(onset is not None and any(u[0] >= onset for u in up))
    k = int(np.argmin(rf_s))
    z_cross = [_interpolate(z_s, i, f) for _, i, f in sorted(down + up)]
    return RFSummary(window=float(window), onset_eps_dev=onset, starts_below=starts_below,
                     intervals=intervals, ends_below=ends_below, regains_RF1=regains,
                     min_RF=float(rf_s[k]), min_RF_eps_dev=float(x[k]),
                     Z_at_onset=z_onset, Z_at_crossings=z_cross)


def format_intervals(intervals, digits=4):
    """``[(0.06, 0.08)]`` -> ``"0.0600-0.0800"``; several joined by ``;``."""
    return ";".join(f"{s:.{digits}f}-{e:.{digits}f}" for s, e in intervals)
