"""One writer per output, and outputs the run cannot write found before the
first step (issue 29): two `dem run` on one output at once (the second is
refused with a line naming the first's pid and host, the first's result is
whole), a read-only directory and a file system without room for the first
checkpoint (each refused within seconds, before a run of minutes starts,
with nothing left behind). Symbolic links, FIFOs, directories and devices
as outputs: tests/cpp/cli_test.cpp."""
import json
import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import h5py
import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("outputs"), [0.28e-3, 0.30e-3], [80, 80], seed=12)


def run_config(d, name, steps, checkpoint_seconds=300.0, rates=(1e-4, -5e-5, -5e-5)):
    """A strain path, or with rates None the fixed cell (a long run the
    cell's shrinking does not refuse)."""
    path = d / name
    control = {"type": "strain_rate", "rates": list(rates)} if rates else {"type": "none"}
    path.write_text(json.dumps({
        "control": control,
        "stop": {"steps": steps}, "output": {"every_steps": 10},
        "checkpoint": {"every_seconds": checkpoint_seconds},
    }))
    return path


def dem(*args, timeout=120):
    return subprocess.run([str(DEM), *map(str, args)], capture_output=True, text=True, timeout=timeout)


def test_two_concurrent_runs_on_one_output(sample, tmp_path):
    """The second run is refused at once; the first ends whole, as if alone."""
    first_cfg = run_config(tmp_path, "first.json", steps=20000, checkpoint_seconds=0.05)
    second_cfg = run_config(tmp_path, "second.json", steps=200, rates=(-1e-4, 5e-5, 5e-5))
    alone = tmp_path / "alone.h5"
    subprocess.run([str(DEM), "run", str(first_cfg), "--sample", str(sample), "-o", str(alone), "--quiet"],
                   check=True, capture_output=True)
    out = tmp_path / "shared.h5"
    first = subprocess.Popen([str(DEM), "run", str(first_cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    checkpoint = Path(str(out) + ".checkpoint")
    deadline = time.time() + 60
    while not checkpoint.exists() and first.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    assert first.poll() is None, "the first run ended before the second could start; raise its step count"
    for mode in ([], ["--resume-if-matching"], ["--resume"]):
        r = dem("run", second_cfg, "--sample", sample, "-o", out, "--quiet", *mode)
        assert r.returncode == 1, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1, r.stderr
        assert f"pid {first.pid} on host {socket.gethostname()}" in lines[0], lines[0]
        assert "being written by another dem run" in lines[0] and f"{out}.lock" in lines[0]
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    assert not Path(str(out) + ".lock").exists() and not checkpoint.exists()
    with h5py.File(out, "r") as f, h5py.File(alone, "r") as g:
        assert f.attrs["config"] == g.attrs["config"]
        for k in g["series"]:
            assert f["series"][k][()].tobytes() == g["series"][k][()].tobytes(), k
    # Once the first has ended, the second may write the output.
    r = dem("run", second_cfg, "--sample", sample, "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr


def test_a_run_killed_with_sigkill_leaves_a_lock_file_that_is_taken_over(sample, tmp_path):
    cfg = run_config(tmp_path, "run.json", steps=20000, checkpoint_seconds=0.05)
    out = tmp_path / "o.h5"
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    lock = Path(str(out) + ".lock")
    deadline = time.time() + 60
    while not Path(str(out) + ".checkpoint").exists() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    assert proc.poll() is None, proc.stderr.read()
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert lock.exists() and f"pid {proc.pid} " in lock.read_text()
    short = run_config(tmp_path, "short.json", steps=100)
    r = dem("run", short, "--sample", sample, "-o", out, "--quiet")
    assert r.returncode == 0, r.stderr
    assert not lock.exists()


class Mount:
    """A tmpfs at `path` (root only), unmounted at the end."""

    def __init__(self, path, options):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(self.path)], check=True)

    def close(self):
        subprocess.run(["umount", str(self.path)], check=True)


@pytest.fixture
def read_only_directory(tmp_path):
    """A directory no write reaches: as root (whom permission bits do not
    stop) a read-only tmpfs, otherwise a directory without write permission."""
    d = tmp_path / "ro"
    if os.geteuid() == 0:
        m = Mount(d, "ro,size=1m")
        yield d, "Read-only file system"
        m.close()
    else:
        d.mkdir()
        d.chmod(0o555)
        yield d, "Permission denied"
        d.chmod(0o755)


def assert_refused_fast(r, started, *needles):
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    # The run itself would take minutes: refused before its first step.
    assert time.time() - started < 20


def test_a_read_only_directory_is_caught_before_the_first_step(sample, tmp_path, read_only_directory):
    d, cause = read_only_directory
    cfg = run_config(tmp_path, "long.json", steps=5_000_000, checkpoint_seconds=1.0, rates=None)
    started = time.time()
    r = dem("run", cfg, "--sample", sample, "-o", d / "o.h5", "--quiet")
    assert_refused_fast(r, started, f"cannot write in {d}", cause)
    assert list(d.iterdir()) == []
    prep = tmp_path / "prep.json"
    prep.write_text(json.dumps({"particles": {"diameters": [0.28e-3], "counts": [4000]}}))
    started = time.time()
    r = dem("prepare", prep, "-o", d / "s.h5", "--quiet")
    assert_refused_fast(r, started, f"cannot write in {d}", cause)


@pytest.mark.skipif(os.geteuid() != 0, reason="mounting a tmpfs needs root (CI runs as root)")
def test_no_room_for_the_first_checkpoint_is_caught_before_the_first_step(sample, tmp_path):
    m = Mount(tmp_path / "small", f"size={max(4096, Path(sample).stat().st_size // 4 // 4096 * 4096)}")
    try:
        cfg = run_config(tmp_path, "long.json", steps=5_000_000, checkpoint_seconds=1.0, rates=None)
        out = m.path / "o.h5"
        started = time.time()
        r = dem("run", cfg, "--sample", sample, "-o", out, "--quiet")
        assert_refused_fast(r, started, f"no room for {out}.checkpoint", "its first checkpoint",
                            "No space left on device")
        assert list(m.path.iterdir()) == []
        # dem prepare: room for its particles' arrays, before the compaction.
        prep = tmp_path / "prep.json"
        prep.write_text(json.dumps({"particles": {"diameters": [0.28e-3], "counts": [4000]}}))
        started = time.time()
        r = dem("prepare", prep, "-o", m.path / "s.h5", "--quiet")
        assert_refused_fast(r, started, f"no room for {m.path / 's.h5'}", "No space left on device")
        assert list(m.path.iterdir()) == []
    finally:
        m.close()


def test_a_signal_while_the_input_is_being_read_ends_the_run_at_once(sample, tmp_path):
    """Before the first step there is nothing to checkpoint: a signal ends
    the run at once, here while it reads a checkpoint on which HDF5 loops
    (fuzz/regressions/checkpoint; the run would give up on it after 30 s)."""
    looping = Path(__file__).resolve().parents[2] / "fuzz" / "regressions" / "checkpoint" / \
        "global_heap_loop_in_hdf5.h5"
    cfg = run_config(tmp_path, "run.json", steps=100)
    out = tmp_path / "o.h5"
    Path(str(out) + ".checkpoint").write_bytes(looping.read_bytes())
    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                                 "--resume-if-matching", "--quiet"], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(1.0)
        assert proc.poll() is None, proc.stderr.read()
        sent = time.time()
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=20)
        assert time.time() - sent < 5
        assert proc.returncode == 128 + sig, err
        assert "stopped by a signal before the first step" in err, err
        assert not out.exists() and not Path(str(out) + ".lock").exists()
