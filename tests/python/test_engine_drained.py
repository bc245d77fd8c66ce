"""The drained loading on a real (prepared, frictional) packing at the
default run's strain rate: the lateral servo holds the lateral stress at its
target while the packing yields and dilates. A proportional servo alone
lags such a steadily pushed stress (and the packing's modulus estimate, an
affine upper bound, makes it lag more while the packing shears); the
integral action removes the lag."""
import json
import subprocess

import h5py
import numpy as np
import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

LATERAL = 1e5


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [80, 160, 80], seed=7)


def lateral_errors(sample, directory, servo):
    """Relative lateral stress errors of a drained run to 3 % axial strain, past 0.5 %."""
    control = {"type": "drained", "lateral_stress": LATERAL, "axial_rate": 1e-4, "axial_strain": 0.03}
    if servo is not None:
        control["servo"] = servo
    cfg = directory / "drained.json"
    cfg.write_text(json.dumps({"control": control, "output": {"every_steps": 20},
                               "checkpoint": {"every_seconds": 0}}))
    out = directory / "drained.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                   check=True, capture_output=True)
    with h5py.File(out, "r") as f:
        stress = f["series/stress"][()]
        axial = f["series/strain"][()][:, 0]
    assert axial[-1] >= 0.03
    lateral = np.stack([stress[:, 1, 1], stress[:, 2, 2]], axis=1) / LATERAL - 1.0
    return lateral[axial > 0.005]


def test_the_default_servo_holds_the_lateral_stress_without_lag(sample, tmp_path):
    err = lateral_errors(sample, tmp_path, None)
    assert abs(err.mean()) < 0.01, f"lateral stress biased by {err.mean():+.1%}"
    assert np.sqrt((err**2).mean()) < 0.035, "lateral stress scatter (rms) within 3.5 % on 320 spheres"


def test_a_proportional_servo_alone_lags(sample, tmp_path):
    err = lateral_errors(sample, tmp_path, {"integral": 0.0})
    assert err.mean() > 0.05, "without integral action the lateral stress runs above its target"
