"""Physical sanity guards stop a run that has gone wrong with a message saying
what happened, when and where; no output file is left, the checkpoint stays."""
import json
import subprocess

import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def error_lines(stderr):
    """The error lines of a run's stderr: anything else is the log's first line
    (what runs, job_log.hpp), printed before the run went wrong."""
    lines = stderr.strip().splitlines()
    assert all(line.startswith("dem: error") for line in lines[1:]), stderr
    return [line for line in lines if line.startswith("dem: error")]


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("guards"), [0.28e-3, 0.30e-3], [60, 60], seed=5)


def run_config(tmp_path, dt=None, rate=1e-4):
    cfg = tmp_path / "run.json"
    body = {"control": {"type": "strain_rate", "rates": [rate, -rate / 2, -rate / 2]},
            "stop": {"steps": 2000}, "output": {"every_steps": 1}}
    if dt:
        body["timestep"] = {"dt": dt}
    cfg.write_text(json.dumps(body))
    return cfg


def overlapping_pair(path):
    import h5py
    import numpy as np
    with h5py.File(path, "w") as f:  # a minimal hand-made sample: two spheres 10 % interpenetrated
        f["cell/h"] = np.eye(3) * 5e-3
        f["particles/radius"] = np.array([1.5e-4, 1.5e-4])
        f["particles/position"] = np.array([[2.0e-3, 2.5e-3, 2.5e-3], [2.27e-3, 2.5e-3, 2.5e-3]])
    return path


def test_gross_overlap_is_stopped(tmp_path):
    sample = overlapping_pair(tmp_path / "overlap.h5")
    out = tmp_path / "run.h5"
    r = subprocess.run([str(DEM), "run", str(run_config(tmp_path)), "--sample", str(sample), "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert len(error_lines(r.stderr)) == 1, r.stderr
    assert "particles 0 and 1 overlap by 0.2" in r.stderr and "step 0" in r.stderr
    assert "guards.max_overlap_fraction" in r.stderr  # names the key that would let it pass
    assert not out.exists()


@pytest.mark.parametrize("limit, passes", [(0.19, False), (0.21, True)])
def test_overlap_limit_is_configurable(tmp_path, limit, passes):
    # The pair overlaps by 0.2 of the radius at step 0 and flies apart after.
    sample = overlapping_pair(tmp_path / "overlap.h5")
    cfg = run_config(tmp_path)
    body = json.loads(cfg.read_text())
    body["guards"] = {"max_overlap_fraction": limit}
    body["stop"] = {"steps": 10}
    cfg.write_text(json.dumps(body))
    out = tmp_path / "run.h5"
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                       capture_output=True, text=True)
    assert (r.returncode == 0) == passes, r.stderr
    assert out.exists() == passes


@pytest.mark.parametrize("value", [0, 1.5, "0.1"])
def test_bad_overlap_limit_is_rejected(tmp_path, value):
    cfg = run_config(tmp_path)
    body = json.loads(cfg.read_text())
    body["guards"] = {"max_overlap_fraction": value}
    cfg.write_text(json.dumps(body))
    sample = overlapping_pair(tmp_path / "overlap.h5")
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(tmp_path / "run.h5")],
                       capture_output=True, text=True)
    assert r.returncode != 0
    assert len(r.stderr.strip().splitlines()) == 1 and "guards.max_overlap_fraction" in r.stderr, r.stderr


@pytest.mark.parametrize("dt, expected", [
    # ~17 x the critical step: contacts crush or a particle jumps, whichever
    # the packing's numbering makes come first.
    (1.0, ("overlap by", "more than the Verlet skin")),
    (30.0, ("overlap by", "more than the Verlet skin")),
])
def test_unstable_time_step_is_stopped(sample, tmp_path, dt, expected):
    # (A rate slow enough that 2000 steps of dt do not collapse the cell,
    # which the engine refuses before the first step.)
    cfg = run_config(tmp_path, dt, rate=1e-4 / dt)
    out = tmp_path / "run.h5"
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode != 0
    lines = error_lines(r.stderr)
    assert len(lines) == 1, r.stderr
    assert any(e in lines[0] for e in expected) and "step" in lines[0]
    assert not out.exists()
