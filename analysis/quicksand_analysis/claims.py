"""The paper's claims as data (``paper/claims.yaml``) and their machine checks.

Each claim in the YAML file has ``id``, ``section``, ``quote`` (the paper's
words) and ``check: {function: NAME, params: {...}}``. ``NAME`` is a function
here registered with ``@check(deciding=...)``; it gets the analysed runs plus keyword
parameters: the claim's own ``params`` and, where the function accepts them,
the file's shared ``parameters`` (e.g. which porosities count as "very loose").
A check returns ``(passed, summary, details)``: ``passed`` is True/False, or
None when the data hold no run the claim is about; ``summary`` is one line of
the numbers behind the verdict; ``details`` is a dict of the same numbers,
with ``details["value"]`` the one number that decides it (``DECIDING`` says
what it is for each check), as the studies' claims matrix shows.
"""

import dataclasses
import inspect

import numpy as np
import yaml

from quicksand_analysis.runs.classify import LIQUEFACTION, NO_FLOW, TEMPORARY
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.io import path_sort_key
from quicksand_analysis.runs.onsets import onset_sort_key
from quicksand_analysis.runs.order_check import order_violations
from quicksand_analysis.runs.summary import analysis_table

CHECKS = {}

DECIDING = {}
"""What ``details["value"]`` of each check measures (each check declares it)."""

SMALL_STRAIN_CHECKS = set()
"""Checks whose verdict and number a run stopped early decides as the whole
run would: they read only the RF < 1 onsets ("never" in a run stopped at
eps_dev h meaning "after h", later than every onset it has)."""


def check(*, deciding, small_strain=False):
    """Register a claim check under its function's name, with what the number
    it returns as ``details["value"]`` measures (``deciding``: a claim without
    one cannot be registered), and whether it reads only what a run's small
    strains decide (``small_strain``)."""
    if not (isinstance(deciding, str) and deciding.strip()):
        raise TypeError("a claim check must say what its deciding number measures")

    def register(fn):
        CHECKS[fn.__name__] = fn
        DECIDING[fn.__name__] = deciding
        if small_strain:
            SMALL_STRAIN_CHECKS.add(fn.__name__)
        return fn
    return register


@dataclasses.dataclass
class ClaimResult:
    id: str
    section: str
    quote: str
    function: str
    params: dict
    passed: bool | None
    summary: str
    details: dict

    @property
    def verdict(self):
        return {True: "yes", False: "no", None: "n/a (no data)"}[self.passed]


# ---- helpers ---------------------------------------------------------------------

def _by_path(analyses, paths=None):
    present = sorted({a.path for a in analyses}, key=path_sort_key)
    chosen = present if paths is None else [p for p in paths if p in present]
    return {p: sorted((a for a in analyses if a.path == p), key=lambda a: a.porosity)
            for p in chosen}


def same_porosity(a, b, tol):
    return abs(a - b) <= tol + 1e-12


def _find(analyses, path, porosity, tol):
    hits = [a for a in analyses if a.path == path and same_porosity(a.porosity, porosity, tol)]
    return hits[0] if hits else None


def _pairs(analyses, path_a, path_b, tol):
    """(porosity, run on path_a, run on path_b) for samples run on both paths."""
    out = []
    for a in sorted((x for x in analyses if x.path == path_a), key=lambda x: x.porosity):
        b = _find(analyses, path_b, a.porosity, tol)
        if b is not None:
            out.append((a.porosity, a, b))
    return out


def _onset(a):
    v = a.rf.onset_eps_dev
    return "never" if v is None else f"{v:.4g}"


def _kpa(v):
    return f"{v / 1e3:.1f}"


def _result(tested, parts, failures, details):
    passed = None if not tested else not failures
    summary = "; ".join(parts) if parts else "no matching runs"
    if failures:
        summary += " | FAILS: " + "; ".join(failures)
    return passed, summary, details


# ---- the checks ------------------------------------------------------------------

@check(deciding="the loosest run's largest p' rise (fraction)")
def loosest_only_without_p_rise(analyses, paths=None):
    """In each path the loosest run is the only one whose p' does not first rise."""
    parts, failures, details = [], [], {}
    groups = _by_path(analyses, paths)
    for path, runs in groups.items():
        loosest = runs[-1]
        for a in runs:
            details[a.meta.label] = {"p_rise": a.cls.p_rise, "p_rises": a.cls.p_rises}
            if a.cls.p_rises == (a is loosest):
                failures.append(f"{a.meta.label} p' {'rises' if a.cls.p_rises else 'does not rise'}")
        parts.append(f"{path} max p' rise: " + ", ".join(
            f"n={a.porosity:.3f} {a.cls.p_rise:+.1%}" for a in reversed(runs)))
    if groups:
        details["value"] = max(runs[-1].cls.p_rise for runs in groups.values())
    return _result(bool(groups), parts, failures, details)


@check(deciding="fraction of the very loose runs that liquefy without regaining RF = 1")
def very_loose_liquefy(analyses, very_loose_min_porosity, porosity_tolerance):
    """Very loose runs (n >= threshold) liquefy, and RF never regains 1 after crossing."""
    parts, failures, details = [], [], {}
    chosen = [a for a in analyses if a.porosity >= very_loose_min_porosity - porosity_tolerance]
    for a in sorted(chosen, key=lambda a: (path_sort_key(a.path), -a.porosity)):
        ok = a.cls.label == LIQUEFACTION and a.rf.crosses and not a.rf.regains_RF1
        details[a.meta.label] = {"class": a.cls.label, "onset": a.rf.onset_eps_dev,
                                 "regains_RF1": a.rf.regains_RF1}
        text = (f"{a.meta.label}: {a.cls.label}, RF<1 from {_onset(a)}, "
                f"{'regains' if a.rf.regains_RF1 else 'no regain'}")
        parts.append(text)
        if not ok:
            failures.append(text)
    if chosen:
        details["value"] = 1.0 - len(failures) / len(chosen)
    return _result(bool(chosen), parts, failures, details)


@check(deciding="fraction of the medium loose runs in the expected class")
def medium_loose_temporary(analyses, very_loose_min_porosity, porosity_tolerance,
                           exception_path="UPS", exception_porosity=0.405):
    """Medium-loose runs show temporary liquefaction, except one run with no flow."""
    parts, failures, details = [], [], {}
    chosen = [a for a in analyses if a.porosity < very_loose_min_porosity - porosity_tolerance]
    for a in sorted(chosen, key=lambda a: (path_sort_key(a.path), -a.porosity)):
        is_exception = (a.path == exception_path
                        and same_porosity(a.porosity, exception_porosity, porosity_tolerance))
        expected = NO_FLOW if is_exception else TEMPORARY
        details[a.meta.label] = {"class": a.cls.label, "expected": expected}
        text = f"{a.meta.label}: {a.cls.label}"
        parts.append(text)
        if a.cls.label != expected:
            failures.append(f"{text} (expected {expected})")
    if chosen:
        details["value"] = 1.0 - len(failures) / len(chosen)
    return _result(bool(chosen), parts, failures, details)


@check(deciding="looser samples with a peak q no lower than a denser one's")
def peak_q_falls_with_porosity(analyses, paths=None):
    """Within each path, peak q strictly decreases as porosity increases."""
    parts, failures, details = [], [], {}
    groups = _by_path(analyses, paths)
    for path, runs in groups.items():
        details[path] = {f"{a.porosity:.3f}": a.cls.peak_q for a in runs}
        parts.append(f"{path} peak q (kPa) from densest: "
                     + " > ".join(f"{_kpa(a.cls.peak_q)}" for a in runs))
        for dense, loose in zip(runs, runs[1:]):
            if loose.porosity > dense.porosity and not loose.cls.peak_q < dense.cls.peak_q:
                failures.append(f"{path} n={loose.porosity:.3f} peak {_kpa(loose.cls.peak_q)} kPa "
                                f">= n={dense.porosity:.3f} {_kpa(dense.cls.peak_q)} kPa")
    details["value"] = len(failures)
    return _result(bool(groups), parts, failures, details)


@check(deciding="onset pairs out of porosity order", small_strain=True)
def onsets_ordered_by_porosity(analyses, tol=0.0):
    """RF < 1 onsets: looser => earlier or equal in each path (never = latest)."""
    groups = _by_path(analyses)
    parts = [f"{path} onsets from loosest: " + ", ".join(
        f"n={a.porosity:.3f} {_onset(a)}" for a in reversed(runs)) for path, runs in groups.items()]
    details = {a.meta.label: a.rf.onset_eps_dev for a in analyses}
    failures = order_violations(analysis_table(analyses), tol=tol) if analyses else []
    details["value"] = len(failures)
    return _result(bool(analyses), parts, failures, details)


def _fraction_above(upper, lower, grid_points):
    """Fraction of the common eps_dev range where upper's smoothed RF > lower's."""
    lo = max(upper.eps_dev[0], lower.eps_dev[0])
    hi = min(upper.eps_dev[-1], lower.eps_dev[-1])
    if not hi > lo:
        return None, 0.0
    grid = np.linspace(lo, hi, grid_points)
    above = np.interp(grid, upper.eps_dev, upper.RF_smooth) > np.interp(grid, lower.eps_dev,
                                                                         lower.RF_smooth)
    return float(np.mean(above)), float(hi - lo)


@check(deciding="fraction of the common eps_dev range with RF(UPS) > RF(UTC)")
def rf_generally_above(analyses, porosity_tolerance, upper_path="UPS", lower_path="UTC",
                       min_sample_fraction=0.6, min_aggregate_fraction=0.6,
                       excused_porosities=(), grid_points=2001):
    """"Generally above": RF(upper) > RF(lower) on at least a fraction of the common
    eps_dev range, for every sample not excused, and over all samples together
    (fractions weighted by the common range)."""
    parts, failures, details = [], [], {}
    weighted, total = 0.0, 0.0
    for n, up, low in _pairs(analyses, upper_path, lower_path, porosity_tolerance):
        frac, width = _fraction_above(up, low, grid_points)
        if frac is None:
            continue
        weighted, total = weighted + frac * width, total + width
        excused = any(same_porosity(n, e, porosity_tolerance) for e in excused_porosities)
        details[f"{n:.3f}"] = {"fraction": frac, "range": width, "excused": excused}
        parts.append(f"n={n:.3f} {frac:.0%}{' (excused)' if excused else ''}")
        if frac < min_sample_fraction and not excused:
            failures.append(f"n={n:.3f} only {frac:.0%} < {min_sample_fraction:.0%}")
    if total > 0:
        aggregate = weighted / total
        details["aggregate"] = details["value"] = aggregate
        parts.insert(0, f"RF {upper_path} > {lower_path} on {aggregate:.0%} of the common "
                        "eps_dev range overall")
        if aggregate < min_aggregate_fraction:
            failures.append(f"aggregate {aggregate:.0%} < {min_aggregate_fraction:.0%}")
    return _result(total > 0, parts, failures, details)


@check(deciding="median Z at the RF = 1 crossings")
def z_at_rf_crossings(analyses, z_min=4.0, z_max=4.5):
    """Z where RF crosses 1 is "slightly in excess of four": all > z_min, median <= z_max."""
    values = [z for a in analyses for z in a.rf.Z_at_crossings]
    if not values:
        return _result(False, [], [], {})
    z = np.asarray(values)
    med = float(np.median(z))
    details = {"count": int(z.size), "min": float(z.min()), "median": med, "max": float(z.max()), "value": med}
    parts = [f"Z at {z.size} RF=1 crossings: min {z.min():.3f}, median {med:.3f}, "
             f"max {z.max():.3f}"]
    failures = []
    if z.min() <= z_min:
        failures.append(f"min Z {z.min():.3f} <= {z_min}")
    if med > z_max:
        failures.append(f"median Z {med:.3f} > {z_max}")
    return _result(True, parts, failures, details)


def _rf_dip_is_temporary(a, near_one):
    """RF went below 1 and afterwards came back to within ``near_one`` of 1 (or above)."""
    if not a.rf.crosses:
        return False
    k = int(np.argmin(a.RF_smooth))
    return bool(np.max(a.RF_smooth[k:]) >= 1.0 - near_one)


@check(deciding="fraction of runs whose q reversal matches a temporary RF < 1")
def reversal_iff_temporary_rf_dip(analyses, near_one=0.03):
    """A reversal of q happens exactly in the runs whose RF < 1 for part of the run.

    "Part of the run" = RF drops below 1 and later returns to >= 1 - near_one
    (the paper: "go up until they get close to or even cross"). This implies
    the paper's literal statement: RF >= 1 throughout => no reversal.
    """
    parts, failures, details = [], [], {}
    for a in sorted(analyses, key=lambda a: (path_sort_key(a.path), -a.porosity)):
        dip = _rf_dip_is_temporary(a, near_one)
        details[a.meta.label] = {"reversal": a.cls.reversal, "rf_below": a.rf.crosses,
                                 "temporary_rf_dip": dip}
        rf_text = ("RF>=1 throughout" if not a.rf.crosses
                   else "temporary RF<1" if dip else "RF<1 to the end")
        parts.append(f"{a.meta.label}: {'reversal' if a.cls.reversal else 'no reversal'}, {rf_text}")
        if a.cls.reversal != dip:
            failures.append(f"{a.meta.label}: {'reversal' if a.cls.reversal else 'no reversal'} "
                            f"but {rf_text}")
    if analyses:
        details["value"] = 1.0 - len(failures) / len(analyses)
    return _result(bool(analyses), parts, failures, details)


@check(deciding="eps_dev width of RF < 1 of the densest UTC run")
def brief_rf_dip(analyses, porosity_tolerance, path="UTC", porosity=0.405,
                 paper_interval=(0.06, 0.08), max_total_width=0.05):
    """One run goes RF < 1 only briefly: >= 1 interval, RF regains 1, total width small."""
    a = _find(analyses, path, porosity, porosity_tolerance)
    if a is None:
        return _result(False, [], [], {})
    iv = a.rf.intervals
    width = sum(e - s for s, e in iv)
    p0, p1 = paper_interval
    overlap = sum(max(0.0, min(e, p1) - max(s, p0)) for s, e in iv)
    details = {"intervals": iv, "total_width": width, "overlap_with_paper": overlap, "value": width}
    where = ", ".join(f"{s:.4f}-{e:.4f}" for s, e in iv) or "none"
    parts = [f"{a.meta.label}: RF<1 at eps_dev {where} (total {width:.4f}; "
             f"{overlap:.4f} inside the paper's {p0}-{p1})"]
    failures = []
    if not iv:
        failures.append("RF never below 1")
    elif a.rf.ends_below:
        failures.append("RF still below 1 at the end")
    if width > max_total_width:
        failures.append(f"total width {width:.4f} > {max_total_width}")
    return _result(True, parts, failures, details)


@check(deciding="smaller of the fractions with a UPS onset no earlier / peak q no lower")
def path_more_resistant(analyses, porosity_tolerance, stronger_path="UPS",
                        weaker_path="UTC", min_fraction=0.8):
    """Per sample: onset on the stronger path no earlier and peak q no lower; each
    holding for at least ``min_fraction`` of the samples run on both paths."""
    pairs = _pairs(analyses, stronger_path, weaker_path, porosity_tolerance)
    parts, failures, details = [], [], {}
    later = higher = 0
    for n, s, w in pairs:
        is_later = onset_sort_key(s.rf.onset_eps_dev) >= onset_sort_key(w.rf.onset_eps_dev)
        is_higher = s.cls.peak_q >= w.cls.peak_q
        later, higher = later + is_later, higher + is_higher
        details[f"{n:.3f}"] = {"onset_later": is_later, "peak_higher": is_higher}
        parts.append(f"n={n:.3f} onset {_onset(s)} vs {_onset(w)}, "
                     f"peak q {_kpa(s.cls.peak_q)} vs {_kpa(w.cls.peak_q)} kPa")
    if pairs:
        k = len(pairs)
        parts.insert(0, f"{stronger_path} vs {weaker_path}: onset no earlier in {later}/{k}, "
                        f"peak q no lower in {higher}/{k}")
        details["value"] = min(later, higher) / k
        if later / k < min_fraction:
            failures.append(f"later onset in only {later}/{k}")
        if higher / k < min_fraction:
            failures.append(f"higher peak q in only {higher}/{k}")
    return _result(bool(pairs), parts, failures, details)


# ---- the claims file ---------------------------------------------------------------

CLAIM_KEYS = ("id", "section", "quote", "check")


def load_claims(file):
    """(shared parameters, claims) from a claims YAML file, validated."""
    try:
        with open(file, encoding="utf-8") as fh:
            doc = yaml.safe_load(fh)
    except FileNotFoundError:
        raise AnalysisError(f"{file}: no such file") from None
    except yaml.YAMLError as exc:
        raise AnalysisError(f"{file}: not valid YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("claims"), list):
        raise AnalysisError(f"{file}: expected a mapping with a 'claims' list")
    shared = doc.get("parameters") or {}
    if not isinstance(shared, dict):
        raise AnalysisError(f"{file}: 'parameters' must be a mapping")
    seen = set()
    for i, claim in enumerate(doc["claims"]):
        where = f"{file}: claim {i + 1}"
        if not isinstance(claim, dict):
            raise AnalysisError(f"{where}: must be a mapping")
        missing = [k for k in CLAIM_KEYS if k not in claim]
        if missing:
            raise AnalysisError(f"{where}: missing key(s) {', '.join(missing)}")
        if claim["id"] in seen:
            raise AnalysisError(f"{where}: duplicate id {claim['id']!r}")
        seen.add(claim["id"])
        chk = claim["check"]
        if not isinstance(chk, dict) or chk.get("function") not in CHECKS:
            raise AnalysisError(f"{file}: claim {claim['id']}: check.function must be one of "
                                f"{', '.join(sorted(CHECKS))}")
        _bind(claim, shared, file)
    return shared, doc["claims"]


def _bind(claim, shared, file):
    """Keyword arguments for a claim's check: shared params it accepts + its own."""
    fn = CHECKS[claim["check"]["function"]]
    own = claim["check"].get("params") or {}
    if not isinstance(own, dict):
        raise AnalysisError(f"{file}: claim {claim['id']}: check.params must be a mapping")
    accepted = [p for p in inspect.signature(fn).parameters if p != "analyses"]
    unknown = [k for k in own if k not in accepted]
    if unknown:
        raise AnalysisError(f"{file}: claim {claim['id']}: unknown parameter(s) "
                            f"{', '.join(unknown)} for {fn.__name__}")
    kwargs = {k: v for k, v in shared.items() if k in accepted}
    kwargs.update(own)
    try:
        inspect.signature(fn).bind(None, **kwargs)
    except TypeError as exc:
        raise AnalysisError(f"{file}: claim {claim['id']}: {exc}") from None
    return kwargs


def evaluate_claims(analyses, claims_file, small_strain_only=False):
    """Run every claim of ``claims_file`` on ``analyses``; list of ``ClaimResult``.
    ``small_strain_only``: the runs stopped early, so only SMALL_STRAIN_CHECKS
    are run (the others are untested: passed None)."""
    shared, claims = load_claims(claims_file)
    results = []
    for claim in claims:
        kwargs = _bind(claim, shared, claims_file)
        fn = CHECKS[claim["check"]["function"]]
        if small_strain_only and fn.__name__ not in SMALL_STRAIN_CHECKS:
            passed, summary, details = None, "not tested: the runs stop before the strains it needs", {}
        else:
            passed, summary, details = fn(analyses, **kwargs)
        results.append(ClaimResult(
            id=str(claim["id"]), section=str(claim["section"]),
            quote=" ".join(str(claim["quote"]).split()), function=fn.__name__,
            params=kwargs, passed=passed, summary=summary, details=details))
    return results

