"""Whether two results directories hold the same science: every sample and
run file with the same datasets and attributes bit for bit, and the same
onset tables, wall-clock fields aside (they record how long a job took, not
what it computed).

    python3 -m quicksand_analysis same-results DIR_A DIR_B [--under samples runs ...]

A kill-and-resume, a cluster run or another thread count must give the same
results as an uninterrupted local run: this is the check.
"""

import csv
import os

from quicksand_analysis.errors import AnalysisError

WALL_CLOCK = frozenset({"wall_seconds", "prepare_seconds", "seconds", "engine_build"})
"""Datasets and attributes that time a job or name the build that ran it
(its commit); they differ from run to run, not in what was computed."""

OF_THE_WHOLE_FILE = frozenset({"checksum"})
"""Attributes computed over the whole file, wall-clock fields included (what
they cover is compared item by item)."""

TABLE_DROP = frozenset({"wall_seconds", "file"})
"""Onset-table columns that time a job or name where its file was."""

DEFAULT_UNDER = ("samples", "runs")


def _h5_contents(path):
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name.rsplit("/", 1)[-1] not in WALL_CLOCK:
                out[name] = obj[()].tobytes()
            for key, value in obj.attrs.items():
                if key not in WALL_CLOCK and key not in OF_THE_WHOLE_FILE:
                    out[f"{name}@{key}"] = repr(value)
        visit("/", f)
        f.visititems(visit)
    return out


def _table(path):
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        return []
    keep = [k for k, name in enumerate(rows[0]) if name not in TABLE_DROP]
    return [[row[k] for k in keep if k < len(row)] for row in rows]


def _files(root, under):
    found = {}
    for sub in under:
        base = os.path.join(root, sub)
        for dirpath, _, names in os.walk(base):
            for name in names:
                if ".tmp." in name:
                    continue
                if name.endswith(".h5") or name == "onsets.csv" or name.endswith("claims_matrix.csv"):
                    full = os.path.join(dirpath, name)
                    found[os.path.relpath(full, root)] = full
    for name in ("onsets.csv",):
        full = os.path.join(root, name)
        if os.path.isfile(full):
            found[name] = full
    return found


def differences(dir_a, dir_b, under=DEFAULT_UNDER):
    """Human-readable differences between two results directories (empty: the same)."""
    for d in (dir_a, dir_b):
        if not os.path.isdir(d):
            raise AnalysisError(f"{d}: no such directory")
    a, b = _files(dir_a, under), _files(dir_b, under)
    out = [f"{name}: only in {dir_a}" for name in sorted(a.keys() - b.keys())]
    out += [f"{name}: only in {dir_b}" for name in sorted(b.keys() - a.keys())]
    for name in sorted(a.keys() & b.keys()):
        if name.endswith(".csv"):
            if _table(a[name]) != _table(b[name]):
                out.append(f"{name}: the tables differ")
            continue
        ca, cb = _h5_contents(a[name]), _h5_contents(b[name])
        if ca.keys() != cb.keys():
            out.append(f"{name}: different datasets or attributes "
                       f"({sorted(ca.keys() ^ cb.keys())[:3]})")
            continue
        changed = [k for k in ca if ca[k] != cb[k]]
        if changed:
            out.append(f"{name}: {len(changed)} differ, e.g. {changed[0]}")
    if not a and not b:
        out.append(f"no result files under {', '.join(under)} in either directory")
    return out
