"""A full disk loses nothing: the engine's outputs (run files, samples,
checkpoints) written onto a small tmpfs that fills up at several points give
a non-zero exit, one line naming the file and the cause, no file under the
final name (or the old one unchanged) and no crash; a checkpoint that cannot
be written keeps the previous one and the run goes on; after space is freed
the run resumes and ends bit-identical to an uninterrupted one. An output
that is an input (same path, symlink, hard link) is refused before any work.

The tmpfs is mounted by the test itself (root, as in CI)."""
import json
import os
import subprocess
from pathlib import Path

import h5py
import pytest

from engine_samples import DEM, prepare_sample

pytestmark = [
    pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)"),
]

needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="mounting a tmpfs needs root (CI runs as root)")


class Tmpfs:
    """A tmpfs of `size` bytes at `path`, resizable, unmounted at the end."""

    def __init__(self, path, size):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(self.path)], check=True)

    def resize(self, size):
        subprocess.run(["mount", "-o", f"remount,size={size}", str(self.path)], check=True)

    def close(self):
        subprocess.run(["umount", str(self.path)], check=True)


@pytest.fixture
def tmpfs(tmp_path):
    mounted = []

    def make(size, name="full"):
        fs = Tmpfs(tmp_path / name, size)
        mounted.append(fs)
        return fs

    yield make
    for fs in mounted:
        fs.close()


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("fullsample"), [0.28e-3, 0.30e-3], [80, 80], seed=11)


def write_json(path, obj):
    path.write_text(json.dumps(obj))
    return path


def run_config(d, steps, checkpoint_seconds=300.0, every_steps=10):
    return write_json(d / "run.json", {
        "control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
        "stop": {"steps": steps}, "output": {"every_steps": every_steps},
        "checkpoint": {"every_seconds": checkpoint_seconds},
    })


def dem(*args):
    return subprocess.run([str(DEM), *map(str, args)], capture_output=True, text=True)


def assert_failed_cleanly(r, path, cause="No space left on device"):
    assert r.returncode not in (0,) and r.returncode > 0, (r.returncode, r.stderr)  # no signal: no crash
    lines = [line for line in r.stderr.splitlines() if line.startswith("dem: error")]
    assert len(lines) == 1, r.stderr
    assert str(path) in lines[0] and cause in lines[0], lines[0]


def leftovers(directory, name):
    return sorted(p.name for p in Path(directory).iterdir() if p.name.startswith(name) and ".tmp." in p.name)


def series_and_final(path):
    with h5py.File(path, "r") as f:
        out = {f"series/{k}": f["series"][k][()].tobytes() for k in f["series"]}
        f["final"].visititems(lambda name, obj: out.__setitem__(f"final/{name}", obj[()].tobytes())
                              if isinstance(obj, h5py.Dataset) else None)
    return out


@pytest.fixture(scope="module")
def output_size(sample, tmp_path_factory):
    """Bytes of the 50-step run file the full-disk tests write."""
    d = tmp_path_factory.mktemp("size")
    out = d / "o.h5"
    subprocess.run([str(DEM), "run", str(run_config(d, steps=50)), "--sample", str(sample), "-o", str(out),
                    "--quiet"], check=True, capture_output=True)
    return out.stat().st_size


def pages(nbytes):
    """A tmpfs size: whole 4 KiB pages, at least one."""
    return str(max(4096, int(nbytes) // 4096 * 4096))


@needs_root
@pytest.mark.parametrize("fraction", [0.0, 0.5, 0.97])
def test_a_run_onto_a_full_disk_fails_cleanly(sample, tmp_path, tmpfs, output_size, fraction):
    """The disk fills at the start, the middle and the end of the file."""
    cfg = run_config(tmp_path, steps=50)
    full = tmpfs(pages(fraction * output_size))
    out = full.path / "o.h5"
    r = dem("run", cfg, "--sample", sample, "-o", out, "--quiet")
    assert_failed_cleanly(r, out)
    assert not out.exists() and not leftovers(full.path, "o.h5")


@needs_root
def test_an_old_output_stays_as_it_was(sample, tmp_path, tmpfs, output_size):
    cfg = run_config(tmp_path, steps=50)
    full = tmpfs(pages(0.5 * output_size))
    out = full.path / "o.h5"
    out.write_bytes(b"the previous output")
    r = dem("run", cfg, "--sample", sample, "-o", out, "--quiet")
    assert_failed_cleanly(r, out)
    assert out.read_bytes() == b"the previous output"
    assert not leftovers(full.path, "o.h5")


@needs_root
@pytest.mark.parametrize("fraction", [0.0, 0.9])
def test_a_preparation_onto_a_full_disk_fails_cleanly(tmp_path, tmpfs, fraction):
    cfg = write_json(tmp_path / "prep.json", {
        "particles": {"diameters": [0.28e-3, 0.30e-3], "counts": [40, 40]}, "seed": 2,
        "prepare": {"compaction_friction": 0.3}})
    whole = tmp_path / "whole.h5"
    subprocess.run([str(DEM), "prepare", str(cfg), "-o", str(whole), "--quiet"], check=True, capture_output=True)
    full = tmpfs(pages(fraction * whole.stat().st_size))
    out = full.path / "s.h5"
    r = dem("prepare", cfg, "-o", out, "--quiet")
    assert_failed_cleanly(r, out)
    assert not out.exists() and not leftovers(full.path, "s.h5")


@needs_root
def test_a_checkpoint_that_cannot_be_written_keeps_the_last_one_and_the_run_resumes(sample, tmp_path, tmpfs):
    steps = 6000
    cfg = run_config(tmp_path, steps=steps, checkpoint_seconds=1e-6, every_steps=5)
    reference = tmp_path / "ref.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(reference), "--quiet"],
                   check=True, capture_output=True)
    size = reference.stat().st_size
    # Room for one checkpoint, not for its successor beside it (a new one is
    # written whole before it replaces the old): later ones fail, and so
    # does the output.
    full = tmpfs(pages(1.15 * size / 2))
    out = full.path / "o.h5"
    checkpoint = full.path / "o.h5.checkpoint"
    r = dem("run", cfg, "--sample", sample, "-o", out, "--quiet")
    warnings = [line for line in r.stderr.splitlines() if "warning: checkpoint not written" in line]
    assert warnings and all("No space left on device" in w for w in warnings), r.stderr
    assert "the previous checkpoint is kept" in warnings[-1]
    assert_failed_cleanly(r, out)
    assert "--resume" in r.stderr
    assert not out.exists() and not leftovers(full.path, "o.h5")
    with h5py.File(checkpoint, "r") as f:  # the kept checkpoint is whole
        kept_rows = f["series/step"].shape[0]
    assert 1 <= kept_rows < steps // 5
    full.resize(pages(4 * size))
    r = dem("run", cfg, "--sample", sample, "-o", out, "--resume", "--quiet")
    assert r.returncode == 0, r.stderr
    assert not checkpoint.exists()
    assert series_and_final(out) == series_and_final(reference)


@pytest.mark.parametrize("how", ["same path", "symlink", "hard link"])
def test_an_output_that_is_an_input_is_refused(sample, tmp_path, how):
    own = tmp_path / "s.h5"
    own.write_bytes(Path(sample).read_bytes())
    before = own.read_bytes()
    cfg = run_config(tmp_path, steps=20)
    prep = write_json(tmp_path / "prep.json", {
        "particles": {"diameters": [0.28e-3], "counts": [20]}, "prepare": {"compaction_friction": 0.3}})
    alias = {"same path": own, "symlink": tmp_path / "link.h5", "hard link": tmp_path / "hard.h5"}[how]
    prep_alias = {"same path": prep, "symlink": tmp_path / "link.json", "hard link": tmp_path / "hard.json"}[how]
    if how == "symlink":
        alias.symlink_to(own)
        prep_alias.symlink_to(prep)
    elif how == "hard link":
        os.link(own, alias)
        os.link(prep, prep_alias)
    listing = sorted(p.name for p in tmp_path.iterdir())
    for args, victim in ((("run", cfg, "--sample", own, "-o", alias), "the sample"),
                         (("run", cfg, "--sample", own, "-o", cfg), "the config"),
                         (("prepare", prep, "-o", prep_alias), "the config")):
        r = dem(*args, "--quiet")
        assert r.returncode == 1, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and f"is {victim}" in r.stderr, r.stderr
    assert own.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == listing


@needs_root
@pytest.mark.parametrize("command", ["onsets", "figures"])
def test_analysis_outputs_onto_a_full_disk_fail_cleanly(paper_files, tmpfs, command):
    """The analysis package's outputs (here the onset table and the figures)
    on a full disk: exit 2, one line naming the output and the cause, no
    partial file."""
    full = tmpfs("4k")
    target = full.path / ("onsets.csv" if command == "onsets" else "figures")
    args = ["-o", str(target)] if command == "onsets" else ["--outdir", str(target)]
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[2] / "analysis"))
    r = subprocess.run(["/usr/bin/python3", "-m", "quicksand_analysis", command, *paper_files, *args],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "No space left on device" in lines[0] and str(full.path) in lines[0], r.stderr
    leftover = [p for p in full.path.rglob("*") if p.is_file()]
    assert leftover == [], leftover
