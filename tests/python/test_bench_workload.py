"""`dem bench --workload`: the real job types timed beside the synthetic
figure. Its accounting must add up: the shear run's parts (stepping, rows,
snapshots, checkpoints, final write, setup) sum to its wall time, its
whole-job cost is at least its steps' cost, the rows and snapshots are the
ones its schedule asks for, and the preparation trial reaches its porosity
in one trial; the scratch files are gone afterwards."""
import os
import re
import subprocess
import tempfile

import pytest

from engine_samples import DEM, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    sample = prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [80, 160, 80], seed=5)
    before = set(os.listdir(tempfile.gettempdir()))
    out = subprocess.run([str(DEM), "bench", "--sample", str(sample), "--steps", "100", "--workload"],
                         capture_output=True, text=True, check=True, timeout=600).stdout
    return out, before


def numbers(line, *names):
    return [float(re.search(rf"{name} ([0-9.]+)", line).group(1)) for name in names]


def test_the_shear_jobs_parts_add_up(output):
    out, _ = output
    line = next(l for l in out.splitlines() if l.startswith("workload shear  "))
    whole, steps_alone = (float(x) for x in re.findall(r"ns_per_particle_step ([0-9.]+) \(whole job\), ([0-9.]+)", line)[0])
    assert whole >= steps_alone > 0
    wall = float(re.search(r"wall ([0-9.]+) s", line).group(1))
    parts = [float(x) for x in re.findall(r"(?:stepping|rows|snapshots|checkpoints|write|setup) ([0-9.]+)", line)]
    assert len(parts) == 6 and sum(parts) == pytest.approx(wall, abs=0.011)
    rows = int(re.search(r"(\d+) rows", line).group(1))
    # Fine rows every 1e-5 to 0.01, then every 1e-3 to 0.02, and the first: ~1011.
    assert 1000 <= rows <= 1020
    assert int(re.search(r"(\d+) snapshots", line).group(1)) == 7
    phases = next(l for l in out.splitlines() if l.startswith("workload shear phases_us_per_step"))
    assert sum(numbers(phases, "kick_drift_region", "between_regions", "force_region")) > 0


def test_the_preparation_trial_reaches_its_porosity(output):
    out, before = output
    line = next(l for l in out.splitlines() if l.startswith("workload prepare  "))
    assert numbers(line, "ns_per_particle_step")[0] > 0
    assert int(re.search(r"trials (\d+)", line).group(1)) == 1
    porosity, target = (float(x) for x in re.search(r"porosity ([0-9.]+) \(target ([0-9.]+)\)", line).groups())
    assert abs(porosity - target) < 2e-3
    leftovers = [f for f in set(os.listdir(tempfile.gettempdir())) - before if f.startswith("quicksand_bench_")]
    assert not leftovers
