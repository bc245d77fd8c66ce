"""Small samples prepared by the engine for the tests that run it (the dem
CLI at build/bin/dem, isotropic 100 kPa)."""
import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DEM = ROOT / "build" / "bin" / "dem"


def prepare_sample(directory, diameters, counts, seed, compaction_friction=0.3, dem=DEM, name="s.h5"):
    """`dem prepare` of the given size distribution into directory/name; its path."""
    directory = Path(directory)
    cfg = directory / (Path(name).stem + "_prep.json")
    cfg.write_text(json.dumps({
        "particles": {"diameters": list(diameters), "counts": list(counts)},
        "mean_stress": 1e5, "seed": seed, "prepare": {"compaction_friction": compaction_friction},
    }))
    out = directory / name
    subprocess.run([str(dem), "prepare", str(cfg), "-o", str(out), "--quiet"], check=True, capture_output=True)
    return out


def interrupt_at_first_checkpoint(cfg, sample, out, dem=DEM, sig=None, timeout=60):
    """Start `dem run` (quiet), wait until it has written its first checkpoint,
    stop it with `sig` (SIGINT by default: it checkpoints again and exits);
    returns (returncode, stderr). The checkpoint is `out` + ".checkpoint"."""
    import signal
    import time

    checkpoint = Path(str(out) + ".checkpoint")
    proc = subprocess.Popen([str(dem), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + timeout
    while not checkpoint.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGINT if sig is None else sig)
    _, err = proc.communicate(timeout=timeout)
    return proc.returncode, err


def timed_run(cfg, sample, out, dem=DEM):
    """An uninterrupted, quiet `dem run` to its end; its wall time in seconds
    (what a test interrupting the same run scales its moments by)."""
    import time

    started = time.time()
    subprocess.run([str(dem), "run", str(cfg), "--sample", str(sample), "-o", str(out), "--quiet"],
                   check=True, capture_output=True)
    return time.time() - started
