"""The studies' analysis (analysis/quicksand_analysis/studies/evaluate.py) on synthetic
replicate sets with known answers: a claim holds under a condition when it
holds in a majority of the sets (k of K), its value is the median over them;
the rate study's convergence check compares the two slowest rates; the class
transitions are read between neighbouring porosities; the CLI writes every
table and the report over the studies."""

import json
import os
import subprocess

import numpy as np
import pytest

import synthetic_runs as S
from quicksand_analysis.studies.agreement import convergence_rows
from quicksand_analysis.studies.evaluate import evaluate_study, matrix_rows, transition_rows

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLAIMS = os.path.join(ROOT, "paper", "claims.yaml")
C4 = "C4-strength-vs-porosity"


def stronger_utc_0419(path, n, c):
    """Breaks C4 (peak q falls with porosity): the 0.419 UTC run stronger than 0.414's."""
    if (path, n) == ("UTC", 0.419):
        c["q"] = 1.5 * c["q"]


def later_onset_utc_0419(path, n, c):
    """The 0.419 UTC run's RF < 1 onset three times later."""
    if (path, n) == ("UTC", 0.419):
        c["RF"] = 0.7 + 0.6 * np.exp(-c["eps"] / 0.006)


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    """Replicate sets of paper-like runs: 'ok' sets, and sets altered by each modifier."""
    out = {}
    for name, modify in (("ok1", None), ("ok2", None), ("ok3", None), ("c4a", stronger_utc_0419),
                         ("c4b", stronger_utc_0419), ("late", later_onset_utc_0419)):
        d = tmp_path_factory.mktemp(name)
        out[name] = S.paper_like_set(str(d), modify)
    return out


def plan(study, conditions, settings=None):
    return {"study": study, "settings": settings or {},
            "conditions": [{"key": key, "label": key, "value": value,
                            "sets": {str(k + 1): files for k, files in enumerate(file_sets)}}
                           for key, value, file_sets in conditions]}


def cell(result, claim, condition):
    return next(c for c in result.cells if c.claim == claim and c.condition == condition)


def test_a_claim_holds_when_it_holds_in_a_majority_of_the_sets(sets):
    result = evaluate_study(plan("replicates", [
        ("all", 1, [sets["ok1"], sets["ok2"], sets["ok3"]]),
        ("two_of_three", 2, [sets["c4a"], sets["ok2"], sets["ok3"]]),
        ("one_of_three", 3, [sets["c4a"], sets["c4b"], sets["ok3"]]),
    ]), CLAIMS)
    assert (cell(result, C4, "all").held, cell(result, C4, "all").tested) == (3, 3)
    assert cell(result, C4, "all").holds is True
    assert (cell(result, C4, "two_of_three").held, cell(result, C4, "two_of_three").holds) == (2, True)
    assert (cell(result, C4, "one_of_three").held, cell(result, C4, "one_of_three").holds) == (1, False)
    # Every claim of the file under every condition, in the matrix.
    rows = matrix_rows(result)
    assert len(rows) == 10 * 3
    row = next(r for r in rows if r["claim"] == C4 and r["condition"] == "one_of_three")
    assert row["holds"] == "false" and row["held"] == 1 and row["sets"] == 3
    # The replicate sets' runs are all kept, labelled by condition and set.
    assert len(result.runs) == 3 * 3 * 12
    assert {r.replicate for r in result.runs if r.condition == "all"} == {1, 2, 3}


def test_the_median_over_the_sets_is_the_claims_value(sets):
    result = evaluate_study(plan("replicates", [("c", 1, [sets["ok1"], sets["c4a"], sets["ok2"]])]), CLAIMS)
    c = cell(result, "C5-onset-order", "c")
    # Identical sets but one: the median is the unaltered sets' value, inside [min, max].
    assert c.value_min <= c.value <= c.value_max


def test_claims_are_checked_on_the_claim_porosities_and_every_run_is_kept(sets):
    broken = plan("rate", [("x1", 1.0, [sets["c4a"]])])
    assert cell(evaluate_study(broken, CLAIMS), C4, "x1").holds is False
    # The run that breaks C4 (n = 0.419) as a sweep porosity: out of the claims, in the tables.
    broken["claim_porosities"] = [0.425, 0.414, 0.411, 0.408, 0.405]
    result = evaluate_study(broken, CLAIMS)
    assert cell(result, C4, "x1").holds is True
    assert 0.419 in {r.porosity for r in result.runs} and len(result.runs) == 12


def test_convergence_compares_the_two_slowest_rates(sets):
    same = evaluate_study(plan("rate", [("x1", 1.0, [sets["late"]]), ("x0.3", 0.3, [sets["ok1"]]),
                                        ("x0.1", 0.1, [sets["ok2"]])]), CLAIMS)
    rows = convergence_rows(same)
    assert rows and all(r["converged"] for r in rows), [r for r in rows if not r["converged"]]
    assert {r["slowest"] for r in rows} == {"x0.1"} and {r["next_slowest"] for r in rows} == {"x0.3"}
    differ = evaluate_study(plan("rate", [("x1", 1.0, [sets["ok1"]]), ("x0.3", 0.3, [sets["ok2"]]),
                                          ("x0.1", 0.1, [sets["late"]])]), CLAIMS)
    bad = [(r["path"], r["porosity"], r["quantity"]) for r in convergence_rows(differ) if not r["converged"]]
    assert ("UTC", 0.419, "RF < 1 onset") in bad
    assert all(path == "UTC" and n == 0.419 for path, n, _ in bad)


def test_class_transitions_between_neighbouring_porosities(sets):
    result = evaluate_study(plan("preparation", [("arrested", "arrested", [sets["ok1"]])]), CLAIMS)
    rows = transition_rows(result)
    # The paper-like set: liquefaction down to 0.414, temporary from 0.411 (both
    # paths); under UPS no flow at 0.405.
    assert {(r["path"], r["looser"], r["denser"]) for r in rows} >= {("UTC", 0.414, 0.411), ("UPS", 0.414, 0.411)}
    assert ("UPS", 0.408, 0.405) in {(r["path"], r["looser"], r["denser"]) for r in rows}


def test_study_and_studies_report_commands(sets, tmp_path):
    env = {**os.environ, "PYTHONPATH": os.path.join(ROOT, "analysis")}
    p = tmp_path / "plan.json"
    p.write_text(json.dumps(plan("rate", [("x1", 1.0, [sets["ok1"], sets["ok2"]]),
                                          ("x0.5", 0.5, [sets["ok3"], sets["late"]])])))
    out = tmp_path / "rate"
    cmd = ["/usr/bin/python3", "-m", "quicksand_analysis"]
    subprocess.run(cmd + ["study", str(p), "--claims", CLAIMS, "--outdir", str(out)], check=True, env=env,
                   capture_output=True)
    for name in ("claims_matrix.csv", "summary.csv", "convergence.csv", "transitions.csv", "result.json",
                 "report.md", "report.html"):
        assert (out / name).exists(), name
    matrix = (out / "claims_matrix.csv").read_text().splitlines()
    # Two rates, and the rate study's column at the converged rate.
    assert len(matrix) == 1 + 10 * 3
    subprocess.run(cmd + ["studies-report", str(out), "--md", str(tmp_path / "all.md"), "--html",
                          str(tmp_path / "all.html")], check=True, env=env, capture_output=True)
    text = (tmp_path / "all.md").read_text()
    assert "Which claims hold, under what" in text and "C4-strength-vs-porosity" in text
    assert "at the converged rate" in text
