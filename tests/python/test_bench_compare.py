"""bench/compare.py end to end with quicksand alone (the peers are optional
Debian packages): one row per thread count from `dem bench`, ratios against
itself of 1, and on two threads the note of how far apart the cores ran."""
import json
import math
import subprocess
import sys

import pytest

from engine_samples import DEM, ROOT, prepare_sample

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")


def run_compare(sample, work, *args):
    """compare.py on `sample` with quicksand alone, its workdir `work`."""
    return subprocess.run([sys.executable, str(ROOT / "bench" / "compare.py"), "--sample", str(sample),
                           "--codes", "quicksand", "--dem", str(DEM), "--workdir", str(work), *args],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [80, 160, 80], seed=7)


def test_compare_reports_quicksand_on_one_and_two_threads(sample, tmp_path):
    out = tmp_path / "compare.json"
    r = run_compare(sample, tmp_path / "work", "--threads", "1", "2", "--repeat", "2", "--steps", "20",
                    "--json", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    result = json.loads(out.read_text())
    rows = {row["threads"]: row for row in result["results"] if row["code"] == "quicksand"}
    assert sorted(rows) == [1, 2], result
    for threads, row in rows.items():
        assert row["particles"] == 320
        assert row["ns"] > 0 and math.isfinite(row["ns"])
        assert row["ratio_to_quicksand"] == 1.0
        # steps/s and ns per particle-step describe the same timing.
        assert row["steps_per_s"] == pytest.approx(1e9 / (row["ns"] * row["particles"]), rel=0.01)
    # Two runs each: the row keeps the fastest, with the median of them all.
    for row in rows.values():
        assert len(row["ns_every_run"]) == 2 and row["ns"] == min(row["ns_every_run"])
        assert row["ns_median"] == pytest.approx(sum(row["ns_every_run"]) / 2)
    assert "core_to_core_ns" not in rows[1]
    assert rows[2]["core_to_core_ns"] > 1.0
    assert any("quicksand on 2 threads: its cores were" in n for n in result["notes"]), result["notes"]
    assert "cores were" in r.stdout


def test_compare_runs_the_tiled_sample_when_asked(sample, tmp_path):
    out = tmp_path / "compare.json"
    r = run_compare(sample, tmp_path / "work", "--replicate", "2", "--repeat", "1", "--steps", "10",
                    "--json", str(out))
    assert r.returncode == 0, r.stdout + r.stderr
    result = json.loads(out.read_text())
    assert result["replicate"] == 2
    assert [row["particles"] for row in result["results"]] == [8 * 320]
    assert "2560 spheres (the sample tiled 2^3)" in r.stdout
    # The peers' export is tiled the same way.
    assert json.loads((tmp_path / "work" / "params.json").read_text())["particles"] == 2560


@pytest.mark.parametrize("k", ["0", "65"])
def test_compare_refuses_a_tiling_dem_bench_would_refuse_before_writing_anything(sample, tmp_path, k):
    work = tmp_path / "work"
    r = run_compare(sample, work, "--replicate", k)
    assert r.returncode != 0
    assert r.stderr.strip() == f"compare: --replicate must be between 1 and 64, got {k}"
    assert not work.exists()
