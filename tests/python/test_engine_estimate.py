"""`dem estimate` against what the engine then does: the steps each job
really takes. A constant-rate run's eps_dev grows linearly in time, so at a
fixed time step the estimate is the run's steps to the step; where the run
adapts (the stiffness step, a servo, a preparation) it is told within the
scatter the workflow plans with."""
import json
import subprocess

import h5py
import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

UTC = {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]}


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("estimate"), [0.27e-3, 0.29e-3, 0.31e-3], [100, 200, 100],
                          seed=3)


def estimate(*args, stdin=None):
    proc = subprocess.run([str(DEM), "estimate", *map(str, args)], input=stdin, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


def steps_run(tmp_path, sample, doc):
    """(the estimate, the steps the run took)."""
    cfg, out = tmp_path / "run.json", tmp_path / "run.h5"
    cfg.write_text(json.dumps({"output": {"every_steps": 50}, **doc}))
    told = estimate("run", cfg, "--sample", sample)
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                   check=True, capture_output=True)
    with h5py.File(out, "r") as f:
        return told, int(f["series/step"][-1])


@pytest.mark.parametrize("doc, within", [
    ({"control": UTC, "stop": {"eps_dev": 0.004}}, 1),                             # to the step
    ({"control": UTC, "stop": {"eps_dev": 0.004}, "timestep": {"dt": 0.05}}, 1),
    ({"control": UTC, "stop": {"eps_dev": 0.5, "steps": 700}}, 0),                 # the first stop
    ({"control": UTC, "stop": {"time": 1.0e-4}, "timestep": {"dt": 1e-7}}, 1),
    ({"control": {"type": "mixed", "rates": [1e-4, None, -1e-4], "target": [None, 1e5, None]},
      "stop": {"eps_dev": 0.003}}, 1),                                             # (still axis 2: exact here)
])
def test_a_constant_rate_run_takes_the_steps_it_is_told(tmp_path, sample, doc, within):
    told, took = steps_run(tmp_path, sample, doc)
    assert abs(told["steps"] - took) <= within, (told, took)


@pytest.mark.parametrize("doc, rel", [
    # the stiffness step averages about 0.85 safety T_R in these packings
    ({"control": UTC, "stop": {"eps_dev": 0.004}, "timestep": {"method": "stiffness"}}, 0.25),
    # a drained test ends at its axial strain by itself; eps_dev ~ the axial strain
    ({"control": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4, "axial_strain": 0.003},
      "stop": {}}, 0.05),
    ({"control": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4}, "stop": {"eps_dev": 0.003}}, 0.3),
    # ... and at the first of its own end and its stop
    ({"control": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4, "axial_strain": 0.003},
      "stop": {"eps_dev": 0.02}}, 0.05),
    ({"control": UTC, "stop": {"time": 12.0}, "timestep": {"method": "stiffness"}}, 0.25),
])
def test_an_adapting_run_takes_about_the_steps_it_is_told(tmp_path, sample, doc, rel):
    told, took = steps_run(tmp_path, sample, doc)
    assert told["steps"] == pytest.approx(took, rel=rel), (told, took)


def test_a_preparation_takes_about_the_steps_it_is_told(sample):
    told = estimate("prepare", sample.parent / "s_prep.json")
    with h5py.File(sample, "r") as f:
        took = int(f["calibration/steps"][()].sum())
    assert told["steps"] == pytest.approx(took, rel=0.35), (told, took)


def test_a_preparation_counts_the_spheres_it_makes_and_the_trials_it_may_take(tmp_path, sample):
    doc = json.loads((sample.parent / "s_prep.json").read_text())
    base = estimate("prepare", sample.parent / "s_prep.json")["steps"]
    cases = {
        # a size of count 0 makes no sphere, so no shorter step
        "unused_size": {**doc, "particles": {"diameters": [0.1e-3, *doc["particles"]["diameters"]],
                                             "counts": [0, *doc["particles"]["counts"]]}},
        "converged": {**doc, "prepare": {"protocol": "converged"}},
        "one_trial": {**doc, "prepare": {"protocol": "converged", "max_trials": 1}},
        "short_stages": {**doc, "prepare": {**doc["prepare"], "max_steps": 1000}},
    }
    got = {}
    for name, case in cases.items():
        (tmp_path / f"{name}.json").write_text(json.dumps(case))
        got[name] = estimate("prepare", tmp_path / f"{name}.json")["steps"]
    assert got["unused_size"] == base
    assert got["converged"] == pytest.approx(2 * got["one_trial"], abs=2)
    assert got["short_stages"] <= 3 * 1000 < base


@pytest.mark.parametrize("doc, says", [
    ({"control": {"type": "strain_rate", "rates": [1e-4, 1e-4, 1e-4]}, "stop": {"eps_dev": 0.01}},
     "is never reached: the run would not end"),
    ({"control": {"type": "none"}, "stop": {"eps_dev": 0.01}}, "is never reached: the run would not end"),
    ({"control": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4, "axial_strain": -0.01}, "stop": {}},
     "control.axial_strain"),
])
def test_a_run_that_would_not_end_is_refused_as_dem_run_refuses_it(tmp_path, sample, doc, says):
    cfg = tmp_path / "never.json"
    cfg.write_text(json.dumps(doc))
    for command in (["estimate", "run", cfg, "--sample", sample], ["run", cfg, "--sample", sample, "-o", tmp_path / "o.h5"]):
        proc = subprocess.run([str(DEM), *map(str, command)], capture_output=True, text=True, timeout=60)
        assert proc.returncode != 0 and says in proc.stderr, (command[0], proc.stderr)


def test_a_run_past_any_count_of_steps_has_no_estimate(tmp_path, sample):
    cfg = tmp_path / "forever.json"
    cfg.write_text(json.dumps({"control": UTC, "stop": {"time": 1e300}}))
    assert estimate("run", cfg, "--sample", sample)["steps"] is None


@pytest.mark.parametrize("doc", [
    {"control": {"type": "stress", "target": [1e5, 1e5, 1e5]}, "stop": {"converged": True}},
    # a cyclic test's half cycles span what the packing gives: 28 to 4 748 steps for two cycles of this
    # sample at CSR 0.1 to 0.3
    {"control": {"type": "cyclic_undrained", "csr": 0.2, "rate": 1e-4}, "stop": {}},
])
def test_a_run_whose_end_is_the_packings_has_no_estimate(tmp_path, sample, doc):
    cfg = tmp_path / "servo.json"
    cfg.write_text(json.dumps(doc))
    assert estimate("run", cfg, "--sample", sample)["steps"] is None


def test_a_batch_estimates_each_config_and_names_a_bad_one(sample):
    runs = {"utc": {"control": UTC, "stop": {"eps_dev": 0.004}, "timestep": {"dt": 0.05}},
            "bad": {"control": {"type": "shear_box"}, "stop": {"eps_dev": 0.1}}}
    prepares = {"s": json.loads((sample.parent / "s_prep.json").read_text())}
    got = estimate("--batch", stdin=json.dumps({"min_radius": 0.135e-3, "runs": runs, "prepares": prepares}))
    # eps_dev / (its rate x dt): the deviatoric rate of [1e-4, -5e-5, -5e-5] is 1.5e-4 sqrt(2/3)
    assert abs(got["runs"]["utc"]["steps"] - 0.004 / (1.5e-4 * (2 / 3) ** 0.5 * 0.05)) <= 1
    assert "control.type" in got["runs"]["bad"]["error"] and "shear_box" in got["runs"]["bad"]["error"]
    assert got["prepares"]["s"] == estimate("prepare", sample.parent / "s_prep.json")


@pytest.mark.parametrize("batch, says", [
    ({"min_radius": 1e-4, "run": {}}, "unknown key 'batch.run'"),
    ({"min_radius": 1e-4, "runs": [{"control": UTC}]}, "'batch.runs' must be an object"),
    ({"min_radius": 1e-4, "runs": {"a": 5}}, "'batch.runs.a' must be a config"),
    ({"runs": {}}, "batch.min_radius"),
    ([1, 2], "batch: must be an object"),
])
def test_a_wrong_batch_is_one_line_and_a_failure(batch, says):
    proc = subprocess.run([str(DEM), "estimate", "--batch"], input=json.dumps(batch), capture_output=True, text=True)
    assert proc.returncode != 0 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and says in proc.stderr, proc.stderr


@pytest.mark.parametrize("args, says", [
    (("run", "CFG"), "exactly one of --sample and --min-radius"),
    (("run", "CFG", "--min-radius", "-1"), "--min-radius needs a length"),
    (("shear", "CFG", "--min-radius", "1e-4"), "'run' or 'prepare'"),
    (("run", "CFG", "--sample", "/nonexistent.h5"), "/nonexistent.h5"),
    (("run", "CFG", "--min-radius", "1e-4", "-o", "x.h5"), "takes no -o"),
    (("run", "CFG", "--min-radius", "1e-4", "--threads", "2"), "takes no --threads"),
    (("prepare", "CFG", "--min-radius", "1e-4"), "takes no --sample or --min-radius"),
])
def test_a_wrong_estimate_call_is_one_line_and_a_failure(tmp_path, args, says):
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps({"control": UTC, "stop": {"eps_dev": 0.01}}))
    proc = subprocess.run([str(DEM), "estimate", *(str(cfg) if a == "CFG" else a for a in args)],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and says in proc.stderr, proc.stderr
