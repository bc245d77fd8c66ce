"""Cycles to liquefaction (analysis/quicksand_analysis/loading_tests/cyclic_analysis.py) on synthetic
cyclic series with known answers, and the drained numbers on a synthetic
drained run.

The synthetic cyclic test: a triangular axial-strain history reversed at
+-q_cyc, q = G e_a with a stiffness G that softens each half cycle (so the
strain amplitude grows by a known factor), p' falling linearly in the
half cycles, RF falling linearly; each criterion's N_L follows in closed
form from those.
"""

import json
import math
import os
import subprocess

import h5py
import numpy as np
import pytest

from quicksand_analysis.loading_tests.cyclic_analysis import (analyze_cyclic, cycle_coordinate, double_amplitude, first_crossing,
                                       rf_order, summary_rows)
from quicksand_analysis.loading_tests.drained_analysis import analyze_drained
from quicksand_analysis.runs.io import read_run
from synthetic_runs import write_run

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
P0 = 100e3


def synthetic_cyclic(csr=0.1, halves=12, rows_per_quarter=50, growth=1.3, e0=2e-4, p_drop=0.08,
                     rf0=1.3, rf_drop=0.03):
    """Rows of a cyclic test: (e_a, q, p, RF, reversals), reversal rows included.

    Half cycle k (k = 0 the first loading, a quarter cycle) ends at the tip
    e_k = +-e0 growth^k; q is linear in e_a within it, from the last tip's
    -+q_cyc to +-q_cyc. p' falls by p_drop p0 per half cycle, RF by rf_drop.
    """
    q_cyc = 2 * csr * P0
    e, q, p, rf, rev = [], [], [], [], []
    tip_e, tip_q = 0.0, 0.0
    for k in range(halves):
        sign = 1.0 if k % 2 == 0 else -1.0
        target_e, target_q = sign * e0 * growth ** k, sign * q_cyc
        rows = rows_per_quarter if k == 0 else 2 * rows_per_quarter
        for j in range(1, rows + 1):
            t = j / rows
            e.append(tip_e + t * (target_e - tip_e))
            q.append(tip_q + t * (target_q - tip_q))
            h = k + t  # half cycles done
            p.append(P0 * (1 - p_drop * h))
            rf.append(rf0 - rf_drop * h)
            rev.append(k + 1 if j == rows else k)  # the tip row carries the new reversal
        tip_e, tip_q = target_e, target_q
    return {k: np.array(v) for k, v in (("e", [0.0] + e), ("q", [0.0] + q), ("p", [P0] + p),
                                        ("RF", [rf0] + rf), ("reversals", [0] + rev))}


def write_cyclic(file, rows, csr=0.1, double_amplitude=0.05, p_ratio=0.05, porosity=0.425, replicate=1):
    """A run file of the engine's layout: the series of write_run with the
    axial strain and the signed q put into strain and stress."""
    n = rows["e"].size
    config = {"control": {"type": "cyclic_undrained", "csr": csr, "path": "triaxial",
                          "liquefaction": {"double_amplitude": double_amplitude, "p_ratio": p_ratio}},
              "meta": {"path": "CTX", "porosity": porosity, "sample": f"n{porosity}", "replicate": replicate}}
    q_abs = np.abs(rows["q"])
    write_run(file, np.abs(rows["e"]), q_abs, rows["p"], rows["RF"], config=config, porosity=porosity)
    with h5py.File(file, "r+") as h5:
        s = h5["series"]
        strain = np.zeros((n, 3))
        strain[:, 0], strain[:, 1], strain[:, 2] = rows["e"], -rows["e"] / 2, -rows["e"] / 2
        s["strain"][...] = strain
        stress = np.zeros((n, 3, 3))
        stress[:, 0, 0] = rows["p"] + 2 * rows["q"] / 3
        stress[:, 1, 1] = stress[:, 2, 2] = rows["p"] - rows["q"] / 3
        s["stress"][...] = stress
        s.create_dataset("reversals", data=rows["reversals"].astype(float))
        s.create_dataset("cycle", data=(rows["reversals"] // 2).astype(float))
    return file


def test_cycle_coordinate_of_the_triangular_command():
    q_cyc = 10.0
    # First loading (quarter), first reversal at +q_cyc, through zero, at -q_cyc, back through zero.
    q = np.array([0.0, 5.0, 10.0, 0.0, -10.0, 0.0, 10.0])
    rev = np.array([0, 0, 1, 1, 2, 2, 3])
    assert np.allclose(cycle_coordinate(q, rev, q_cyc), [0, 0.125, 0.25, 0.5, 0.75, 1.0, 1.25])
    # A first loading that never reaches q_cyc (flow) stays below a quarter cycle.
    flow = cycle_coordinate(np.array([0.0, 6.0, 8.0, 3.0, 1.0]), np.zeros(5, int), q_cyc)
    assert flow.max() == pytest.approx(0.2) and (np.diff(flow) >= 0).all()


def test_double_amplitude_spans_this_and_the_previous_half_cycle():
    e = np.array([0.0, 1.0, 2.0, 0.0, -3.0, -1.0])
    rev = np.array([0, 0, 1, 1, 2, 2])
    assert list(double_amplitude(e, rev)) == [0.0, 1.0, 2.0, 2.0, 5.0, 5.0]


def test_first_crossing_interpolates_and_reports_never():
    n = np.array([0.0, 1.0, 2.0])
    assert first_crossing(n, [10.0, 6.0, 2.0], 4.0, below=True) == pytest.approx(1.5)
    assert math.isnan(first_crossing(n, [10.0, 6.0, 5.0], 4.0, below=True))
    assert first_crossing(n, [0.0, 1.0, 3.0], 2.0, below=False) == pytest.approx(1.5)


@pytest.mark.parametrize("rf_drop, order", [(0.03, "before"), (0.0, "after")])  # (never: not before)
def test_n_l_by_each_criterion_on_a_synthetic_test(tmp_path, rf_drop, order):
    growth, e0, p_drop, rf0, da = 1.3, 2e-4, 0.08, 1.3, 0.01
    rows = synthetic_cyclic(growth=growth, e0=e0, p_drop=p_drop, rf0=rf0, rf_drop=rf_drop, halves=20)
    r = analyze_cyclic(read_run(write_cyclic(tmp_path / "c.h5", rows, double_amplitude=da, p_ratio=0.05)))
    # Strain: in half cycle k the axial strain runs from the last tip a = e0 g^(k-1)
    # towards the next, c = e0 g^k, the other way; the tip before, b = e0 g^(k-2)
    # (0 for k = 1: the first loading starts at 0). After a travel d the range
    # over both half cycles is a + max(b, d - a), and N = 0.25 + 0.5 (k - 1) +
    # 0.5 d / (a + c).
    for k in range(1, 20):
        a, c, b = e0 * growth ** (k - 1), e0 * growth ** k, (e0 * growth ** (k - 2) if k >= 2 else 0.0)
        if a + c >= da:
            assert a + b < da
            expected_strain = 0.25 + 0.5 * (k - 1) + 0.5 * da / (a + c)
            break
    assert r.n_l_strain == pytest.approx(expected_strain, abs=0.01)
    # p': p0 (1 - p_drop h) < 0.05 p0 past h = 0.95 / p_drop half cycles done;
    # N = h / 4 in the first loading, 0.25 + 0.5 (h - 1) after it.
    h = 0.95 / p_drop
    expected_p = 0.25 + 0.5 * (h - 1) if h >= 1 else h / 4
    assert r.n_l_p == pytest.approx(expected_p, abs=0.01)
    if rf_drop:
        h_rf = (rf0 - 1.0) / rf_drop
        assert r.n_l_rf == pytest.approx(0.25 + 0.5 * (h_rf - 1), abs=0.02)
    else:
        assert math.isnan(r.n_l_rf)
    assert r.rf_order == order
    assert not r.first_loading_flow
    assert r.q_cyc == pytest.approx(2 * 0.1 * P0)
    assert r.reversals == 20


def test_flow_in_the_first_loading_and_a_censored_run(tmp_path):
    # Flow: q peaks below q_cyc and p' collapses before any reversal.
    e = np.linspace(0.0, 0.06, 200)
    q = 15e3 * np.exp(-((e - 0.002) / 0.002) ** 2) + 1e2
    p = P0 * np.maximum(0.01, 1 - e / 0.01)
    rows = {"e": e, "q": q, "p": p, "RF": 1.2 - 5 * e, "reversals": np.zeros(200)}
    r = analyze_cyclic(read_run(write_cyclic(tmp_path / "flow.h5", rows, csr=0.1)))
    assert r.first_loading_flow and r.reversals == 0 and r.n_l_p < 0.25
    # A run that meets no criterion: NaN N_L, followed to its last N.
    rows = synthetic_cyclic(growth=1.0, p_drop=0.01, rf_drop=0.0, halves=8)
    r2 = analyze_cyclic(read_run(write_cyclic(tmp_path / "none.h5", rows, replicate=2)))
    assert math.isnan(r2.n_l_strain) and math.isnan(r2.n_l_p)
    assert r2.n_end == pytest.approx(0.25 + 0.5 * 7)
    # The summary keeps the censored run out of the medians and counts it.
    r3 = analyze_cyclic(read_run(write_cyclic(tmp_path / "none3.h5", synthetic_cyclic(p_drop=0.2, halves=8),
                                              replicate=3)))
    row = [s for s in summary_rows([r2, r3]) if s["csr"] == 0.1][0]
    assert row["replicates"] == 2 and row["n_l_p_met"] == 1 and row["n_l_p_median"] == pytest.approx(r3.n_l_p)


def test_rf_order():
    assert rf_order(1.0, 3.0, math.nan) == "before"
    assert rf_order(2.9, 3.0, 5.0) == "with"
    assert rf_order(4.0, 3.0, 3.5) == "after"
    assert rf_order(math.nan, 3.0, math.nan) == "after"
    assert rf_order(math.nan, math.nan, math.nan) == ""


def test_drained_numbers_on_a_synthetic_run(tmp_path):
    # Lateral stress 100 kPa; s1 rises as a hyperbola to a friction angle of 30 deg;
    # eps_v contracts then dilates with a known end slope.
    e = np.linspace(0.0, 0.2, 401)
    sin_phi = 0.5 * e / (e + 0.01)
    s3 = np.full_like(e, P0)
    s1 = s3 * (1 + sin_phi) / (1 - sin_phi)
    q, p = s1 - s3, (s1 + 2 * s3) / 3
    eps_v = 0.01 * np.sin(np.pi * e / 0.05) * (e < 0.05) - 0.3 * np.maximum(0.0, e - 0.05)
    config = {"control": {"type": "drained", "lateral_stress": P0, "axial_rate": 1e-4, "axial_strain": 0.2},
              "meta": {"path": "DTC", "porosity": 0.405, "sample": "n0.405"}}
    file = write_run(tmp_path / "d.h5", e, q, p, np.full_like(e, 1.2), config=config, porosity=0.405)
    with h5py.File(file, "r+") as h5:
        strain = np.zeros((e.size, 3))
        strain[:, 0] = e
        h5["series/strain"][...] = strain
        h5["series/eps_vol"][...] = eps_v
    r = analyze_drained(read_run(file))
    assert r.peak_q == pytest.approx(q.max())
    assert r.peak_axial_strain == pytest.approx(0.2)
    phi_end = math.degrees(math.asin(0.5 * 0.2 / 0.21))
    assert r.end_friction_deg == pytest.approx(phi_end, abs=0.3)
    assert r.end_dilatancy == pytest.approx(0.3, rel=1e-6)
    assert r.max_contraction == pytest.approx(0.01, rel=1e-3)
    assert r.end_eps_v == pytest.approx(-0.3 * 0.15)


def test_cyclic_and_drained_commands_write_their_outputs(tmp_path):
    runs = [write_cyclic(tmp_path / f"CTX_n0.425_csr{c}.h5", synthetic_cyclic(csr=c, p_drop=0.1 + c), csr=c)
            for c in (0.05, 0.1)]
    runs += [write_cyclic(tmp_path / f"CTX_n0.405_csr{c}.h5", synthetic_cyclic(csr=c, p_drop=0.02 + c / 2),
                          csr=c, porosity=0.405) for c in (0.05, 0.1)]
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps({"study": "cyclic", "settings": {"liquefaction": {"double_amplitude": 0.05}},
                                "runs": [str(f) for f in runs]}))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.path.join(ROOT, "analysis")}
    subprocess.run(["/usr/bin/python3", "-m", "quicksand_analysis", "cyclic", str(plan), "--outdir", str(out)],
                   check=True, env=env, capture_output=True)
    for name in ("runs.csv", "summary.csv", "result.json", "report.md", "report.html",
                 "figures/cyclic_csr_nl.png", "figures/cyclic_butterfly.png", "figures/cyclic_rf.png"):
        assert (out / name).exists(), name
    report = (out / "report.md").read_text()
    # N_L falls with CSR (p' drops faster at the larger CSR) and with porosity.
    assert "n = 0.425: yes" in report and "CSR 0.05: yes" in report
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"study": "drained", "runs": []}))
    proc = subprocess.run(["/usr/bin/python3", "-m", "quicksand_analysis", "cyclic", str(bad), "--outdir",
                           str(tmp_path / "o2")], env=env, capture_output=True, text=True)
    assert proc.returncode == 2 and "not a cyclic plan" in proc.stderr and proc.stderr.count("\n") == 1
