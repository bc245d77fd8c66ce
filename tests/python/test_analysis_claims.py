"""Each claim check passes on paper-like data and fails on data built to violate it."""

import os

import numpy as np
import pytest

import synthetic_runs as S
from quicksand_analysis.claims import CHECKS, evaluate_claims, load_claims
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.io import read_run
from quicksand_analysis.runs.summary import analyze_run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLAIMS = os.path.join(ROOT, "paper", "claims.yaml")


@pytest.fixture(scope="module")
def paper(paper_files):
    return [analyze_run(read_run(f)) for f in paper_files]


@pytest.fixture
def altered(paper, tmp_path):
    """altered({(path, n): modify, ...}) -> the paper set with those runs rewritten."""

    def make(changes):
        out = []
        for a in paper:
            key = (a.path, a.porosity)
            if key not in changes:
                out.append(a)
                continue
            c = S.paper_like_curves(*key)
            changes[key](c)
            f = S.write_run(str(tmp_path / f"{key[0]}_n{key[1]:.3f}.h5"), c["eps"], c["q"], c["p"],
                            c["RF"], c["f"], path=key[0], porosity=key[1])
            out.append(analyze_run(read_run(f)))
        return out

    return make


def results(analyses):
    return {r.id: r for r in evaluate_claims(analyses, CLAIMS)}


def test_claims_file_lists_the_ten_claims():
    shared, claims = load_claims(CLAIMS)
    assert shared["very_loose_min_porosity"] == 0.414
    assert len(claims) == 10
    assert all(c["check"]["function"] in CHECKS for c in claims)
    assert all(c["quote"].strip() and c["section"] for c in claims)


def test_every_claim_passes_on_paper_like_data(paper):
    res = results(paper)
    failed = {k: r.summary for k, r in res.items() if r.passed is not True}
    assert failed == {}
    assert "0.0600-0.0800" in res["C9-densest-utc-brief-dip"].summary
    assert res["C9-densest-utc-brief-dip"].details["overlap_with_paper"] == pytest.approx(0.02, abs=1e-4)
    z = res["C7-z-at-rf1"].details
    assert z["median"] == pytest.approx(12 / (3 - 2 * S.F_SLIDING), rel=1e-6)


def test_onsets_match_the_constructed_answers(paper, paper_files):
    """Within 1e-5 (one fine sample; linear interpolation of curved RF in the coarse part)."""
    raw = {(a.path, a.porosity): a for a in (analyze_run(read_run(f), 0) for f in paper_files)}
    for a in paper:
        expected = S.rf_onset(a.path, a.porosity)
        r = raw[(a.path, a.porosity)]
        if expected is None:
            assert a.rf.onset_eps_dev is None and r.rf.onset_eps_dev is None
        else:
            assert a.rf.onset_eps_dev == pytest.approx(expected, abs=1e-5)
            assert r.rf.onset_eps_dev == pytest.approx(expected, abs=1e-5)


def rising_p(c):
    c["p"] = S.P0 * (1 + 0.06 * S.bump(c["eps"], 0.003))


def falling_p(c):
    c["p"] = S.P0 * np.exp(-c["eps"] / 0.01)


def temporary_rf(c):
    c["RF"] = 1.2 - 0.4 * np.exp(-(((c["eps"] - 0.02) / 0.01) ** 2))


def no_flow_q(c):
    c["q"] = 300e3 * (1 - np.exp(-c["eps"] / 0.02))


def scale_q(k):
    def f(c):
        c["q"] = k * c["q"]
    return f


def rf_above_one(c):
    c["RF"] = np.full_like(c["eps"], 1.2)


VIOLATIONS = {
    "C1-p-rise": [{("UTC", 0.425): rising_p}, {("UPS", 0.419): falling_p}],
    "C2-very-loose-liquefy": [{("UTC", 0.419): temporary_rf}, {("UPS", 0.414): no_flow_q}],
    "C3-medium-loose-temporary": [{("UTC", 0.408): no_flow_q},
                                  {("UPS", 0.405): lambda c: c.update(S.paper_like_curves("UTC", 0.405))}],
    "C4-strength-vs-porosity": [{("UTC", 0.419): scale_q(1.5)}],
    "C5-onset-order": [{("UTC", 0.419): lambda c: c.update(RF=0.7 + 0.6 * np.exp(-c["eps"] / 0.006))},
                       {("UPS", 0.425): rf_above_one}],
    "C6-rf-ups-above-utc": [{(p, n): (lambda c: c.update(RF=c["RF"] - 0.1))
                             for p, n in [("UPS", x) for x in S.POROSITIES]}],
    "C7-z-at-rf1": [{(p, n): (lambda c: c.update(f=np.full_like(c["eps"], 0.4)))
                     for p in S.PATHS for n in S.POROSITIES}],
    "C8-reversal-iff-rf-dip": [{("UTC", 0.408): rf_above_one}, {("UTC", 0.419): temporary_rf}],
    "C9-densest-utc-brief-dip": [{("UTC", 0.405): rf_above_one},
                                 {("UTC", 0.405): lambda c: c.update(
                                     RF=1.2 - 0.4 * np.exp(-(((c["eps"] - 0.1) / 0.05) ** 2)))},
                                 {("UTC", 0.405): lambda c: c.update(
                                     RF=0.7 + 0.6 * np.exp(-c["eps"] / 0.1))}],
    "C10-ups-more-resistant": [{("UPS", n): scale_q(0.7) for n in S.POROSITIES}],
}
CASES = [(cid, i) for cid, alts in VIOLATIONS.items() for i in range(len(alts))]


@pytest.mark.parametrize("claim,case", CASES, ids=[f"{c}-{i}" for c, i in CASES])
def test_claim_fails_on_violating_data(altered, claim, case):
    res = results(altered(dict(VIOLATIONS[claim][case])))
    assert res[claim].passed is False, res[claim].summary
    assert "FAILS" in res[claim].summary


def test_claims_without_matching_runs_are_not_testable(paper):
    utc_only = [a for a in paper if a.path == "UTC"]
    res = results(utc_only)
    for cid in ("C6-rf-ups-above-utc", "C10-ups-more-resistant"):
        assert res[cid].passed is None and res[cid].verdict.startswith("n/a")
    assert res["C9-densest-utc-brief-dip"].passed is True


def test_very_loose_threshold_comes_from_the_claims_file(paper, tmp_path):
    text = open(CLAIMS).read().replace("very_loose_min_porosity: 0.414",
                                       "very_loose_min_porosity: 0.410")
    moved = tmp_path / "claims.yaml"
    moved.write_text(text)
    res = {r.id: r for r in evaluate_claims(paper, str(moved))}
    assert res["C2-very-loose-liquefy"].passed is False      # 0.411 now "very loose"


@pytest.mark.parametrize("text,match", [
    ("claims: 3\n", "a 'claims' list"),
    ("claims:\n  - {id: a, section: '1', quote: q}\n", "missing key"),
    ("claims:\n  - {id: a, section: '1', quote: q, check: {function: nope}}\n", "must be one of"),
    ("claims:\n  - {id: a, section: '1', quote: q, check: {function: z_at_rf_crossings,"
     " params: {zz: 1}}}\n", "unknown parameter"),
    ("claims:\n  - {id: a, section: '1', quote: q, check: {function: very_loose_liquefy}}\n",
     "missing a required argument"),
    ("claims: [\n", "not valid YAML"),
])
def test_bad_claims_files(tmp_path, text, match):
    f = tmp_path / "claims.yaml"
    f.write_text(text)
    with pytest.raises(AnalysisError, match=match):
        load_claims(str(f))
