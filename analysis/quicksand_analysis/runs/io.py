"""Read quicksand run files (HDF5, docs/file_formats.md) into tidy DataFrames.

A run file holds ``/series/NAME`` datasets of equal length (one entry per
output), root attributes ``config`` (JSON), ``engine_version``, ``threads``,
``wall_seconds`` and a ``/final`` sample group. One run becomes a ``Run``:
a DataFrame with one row per output (``strain`` split into ``e1, e2, e3``;
``stress`` into ``s11, s22, s33, s12, s13, s23``; all SI units, Pa for
stress) plus ``RunMeta``.

The strain-path name and the sample porosity of a run come from the optional
free-form ``"meta"`` object of the ``config`` attribute, e.g.
``{"meta": {"path": "UTC", "porosity": 0.425, "sample": "n0.425"}}``; when
absent, from the file name ``{PATH}_n{POROSITY}.h5``; failing that, the path
is inferred from the control's strain rates (UTC/UPS ratios) and the porosity
is the first value of the porosity series.
"""

import dataclasses
import json
import math
import os
import re

import numpy as np
import pandas as pd

from quicksand_analysis.errors import AnalysisError

REQUIRED_SERIES = ("step", "time", "strain", "stress", "p", "q", "eps_dev",
                   "f_sliding", "RF", "Z")
"""Series the analysis needs; a run file without any of them is rejected."""

OPTIONAL_SERIES = ("eps_vol", "porosity", "contacts", "sliding", "Z_mech",
                   "RF_mech", "kinetic_energy", "unbalanced_force", "inertial_number", "dt")
"""The rest of a run file's standard series; read when present (the engine writes them all)."""

STRAIN_COLUMNS = ("e1", "e2", "e3")
STRESS_COLUMNS = {"s11": (0, 0), "s22": (1, 1), "s33": (2, 2),
                  "s12": (0, 1), "s13": (0, 2), "s23": (1, 2)}

FILE_NAME_PATTERN = re.compile(r"^(?P<path>.+)_n(?P<porosity>\d*\.\d+|\d+)\.h5$")
"""``{PATH}_n{POROSITY}.h5``, e.g. ``UTC_n0.425.h5``."""

PAPER_PATHS = ("UTC", "UPS")
"""The paper's strain paths, in the paper's order; other paths sort after them."""

KNOWN_PATH_RATES = {"UTC": (1.0, -0.5, -0.5), "UPS": (1.0, 0.0, -1.0)}
"""Principal strain-rate ratios of the paper's two undrained paths (constant volume)."""


@dataclasses.dataclass
class RunMeta:
    """What a run is (strain path, sample) and how it was made."""

    file: str
    path: str
    porosity: float
    sample: str
    meta_source: str          # "config", "file name" or "inferred"
    config: dict
    engine_version: str | None
    threads: int | None
    wall_seconds: float | None
    final_porosity: float | None

    @property
    def label(self):
        """Short human label, e.g. ``UTC n = 0.425``."""
        return f"{self.path} {porosity_label(self.porosity)}"


@dataclasses.dataclass
class Run:
    """One run file: its series (one row per output) and metadata."""

    data: pd.DataFrame
    meta: RunMeta


def path_sort_key(path):
    """UTC, UPS first (the paper's order), then any other path alphabetically."""
    upper = str(path).upper()
    rank = PAPER_PATHS.index(upper) if upper in PAPER_PATHS else len(PAPER_PATHS)
    return (rank, str(path))


def porosity_label(porosity):
    """Legend text for a porosity, as in the paper: ``n = 0.425``."""
    return f"n = {porosity:.3f}"


def _attr(obj, name):
    """An HDF5 attribute as a Python value (bytes -> str, 0-d arrays -> scalars)."""
    if name not in obj.attrs:
        return None
    value = obj.attrs[name]
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.reshape(-1)[0]
    if isinstance(value, bytes):
        value = value.decode("utf-8", errors="replace")
    if isinstance(value, np.generic):
        value = value.item()
    return value


def _parse_config(text, file):
    if text is None:
        return {}
    try:
        config = json.loads(text)
    except (TypeError, ValueError) as exc:
        raise AnalysisError(f"{file}: attribute 'config' is not valid JSON ({exc})") from None
    if not isinstance(config, dict):
        raise AnalysisError(f"{file}: attribute 'config' is not a JSON object")
    return config


def _infer_path_from_rates(config):
    """UTC/UPS from the control's principal strain rates, or None."""
    control = config.get("control")
    if not isinstance(control, dict) or control.get("type") != "strain_rate":
        return None
    rates = control.get("rates")
    try:
        rates = np.asarray(rates, dtype=float).reshape(3)
    except (TypeError, ValueError):
        return None
    if rates[0] == 0:
        return None
    for name, ratios in KNOWN_PATH_RATES.items():
        if np.allclose(rates / rates[0], ratios, atol=1e-9):
            return name
    return None


def _resolve_identity(file, config, porosity_series):
    """(path, porosity, sample, source) from config meta, file name, or inference."""
    meta = config.get("meta")
    meta = meta if isinstance(meta, dict) else {}
    match = FILE_NAME_PATTERN.match(os.path.basename(file))
    path = meta.get("path")
    porosity = meta.get("porosity")
    source = "config"
    if path is None or porosity is None:
        source = "file name" if match else "inferred"
    if path is None:
        path = match.group("path") if match else _infer_path_from_rates(config)
    if porosity is None:
        if match:
            porosity = float(match.group("porosity"))
        elif porosity_series is not None and porosity_series.size:
            porosity = float(porosity_series[0])
    if path is None or porosity is None:
        raise AnalysisError(
            f"{file}: cannot tell the strain path and porosity: no config 'meta' "
            "object and the file name is not {PATH}_n{POROSITY}.h5")
    try:
        porosity = float(porosity)
    except (TypeError, ValueError):
        raise AnalysisError(f"{file}: config meta 'porosity' is not a number: {porosity!r}") from None
    if not math.isfinite(porosity) or not 0 < porosity < 1:
        raise AnalysisError(f"{file}: porosity {porosity} is not between 0 and 1")
    sample = str(meta.get("sample", f"n{porosity:.3f}"))
    return str(path), porosity, sample, source


def _read_series(series, file):
    """All series as 1-D/2-D/3-D arrays, checked for presence and equal length."""
    missing = [name for name in REQUIRED_SERIES if name not in series]
    if missing:
        raise AnalysisError(f"{file}: missing dataset(s) /series/{', /series/'.join(missing)}")
    arrays = {}
    for name, item in series.items():
        if not hasattr(item, "shape"):
            continue
        try:
            arrays[name] = np.asarray(item[()])
        except (OSError, RuntimeError) as exc:
            raise AnalysisError(f"{file}: cannot read /series/{name} ({exc})") from None
    lengths = {name: (a.shape[0] if a.ndim else None) for name, a in arrays.items()}
    n = lengths["step"]
    unequal = sorted(name for name, length in lengths.items()
                     if name in REQUIRED_SERIES + OPTIONAL_SERIES and length != n)
    if n is None or unequal:
        raise AnalysisError(f"{file}: /series datasets differ in length "
                            f"(step has {n}; {', '.join(unequal) or 'step'} differ)")
    if n == 0:
        raise AnalysisError(f"{file}: /series is empty (no outputs)")
    if arrays["strain"].shape != (n, 3):
        raise AnalysisError(f"{file}: /series/strain has shape {arrays['strain'].shape}, expected ({n}, 3)")
    if arrays["stress"].shape != (n, 3, 3):
        raise AnalysisError(f"{file}: /series/stress has shape {arrays['stress'].shape}, expected ({n}, 3, 3)")
    return arrays, n


def _frame(arrays, n):
    columns = {}
    for name, a in arrays.items():
        if name == "strain":
            for k, col in enumerate(STRAIN_COLUMNS):
                columns[col] = a[:, k].astype(float)
        elif name == "stress":
            for col, (i, j) in STRESS_COLUMNS.items():
                columns[col] = a[:, i, j].astype(float)
        elif a.ndim == 1 and a.shape[0] == n:
            columns[name] = a
    return pd.DataFrame(columns)


def read_run(file):
    """Read one run file into a ``Run``; raises ``AnalysisError`` naming the problem."""
    import h5py  # imported here so `--help` works without HDF5

    file = os.fspath(file)
    if not os.path.exists(file):
        raise AnalysisError(f"{file}: no such file")
    try:
        h5 = h5py.File(file, "r")
    except OSError as exc:
        raise AnalysisError(f"{file}: not a readable HDF5 file ({str(exc).splitlines()[0]})") from None
    with h5:
        series = h5.get("series")
        if series is None or not isinstance(series, h5py.Group):
            raise AnalysisError(f"{file}: no /series group (not a quicksand run file?)")
        arrays, n = _read_series(series, file)
        config = _parse_config(_attr(h5, "config"), file)
        final = h5.get("final")
        final_porosity = _attr(final, "porosity") if isinstance(final, h5py.Group) else None
        threads = _attr(h5, "threads")
        wall = _attr(h5, "wall_seconds")
        version = _attr(h5, "engine_version")
    path, porosity, sample, source = _resolve_identity(file, config, arrays.get("porosity"))
    meta = RunMeta(
        file=file, path=path, porosity=porosity, sample=sample, meta_source=source,
        config=config, engine_version=None if version is None else str(version),
        threads=None if threads is None else int(threads),
        wall_seconds=None if wall is None else float(wall),
        final_porosity=None if final_porosity is None else float(final_porosity))
    return Run(data=_frame(arrays, n), meta=meta)


def read_runs(files):
    """Read several run files; rejects two runs with the same (path, porosity)."""
    runs = [read_run(f) for f in files]
    if not runs:
        raise AnalysisError("no run files given")
    seen = {}
    for run in runs:
        key = (run.meta.path, round(run.meta.porosity, 6))
        if key in seen:
            raise AnalysisError(f"{run.meta.file}: same path and porosity ({run.meta.label}) "
                                f"as {seen[key]}")
        seen[key] = run.meta.file
    return sorted(runs, key=lambda r: (path_sort_key(r.meta.path), -r.meta.porosity))


def long_frame(runs):
    """All runs in one long DataFrame with leading columns path, porosity, sample, file.

    ``porosity`` is the sample's (nominal) porosity; the measured series is
    renamed ``porosity_series``.
    """
    frames = []
    for run in runs:
        df = run.data.rename(columns={"porosity": "porosity_series"})
        df.insert(0, "file", run.meta.file)
        df.insert(0, "sample", run.meta.sample)
        df.insert(0, "porosity", run.meta.porosity)
        df.insert(0, "path", run.meta.path)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def read_long(files):
    """Convenience: ``long_frame(read_runs(files))``."""
    return long_frame(read_runs(files))
