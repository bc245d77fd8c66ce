"""The studies and the cyclic and drained tests in the workflow: each target's
dry run has the jobs its config asks for (counted here from the config, by
hand), the studies reuse the base experiment's samples and runs (one file per
job), and the JSON the workflow writes for a cyclic and a drained run is one
the engine runs."""

from __future__ import annotations

import json
import subprocess
import sys

import h5py
import pytest

from engine_samples import DEM, prepare_sample
from test_workflow import ROOT, _copy_workflow, default_config, dry_counts, snakemake

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import study_plan as sp  # noqa: E402  (workflow/scripts/study_plan.py)

BASE = 6  # porosities
SWEEP = 3  # the rate and preparation studies' extra porosities
PATHS = 2


@pytest.fixture(scope="module")
def wf(tmp_path_factory):
    """A pristine copy of the workflow, for dry runs."""
    return _copy_workflow(tmp_path_factory.mktemp("wf"))


@pytest.mark.parametrize("target, shear, prepare", [
    # factors 6 (three of them stopped early) x replicate sets 3 x (6 + 3) porosities x 2 paths;
    # samples (6 + 3) x 3
    ("study_rate", 6 * 3 * (BASE + SWEEP) * PATHS, (BASE + SWEEP) * 3),
    # 3 sets x 6 x 2; samples 6 x 3
    ("study_replicates", 3 * BASE * PATHS, BASE * 3),
    # 2 laws on the base samples
    ("study_tangential", 2 * BASE * PATHS, BASE),
    # 2 protocols x (6 + 3) porosities
    ("study_preparation", 2 * (BASE + SWEEP) * PATHS, 2 * (BASE + SWEEP)),
    # 3 time steps x 3 replicate sets on the base samples
    ("study_timestep", 3 * 3 * BASE * PATHS, 3 * BASE),
    # 6 CSRs x 3 replicates x 2 porosities; their samples
    ("cyclic", 6 * 3 * 2, 2 * 3),
    # 3 replicates x 2 porosities, and the base UTC and UPS runs of those two
    ("drained", 3 * 2 + 2 * PATHS, 2 * 3),
    # the base runs and 2 values x 12 runs; the base samples and the softer ones' 6
    # (the shear friction runs on the base samples)
    ("study_sweep", 3 * BASE * PATHS, 2 * BASE),
])
def test_each_target_has_the_jobs_of_its_config(wf, target, shear, prepare):
    counts = dry_counts(wf, "--", target)
    assert counts["shear"] == shear
    assert counts["prepare"] == prepare


def test_studies_share_the_base_experiments_jobs(wf):
    # Rate: 324; the replicate study's sets 2 and 3 are the rate study's factor-1
    # sets; tangential adds the other law's 12; preparation the converged 18;
    # the time steps other than the runs' 2 x 36; the cyclic tests 36; the
    # drained 6 (their undrained runs are base runs); the sweep's two values 2 x 12,
    # the softer one on samples of its own (the engine's material enters the preparation).
    together = dry_counts(wf, "--", "all", "studies")
    assert together["shear"] == 324 + 12 + 18 + 72 + 36 + 6 + 24
    assert together["prepare"] == (BASE + SWEEP) * 3 + (BASE + SWEEP) + BASE
    out = snakemake(wf, "-n", "study_rate").stdout
    assert "results/runs/UTC_n0.425.h5" in out and "UTC_n0.425_x1" not in out
    assert "results/runs/UTC_n0.4165_r3_x0.1.h5" in out
    assert "results/runs/UTC_n0.4165_r3_x0.001_to0.004.h5" in out


def test_no_studies_in_the_config_leaves_their_targets_empty(wf, tmp_path):
    extra = tmp_path / "none.yaml"
    extra.write_text("cyclic: {porosities: []}\ndrained: {porosities: []}\n")
    counts = dry_counts(wf, "--configfile", str(extra), "--", "all")
    assert counts["shear"] == BASE * PATHS
    assert "loading_plan" not in counts


def test_reserved_loading_names_are_not_strain_paths(wf, tmp_path):
    extra = tmp_path / "ctx.yaml"
    extra.write_text("strain_paths: {CTX: [1.0e-4, -5.0e-5, -5.0e-5]}\n")
    proc = snakemake(wf, "-n", "--configfile", str(extra), check=False)
    assert proc.returncode != 0
    assert "strain_paths.CTX: 'CTX' names the cyclic tests' runs" in proc.stdout + proc.stderr


def test_cyclic_and_drained_run_jsons():
    config = default_config()
    cyc = sp.loading_runs(config, "cyclic")
    assert [r.name for r in cyc][:2] == ["CTX_n0.425_csr0.04", "CTX_n0.425_csr0.06"]
    assert "CTX_n0.405_r3_csr0.3" in {r.name for r in cyc}
    doc = sp.run_json(config, cyc[0])
    assert doc["control"] == {"type": "cyclic_undrained", "csr": 0.04, "rate": 1e-5, "path": "triaxial",
                              "max_cycles": 30, "liquefaction": {"double_amplitude": 0.05, "p_ratio": 0.05,
                                                                 "end": "all"}}
    assert doc["stop"] == {} and doc["output"] == {"every_steps": 50} and "snapshots" not in doc
    assert doc["meta"]["csr"] == 0.04 and doc["meta"]["path"] == "CTX" and doc["meta"]["replicate"] == 1
    dr = sp.loading_runs(config, "drained")
    assert [r.name for r in dr][:2] == ["DTC_n0.425", "DTC_n0.425_r2"]
    d = sp.run_json(config, dr[0])
    assert d["control"] == {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4, "axial_strain": 0.2}
    config["drained"]["lateral_stress"] = 2e5
    assert sp.loading_runs(config, "drained")[0].name == "DTC_n0.425_p200kPa"


@pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")
def test_the_engine_runs_the_workflows_cyclic_and_drained_jsons(tmp_path):
    sample = prepare_sample(tmp_path, [0.28e-3, 0.29e-3, 0.30e-3], [80, 160, 80], seed=3)
    config = default_config()
    config["cyclic"].update({"csr": [0.02], "max_cycles": 2, "rate": 1e-4, "every_steps": 5})
    config["drained"]["axial_strain"] = 0.002
    config["shear"]["measure"] = ["fabric"]
    for run in (sp.loading_runs(config, "cyclic")[0], sp.loading_runs(config, "drained")[0]):
        cfg = tmp_path / f"{run.name}.json"
        cfg.write_text(json.dumps(sp.run_json(config, run)))
        out = tmp_path / f"{run.name}.h5"
        subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                       check=True, capture_output=True, timeout=300)
        with h5py.File(out, "r") as f:
            assert 0.0 <= f["series/fabric_anisotropy"][-1] < 7.5
            assert f["series/fabric_11"][0] + f["series/fabric_22"][0] + f["series/fabric_33"][0] == \
                pytest.approx(1.0)
            if run.path == "CTX":
                assert f["series/reversals"][-1] == 4 and f["series/cycle"][-1] == 2
            else:
                assert f["series/strain"][-1, 0] == pytest.approx(0.002, rel=0.01)


def test_a_named_loading_is_a_strain_path(wf, tmp_path):
    # A drained path beside UTC and UPS: its runs, with the rate study's factors on its axial rate.
    extra = tmp_path / "dtc.yaml"
    extra.write_text("strain_paths: {DRN: {type: drained, lateral_stress: 1.0e+5, axial_rate: 2.0e-4}}\n")
    counts = dry_counts(wf, "--configfile", str(extra), "--", "all")
    assert counts["shear"] == BASE * (PATHS + 1)
    config = default_config()
    config["strain_paths"]["DRN"] = {"type": "drained", "lateral_stress": 1e5, "axial_rate": 2e-4}
    doc = sp.run_json(config, sp.RunSpec("DRN", sp.SampleSpec(0.425), rate_factor=0.5))
    assert doc["control"] == {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4}
    assert doc["stop"] == {"eps_dev": config["eps_dev_end"]}
    utc = sp.run_json(config, sp.RunSpec("UTC", sp.SampleSpec(0.425), rate_factor=0.5))
    assert utc["control"]["rates"] == [5e-5, -2.5e-5, -2.5e-5]
    bad = tmp_path / "bad.yaml"
    bad.write_text("strain_paths: {DRN: {lateral_stress: 1.0e+5}}\n")
    proc = snakemake(wf, "-n", "--configfile", str(bad), check=False)
    assert proc.returncode != 0 and "strain_paths.DRN" in proc.stdout + proc.stderr


def test_the_replicate_study_pools_its_sets():
    conds = sp.conditions(default_config(), "replicates")
    assert [c.key for c in conds] == ["r1", "r2", "r3", "all"]
    pooled = conds[-1]
    assert sorted(pooled.sets) == [1, 2, 3]
    assert pooled.sets[2] == conds[1].sets[2]  # the same runs, not new ones


def test_a_slow_rate_stopped_early_is_its_own_run_with_its_own_stop():
    config = default_config()
    config["studies"]["rate"]["factors"] = [1, 0.1, {"factor": 0.01, "eps_dev_end": 0.02},
                                            {"factor": 0.003, "eps_dev_end": config["eps_dev_end"]}]
    conds = sp.conditions(config, "rate")
    assert [(c.key, c.eps_dev_end) for c in conds] == [("x1", None), ("x0.1", None), ("x0.01", 0.02),
                                                       ("x0.003", None)]  # (an end at eps_dev_end is the whole run)
    run = conds[2].sets[2][0]
    assert run.name == f"{run.path}_n{config['porosities'][0]:.3f}_r2_x0.01_to0.02"
    doc = sp.run_json(config, run)
    whole = sp.run_json(config, sp.RunSpec(run.path, run.sample, 0.01))
    assert doc["stop"] == {"eps_dev": 0.02} and whole["stop"] == {"eps_dev": config["eps_dev_end"]}
    assert {k: v for k, v in doc.items() if k != "stop"} == {k: v for k, v in whole.items() if k != "stop"}
    plan = sp.plan_json(config, "rate", "runs")
    assert [c["eps_dev_end"] for c in plan["conditions"]] == [None, None, 0.02, None]
    assert "to eps_dev=0.02" in sp.describe_run(config, run)


def test_a_stopped_factor_must_say_where(wf, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("studies: {rate: {factors: [1, {factor: 0.01}]}}\n")
    proc = snakemake(wf, "-n", "--configfile", str(bad), check=False)
    assert proc.returncode != 0 and "factors" in proc.stdout + proc.stderr


def test_the_sweep_study_changes_one_key_at_a_time():
    config = default_config()
    config["studies"]["sweep"] = {"keys": [{"key": "material.youngs_modulus", "values": [7e9, 7e10]},
                                           {"key": "mean_stress", "values": [2e5]},
                                           {"key": "shear.measure", "values": [["fabric", "coordination"]]}]}
    conds = sp.conditions(config, "sweep")
    # The base first; a value equal to the config's (7e10) is the base, not a condition.
    assert [c.key for c in conds][:3] == ["base", "youngs-modulus7e9", "mean-stress2e5"]
    assert len(conds) == 4 and conds[0].value is None
    base_run, soft_run = conds[0].sets[1][0], conds[1].sets[1][0]
    assert base_run.name == "UTC_n0.425" and soft_run.name == "UTC_n0.425_youngs-modulus7e9"
    assert soft_run.sample.name == "n0.425_youngs-modulus7e9"
    # The value reaches the engine's JSONs, of the sample and of the run; nothing else changes.
    prep, base_prep = sp.prepare_json(config, soft_run.sample), sp.prepare_json(config, base_run.sample)
    assert prep["material"]["youngs_modulus"] == 7e9 and base_prep["material"]["youngs_modulus"] == 7e10
    assert {k: v for k, v in prep.items() if k != "material"} == \
        {k: v for k, v in base_prep.items() if k != "material"}
    assert sp.run_json(config, soft_run)["material"]["youngs_modulus"] == 7e9
    # A key outside the engine block: a path into the config.
    stress_run = conds[2].sets[1][0]
    assert sp.prepare_json(config, stress_run.sample)["mean_stress"] == 2e5
    # A key only the shear runs read: the base samples, a run of its own.
    measured = conds[3].sets[1][0]
    assert measured.sample == base_run.sample and measured.name.startswith("UTC_n0.425_measure")
    assert sp.run_json(config, measured)["measure"] == ["fabric", "coordination"]
    # The study's config is left as it was.
    assert config["engine"]["material"]["youngs_modulus"] == 7e10
    # An object value, named: the whole prepare object, samples of its own under that name.
    config["studies"]["sweep"] = {"keys": [{"key": "prepare", "values": [{"max_steps": 10}],
                                            "names": ["long-stages"]}]}
    (slow,) = sp.conditions(config, "sweep")[1].sets[1][:1]
    assert slow.sample.name == "n0.425_long-stages" and slow.name == "UTC_n0.425_long-stages"
    assert sp.prepare_json(config, slow.sample)["prepare"] == {"max_steps": 10}


def test_older_configs_extra_porosities_at_studies_sweep():
    config = default_config()
    config["studies"]["sweep"] = [0.4165]
    config["studies"].pop("extra_porosities", None)
    assert 0.4165 in sp.study_porosities(config, "rate") and sp.conditions(config, "sweep") == []


def test_a_swept_value_whose_samples_cannot_be_prepared_is_refused_by_the_dry_run(wf, tmp_path):
    # Compaction friction up to the material's: 0.425 is out of reach at 0.3.
    bad = tmp_path / "bad.yaml"
    bad.write_text("studies: {sweep: {keys: [{key: material.friction, values: [0.3]}]}}\n")
    proc = snakemake(wf, "-n", "--configfile", str(bad), check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "studies.sweep: with material.friction = 0.3" in out and "0.425" in out
    # The shear friction alone runs on the base samples: nothing to refuse.
    good = tmp_path / "good.yaml"
    good.write_text("studies: {sweep: {keys: [{key: shear.material.friction, values: [0.3]}]}}\n")
    assert snakemake(wf, "-n", "--configfile", str(good), check=False).returncode == 0
