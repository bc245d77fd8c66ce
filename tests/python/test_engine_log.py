"""Every engine log starts with a line saying what runs and ends with one
giving its wall time, however short the job (the progress lines come only
every 30 s in a log file); --quiet prints neither: a successful quiet job
leaves stderr empty."""
import json
import re
import subprocess

import pytest

from engine_samples import DEM, interrupt_at_first_checkpoint

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def prepare_config(d):
    cfg = d / "prep.json"
    cfg.write_text(json.dumps({"particles": {"diameters": [0.28e-3, 0.30e-3], "counts": [40, 40]},
                               "mean_stress": 1e5, "seed": 3, "prepare": {"compaction_friction": 0.3}}))
    return cfg


def run_config(d, steps=40, checkpoint_seconds=300.0):
    cfg = d / "run.json"
    cfg.write_text(json.dumps({"control": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
                               "stop": {"steps": steps}, "output": {"every_steps": 10},
                               "checkpoint": {"every_seconds": checkpoint_seconds}}))
    return cfg


def dem(*args):
    r = subprocess.run([str(DEM), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r.stderr.splitlines()


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    d = tmp_path_factory.mktemp("log")
    out = d / "s.h5"
    lines = dem("prepare", prepare_config(d), "-o", out)
    return d, out, lines


def test_prepare_log_says_what_runs_and_how_long_it_took(sample):
    d, out, lines = sample
    first, last = lines[0], lines[-1]
    assert first.startswith(f"dem prepare: {d / 'prep.json'}: 80 particles (2 sizes, seed 3)"), first
    assert "p' 100 kPa" in first and "compaction friction 0.3" in first and first.endswith(f"-> {out}, 1 thread")
    assert re.fullmatch(rf"dem prepare: done in \d+\.\d s wall: 1 trial, \d+ steps; porosity 0\.\d+, "
                        rf"p' [\d.]+ kPa \(trial mu_c 0\.3\) -> {re.escape(str(out))}", last), last
    assert any(line.startswith("trial mu_c=0.3000") for line in lines[1:-1])


def test_a_short_run_log_says_what_runs_and_how_long_it_took(sample, tmp_path):
    _, s, _ = sample
    cfg, out = run_config(tmp_path), tmp_path / "r.h5"
    lines = dem("run", cfg, "--sample", s, "-o", out, "--threads", 2)
    assert len(lines) == 2, lines  # (40 steps: no progress line)
    assert lines[0] == (f"dem run: {cfg}: strain_rate (0.0001, -5e-05, -5e-05) 1/s for 40 steps; "
                        f"from {s} (80 particles) -> {out}, 2 threads"), lines[0]
    assert re.fullmatch(rf"dem run: done in \d+\.\d s wall: step 40, 5 rows, 0 snapshots, eps_dev [\d.e-]+ "
                        rf"-> {re.escape(str(out))}", lines[1]), lines[1]


def test_a_resumed_run_says_so(sample, tmp_path):
    _, s, _ = sample
    cfg, out = run_config(tmp_path, steps=20000, checkpoint_seconds=0.05), tmp_path / "r.h5"
    interrupt_at_first_checkpoint(cfg, s, out)
    lines = dem("run", cfg, "-o", out, "--resume")
    assert re.fullmatch(rf"dem run: {re.escape(str(cfg))}: .* for 20000 steps; resumed at step \d+ from its "
                        rf"checkpoint \(80 particles\) -> {re.escape(str(out))}, 1 thread", lines[0]), lines[0]
    assert lines[-1].startswith("dem run: done in ") and "step 20000" in lines[-1]


def test_quiet_jobs_print_nothing(sample, tmp_path):
    _, s, _ = sample
    assert dem("prepare", prepare_config(tmp_path), "-o", tmp_path / "q.h5", "--quiet") == []
    assert dem("run", run_config(tmp_path), "--sample", s, "-o", tmp_path / "q_run.h5", "--quiet") == []
