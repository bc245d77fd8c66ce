"""Every dataset the engine writes names its units (a string attribute
`units`, SI, "1" for dimensionless): walked in a sample file (with its
calibration), in run files of each kind of loading (their series' extra
columns too) and in their checkpoints (the loadings' own state); a few
units checked against what the quantities are. The list is
docs/file_formats.md's."""
import json
import subprocess
from pathlib import Path

import h5py
import pytest

from engine_samples import DEM, interrupt_at_first_checkpoint, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

SI = {"m", "Pa", "s", "kg", "1", "1/s", "N", "N m", "rad/s", "m/s", "J"}

LOADINGS = {
    "strain_rate": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
    "cyclic_undrained": {"type": "cyclic_undrained", "csr": 0.02, "rate": 1e-4, "max_cycles": 100000,
                         "liquefaction": {"double_amplitude": 0, "p_ratio": 0}},
    "drained": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4},
}

# What some datasets are, whatever file holds them (a path's last part, or all of it).
EXPECTED = {
    "series/p": "Pa", "series/q": "Pa", "series/stress": "Pa", "series/time": "s", "series/eps_dev": "1",
    "series/step": "1", "series/kinetic_energy": "J", "series/fabric_11": "1", "series/cycle": "1",
    "cell/h": "m", "cell/velocity_gradient": "1/s", "particles/position": "m", "particles/radius": "m",
    "particles/velocity": "m/s", "particles/angular_velocity": "rad/s", "particles/force": "N",
    "particles/torque": "N m", "particles/fractional_position": "1", "contacts/overlap": "m",
    "contacts/force": "N", "contacts/moment": "N m", "contacts/t_star": "N", "contacts/pairs": "1",
    "calibration/mean_stress": "Pa", "calibration/seconds": "s", "calibration/porosity": "1",
    "resume/h_reference": "m", "control/L": "1/s", "control/axial_ranges": "1",
    "branch": "m", "normal_force": "N", "tangential_force": "N",
}


def units_of(path):
    """{dataset path: its units attribute (None when absent)}."""
    found = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                u = obj.attrs.get("units")
                found[name] = u.decode() if isinstance(u, bytes) else u
        f.visititems(visit)
    return found


def check(path):
    units = units_of(path)
    assert units, f"{path} holds no datasets"
    missing = sorted(k for k, u in units.items() if u is None)
    assert not missing, f"{path.name}: datasets without units: {missing}"
    odd = sorted(f"{k}={u!r}" for k, u in units.items() if u not in SI)
    assert not odd, f"{path.name}: units outside {sorted(SI)}: {odd}"
    for name, u in units.items():
        for key, expected in EXPECTED.items():
            if name == key or name.endswith("/" + key):
                assert u == expected, f"{path.name}: {name} in {u!r}, expected {expected!r}"
    return units


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [60, 120, 60], seed=4)


def run_config(d, loading, steps, checkpoint_seconds=300.0):
    path = d / f"{loading}.json"
    path.write_text(json.dumps({
        "control": LOADINGS[loading], "stop": {"steps": steps}, "output": {"every_steps": 20},
        "snapshots": {"at_eps_dev": [0.0]}, "measure": ["fabric"],
        "checkpoint": {"every_seconds": checkpoint_seconds}}))
    return path


def test_a_sample_file_names_every_units(sample):
    units = check(sample)
    assert "calibration/porosity" in units and "contacts/t_star" in units


@pytest.mark.parametrize("loading", sorted(LOADINGS))
def test_a_run_file_names_every_units(sample, tmp_path, loading):
    out = tmp_path / "run.h5"
    subprocess.run([str(DEM), "run", str(run_config(tmp_path, loading, 300)), "--sample", str(sample),
                    "-o", str(out), "--quiet"], check=True, capture_output=True)
    units = check(out)
    assert "series/fabric_anisotropy" in units and "snapshots/00000/velocity" in units
    if loading == "cyclic_undrained":
        assert units["series/cycle"] == "1" and units["series/reversals"] == "1"


@pytest.mark.parametrize("loading", sorted(LOADINGS))
def test_a_checkpoint_names_every_units(sample, tmp_path, loading):
    out = tmp_path / "run.h5"
    checkpoint = Path(str(out) + ".checkpoint")
    _, err = interrupt_at_first_checkpoint(run_config(tmp_path, loading, 60000, 0.05), sample, out)
    assert checkpoint.exists(), err
    units = check(checkpoint)
    assert "resume/h_reference" in units
    if loading == "drained":
        assert units["resume/control/L"] == "1/s"
    if loading == "cyclic_undrained":
        assert units["resume/control/axial_ranges"] == "1"
