"""Whether two conditions of a study give the same answer, against the
replicate sets' own scatter.

Two conditions agree on a quantity for a path and porosity when their
medians over the replicate sets differ by no more than the scatter of the
sets (the larger of the two conditions' ranges), or than a floor where the
sets agree closer than that (the study's ``convergence`` settings: relative
for the onset and peak q, absolute for the strain of the minimum RF and for
min RF). With one set per condition the floor alone decides, and the row
says so. The class agrees when the majority classes are equal, or when the
replicate sets themselves split between them.

The rate study asks it of its two slowest rates (converged or not), the
time-step study of each time step against the first listed.
"""

import math

import numpy as np

from .claims import DECIDING
from .study import group_runs, majority_class

FLOORS = {"onset": 0.25, "peak_q": 0.15, "min_rf_eps_dev": 0.02, "min_rf": 0.02}
"""Default floors (onset, peak_q relative; min_rf_eps_dev, min_rf absolute)."""

QUANTITIES = (
    # key, label, relative floor?, scale for the table
    ("onset", "RF < 1 onset", True, 1.0),
    ("min_rf", "min RF", False, 1.0),
    ("min_rf_eps_dev", "eps_dev of the minimum RF", False, 1.0),
    ("peak_q", "peak q (kPa)", True, 1e-3),
)


def _finite(values):
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def _spread(values):
    return max(values) - min(values) if len(values) > 1 else 0.0


def compare(a_runs, b_runs, key, relative, floor):
    """(agree, median a, median b, scatter, allowed) for one quantity."""
    a = _finite(getattr(r, key) for r in a_runs)
    b = _finite(getattr(r, key) for r in b_runs)
    if key == "onset" and (not a or not b):
        # RF never below 1 in every set of one side: agree only if in every set of both.
        both_never = not a and not b
        return both_never, math.nan if not a else float(np.median(a)), \
            math.nan if not b else float(np.median(b)), 0.0, 0.0
    if not a or not b:
        return False, math.nan, math.nan, 0.0, 0.0
    ma, mb = float(np.median(a)), float(np.median(b))
    scatter = max(_spread(a), _spread(b))
    base = floor * max(abs(ma), abs(mb)) if relative else floor
    allowed = max(scatter, base)
    return abs(ma - mb) <= allowed, ma, mb, scatter, allowed


def classes_agree(a_runs, b_runs):
    ca, cb = majority_class(a_runs), majority_class(b_runs)
    if ca == cb:
        return True
    return cb in {r.cls for r in a_runs} or ca in {r.cls for r in b_runs}


def agreement_rows(result, reference, other, floors=None):
    """Per path, porosity and quantity of the two conditions (keys): whether
    `other` agrees with `reference` within the replicates' scatter."""
    floors = dict(FLOORS, **(floors or {}))
    groups = group_runs(result)
    rows = []
    for (cond, path, porosity), ref_runs in groups.items():
        if cond != reference or (other, path, porosity) not in groups:
            continue
        runs = groups[(other, path, porosity)]
        sets = min(len(ref_runs), len(runs))
        for key, label, relative, scale in QUANTITIES:
            agree, ma, mb, scatter, allowed = compare(ref_runs, runs, key, relative, floors[key])
            basis = "the replicates' scatter" if scatter >= allowed > 0 else (
                f"the floor {floors[key]:g}{' (relative)' if relative else ''}"
                + (" (one set: no scatter)" if sets < 2 else ""))
            rows.append({"path": path, "porosity": porosity, "quantity": label, "reference": reference,
                         "other": other, "at_reference": ma * scale, "at_other": mb * scale,
                         "difference": abs(ma - mb) * scale if math.isfinite(ma - mb) else math.nan,
                         "allowed": allowed * scale, "scatter": scatter * scale, "sets": sets,
                         "agree": bool(agree), "basis": basis})
        rows.append({"path": path, "porosity": porosity, "quantity": "class", "reference": reference,
                     "other": other, "at_reference": majority_class(ref_runs), "at_other": majority_class(runs),
                     "difference": math.nan, "allowed": math.nan, "scatter": math.nan, "sets": sets,
                     "agree": classes_agree(ref_runs, runs),
                     "basis": "the same majority class, or one the other's sets also give"})
    return rows


def by_value(result):
    """The conditions ordered by their axis value (a rate factor), slowest first."""
    return sorted(result.conditions, key=lambda c: float(c["value"]))


def convergence_rows(result):
    """Rate study: the two slowest rates against each other (converged where
    they agree). Columns as agreement_rows', with next_slowest / slowest."""
    order = by_value(result)
    if len(order) < 2:
        return []
    slowest, next_slowest = order[0]["key"], order[1]["key"]
    rows = agreement_rows(result, next_slowest, slowest, result.settings.get("convergence"))
    for r in rows:
        r.update({"next_slowest": next_slowest, "slowest": slowest, "at_next_slowest": r["at_reference"],
                  "at_slowest": r["at_other"], "converged": r["agree"]})
    return rows


def timestep_rows(result):
    """Time-step study: every time step against the first listed."""
    if len(result.conditions) < 2:
        return []
    reference = result.conditions[0]["key"]
    floors = result.settings.get("agreement")
    return [row for c in result.conditions[1:] for row in agreement_rows(result, reference, c["key"], floors)]


CONVERGED = "converged"
"""The matrix's condition key of the claims at the converged rate."""


def converged_matrix_rows(result):
    """Rows of the claims matrix (study.MATRIX_COLUMNS) for the rate study's
    "at the converged rate" column (condition key CONVERGED)."""
    functions = {cid: fn for cid, _, fn in result.claims}
    return [{"claim": claim, "condition": CONVERGED, "holds": "" if holds is None else ("true" if holds else "false"),
             "value": value, "held": "", "sets": "", "value_min": "", "value_max": "",
             "deciding_number": DECIDING.get(functions.get(claim), ""), "study": result.study,
             "condition_label": "at the converged rate", "summary": note}
            for claim, holds, value, note in converged_cells(result)]


def converged_cells(result):
    """Rate study: each claim at the slowest rate, where its verdict and its
    deciding number agree with the next faster rate's (the number within the
    spread of both over their replicate sets); else not converged. A list
    of (claim, holds or None, value, note)."""
    order = by_value(result)
    if len(order) < 2:
        return []
    slowest, nxt = order[0], order[1]
    cells = {(c.claim, c.condition): c for c in result.cells}
    out = []
    for claim_id, _, _ in result.claims:
        a, b = cells.get((claim_id, slowest["key"])), cells.get((claim_id, nxt["key"]))
        if a is None or b is None or a.holds is None or b.holds is None:
            out.append((claim_id, None, math.nan, "not testable at the two slowest rates"))
            continue
        spread = max(_spread(_finite([a.value_min, a.value_max])), _spread(_finite([b.value_min, b.value_max])))
        close = (not math.isfinite(a.value) and not math.isfinite(b.value)) or \
            abs(a.value - b.value) <= max(spread, 1e-12 * max(abs(a.value), abs(b.value)))
        if a.holds == b.holds and close:
            out.append((claim_id, a.holds, a.value, f"at {slowest['label']}, as at {nxt['label']}"))
        else:
            out.append((claim_id, None, a.value,
                        f"not converged: {'holds' if b.holds else 'fails'} at {nxt['label']} ({b.value:.3g}), "
                        f"{'holds' if a.holds else 'fails'} at {slowest['label']} ({a.value:.3g})"))
    return out
