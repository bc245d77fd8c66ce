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

The rate study asks it, per quantity, of the two slowest rates that decide
that quantity (converged or not); the time-step study of each time step
against the first listed. A slow rate whose runs stop early (a condition's
eps_dev_end, the small-strain prefix of its runs) decides only what lies
well within its strain (study.RunNumbers.decided): its onset, its sliding
fraction, a minimum RF or peak q it has passed, never the class. An onset it
has not reached by its end h counts as "at h or later": two rates disagree
when even h is later than the faster rate's onset by more than allowed, and
are undecided otherwise.
"""

import math

import numpy as np

from quicksand_analysis.studies.evaluate import (SMALL_STRAIN, ClaimCell,
                                                derived_matrix_rows, group_runs, majority_class)

FLOORS = {"onset": 0.25, "peak_q": 0.15, "min_rf_eps_dev": 0.02, "min_rf": 0.02, "f_small": 0.02,
          "onset_resolution": 1e-5}
"""Default floors (onset, peak_q relative; the others absolute). Two onsets
closer than onset_resolution (the runs' finest output spacing in eps_dev,
the default config's) cannot be told apart: RF < 1 from the first outputs."""

QUANTITIES = (
    # key, label, relative floor?, scale for the table
    ("onset", "RF < 1 onset", True, 1.0),
    ("min_rf", "min RF", False, 1.0),
    ("min_rf_eps_dev", "eps_dev of the minimum RF", False, 1.0),
    ("peak_q", "peak q (kPa)", True, 1e-3),
    ("f_small", f"sliding fraction at eps_dev {SMALL_STRAIN:g}", False, 1.0),
)
CLASS = "class"


def _finite(values):
    return [float(v) for v in values if v is not None and math.isfinite(float(v))]


def _spread(values):
    return max(values) - min(values) if len(values) > 1 else 0.0


def _censored(runs):
    """Whether some run stopped before its RF fell below 1."""
    return any(not r.decided("onset") for r in runs)


def _onset_bounds(runs):
    """The onsets, an onset not reached by a run's end taken as that end (a lower bound)."""
    return [r.onset if math.isfinite(r.onset) else r.horizon for r in runs
            if math.isfinite(r.onset) or math.isfinite(r.horizon)]


def _medians_allowed(a, b, relative, floor, least):
    """(median a, median b, scatter, allowed): allowed the larger of the two
    sides' spread and the floor (relative to the larger median, or absolute),
    and at least `least`."""
    ma, mb = float(np.median(a)), float(np.median(b))
    scatter = max(_spread(a), _spread(b))
    return ma, mb, scatter, max(scatter, floor * max(abs(ma), abs(mb)) if relative else floor, least)


def compare(a_runs, b_runs, key, relative, floor, least=0.0):
    """(agree, median a, median b, scatter, allowed) for one quantity (allowed
    at least `least`); agree None when a run stopped early leaves it undecided."""
    if key == "onset" and (_censored(a_runs) or _censored(b_runs)):
        a, b = _onset_bounds(a_runs), _onset_bounds(b_runs)
        if not a or not b:
            return None, math.nan, math.nan, 0.0, 0.0
        ma, mb, scatter, allowed = _medians_allowed(a, b, relative, floor, least)
        # A censored side's median is a lower bound: only "later by more than allowed" is certain.
        later_is_censored = (ma > mb and _censored(a_runs)) or (mb > ma and _censored(b_runs))
        certain = later_is_censored and not (_censored(a_runs) and _censored(b_runs))
        return (False if certain and abs(ma - mb) > allowed else None), ma, mb, scatter, allowed
    if not all(r.decided(key) for r in (*a_runs, *b_runs)):
        return None, math.nan, math.nan, 0.0, 0.0
    a = _finite(getattr(r, key) for r in a_runs)
    b = _finite(getattr(r, key) for r in b_runs)
    if key == "onset" and (not a or not b):
        # RF never below 1 in every set of one side: agree only if in every set of both.
        both_never = not a and not b
        return both_never, math.nan if not a else float(np.median(a)), \
            math.nan if not b else float(np.median(b)), 0.0, 0.0
    if not a or not b:
        return False, math.nan, math.nan, 0.0, 0.0
    ma, mb, scatter, allowed = _medians_allowed(a, b, relative, floor, least)
    return abs(ma - mb) <= allowed, ma, mb, scatter, allowed


def classes_agree(a_runs, b_runs):
    ca, cb = majority_class(a_runs), majority_class(b_runs)
    if ca == cb:
        return True
    return cb in {r.cls for r in a_runs} or ca in {r.cls for r in b_runs}


def quantity_row(ref_runs, runs, key, floors):
    """One row of agreement_rows: `runs` against `ref_runs` on quantity `key`
    (one of QUANTITIES, or CLASS)."""
    path, porosity, reference, other = ref_runs[0].path, ref_runs[0].porosity, ref_runs[0].condition, \
        runs[0].condition
    sets = min(len(ref_runs), len(runs))
    row = {"path": path, "porosity": porosity, "reference": reference, "other": other, "sets": sets}
    if key == CLASS:
        decided = all(r.decided("cls") for r in (*ref_runs, *runs))
        return {**row, "quantity": CLASS, "at_reference": majority_class(ref_runs), "at_other": majority_class(runs),
                "difference": math.nan, "allowed": math.nan, "scatter": math.nan,
                "agree": classes_agree(ref_runs, runs) if decided else None,
                "basis": "the same majority class, or one the other's sets also give" if decided
                else "undecided: a run stops before the strains the class needs"}
    _, label, relative, scale = next(q for q in QUANTITIES if q[0] == key)
    least = floors["onset_resolution"] if key == "onset" else 0.0
    agree, ma, mb, scatter, allowed = compare(ref_runs, runs, key, relative, floors[key], least)
    if agree is None:
        basis = "undecided: a run stops before it"
    elif scatter >= allowed > 0:
        basis = "the replicates' scatter"
    elif least > 0 and allowed == least:
        basis = f"the onset resolution {least:g}"
    else:
        basis = f"the floor {floors[key]:g}{' (relative)' if relative else ''}" + \
            (" (one set: no scatter)" if sets < 2 else "")
    if agree is False and key == "onset" and (_censored(ref_runs) or _censored(runs)):
        basis += "; an onset after a run's end counted at that end"
    return {**row, "quantity": label, "at_reference": ma * scale, "at_other": mb * scale,
            "difference": abs(ma - mb) * scale if math.isfinite(ma - mb) else math.nan,
            "allowed": allowed * scale, "scatter": scatter * scale, "agree": agree, "basis": basis}


KEYS = (*(q[0] for q in QUANTITIES), CLASS)


def agreement_rows(result, reference, other, floors=None):
    """Per path, porosity and quantity of the two conditions (keys): whether
    `other` agrees with `reference` within the replicates' scatter (None:
    undecided)."""
    floors = dict(FLOORS, **(floors or {}))
    groups = group_runs(result)
    return [quantity_row(ref_runs, groups[(other, path, porosity)], key, floors)
            for (cond, path, porosity), ref_runs in groups.items()
            if cond == reference and (other, path, porosity) in groups for key in KEYS]


def _sees(runs, key):
    """Whether a condition's runs decide quantity `key`, or (an onset) bound it from below."""
    if key == "onset":
        return True
    return all(r.decided("cls" if key == CLASS else key) for r in runs)


def by_value(result):
    """The conditions ordered by their axis value (a rate factor), slowest first."""
    return sorted(result.conditions, key=lambda c: float(c["value"]))


def convergence_rows(result):
    """Rate study: per path, porosity and quantity, the two slowest rates that
    decide it against each other (converged where they agree; None where a
    run stopped early leaves it open). Columns as agreement_rows', with
    next_slowest / slowest."""
    order = [c["key"] for c in by_value(result)]
    if len(order) < 2:
        return []
    floors = dict(FLOORS, **(result.settings.get("convergence") or {}))
    groups = group_runs(result)
    places = sorted({(path, porosity) for _, path, porosity in groups},
                    key=lambda pp: [k[1:] for k in groups].index(pp))
    rows = []
    for path, porosity in places:
        for key in KEYS:
            seeing = [c for c in order if (c, path, porosity) in groups and _sees(groups[(c, path, porosity)], key)]
            if len(seeing) < 2:
                continue
            slowest, next_slowest = seeing[0], seeing[1]
            r = quantity_row(groups[(next_slowest, path, porosity)], groups[(slowest, path, porosity)], key, floors)
            r.update({"next_slowest": next_slowest, "slowest": slowest, "at_next_slowest": r["at_reference"],
                      "at_slowest": r["at_other"], "converged": r["agree"]})
            rows.append(r)
    return rows


def against_first_rows(result, floors_key="agreement"):
    """Every condition against the first listed (the time steps, the swept
    values), with the floors of the study's settings[floors_key]."""
    if len(result.conditions) < 2:
        return []
    reference = result.conditions[0]["key"]
    floors = result.settings.get(floors_key)
    return [row for c in result.conditions[1:] for row in agreement_rows(result, reference, c["key"], floors)]


CONVERGED = "converged"
"""The matrix's condition key of the claims at the converged rate."""


def converged_column(result):
    """The rate study's "at the converged rate" column of the claims matrix,
    as ClaimCells (condition key CONVERGED; held and tested 0: it is read
    from two rates, not counted over sets)."""
    return [ClaimCell(claim=claim, condition=CONVERGED, holds=holds, held=0, tested=0, value=value,
                      value_min=value, value_max=value, summary=note)
            for claim, holds, value, note in converged_cells(result)]


def converged_matrix_rows(result):
    """Rows of the claims matrix (study.MATRIX_COLUMNS) for the column at the converged rate."""
    return derived_matrix_rows(result, "at the converged rate", converged_column(result))


def converged_cells(result):
    """Rate study: each claim at the slowest rate, where its verdict and its
    deciding number agree with the next faster rate's (the number within the
    spread of both over their replicate sets); else not converged. A list
    of (claim, holds or None, value, note)."""
    order = by_value(result)
    if len(order) < 2:
        return []
    cells = {(c.claim, c.condition): c for c in result.cells}
    out = []
    for claim_id, _, _ in result.claims:
        # The two slowest rates whose runs reach the strains the claim needs.
        testable = [c for c in order if c.get("eps_dev_end") is None
                    or (cells.get((claim_id, c["key"])) is not None and cells[(claim_id, c["key"])].holds is not None)]
        if len(testable) < 2:
            out.append((claim_id, None, math.nan, "not testable at two rates"))
            continue
        slowest, nxt = testable[0], testable[1]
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
