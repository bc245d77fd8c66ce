"""A study: the paper's claims under every condition of one axis.

The plan (``results/studies/NAME/plan.json``, written by the workflow) lists
the study's conditions, each with replicate sets of run files (one run per
strain path and porosity). Every claim of ``paper/claims.yaml`` is checked on
every replicate set; under a condition it *holds* when it holds in a majority
of the sets ("holds in k of K"), and its value is the median over the sets of
the number that decides it (``claims.DECIDING``).

Per run the same numbers as the base report (onset, peak q, minimum RF and
where, class), with the run's inertial number and its structure at the start
(Z, rattlers); per condition, path and porosity their median and range over
the replicate sets. Whether two conditions agree (the rate study's two
slowest rates, the time steps) is agreement.py's; the rate and preparation
studies say between which porosities the class changes.
"""

import collections
import dataclasses
import json
import math

import numpy as np

from quicksand_analysis.claims import DECIDING, evaluate_claims, same_porosity
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.io import path_sort_key, read_runs
from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW
from quicksand_analysis.runs.summary import analyze_runs

CLASS_ORDER = ("liquefaction", "strain softening", "temporary liquefaction", "no flow")
"""From the most to the least liquefiable (transitions are read in this order)."""

SMALL_STRAIN = 5e-4
"""eps_dev at which the sliding fraction is read (RF falls below 1 about there)."""

DECIDED_BEFORE = 0.8
"""A run stopped early at eps_dev h (a condition's eps_dev_end) decides a
minimum or a peak only where it lies before this fraction of h: nearer the
end the curve may still be falling (or rising) past it."""

BEYOND = "beyond the horizon"
"""The class of a run stopped early: it needs the whole strain range."""


@dataclasses.dataclass
class RunNumbers:
    """One run of a study: what identifies it and what it measured."""

    condition: str
    replicate: int
    path: str
    porosity: float
    file: str
    onset: float            # nan: RF never below 1
    peak_q: float
    min_rf: float
    min_rf_eps_dev: float
    cls: str
    regains: bool
    inertial_start: float   # at the start of the loading (the second output, p' ~ the sample's)
    inertial_median: float  # over the run
    f_small: float          # sliding fraction at SMALL_STRAIN
    z_start: float
    z_mech_start: float
    rattlers_start: float   # fraction of particles with fewer than 2 contacts at the start (nan: no snapshot)
    horizon: float = math.inf  # where the run stopped, when before the study's eps_dev_end
    fabric_start: float = math.nan  # contact-normal fabric anisotropy a_d at the start (nan: not measured)
    # (Beyond the horizon: onset, min RF and peak q are nan, the class BEYOND;
    # an onset nan in a run with a finite horizon means "not by the horizon".)

    def decided(self, key):
        """Whether the run decides quantity `key` (an onset: whether it has one or ran the whole range)."""
        if key == "onset":
            return math.isfinite(self.onset) or math.isinf(self.horizon)
        if key == "cls":
            return self.cls != BEYOND
        return math.isfinite(getattr(self, key))


@dataclasses.dataclass
class ClaimCell:
    claim: str
    condition: str
    holds: bool | None      # None: testable in no set
    held: int               # sets where it holds
    tested: int             # sets where it is testable
    value: float            # median over the sets of the deciding number
    value_min: float
    value_max: float
    summary: str            # the first set's numbers


@dataclasses.dataclass
class StudyResult:
    study: str
    settings: dict
    conditions: list        # [{"key", "label", "value"}]
    runs: list              # [RunNumbers]
    cells: list             # [ClaimCell]
    claims: list            # [(id, quote, function)] in claims-file order


def read_plan_json(file):
    """A plan file's JSON (the workflow writes one per study and test)."""
    try:
        with open(file, encoding="utf-8") as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise AnalysisError(f"{file}: no such file") from None
    except ValueError as exc:
        raise AnalysisError(f"{file}: not valid JSON ({exc})") from None


def load_plan(file):
    plan = read_plan_json(file)
    if not isinstance(plan, dict) or not isinstance(plan.get("conditions"), list) or "study" not in plan:
        raise AnalysisError(f"{file}: expected a study plan with 'study' and 'conditions'")
    for c in plan["conditions"]:
        if not isinstance(c, dict) or not {"key", "label", "sets"} <= c.keys():
            raise AnalysisError(f"{file}: each condition needs key, label and sets")
    return plan


def _at(x, y, x0):
    return float(np.interp(x0, x, y)) if len(x) else math.nan


def _rattlers(run):
    """Fraction of particles with fewer than two contacts in the run's first snapshot."""
    from quicksand_analysis.runs.snapshots import list_snapshots, read_snapshot

    snaps = list_snapshots(run.meta.file)
    if not snaps or snaps[0].eps_dev > 0:
        return math.nan
    snap = read_snapshot(snaps[0])
    counts = np.bincount(np.asarray(snap.pairs).ravel(), minlength=len(snap.radius))
    return float(np.mean(counts < 2))


def run_numbers(condition, replicate, analysis, horizon=None):
    """The numbers of one analysed run (summary.RunAnalysis); `horizon`: the
    eps_dev its condition stops at, when before the study's end (what lies
    beyond DECIDED_BEFORE of it is left undecided)."""
    df = analysis.run.data
    eps = df["eps_dev"].to_numpy(dtype=float)
    inertial = df["inertial_number"].to_numpy(dtype=float) if "inertial_number" in df else np.full(len(df), np.nan)
    onset = analysis.rf.onset_eps_dev
    h = math.inf if horizon is None else float(horizon)
    within = lambda at: at < DECIDED_BEFORE * h  # noqa: E731
    rf_decided = within(analysis.rf.min_RF_eps_dev)
    return RunNumbers(
        condition=condition, replicate=replicate, path=analysis.path, porosity=analysis.porosity,
        file=analysis.meta.file, onset=math.nan if onset is None else float(onset),
        peak_q=analysis.cls.peak_q if within(analysis.cls.peak_eps_dev) else math.nan,
        min_rf=analysis.rf.min_RF if rf_decided else math.nan,
        min_rf_eps_dev=analysis.rf.min_RF_eps_dev if rf_decided else math.nan,
        cls=analysis.cls.label if math.isinf(h) else BEYOND, regains=analysis.rf.regains_RF1,
        horizon=h,
        # (The first output is before the first step, at the sample's own
        # velocity gradient: the second is the loading's.)
        inertial_start=float(inertial[min(1, len(inertial) - 1)]), inertial_median=float(np.nanmedian(inertial)),
        f_small=_at(eps, df["f_sliding"].to_numpy(dtype=float), SMALL_STRAIN),
        z_start=float(df["Z"].iloc[0]),
        z_mech_start=float(df["Z_mech"].iloc[0]) if "Z_mech" in df else math.nan,
        rattlers_start=_rattlers(analysis.run),
        fabric_start=float(df["fabric_anisotropy"].iloc[0]) if "fabric_anisotropy" in df else math.nan)


def _finite(values):
    return [v for v in values if v is not None and not (isinstance(v, float) and math.isnan(v))]


def _claimed(analyses, porosities):
    """The analyses on the porosities the claims are checked on (all if None)."""
    if porosities is None:
        return analyses
    return [a for a in analyses if any(same_porosity(a.porosity, p, 0.0) for p in porosities)]


def evaluate_study(plan, claims_file, window=DEFAULT_WINDOW):
    """Every claim on every replicate set of every condition (on the plan's
    claim_porosities; every run enters the tables); a StudyResult."""
    runs, cells, claim_list = [], [], None
    claim_porosities = plan.get("claim_porosities")
    for cond in plan["conditions"]:
        per_claim = collections.defaultdict(list)  # id -> [(passed, value, summary)]
        for k, files in sorted(cond["sets"].items(), key=lambda kv: int(kv[0])):
            analyses = analyze_runs(read_runs(files), window)
            runs += [run_numbers(cond["key"], int(k), a, cond.get("eps_dev_end")) for a in analyses]
            results = evaluate_claims(_claimed(analyses, claim_porosities), claims_file,
                                      small_strain_only=cond.get("eps_dev_end") is not None)
            if claim_list is None:
                claim_list = [(r.id, r.quote, r.function) for r in results]
            for r in results:
                per_claim[r.id].append((r.passed, r.details.get("value", math.nan), r.summary))
        for claim_id, _, _ in claim_list or []:
            outcomes = per_claim[claim_id]
            tested = [o for o in outcomes if o[0] is not None]
            held = sum(1 for o in tested if o[0])
            values = _finite([float(o[1]) for o in tested if o[1] is not None])
            cells.append(ClaimCell(
                claim=claim_id, condition=cond["key"],
                holds=None if not tested else held > len(tested) / 2, held=held, tested=len(tested),
                value=float(np.median(values)) if values else math.nan,
                value_min=min(values) if values else math.nan, value_max=max(values) if values else math.nan,
                summary=outcomes[0][2] if outcomes else ""))
    conditions = [{k: c[k] for k in ("key", "label", "value", "eps_dev_end") if c.get(k) is not None}
                  for c in plan["conditions"]]
    return StudyResult(plan["study"], plan.get("settings") or {}, conditions, runs, cells, claim_list or [])


# ------------------------------------------------------------------ tables


MATRIX_COLUMNS = ("claim", "condition", "holds", "value", "held", "sets", "value_min", "value_max",
                  "deciding_number", "study", "condition_label", "summary")


def matrix_rows(result):
    labels = {c["key"]: c["label"] for c in result.conditions}
    functions = {cid: fn for cid, _, fn in result.claims}
    return [{
        "claim": c.claim, "condition": c.condition,
        "holds": "" if c.holds is None else ("true" if c.holds else "false"),
        "value": c.value, "held": c.held, "sets": c.tested, "value_min": c.value_min, "value_max": c.value_max,
        "deciding_number": DECIDING.get(functions.get(c.claim), ""), "study": result.study,
        "condition_label": labels.get(c.condition, c.condition), "summary": c.summary,
    } for c in result.cells]


def derived_matrix_rows(result, label, cells):
    """Matrix rows of a column derived from the others (held and sets blank:
    not counted over replicate sets), e.g. the rate study's converged one."""
    functions = {cid: fn for cid, _, fn in result.claims}
    return [{"claim": c.claim, "condition": c.condition,
             "holds": "" if c.holds is None else ("true" if c.holds else "false"),
             "value": c.value, "held": "", "sets": "", "value_min": "", "value_max": "",
             "deciding_number": DECIDING.get(functions.get(c.claim), ""), "study": result.study,
             "condition_label": label, "summary": c.summary} for c in cells]


def group_runs(result):
    """(condition, path, porosity) -> [RunNumbers] over the replicate sets, in condition order."""
    order = {c["key"]: i for i, c in enumerate(result.conditions)}
    groups = collections.defaultdict(list)
    for r in result.runs:
        groups[(r.condition, r.path, r.porosity)].append(r)
    return dict(sorted(groups.items(), key=lambda kv: (order[kv[0][0]], path_sort_key(kv[0][1]), -kv[0][2])))


def _stats(values):
    v = _finite(values)
    if not v:
        return math.nan, math.nan, math.nan
    return float(np.median(v)), float(min(v)), float(max(v))


def majority_class(runs):
    counts = collections.Counter(r.cls for r in runs)
    top = max(counts.values())
    # Ties go to the more liquefiable class (the conservative reading).
    return next(c for c in CLASS_ORDER + tuple(counts) if counts.get(c) == top)


SUMMARY_QUANTITIES = ("onset", "peak_q", "min_rf", "min_rf_eps_dev", "inertial_start", "f_small", "z_start",
                      "rattlers_start", "fabric_start")


def summary_rows(result):
    """Per condition, path and porosity: median, min and max over the replicate sets."""
    rows = []
    for (cond, path, porosity), runs in group_runs(result).items():
        row = {"condition": cond, "path": path, "porosity": porosity, "sets": len(runs),
               "class": majority_class(runs),
               "classes": ";".join(f"{c}:{n}" for c, n in collections.Counter(r.cls for r in runs).items()),
               "never_below_1": sum(1 for r in runs if math.isnan(r.onset) and math.isinf(r.horizon))}
        for q in SUMMARY_QUANTITIES:
            row[f"{q}_median"], row[f"{q}_min"], row[f"{q}_max"] = _stats([getattr(r, q) for r in runs])
        row["eps_dev_end"] = min(r.horizon for r in runs) if any(math.isfinite(r.horizon) for r in runs) else ""
        row["onset_after_horizon"] = sum(1 for r in runs if math.isnan(r.onset) and math.isfinite(r.horizon))
        rows.append(row)
    return rows


# -------------------------------------------------------------- transitions


def transition_rows(result):
    """Per condition and path: the porosities between which the majority class
    changes (loosest first), e.g. liquefaction at 0.419, temporary liquefaction
    at 0.414."""
    rows = []
    groups = group_runs(result)
    keys = sorted({(cond, path) for cond, path, _ in groups}, key=lambda k: (
        [c["key"] for c in result.conditions].index(k[0]), path_sort_key(k[1])))
    for cond, path in keys:
        series = sorted(((p, majority_class(runs), len(runs)) for (c, pa, p), runs in groups.items()
                         if c == cond and pa == path), key=lambda t: -t[0])
        for (n_loose, cls_loose, k_loose), (n_dense, cls_dense, k_dense) in zip(series, series[1:]):
            if cls_loose != cls_dense and BEYOND not in (cls_loose, cls_dense):
                rows.append({"condition": cond, "path": path, "looser": n_loose, "looser_class": cls_loose,
                             "denser": n_dense, "denser_class": cls_dense,
                             "sets": min(k_loose, k_dense)})
    return rows
