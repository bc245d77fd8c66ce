"""The default time step (0.2 x Rayleigh) is small enough: halving it does not
change the reported curves (p', q, RF against eps_dev). Before the peak the
curves agree closely; once a loose sample collapses the motion is unstable
(chaotic), so there the check allows the scatter of a 600-sphere sample."""
import json
import subprocess

import h5py
import numpy as np
import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def run(tmp_path, sample, fraction):
    cfg = tmp_path / f"utc_{fraction}.json"
    cfg.write_text(json.dumps({
        "timestep": {"rayleigh_fraction": fraction},
        "control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
        "stop": {"eps_dev": 0.03}, "output": {"every_strain": 2e-4},
    }))
    out = tmp_path / f"utc_{fraction}.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                   check=True, capture_output=True)
    with h5py.File(out, "r") as f:
        s = f["series"]
        return {k: s[k][()] for k in ("eps_dev", "p", "q", "RF", "step")}


def test_halving_the_default_timestep_keeps_the_curves(tmp_path):
    sample = prepare_sample(tmp_path, [0.27e-3, 0.29e-3, 0.31e-3], [150, 300, 150], seed=11,
                            compaction_friction=0.5)
    base, half = run(tmp_path, sample, 0.2), run(tmp_path, sample, 0.1)
    # Half the step takes twice the steps to the same strain.
    assert half["step"][-1] == pytest.approx(2 * base["step"][-1], rel=0.01)
    p0 = base["p"][0]
    for grid, scale in ((np.linspace(0.0002, 0.002, 10), 0.02), (np.linspace(0.0005, 0.03, 60), 0.12)):
        for key, tolerance in (("p", scale * p0), ("q", scale * p0), ("RF", scale)):
            a = np.interp(grid, base["eps_dev"], base[key])
            b = np.interp(grid, half["eps_dev"], half[key])
            assert np.max(np.abs(a - b)) < tolerance, f"{key} changes when dt is halved (range to {grid[-1]})"
