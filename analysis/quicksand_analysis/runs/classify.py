"""Classify a run's q(eps_dev) curve as in Gong (2015), section 3.1.

Classes (thresholds are the named constants below, all dimensionless):

* ``"no flow"``: no peak-drop. There is no point where q has fallen by at
  least ``PEAK_DROP_MIN`` (20 %) below its running maximum, counting only
  maxima of at least ``PEAK_MIN_REL_P0`` (5 %) of the initial p' (smaller
  wiggles are start-up noise). Peak q is then the maximum of the run.
* A peak-drop exists: the *peak* is the first maximum that q later falls
  ``PEAK_DROP_MIN`` below; the *minimum* is the lowest q after the peak;
  the *recovery* is (max q after the minimum - minimum) / peak.
  - ``"temporary liquefaction"``: recovery >= ``RECOVERY_MIN`` (20 % of the
    peak): q rises again clearly above a quasi-steady minimum (a reversal).
  - ``"liquefaction"``: recovery < ``RECOVERY_MIN`` and the minimum is small,
    <= ``RESIDUAL_MAX`` (25 %) of the peak: a steady state at small q.
  - ``"strain softening"``: recovery < ``RECOVERY_MIN`` but the residual is
    not small (limited flow, none of the paper's classes).

Also: whether p' *first rises*: max p' over eps_dev <= ``P_RISE_WINDOW``
(0.02) exceeds the initial p' by more than ``P_RISE_MIN`` (1 %).

q and p' are smoothed with the same centered moving average as RF
(``smoothing``), so all quantities of a run share one stated smoothing.
"""

import dataclasses

import numpy as np

from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW, moving_average

PEAK_DROP_MIN = 0.20
PEAK_MIN_REL_P0 = 0.05
RECOVERY_MIN = 0.20
RESIDUAL_MAX = 0.25
P_RISE_WINDOW = 0.02
P_RISE_MIN = 0.01

LIQUEFACTION = "liquefaction"
TEMPORARY = "temporary liquefaction"
NO_FLOW = "no flow"
SOFTENING = "strain softening"

THRESHOLDS = {
    "PEAK_DROP_MIN": PEAK_DROP_MIN, "PEAK_MIN_REL_P0": PEAK_MIN_REL_P0,
    "RECOVERY_MIN": RECOVERY_MIN, "RESIDUAL_MAX": RESIDUAL_MAX,
    "P_RISE_WINDOW": P_RISE_WINDOW, "P_RISE_MIN": P_RISE_MIN,
}
"""For the report: the criteria as stated."""


@dataclasses.dataclass
class Classification:
    """Class of a q(eps_dev) curve and the numbers that decided it (q in Pa)."""

    label: str
    peak_q: float
    peak_eps_dev: float
    min_q: float | None            # lowest q after the peak (None for no flow)
    min_eps_dev: float | None
    end_q: float
    recovery: float | None         # (max q after min - min q) / peak q
    p0: float
    p_rise: float                  # max p' over eps_dev <= P_RISE_WINDOW, over p0, minus 1
    p_rises: bool

    @property
    def reversal(self):
        """A reversal of q in the stress path (the paper's temporary liquefaction)."""
        return self.label == TEMPORARY


def _first_peak_drop(q, floor):
    """Index of the first significant peak that q later drops PEAK_DROP_MIN below, or None."""
    running_max = np.maximum.accumulate(q)
    dropped = (running_max >= floor) & (q <= (1.0 - PEAK_DROP_MIN) * running_max)
    hits = np.nonzero(dropped)[0]
    if hits.size == 0:
        return None
    return int(np.argmax(q[: hits[0] + 1]))


def classify(eps_dev, q, p, window=DEFAULT_WINDOW):
    """Classify one run from its q(eps_dev) and p'(eps_dev) series (see module doc)."""
    x = np.asarray(eps_dev, dtype=float)
    qs = moving_average(x, q, window)
    ps = moving_average(x, p, window)
    p0 = float(ps[0])
    scale = p0 if p0 > 0 else float(np.max(np.abs(qs)))
    early = x <= x[0] + P_RISE_WINDOW
    p_rise = float(np.max(ps[early]) / p0 - 1.0) if p0 > 0 else float("nan")

    common = dict(end_q=float(qs[-1]), p0=p0, p_rise=p_rise,
                  p_rises=bool(p_rise > P_RISE_MIN))
    ipk = _first_peak_drop(qs, PEAK_MIN_REL_P0 * scale)
    if ipk is None:
        k = int(np.argmax(qs))
        return Classification(NO_FLOW, float(qs[k]), float(x[k]), None, None, recovery=None,
                              **common)
    imin = ipk + int(np.argmin(qs[ipk:]))
    peak, low = float(qs[ipk]), float(qs[imin])
    recovery = (float(np.max(qs[imin:])) - low) / peak
    if recovery >= RECOVERY_MIN:
        label = TEMPORARY
    elif low <= RESIDUAL_MAX * peak:
        label = LIQUEFACTION
    else:
        label = SOFTENING
    return Classification(label, peak, float(x[ipk]), low, float(x[imin]),
                          recovery=recovery, **common)
