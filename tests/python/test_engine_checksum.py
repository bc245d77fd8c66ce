"""The checksum of the engine's files (docs/file_formats.md, "Checksum")
equals the one computed from its definition by an independent
implementation (engine_checksum.py: h5py and hashlib) for a prepared
sample, a run file and a checkpoint; a byte flipped inside a prepared
sample's datasets is refused with one line (it used to shift q by 66 Pa
without a word); a sample without a checksum (an older engine's, or one
made by hand) still loads, unverified."""
import json
import signal
import subprocess
import time
from pathlib import Path

import h5py
import pytest

from engine_checksum import checksum
from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("checksum"), [0.28e-3, 0.30e-3], [60, 60], seed=9)


def run_config(d, steps):
    path = d / "run.json"
    path.write_text(json.dumps({
        "control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
        "stop": {"steps": steps}, "output": {"every_steps": 10},
        "snapshots": {"at_eps_dev": [0.0]}, "measure": ["fabric"],
    }))
    return path


def dem(*args):
    return subprocess.run([str(DEM), *map(str, args)], capture_output=True, text=True)


def test_the_engine_computes_the_documented_checksum(sample, tmp_path):
    out = tmp_path / "o.h5"
    cfg = run_config(tmp_path, 20000)
    started = time.time()
    assert dem("run", cfg, "--sample", sample, "-o", out, "--quiet").returncode == 0
    seconds = time.time() - started
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(tmp_path / "c.h5"),
                             "--quiet"], stderr=subprocess.DEVNULL)
    time.sleep(0.4 * seconds)  # (mid-run)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    checkpoint = tmp_path / "c.h5.checkpoint"
    for path in (sample, out, checkpoint):
        with h5py.File(path, "r") as f:
            assert f.attrs["checksum"].startswith("sha256:")
            assert checksum(f) == f.attrs["checksum"], path


def flip_a_byte(path, dataset, offset=3):
    with h5py.File(path, "r") as f:
        at = f[dataset].id.get_offset()
    assert at is not None, f"{dataset} is not stored contiguously"
    data = bytearray(Path(path).read_bytes())
    data[at + offset] ^= 0x10
    Path(path).write_bytes(bytes(data))


@pytest.mark.parametrize("dataset", ["particles/radius", "particles/position", "contacts/tangential_force"])
def test_a_flipped_byte_in_a_sample_is_refused(sample, tmp_path, dataset):
    damaged = tmp_path / "damaged.h5"
    damaged.write_bytes(Path(sample).read_bytes())
    flip_a_byte(damaged, dataset)
    out = tmp_path / "o.h5"
    r = dem("run", run_config(tmp_path, 20), "--sample", damaged, "-o", out, "--quiet")
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"sample: {damaged}: checksum mismatch" in lines[0], r.stderr
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["damaged.h5", "run.json"]


def test_a_sample_without_a_checksum_loads_unverified(sample, tmp_path):
    old = tmp_path / "old.h5"
    old.write_bytes(Path(sample).read_bytes())
    with h5py.File(old, "r+") as f:
        del f.attrs["checksum"]
    out = tmp_path / "o.h5"
    r = dem("run", run_config(tmp_path, 20), "--sample", old, "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        assert checksum(f) == f.attrs["checksum"]  # (what it writes has one)
