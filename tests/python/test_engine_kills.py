"""Soak test: a run killed with SIGKILL at 20 random moments (while it
steps, while it writes a checkpoint, while it writes its output) and resumed
each time ends bit-identical to an uninterrupted run, and leaves no
temporary behind. (The whole-DAG version, killing snakemake, is in
test_workflow_kills.py.)"""
import json
import os
import random
import signal
import subprocess
import time
from pathlib import Path

import h5py
import pytest

from engine_samples import DEM, prepare_sample, timed_run

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

KILLS = 20


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("kills"), [0.28e-3, 0.30e-3], [120, 120], seed=4)


def contents(path):
    """Every dataset's bytes and every attribute but the wall-clock one (and
    the checksum, which covers it)."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
            for key, value in obj.attrs.items():
                if key not in ("wall_seconds", "checksum"):
                    out[f"{name}@{key}"] = repr(value)
        visit("/", f)
        f.visititems(visit)
    return out


def temporaries(directory):
    return [p.name for p in Path(directory).iterdir() if ".tmp." in p.name]


def kill_when(proc, moment, out, deadline):
    """Kills proc at `moment`: ("time", seconds), or as soon as the temporary
    of the checkpoint or of the output appears. Returns what was hit."""
    checkpoint_tmp = f"{out.name}.checkpoint.tmp.{proc.pid}"
    output_tmp = f"{out.name}.tmp.{proc.pid}"
    kind, value = moment
    start = time.time()
    while proc.poll() is None and time.time() < deadline:
        if kind == "time" and time.time() - start >= value:
            break
        if kind in ("checkpoint", "output"):
            names = os.listdir(out.parent)
            if (checkpoint_tmp if kind == "checkpoint" else output_tmp) in names:
                break
    if proc.poll() is not None:
        return "finished"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    return kind


def test_twenty_random_kills_end_bit_identical(sample, tmp_path):
    steps = 30000
    cfg = tmp_path / "run.json"
    cfg.write_text(json.dumps({
        "control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
        "stop": {"steps": steps}, "output": {"every_steps": 20},
        "checkpoint": {"every_seconds": 0.02},
        "snapshots": {"at_eps_dev": [0.0, 1e-4, 2e-4]},
    }))
    reference = tmp_path / "ref.h5"
    seconds = timed_run(cfg, sample, reference)

    work = tmp_path / "killed"
    work.mkdir()
    out = work / "o.h5"
    rng = random.Random(20)
    hits = []
    # Random times (each short enough that all of them together stay well
    # within one run's wall time, which the machine's other load makes vary)
    # and checkpoint writes, then the last few during the output's write
    # (which only comes at the run's end).
    kinds = [rng.choice(["time", "time", "checkpoint"]) for _ in range(KILLS - 3)] + ["output"] * 3
    for kind in kinds:
        moment = (kind, rng.uniform(0.0, 0.05 * seconds)) if kind == "time" else (kind, None)
        proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                                 "--resume", "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        hit = kill_when(proc, moment, out, time.time() + 120)
        hits.append(hit)
        if hit == "finished":
            assert proc.returncode == 0, proc.stderr.read()
            break
        # Killed: either no output, or (killed between its rename and the
        # checkpoint's removal) a whole one.
        if out.exists():
            assert contents(out) == contents(reference)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--resume",
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert contents(out) == contents(reference)
    assert not Path(str(out) + ".checkpoint").exists()
    assert temporaries(work) == []
    # The kills landed where they were meant to (the run did not simply finish early).
    assert hits.count("finished") == 0, hits
    assert {"time", "checkpoint", "output"} <= set(hits), hits
