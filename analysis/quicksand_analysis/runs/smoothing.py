"""Centered moving average in strain units, for non-uniformly sampled series.

Run files are sampled every ~1e-5 of eps_dev up to 0.01 and more coarsely
after, so a window counted in samples would mean different strain widths in
the two parts. Here the window is a strain width ``w``: the smoothed value at
x_i is the mean of the piecewise-linear interpolant of y over
[x_i - h_i, x_i + h_i], h_i = min(w/2, x_i - x_0, x_n - x_i). Shrinking the
window symmetrically near the ends keeps it centered, so the end points are
unchanged and a linear series is reproduced exactly (up to round-off).
Where samples are coarser than the window, the result is just the
interpolant, i.e. the raw data. ``w = 0`` returns the raw series.
"""

import numpy as np

DEFAULT_WINDOW = 2e-4
"""Default smoothing width in eps_dev (20 fine samples; below the coarse spacing)."""


def moving_average(x, y, window=DEFAULT_WINDOW):
    """Return y smoothed by a centered moving average of width ``window`` in x.

    ``x`` must be non-decreasing (repeated values allowed); raises ValueError
    otherwise, or for a negative window.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError("x and y must be 1-D arrays of equal length")
    if window < 0 or not np.isfinite(window):
        raise ValueError(f"smoothing window must be finite and >= 0, got {window}")
    if window == 0 or x.size < 3:
        return y.copy()
    dx = np.diff(x)
    if np.any(dx < 0):
        raise ValueError("eps_dev must be non-decreasing to smooth over it")
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(dx > 0, np.diff(y) / dx, 0.0)
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * dx)])

    def integral_to(xq):
        i = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
        t = xq - x[i]
        return cumulative[i] + y[i] * t + 0.5 * slope[i] * t * t

    half = np.minimum(0.5 * window, np.minimum(x - x[0], x[-1] - x))
    out = y.copy()
    inner = half > 0
    h = half[inner]
    xi = x[inner]
    out[inner] = (integral_to(xi + h) - integral_to(xi - h)) / (2.0 * h)
    return out
