"""Whether two conditions agree (analysis/quicksand_analysis/studies/agreement.py),
on synthetic replicate sets with known answers: the rate study's
convergence verdict per quantity, porosity and path against the replicate
sets' scatter (not a fixed tolerance alone), the "at the converged rate"
column of the claims matrix, and the time-step study's comparison."""

import pytest

import synthetic_runs as S
import test_studies
from quicksand_analysis.studies.agreement import (CONVERGED, convergence_rows, converged_cells, converged_matrix_rows,
                                          against_first_rows)
from quicksand_analysis.studies.evaluate import BEYOND, SMALL_STRAIN, evaluate_study
from test_studies import CLAIMS, C4, plan, sets  # noqa: F401  (sets: the replicate sets' fixture)

# sets: "ok1".."ok3" paper-like and alike; "late": UTC 0.419's onset three
# times later (beyond the 25 % floor); "c4a": UTC 0.419 stronger (breaks C4).


def rows_for(rows, path, n, quantity):
    return [r for r in rows if r["path"] == path and r["porosity"] == n and r["quantity"] == quantity]


def test_converged_when_the_two_slowest_agree_everywhere(sets):
    result = evaluate_study(plan("rate", [("x1", 1.0, [sets["late"]]), ("x0.3", 0.3, [sets["ok1"], sets["ok2"]]),
                                          ("x0.1", 0.1, [sets["ok2"], sets["ok3"]])]), CLAIMS)
    rows = convergence_rows(result)
    assert rows and all(r["converged"] for r in rows)
    # Every quantity of every path and porosity is judged.
    assert {r["quantity"] for r in rows} == {"RF < 1 onset", "min RF", "eps_dev of the minimum RF", "peak q (kPa)",
                                             f"sliding fraction at eps_dev {SMALL_STRAIN:g}", "class"}
    assert len(rows) == 6 * 2 * 6


def test_a_difference_beyond_the_floor_is_converged_when_the_replicates_scatter_as_much(sets):
    # The same shift of the median onset (3x at UTC 0.419) ...
    scattered = evaluate_study(plan("rate", [("x0.3", 0.3, [sets["ok1"], sets["late"], sets["ok2"]]),
                                             ("x0.1", 0.1, [sets["late"], sets["late"], sets["ok3"]])]), CLAIMS)
    tight = evaluate_study(plan("rate", [("x0.3", 0.3, [sets["ok1"], sets["ok2"], sets["ok3"]]),
                                         ("x0.1", 0.1, [sets["late"], sets["late"], sets["late"]])]), CLAIMS)
    (s,) = rows_for(convergence_rows(scattered), "UTC", 0.419, "RF < 1 onset")
    (t,) = rows_for(convergence_rows(tight), "UTC", 0.419, "RF < 1 onset")
    assert s["difference"] == pytest.approx(t["difference"]) and s["difference"] > 0.25 * s["at_slowest"]
    # ... is within the sets' scatter in one study and beyond the floor in the other.
    assert s["converged"] and s["basis"] == "the replicates' scatter"
    assert not t["converged"] and t["scatter"] == 0.0 and "floor" in t["basis"]


def test_converged_only_for_some_porosities(sets):
    result = evaluate_study(plan("rate", [("x0.3", 0.3, [sets["ok1"], sets["ok2"]]),
                                          ("x0.1", 0.1, [sets["late"], sets["late"]])]), CLAIMS)
    bad = {(r["path"], r["porosity"]) for r in convergence_rows(result) if not r["converged"]}
    assert bad == {("UTC", 0.419)}


def test_the_converged_rate_column(sets):
    agree = evaluate_study(plan("rate", [("x1", 1.0, [sets["c4a"]]), ("x0.3", 0.3, [sets["ok1"], sets["ok2"]]),
                                         ("x0.1", 0.1, [sets["ok2"], sets["ok3"]])]), CLAIMS)
    cells = {claim: (holds, note) for claim, holds, _, note in converged_cells(agree)}
    assert len(cells) == 10
    # C4 fails at the paper's rate but holds at both slow ones: it holds at the converged rate.
    assert cells[C4][0] is True and "x0.1" in cells[C4][1]
    rows = converged_matrix_rows(agree)
    assert len(rows) == 10 and {r["condition"] for r in rows} == {CONVERGED}
    # C4 holds at x0.3 and fails at x0.1: not converged, whatever the slowest says.
    moving = evaluate_study(plan("rate", [("x0.3", 0.3, [sets["ok1"], sets["ok2"]]),
                                          ("x0.1", 0.1, [sets["c4a"], sets["c4a"]])]), CLAIMS)
    cells = {claim: (holds, note) for claim, holds, _, note in converged_cells(moving)}
    assert cells[C4][0] is None and cells[C4][1].startswith("not converged")
    row = next(r for r in converged_matrix_rows(moving) if r["claim"] == C4)
    assert row["holds"] == "" and row["summary"].startswith("not converged")


def test_the_time_steps_against_the_first_listed(sets):
    result = evaluate_study(plan("timestep", [("rayleigh0.2", {"rayleigh_fraction": 0.2}, [sets["ok1"]]),
                                              ("stiffness0.5", {"method": "stiffness"}, [sets["ok2"]]),
                                              ("stiffness0.25", {"method": "stiffness"}, [sets["late"]])]),
                            CLAIMS)
    rows = against_first_rows(result)
    assert {r["other"] for r in rows} == {"stiffness0.5", "stiffness0.25"}
    assert {r["reference"] for r in rows} == {"rayleigh0.2"}
    assert all(r["agree"] for r in rows if r["other"] == "stiffness0.5")
    bad = {(r["path"], r["porosity"], r["quantity"]) for r in rows if r["other"] == "stiffness0.25" and not r["agree"]}
    assert ("UTC", 0.419, "RF < 1 onset") in bad and all((p, n) == ("UTC", 0.419) for p, n, _ in bad)
    assert all("one set" in r["basis"] for r in rows if r["quantity"] not in ("class",) and not r["agree"])


# ---- slow rates run only to a small strain (a condition's eps_dev_end)


@pytest.fixture(scope="module")
def prefixes(tmp_path_factory):
    """The paper-like sets stopped at eps_dev 0.02 and 0.003, and the late-onset set stopped at 0.003."""
    out = {}
    for name, end, modify in (("ok1_to0.02", 0.02, None), ("ok2_to0.02", 0.02, None),
                              ("ok1_to0.003", 0.003, None), ("late_to0.003", 0.003, test_studies.later_onset_utc_0419)):
        out[name] = S.paper_like_set(str(tmp_path_factory.mktemp(name)), modify, eps=S.eps_grid(end=end, fine_end=end))
    return out


def stopped_plan(conditions):
    """plan() with each condition's eps_dev_end (None: the whole run)."""
    p = plan("rate", [(key, value, file_sets) for key, value, file_sets, _ in conditions])
    for c, (_, _, _, end) in zip(p["conditions"], conditions):
        c["eps_dev_end"] = end
    return p


def test_a_run_stopped_early_decides_its_onset_and_what_it_has_passed_never_the_class(sets, prefixes):
    result = evaluate_study(stopped_plan([
        ("x1", 1.0, [sets["ok1"], sets["ok2"]], None), ("x0.1", 0.1, [sets["ok2"], sets["ok3"]], None),
        ("x0.01", 0.01, [prefixes["ok1_to0.02"], prefixes["ok2_to0.02"]], 0.02)]), CLAIMS)
    rows = {(r["path"], r["porosity"], r["quantity"]): r for r in convergence_rows(result)}
    # Onsets before 0.02: judged between the stopped rate and the next one (the same curves: converged).
    r = rows[("UTC", 0.425, "RF < 1 onset")]
    assert (r["slowest"], r["next_slowest"], r["converged"]) == ("x0.01", "x0.1", True)
    assert r["at_slowest"] == pytest.approx(S.rf_onset("UTC", 0.425), rel=0.05)
    # UTC 0.408's onset (0.030) lies after the stop: "0.02 or later" neither agrees nor differs.
    r = rows[("UTC", 0.408, "RF < 1 onset")]
    assert r["slowest"] == "x0.01" and r["converged"] is None and "undecided" in r["basis"]
    # The class and a peak after 0.8 of the stop (0.405's): read from the two slowest whole runs.
    for key in (("UTC", 0.405, "class"), ("UTC", 0.405, "peak q (kPa)")):
        assert (rows[key]["slowest"], rows[key]["next_slowest"], rows[key]["converged"]) == ("x0.1", "x1", True)
    # A peak well before the stop (0.425's) is decided by the stopped runs.
    assert rows[("UTC", 0.425, "peak q (kPa)")]["slowest"] == "x0.01"
    assert rows[("UTC", 0.425, f"sliding fraction at eps_dev {SMALL_STRAIN:g}")]["converged"] is True
    stopped = [r for r in result.runs if r.condition == "x0.01"]
    assert {r.cls for r in stopped} == {BEYOND}
    # Only the onset-order claim is checked on runs stopped early; C4 at the converged
    # rate comes from the whole runs.
    tested = {c.claim for c in result.cells if c.condition == "x0.01" and c.holds is not None}
    assert tested == {"C5-onset-order"}
    cells = {claim: (holds, note) for claim, holds, _, note in converged_cells(result)}
    assert cells["C5-onset-order"][0] is True and "x0.01" in cells["C5-onset-order"][1]
    assert cells[C4][0] is True and "x0.1" in cells[C4][1] and "x0.01" not in cells[C4][1]


def test_an_onset_after_the_stop_differs_when_even_the_stop_is_later_than_allowed(sets, prefixes):
    # UTC 0.419's onset at 0.0042 in the slowest runs, stopped at 0.003: "0.003 or later"
    # against 0.0014 at the next rate is later by more than 25 %.
    result = evaluate_study(stopped_plan([
        ("x0.1", 0.1, [sets["ok1"], sets["ok2"]], None),
        ("x0.01", 0.01, [prefixes["late_to0.003"]], 0.003)]), CLAIMS)
    (r,) = rows_for(convergence_rows(result), "UTC", 0.419, "RF < 1 onset")
    assert r["converged"] is False and r["at_slowest"] == pytest.approx(0.003, rel=0.01)
    assert "counted at that end" in r["basis"]
    # The same stop on unaltered curves (onset 0.0014 < 0.003): converged.
    same = evaluate_study(stopped_plan([
        ("x0.1", 0.1, [sets["ok1"], sets["ok2"]], None),
        ("x0.01", 0.01, [prefixes["ok1_to0.003"]], 0.003)]), CLAIMS)
    (r,) = rows_for(convergence_rows(same), "UTC", 0.419, "RF < 1 onset")
    assert r["converged"] is True


def test_onsets_closer_than_the_output_spacing_agree():
    import dataclasses
    import math

    from quicksand_analysis.studies.agreement import FLOORS, compare

    @dataclasses.dataclass
    class Run:
        onset: float
        horizon: float = math.inf

        def decided(self, key):
            return True

    # RF < 1 from the first outputs in both (4.5e-7 against 1.3e-7: 3.5 times
    # apart, both inside the first 1e-5 of strain): the same answer.
    agree, *_, allowed = compare([Run(4.5e-7)], [Run(1.3e-7)], "onset", True, 0.25, FLOORS["onset_resolution"])
    assert agree and allowed == FLOORS["onset_resolution"]
    # Beyond it the relative floor decides again.
    agree, *_ = compare([Run(4.5e-5)], [Run(1.3e-5)], "onset", True, 0.25, FLOORS["onset_resolution"])
    assert not agree
