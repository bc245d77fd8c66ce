"""Trustworthy runs, tested through the dem CLI: a run killed with SIGKILL and
resumed from its checkpoint gives bit-identical series and final state to an
uninterrupted run; 1 and 2 threads give identical bits; the AVX2 build and the
x86-64 baseline build give identical bits; a killed run leaves no output file
that looks complete."""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import h5py
import pytest

from engine_samples import DEM, ROOT, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def write_json(path, obj):
    path.write_text(json.dumps(obj))
    return path


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [80, 160, 80], seed=7)


# The loadings whose runs must resume exactly: a strain path, a cyclic test
# (killed mid-cycle: its direction, reversal count and strain ranges are
# part of the checkpoint) and a drained test (its servo's state).
LOADINGS = {
    "strain_rate": {"type": "strain_rate", "rates": [1e-4, -5e-5, -5e-5]},
    "cyclic_undrained": {"type": "cyclic_undrained", "csr": 0.02, "rate": 1e-4, "max_cycles": 100000,
                         "liquefaction": {"double_amplitude": 0, "p_ratio": 0}},
    "drained": {"type": "drained", "lateral_stress": 1e5, "axial_rate": 1e-4},
}


def run_config(d, steps=3000, checkpoint_seconds=300.0, loading="strain_rate"):
    return write_json(d / f"{loading}.json", {
        "control": LOADINGS[loading],
        "stop": {"steps": steps}, "output": {"every_steps": 10},
        "checkpoint": {"every_seconds": checkpoint_seconds},
    })


def read_all(path):
    with h5py.File(path, "r") as f:
        series = {k: f["series"][k][()] for k in f["series"]}
        final = {k: f["final/particles"][k][()] for k in f["final/particles"]}
        final.update({"contacts/" + k: f["final/contacts"][k][()] for k in f["final/contacts"]})
    return series, final


def assert_bit_identical(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].shape == b[k].shape, k
        assert a[k].tobytes() == b[k].tobytes(), f"{k} differs"


def test_thread_count_does_not_change_bits(sample, tmp_path):
    cfg = run_config(tmp_path, steps=600)
    outs = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}.h5"
        subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                        "--threads", str(threads), "--quiet"], check=True, capture_output=True)
        outs.append(read_all(out))
    assert_bit_identical(outs[0][0], outs[1][0])
    assert_bit_identical(outs[0][1], outs[1][1])


@pytest.mark.parametrize("loading", sorted(LOADINGS))
def test_sigkill_then_resume_is_bit_identical(sample, tmp_path, loading):
    steps = 40000
    reference = tmp_path / "ref.h5"
    cfg = run_config(tmp_path, steps=steps, checkpoint_seconds=0.05, loading=loading)
    started = time.time()
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(reference),
                    "--quiet"], check=True, capture_output=True)
    # The kill comes at a fraction of the uninterrupted run's wall time, so
    # that a faster engine or machine still kills it mid-run.
    run_seconds = time.time() - started

    out = tmp_path / "killed.h5"
    checkpoint = Path(str(out) + ".checkpoint")
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while not checkpoint.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    # Let it run on past a few more checkpoints, then kill it hard at an arbitrary step.
    time.sleep(run_seconds * (0.3 + (os.getpid() % 7) * 0.05))
    if proc.poll() is not None:
        pytest.fail("the run finished before it could be killed; raise the step count")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not out.exists(), "a killed run must not leave a complete-looking output"
    assert checkpoint.exists()
    with h5py.File(checkpoint, "r") as f:
        killed_at = int(f["final"].attrs["step"])
    assert 0 < killed_at < steps

    subprocess.run([str(DEM), "run", str(cfg), "-o", str(out), "--resume", "--quiet"], check=True,
                   capture_output=True)
    assert not checkpoint.exists(), "the checkpoint is removed once the run completes"
    ref_series, ref_final = read_all(reference)
    series, final = read_all(out)
    assert_bit_identical(ref_series, series)
    assert_bit_identical(ref_final, final)
    if loading == "cyclic_undrained":
        reversals = series["reversals"]
        killed_row = int(killed_at // 10)
        assert reversals[killed_row] >= 2 and reversals[-1] > reversals[killed_row] + 2, \
            "the kill falls among reversals, and more follow it"
        # Every reversal is a row of its own (the loops' tips), at |q| >= q_cyc.
        steps_between = series["step"][1:] - series["step"][:-1]
        assert (steps_between < 10).any(), "reversal rows between the regular ones"
        tips = (reversals[1:] - reversals[:-1]) > 0
        assert ((reversals[1:] - reversals[:-1])[tips] == 1).all()
        q_cyc = 2 * LOADINGS[loading]["csr"] * series["p"][0]
        assert (series["q"][1:][tips] >= q_cyc).all()


def test_sigterm_writes_checkpoint_and_resume_completes(sample, tmp_path):
    cfg = run_config(tmp_path, steps=200000, checkpoint_seconds=0.0)
    out = tmp_path / "term.h5"
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM
    assert b"--resume" in err
    assert not out.exists()
    assert Path(str(out) + ".checkpoint").exists()


def test_resume_refuses_a_different_config(sample, tmp_path):
    cfg = run_config(tmp_path, steps=200000, checkpoint_seconds=0.0)
    out = tmp_path / "cfg.h5"
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    other = run_config(tmp_path / ".." , steps=100)
    r = subprocess.run([str(DEM), "run", str(other), "-o", str(out), "--resume"], capture_output=True,
                       text=True)
    assert r.returncode != 0
    assert "different config" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def interrupted(cfg, sample, out):
    """A run of cfg stopped by SIGINT: its checkpoint."""
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    checkpoint = Path(str(out) + ".checkpoint")
    assert checkpoint.exists()
    return checkpoint


def test_a_checkpoint_of_another_sample_is_refused_or_replaced(sample, tmp_path):
    """--resume refuses a checkpoint made from another sample; the workflow's
    --resume-if-matching starts over from the sample given and ends as a
    fresh run does."""
    other_sample = prepare_sample(tmp_path, [0.28e-3, 0.30e-3], [100, 100], seed=8, name="other.h5")
    cfg = run_config(tmp_path, steps=200000, checkpoint_seconds=0.0)
    out = tmp_path / "o.h5"
    interrupted(cfg, other_sample, out)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--resume"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "another sample" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    short = run_config(tmp_path / "..", steps=300)
    fresh = tmp_path / "fresh.h5"
    subprocess.run([str(DEM), "run", str(short), "--sample", str(sample), "-o", str(fresh), "--quiet"],
                   check=True, capture_output=True)
    for stale_cfg, stale_sample in ((cfg, other_sample), (cfg, sample)):  # another sample; another config
        interrupted(stale_cfg, stale_sample, out)
        r = subprocess.run([str(DEM), "run", str(short), "--sample", str(sample), "-o", str(out),
                            "--resume-if-matching", "--quiet"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        assert "starting from the sample" in r.stderr
        for a, b in zip(read_all(fresh), read_all(out)):
            assert_bit_identical(a, b)


def test_resume_if_matching_continues_its_own_checkpoint(sample, tmp_path):
    cfg = run_config(tmp_path, steps=100000, checkpoint_seconds=0.0)
    reference = tmp_path / "ref.h5"
    subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(reference), "--quiet"],
                   check=True, capture_output=True)
    out = tmp_path / "o.h5"
    checkpoint = interrupted(cfg, sample, out)
    with h5py.File(checkpoint, "r") as f:
        assert 0 < int(f["final"].attrs["step"]) < 100000
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                        "--resume-if-matching", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0 and "starting from the sample" not in r.stderr, r.stderr
    for a, b in zip(read_all(reference), read_all(out)):
        assert_bit_identical(a, b)


def baseline_build():
    """The engine built for the x86-64 baseline (no AVX2), next to build/."""
    out = ROOT / "build-baseline"
    for cmd in (["cmake", "-S", str(ROOT), "-B", str(out), "-DCMAKE_BUILD_TYPE=Release",
                 "-DQUICKSAND_AVX2=OFF", "-DQUICKSAND_BUILD_TESTS=OFF"],
                ["cmake", "--build", str(out), "-j2", "--target", "dem"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out / "bin" / "dem"


def build_uses_avx2():
    cache = ROOT / "build" / "CMakeCache.txt"
    return cache.exists() and "QUICKSAND_HAVE_AVX2:INTERNAL=1" in cache.read_text()


@pytest.mark.skipif(not build_uses_avx2(), reason="build/ has no AVX2 (this CPU lacks it): "
                    "both builds would be the baseline")
def test_avx2_build_gives_the_baseline_bits(tmp_path):
    """The SIMD stage computes several contacts per instruction, never other
    operations: a sample prepared and a run made by the AVX2 build equal the
    baseline build's bit for bit."""
    baseline = baseline_build()
    cfg = run_config(tmp_path, steps=2000)
    outs = []
    for name, dem in (("avx2", DEM), ("baseline", baseline)):
        sample = prepare_sample(tmp_path, [0.28e-3, 0.29e-3, 0.30e-3], [60, 120, 60], seed=3, dem=dem,
                                name=f"{name}_s.h5")
        run = tmp_path / f"{name}_r.h5"
        subprocess.run([str(dem), "run", str(cfg), "--sample", str(sample), "-o", str(run), "--quiet"],
                       check=True, capture_output=True)
        with h5py.File(sample, "r") as f:
            particles = {k: f["particles"][k][()] for k in f["particles"]}
        outs.append((particles, *read_all(run)))
    for a, b in zip(outs[0], outs[1]):
        assert_bit_identical(a, b)
