"""same-results (analysis/quicksand_analysis/same_results.py): two results
directories hold the same science when their samples and runs agree bit for
bit, whatever build (commit) or wall time made them."""

import h5py
import numpy as np

from quicksand_analysis.same_results import differences


def _run(path, values, build, wall):
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as f:
        f.create_dataset("series/p", data=np.asarray(values, float))
        f.attrs["engine_build"] = build
        f.attrs["engine_version"] = "1.0.0"
        f.attrs["wall_seconds"] = wall


def test_the_build_and_the_wall_time_are_not_results(tmp_path):
    _run(tmp_path / "a/runs/r.h5", [1.0, 2.0], "quicksand 1.0.0 (v1.0.0-2-gaaaaaaa)", 1.5)
    _run(tmp_path / "b/runs/r.h5", [1.0, 2.0], "quicksand 1.0.0 (v1.0.0-9-gbbbbbbb)", 7.0)
    assert differences(str(tmp_path / "a"), str(tmp_path / "b")) == []


def test_a_changed_bit_and_a_changed_version_are(tmp_path):
    _run(tmp_path / "a/runs/r.h5", [1.0, 2.0], "x", 1.0)
    _run(tmp_path / "b/runs/r.h5", [1.0, np.nextafter(2.0, 3.0)], "x", 1.0)
    (found,) = differences(str(tmp_path / "a"), str(tmp_path / "b"))
    assert "runs/r.h5" in found and "series/p" in found
    with h5py.File(tmp_path / "b/runs/r.h5", "a") as f:
        f["series/p"][...] = [1.0, 2.0]
        f.attrs["engine_version"] = "1.0.1"
    (found,) = differences(str(tmp_path / "a"), str(tmp_path / "b"))
    assert "engine_version" in found
