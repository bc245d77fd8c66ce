"""Soak test of the whole DAG: a small workflow and a small study (real
engine, real analysis: the base runs and the rate study at two rates on two
replicate sets) whose snakemake is killed with SIGKILL, its jobs with it, at
10 random moments and started again each time ends with the same samples,
run files, onset table and claims matrix as an uninterrupted one
(wall-clock fields aside)."""
from __future__ import annotations

import os
import random
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml
from quicksand_analysis.same_results import differences

ROOT = Path(__file__).resolve().parents[2]
DEM = ROOT / "build" / "bin" / "dem"
SNAKEMAKE = ["/usr/bin/snakemake"] if shutil.which("/usr/bin/snakemake") else ["snakemake"]
KILLS = 10
TARGETS = ("runs", "results/onsets.csv", "study_rate")

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def small_config() -> dict:
    config = yaml.safe_load((ROOT / "config" / "ci.yaml").read_text())
    config.update({
        "porosities": [0.42, 0.41],
        "eps_dev_end": 0.02,
        "particles": {"diameters": [0.28e-3, 0.30e-3], "counts": [120, 120]},
        "prepare": {"compaction_friction": 0.3},
        "shear": {"snapshots": {"at_eps_dev": [0.0, 0.01]}, "checkpoint": {"every_seconds": 0.05}},
        "results": "results",
        "report": {"claims": "paper/claims.yaml", "md": "results/report.md", "html": "results/report.html"},
        "studies": {"extra_porosities": [], "rate": {"factors": [1, 0.5], "replicates": 2}},
        "cyclic": {"porosities": []}, "drained": {"porosities": []},
    })
    return config


def workflow_copy(dest: Path) -> Path:
    """The workflow, its config and the analysis package, with the built engine
    (no engine sources: the build rule has nothing to rebuild from)."""
    for name in ("workflow", "analysis"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
    (dest / "paper").mkdir()
    shutil.copy2(ROOT / "paper" / "claims.yaml", dest / "paper" / "claims.yaml")
    (dest / "config").mkdir()
    (dest / "config" / "config.yaml").write_text(yaml.safe_dump(small_config()))
    (dest / "build" / "bin").mkdir(parents=True)
    shutil.copy2(DEM, dest / "build" / "bin" / "dem")
    return dest


def start(workdir: Path) -> subprocess.Popen:
    """What a user does after a crash (README): unlock, then run again,
    redoing what the killed run left incomplete."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")}
    subprocess.run([*SNAKEMAKE, "--unlock", *TARGETS], cwd=workdir, env=env, check=True,
                   capture_output=True, timeout=120)
    return subprocess.Popen([*SNAKEMAKE, "-j2", "--rerun-incomplete", *TARGETS], cwd=workdir,
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def finish(workdir: Path) -> None:
    proc = start(workdir)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-3000:]


def test_ten_kills_of_the_whole_dag_end_with_the_same_files(tmp_path):
    reference = workflow_copy(tmp_path / "reference")
    started = time.time()
    finish(reference)
    seconds = time.time() - started
    assert len(list((reference / "results" / "runs").glob("*.h5"))) == 2 * 2 * 2 * 2  # factors x sets x porosities x paths

    killed = workflow_copy(tmp_path / "killed")
    rng = random.Random(10)
    killed_running = 0
    for _ in range(KILLS):
        proc = start(killed)
        # (Ten kills within about the uninterrupted run's time: each lands while work remains.)
        time.sleep(rng.uniform(0.04, 0.12) * seconds)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)  # snakemake and every job it started
            killed_running += 1
        proc.wait()
    assert killed_running == KILLS, "every kill must land while the DAG runs"
    finish(killed)
    assert differences(reference / "results", killed / "results") == []
    matrix = Path("results") / "studies" / "rate" / "claims_matrix.csv"
    assert (killed / matrix).read_text() == (reference / matrix).read_text()
    leftovers = [p.name for p in (killed / "results").rglob("*") if ".tmp." in p.name]
    assert leftovers == []
