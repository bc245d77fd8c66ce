"""Snapshots are stored deflated (chunked, shuffled, gzip) and read as
before: by h5py transparently, and by the engine, which reads a checkpoint's
snapshots back when it resumes (the resumed run's snapshots equal an
uninterrupted run's bit for bit)."""
import json
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from engine_samples import DEM, interrupt_at_first_checkpoint, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

STEPS = 20000


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [60, 120, 60], seed=9)


def run_config(d):
    path = d / "run.json"
    path.write_text(json.dumps({
        "control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
        "stop": {"steps": STEPS}, "output": {"every_steps": 100},
        "snapshots": {"at_eps_dev": [0.0, 0.001, 0.01, 0.05, 0.1]},
        "checkpoint": {"every_seconds": 0.05}}))
    return path


def snapshots(path):
    with h5py.File(path, "r") as f:
        return {f"{name}/{k}": f["snapshots"][name][k][()] for name in f["snapshots"] for k in f["snapshots"][name]}


def test_snapshot_arrays_are_deflated_and_read_back(sample, tmp_path):
    out = tmp_path / "run.h5"
    subprocess.run([str(DEM), "run", str(run_config(tmp_path)), "--sample", str(sample), "-o", str(out),
                    "--quiet"], check=True, capture_output=True)
    with h5py.File(out, "r") as f, h5py.File(sample, "r") as s:
        snaps = f["snapshots"]
        assert len(snaps) == 5
        for name in snaps:
            for key, ds in snaps[name].items():
                if key == "h" or ds.size == 0:
                    continue
                assert ds.compression == "gzip" and ds.shuffle and ds.chunks is not None, f"{name}/{key}"
            # Integers (the pairs, the sliding flags) compress several-fold.
            pairs = snaps[name]["pairs"]
            assert pairs.id.get_storage_size() < pairs.nbytes / 2
        # What h5py reads is what the state holds: the sample's radii, and
        # the run's first rows' contact count.
        assert np.array_equal(np.sort(snaps["00000/radius"][()]), np.sort(s["particles/radius"][()]))
        assert len(snaps["00000/normal_force"]) == f["series/contacts"][0]


def test_the_engine_reads_compressed_snapshots_when_it_resumes(sample, tmp_path):
    cfg = run_config(tmp_path)
    reference = tmp_path / "ref.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(reference), "--quiet"],
                   check=True, capture_output=True)
    out = tmp_path / "run.h5"
    checkpoint = Path(str(out) + ".checkpoint")
    _, err = interrupt_at_first_checkpoint(cfg, sample, out)
    assert checkpoint.exists(), err
    with h5py.File(checkpoint, "r") as f:
        assert f["snapshots/00000/position"].compression == "gzip"
        assert 0 < int(f["final"].attrs["step"]) < STEPS
    subprocess.run([str(DEM), "run", str(cfg), "-o", str(out), "--resume", "--quiet"], check=True,
                   capture_output=True)
    a, b = snapshots(reference), snapshots(out)
    assert a.keys() == b.keys()
    for key in a:
        assert a[key].tobytes() == b[key].tobytes(), key
