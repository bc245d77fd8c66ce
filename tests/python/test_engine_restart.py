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

from engine_samples import DEM, ROOT, prepare_sample, timed_run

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


# The contact-stiffness time step, recomputed often (its dt, and the
# loadings' elapsed time across its changes, are part of the checkpoint).
STIFFNESS = {"method": "stiffness", "stiffness": {"every_steps": 37}}


def run_config(d, steps=3000, checkpoint_seconds=300.0, loading="strain_rate", timestep=None):
    doc = {"control": LOADINGS[loading], "stop": {"steps": steps}, "output": {"every_steps": 10},
           "checkpoint": {"every_seconds": checkpoint_seconds}}
    if timestep is not None:
        doc["timestep"] = timestep
    return write_json(d / f"{loading}{'_stiffness' if timestep else ''}.json", doc)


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


@pytest.mark.parametrize("timestep", [None, STIFFNESS], ids=["rayleigh", "stiffness"])
def test_thread_count_does_not_change_bits(sample, tmp_path, timestep):
    cfg = run_config(tmp_path, steps=600, timestep=timestep)
    outs = []
    for threads in (1, 2):
        out = tmp_path / f"t{threads}.h5"
        subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                        "--threads", str(threads), "--quiet"], check=True, capture_output=True)
        outs.append(read_all(out))
    assert_bit_identical(outs[0][0], outs[1][0])
    assert_bit_identical(outs[0][1], outs[1][1])


@pytest.mark.parametrize("loading,timestep", [(name, None) for name in sorted(LOADINGS)]
                         + [("strain_rate", STIFFNESS), ("cyclic_undrained", STIFFNESS)],
                         ids=sorted(LOADINGS) + ["strain_rate_stiffness", "cyclic_undrained_stiffness"])
def test_sigkill_then_resume_is_bit_identical(sample, tmp_path, loading, timestep):
    steps = 40000
    reference = tmp_path / "ref.h5"
    cfg = run_config(tmp_path, steps=steps, checkpoint_seconds=0.05, loading=loading, timestep=timestep)
    # The kill comes at a fraction of the uninterrupted run's wall time, so
    # that a faster engine or machine still kills it mid-run.
    run_seconds = timed_run(cfg, sample, reference)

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
    if timestep is not None:
        assert len(set(series["dt"])) > 1, "the step never changed: a weak test"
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
    cfg = run_config(tmp_path, steps=120000, checkpoint_seconds=0.0)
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
    cfg = run_config(tmp_path, steps=120000, checkpoint_seconds=0.0)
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
    cfg = run_config(tmp_path, steps=120000, checkpoint_seconds=0.0)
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


def test_sighup_writes_a_checkpoint_that_resumes_to_the_same_bits(sample, tmp_path):
    """SIGHUP (a closed terminal, a batch system's hangup) ends a run as
    SIGTERM and SIGINT do: a checkpoint, said so on stderr, and the resumed
    run ends as an uninterrupted one."""
    steps = 20000
    cfg = run_config(tmp_path, steps=steps, checkpoint_seconds=300.0)
    reference = tmp_path / "ref.h5"
    seconds = timed_run(cfg, sample, reference)
    out = tmp_path / "hup.h5"
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    time.sleep(0.4 * seconds)  # (mid-run on a machine of any speed)
    proc.send_signal(signal.SIGHUP)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGHUP, err
    checkpoint = Path(str(out) + ".checkpoint")
    assert "stopped by SIGHUP" in err and f"checkpoint {checkpoint} written" in err, err
    with h5py.File(checkpoint, "r") as f:
        assert 0 < int(f["resume"].attrs["step"]) < steps
    subprocess.run([str(DEM), "run", str(cfg), "-o", str(out), "--resume", "--quiet"], check=True,
                   capture_output=True)
    for a, b in zip(read_all(reference), read_all(out)):
        assert_bit_identical(a, b)


# ---------------------------------------------------------------- checkpoints that lie (issue 29)

def edit_final(f):
    v = f["final/particles/velocity"]
    v[0, 0] = v[0, 0] + 1e-9


def remove_series_rows(f):
    for name in list(f["series"]):
        data, attrs = f["series"][name][()], dict(f["series"][name].attrs)
        del f["series"][name]
        f["series"].create_dataset(name, data=data[:-3])
        f["series"][name].attrs.update(attrs)
    for k, v in dict(f["series"].attrs).items():
        f["series"].attrs[k] = v


EDITS = {
    # name: (edit, reseal the checksum afterwards, what the refusal says)
    "edited /final": (edit_final, False, "checksum mismatch"),
    "series rows removed": (remove_series_rows, False, "checksum mismatch"),
    "another engine version": (lambda f: f.attrs.__setitem__("engine_version", "0.9.0"), False,
                               "checksum mismatch"),
    "another format": (lambda f: f.attrs.__setitem__("format", 1), True, "checkpoint format 1"),
    "no checksum": (lambda f: f.attrs.__delitem__("checksum"), False, "no checksum"),
}


@pytest.fixture(scope="module")
def stopped_run(sample, tmp_path_factory):
    """A run stopped by SIGINT (its checkpoint) and the same run from the
    start to its end (what --resume-if-matching must give when it starts over)."""
    d = tmp_path_factory.mktemp("stopped")
    cfg = run_config(d, steps=30000, checkpoint_seconds=300.0)
    fresh = d / "fresh.h5"
    seconds = timed_run(cfg, sample, fresh)
    out = d / "o.h5"
    proc = subprocess.Popen([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    time.sleep(0.4 * seconds)  # (mid-run on a machine of any speed)
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=60)
    assert proc.returncode == 128 + signal.SIGINT, "the run ended before the signal; raise its step count"
    return cfg, Path(str(out) + ".checkpoint"), fresh


def copy_checkpoint(stopped_run, d):
    cfg, checkpoint, _ = stopped_run
    out = d / "o.h5"
    Path(str(out) + ".checkpoint").write_bytes(checkpoint.read_bytes())
    return out, Path(str(out) + ".checkpoint")


@pytest.mark.parametrize("edit", sorted(EDITS))
def test_an_edited_checkpoint_is_refused(sample, stopped_run, tmp_path, edit):
    """--resume: one line naming the checkpoint and how to continue; the
    workflow's --resume-if-matching: one line, then the run starts over and
    ends as a fresh one."""
    from engine_checksum import reseal
    cfg, _, fresh = stopped_run
    out, checkpoint = copy_checkpoint(stopped_run, tmp_path)
    change, resealed, needle = EDITS[edit]
    with h5py.File(checkpoint, "r+") as f:
        change(f)
    if resealed:
        reseal(checkpoint)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--resume",
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert f"checkpoint {checkpoint} cannot be resumed" in lines[0] and needle in lines[0], lines[0]
    assert "delete it, or use --restart" in lines[0] and "sample:" not in lines[0], lines[0]
    assert not out.exists() and checkpoint.exists()
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                        "--resume-if-matching", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "starting from the sample" in lines[0], r.stderr
    for a, b in zip(read_all(fresh), read_all(out)):
        assert_bit_identical(a, b)


def test_a_truncated_checkpoint_does_not_block_the_workflow(sample, stopped_run, tmp_path):
    """It used to fail every retry with a message that named neither the
    checkpoint nor what to do."""
    cfg, _, fresh = stopped_run
    out, checkpoint = copy_checkpoint(stopped_run, tmp_path)
    truncated = checkpoint.read_bytes()[: checkpoint.stat().st_size // 2]
    checkpoint.write_bytes(truncated)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--resume",
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert f"checkpoint {checkpoint} cannot be resumed" in r.stderr and "--restart" in r.stderr, r.stderr
    for _ in range(2):  # (as a workflow's retries: each one succeeds)
        checkpoint.write_bytes(truncated)
        r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out),
                            "--resume-if-matching", "--quiet"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "truncated" in lines[0] and "starting from the sample" in lines[0], r.stderr
        for a, b in zip(read_all(fresh), read_all(out)):
            assert_bit_identical(a, b)


def test_another_engine_version_in_the_same_format_resumes_and_says_so(sample, stopped_run, tmp_path):
    from engine_checksum import reseal
    cfg, _, fresh = stopped_run
    out, checkpoint = copy_checkpoint(stopped_run, tmp_path)
    with h5py.File(checkpoint, "r+") as f:
        f.attrs["engine_version"] = "0.9.0"
    reseal(checkpoint)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--resume",
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "written by engine 0.9.0" in r.stderr and "is the same: resuming it" in r.stderr, r.stderr
    for a, b in zip(read_all(fresh), read_all(out)):
        assert_bit_identical(a, b)


def test_restart_ignores_the_checkpoint(sample, stopped_run, tmp_path):
    cfg, _, fresh = stopped_run
    out, checkpoint = copy_checkpoint(stopped_run, tmp_path)
    r = subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--restart",
                        "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert not checkpoint.exists()
    for a, b in zip(read_all(fresh), read_all(out)):
        assert_bit_identical(a, b)
    r = subprocess.run([str(DEM), "run", str(cfg), "-o", str(out), "--restart"], capture_output=True, text=True)
    assert r.returncode == 1 and "give --sample" in r.stderr


def test_resume_continues_with_the_stored_time_step(sample, stopped_run, tmp_path):
    """The checkpoint's dt, not the one the config would compute, is the
    resumed run's (an adaptive step changes during a run)."""
    from engine_checksum import reseal
    cfg, _, fresh = stopped_run
    out, checkpoint = copy_checkpoint(stopped_run, tmp_path)
    with h5py.File(checkpoint, "r+") as f:
        dt = float(f["resume"].attrs["dt"])
        f["resume"].attrs["dt"] = dt / 2
        step, t0 = int(f["resume"].attrs["step"]), float(f["resume"].attrs["time"])
    reseal(checkpoint)
    subprocess.run([str(DEM), "run", str(cfg), "-o", str(out), "--resume", "--quiet"], check=True,
                   capture_output=True)
    with h5py.File(out, "r") as f:
        steps, times = f["series/step"][()], f["series/time"][()]
        assert float(f["final"].attrs["dt"]) == dt / 2
    with h5py.File(fresh, "r") as f:
        fresh_times = f["series/time"][()]
    after = steps > step
    assert after.any()
    expected = t0 + (steps[after] - step) * (dt / 2)
    assert abs(times[after] - expected).max() <= 1e-9 * expected.max()
    assert abs(times[~after] - fresh_times[:(~after).sum()]).max() == 0.0


@pytest.mark.parametrize("timestep", [None, STIFFNESS], ids=["rayleigh", "stiffness"])
def test_a_run_stopped_early_is_the_prefix_of_the_whole_run(sample, tmp_path, timestep):
    """The rate study's stopped slow factors rest on this: a run to eps_dev h
    gives, row for row, the bits of the first h of a longer run."""
    outs = {}
    for end in (0.002, 0.005):
        doc = {"control": LOADINGS["strain_rate"], "stop": {"eps_dev": end},
               "output": {"every_strain": 1e-4}, "measure": ["fabric"]}
        if timestep is not None:
            doc["timestep"] = timestep
        cfg = write_json(tmp_path / f"to{end}.json", doc)
        out = tmp_path / f"to{end}.h5"
        subprocess.run([str(DEM), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                       check=True, capture_output=True)
        outs[end] = read_all(out)[0]
    short, whole = outs[0.002], outs[0.005]
    rows = len(short["step"])
    assert 10 < rows < len(whole["step"]) and short["eps_dev"][-1] >= 0.002
    for column, values in short.items():
        assert values.tobytes() == whole[column][:rows].tobytes(), f"{column} differs from the longer run's"
