"""Gate: RF < 1 onsets are ordered by porosity within each strain path.

Gong (2015), section 3.2: "a looser sample liquefies earlier in each strain
condition". For every pair of runs on the same path with porosities
n_a > n_b (a looser), onset(a) <= onset(b) must hold. A run that never goes
below RF = 1 counts as the latest (onset +inf), so two never-crossers tie,
and a looser never-crosser with a denser run that crosses is a violation.
Runs of equal porosity are not compared.
"""

import math

from quicksand_analysis.runs.io import path_sort_key
from quicksand_analysis.runs.onsets import onset_sort_key


def _fmt(onset):
    return "never" if math.isinf(onset) else f"{onset:.6g}"


def order_violations(table, tol=0.0):
    """Offending pairs as one-line messages (empty list = ordered).

    ``table`` has columns path, porosity, onset_eps_dev (NaN = never). An
    onset may exceed the denser run's by at most ``tol`` in eps_dev.
    """
    messages = []
    for path, group in table.groupby("path", sort=True):
        runs = sorted((float(r.porosity), onset_sort_key(float(r.onset_eps_dev)))
                      for r in group.itertuples())
        for i, (n_dense, on_dense) in enumerate(runs):
            for n_loose, on_loose in runs[i + 1:]:
                if n_loose > n_dense and on_loose > on_dense + tol:
                    messages.append(
                        f"{path}: looser n={n_loose:.3f} has RF<1 onset {_fmt(on_loose)}, "
                        f"later than denser n={n_dense:.3f} at {_fmt(on_dense)}")
    return messages


def order_summary(table):
    """One line saying what was checked, for the success message."""
    counts = ", ".join(f"{p}: {len(g)} runs" for p, g in sorted(
        table.groupby("path"), key=lambda item: path_sort_key(item[0])))
    return f"RF<1 onsets ordered by porosity in every path ({counts})"
