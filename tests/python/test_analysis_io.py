"""Reading run files (docs/file_formats.md) and their metadata; clean errors for bad files."""

import json

import h5py
import numpy as np
import pytest

from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.io import long_frame, read_run, read_runs
from synthetic_runs import paper_like_curves, write_run


def _write(file, path="UTC", porosity=0.425, **kw):
    c = paper_like_curves("UTC", 0.425)
    return write_run(str(file), c["eps"], c["q"], c["p"], c["RF"], c["f"], path=path,
                     porosity=porosity, **kw)


def test_reads_series_and_metadata_from_config(tmp_path):
    run = read_run(_write(tmp_path / "whatever.h5", path="UPS", porosity=0.411))
    df, m = run.data, run.meta
    assert (m.path, m.porosity, m.sample, m.meta_source) == ("UPS", 0.411, "n0.411", "config")
    assert m.engine_version == "0.0.0-synthetic" and m.threads == 1 and m.wall_seconds == 12.5
    assert m.final_porosity == pytest.approx(0.411)
    for col in ("e1", "e2", "e3", "s11", "s22", "s33", "s12", "s13", "s23", "p", "q",
                "eps_dev", "RF", "Z", "Z_mech", "RF_mech", "inertial_number"):
        assert col in df.columns
    assert "strain" not in df.columns and "stress" not in df.columns
    assert len(df) == len(paper_like_curves("UTC", 0.425)["eps"])
    # principal stresses written for UPS have mean p
    assert np.allclose((df.s11 + df.s22 + df.s33) / 3, df.p)


def test_file_name_fallback(tmp_path):
    run = read_run(_write(tmp_path / "UPS_n0.408.h5", path="UPS", porosity=0.999 - 0.5, meta=False))
    assert (run.meta.path, run.meta.porosity, run.meta.meta_source) == ("UPS", 0.408, "file name")


def test_inferred_from_rates_and_series(tmp_path):
    run = read_run(_write(tmp_path / "custom.h5", path="UPS", porosity=0.4123, meta=False))
    assert (run.meta.path, run.meta.porosity, run.meta.meta_source) == ("UPS", 0.4123, "inferred")


def test_unidentifiable_run_is_an_error(tmp_path):
    f = _write(tmp_path / "custom.h5", meta=False, config={"control": {"type": "none"}},
               drop=("porosity",))
    with pytest.raises(AnalysisError, match="custom.h5: cannot tell the strain path"):
        read_run(f)


def test_missing_dataset_is_named(tmp_path):
    f = _write(tmp_path / "UTC_n0.425.h5", drop=("RF",))
    with pytest.raises(AnalysisError, match=r"UTC_n0.425.h5: missing dataset\(s\) /series/RF"):
        read_run(f)


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(AnalysisError, match="nope.h5: no such file"):
        read_run(tmp_path / "nope.h5")
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"this is not hdf5\n" * 10)
    with pytest.raises(AnalysisError, match="bad.h5: not a readable HDF5 file"):
        read_run(bad)
    empty = tmp_path / "empty.h5"
    with h5py.File(empty, "w"):
        pass
    with pytest.raises(AnalysisError, match="no /series group"):
        read_run(empty)


def test_unequal_lengths_and_shapes(tmp_path):
    f = _write(tmp_path / "a.h5")
    with h5py.File(f, "a") as h5:
        del h5["series/q"]
        h5["series/q"] = np.zeros(5)
    with pytest.raises(AnalysisError, match="differ in length.*q"):
        read_run(f)
    f = _write(tmp_path / "b.h5")
    with h5py.File(f, "a") as h5:
        n = h5["series/step"].shape[0]
        del h5["series/strain"]
        h5["series/strain"] = np.zeros((n, 2))
    with pytest.raises(AnalysisError, match="strain has shape"):
        read_run(f)


def test_bad_config_json(tmp_path):
    f = _write(tmp_path / "UTC_n0.425.h5")
    with h5py.File(f, "a") as h5:
        h5.attrs["config"] = "{not json"
    with pytest.raises(AnalysisError, match="'config' is not valid JSON"):
        read_run(f)


def test_bytes_attributes(tmp_path):
    f = _write(tmp_path / "x.h5")
    with h5py.File(f, "a") as h5:
        h5.attrs["config"] = np.bytes_(json.dumps({"meta": {"path": "UTC", "porosity": 0.419}}))
    assert read_run(f).meta.porosity == 0.419


def test_long_frame_and_duplicates(tmp_path):
    a = _write(tmp_path / "a.h5", path="UTC", porosity=0.425)
    b = _write(tmp_path / "b.h5", path="UPS", porosity=0.425)
    runs = read_runs([a, b])
    df = long_frame(runs)
    assert list(df.columns[:4]) == ["path", "porosity", "sample", "file"]
    assert set(df.path) == {"UTC", "UPS"} and len(df) == 2 * len(runs[0].data)
    c = _write(tmp_path / "c.h5", path="UTC", porosity=0.425)
    with pytest.raises(AnalysisError, match="same path and porosity"):
        read_runs([a, c])
