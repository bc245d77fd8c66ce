"""Snapshots of particles and contacts stored in run files (docs/file_formats.md).

Layout: ``/snapshots/NNNNN`` (00000, 00001, ...) with attributes ``step``,
``time``, ``eps_dev``, ``RF`` and datasets ``h`` (3 x 3, columns = cell
vectors), ``position`` (N x 3, wrapped into the cell), ``radius`` (N),
``velocity``, ``angular_velocity`` (N x 3) and, for the C contacts,
``pairs`` (C x 2), ``branch`` (C x 3, centre of i to the centre of j's
periodic image), ``normal_force`` (C), ``tangential_force`` (C x 3, on i),
``sliding`` (C, int8).

``list_snapshots`` checks the layout (names, shapes) without reading the
arrays; ``read_snapshot`` loads one; ``select_snapshot`` picks one by
number or by state (start, RF minimum, end). Both the XDMF sidecar
(``xdmf``) and the force-chain pictures (``force_chains``) use this module.
"""

import dataclasses
import os
import re

import numpy as np

from quicksand_analysis.errors import AnalysisError

GROUP = "snapshots"
NAME_PATTERN = re.compile(r"^\d{5}$")
ATTRIBUTES = ("step", "time", "eps_dev", "RF")
PARTICLE_REQUIRED = ("position", "radius")
CONTACT_REQUIRED = ("pairs", "branch", "normal_force", "sliding")
CONTACT_OPTIONAL = ("tangential_force",)
STATES = ("start", "rf_min", "end")
"""Named states: the first snapshot, the one closest to the RF minimum of the
series, the last snapshot."""

STATE_LABELS = {"start": "start", "rf_min": "RF minimum", "end": "end"}


@dataclasses.dataclass(frozen=True)
class SnapshotInfo:
    """One snapshot's attributes and dataset shapes/dtypes (no arrays read)."""

    file: str
    name: str                 # "00002"
    number: int               # 2
    step: int
    time: float
    eps_dev: float
    RF: float
    n_particles: int
    n_contacts: int
    shapes: dict              # dataset name -> shape tuple
    dtypes: dict              # dataset name -> numpy dtype

    @property
    def path(self):
        """HDF5 path of the snapshot group, e.g. ``/snapshots/00002``."""
        return f"/{GROUP}/{self.name}"


@dataclasses.dataclass
class Snapshot:
    """One snapshot's arrays (contacts may be empty: C = 0)."""

    info: SnapshotInfo
    h: np.ndarray
    position: np.ndarray
    radius: np.ndarray
    velocity: np.ndarray | None
    pairs: np.ndarray
    branch: np.ndarray
    normal_force: np.ndarray
    sliding: np.ndarray
    tangential_force: np.ndarray | None

    def contact_points(self):
        """(C, 2, 3): centre of i and centre of i + branch (the image of j)."""
        start = self.position[self.pairs[:, 0]]
        return np.stack([start, start + self.branch], axis=1)


def _scalar(value):
    value = np.asarray(value)
    return value.reshape(-1)[0].item() if value.size == 1 else None


def _open(file):
    import h5py

    file = os.fspath(file)
    if not os.path.exists(file):
        raise AnalysisError(f"{file}: no such file")
    try:
        return h5py.File(file, "r")
    except OSError as exc:
        reason = str(exc).splitlines()[0]
        raise AnalysisError(f"{file}: not a readable HDF5 file ({reason})") from None


def _info(file, name, group):
    import h5py

    where = f"{file}: /{GROUP}/{name}"
    attrs = {}
    for key in ATTRIBUTES:
        value = _scalar(group.attrs[key]) if key in group.attrs else None
        if not isinstance(value, (int, float)) or not np.isfinite(value):
            raise AnalysisError(f"{where}: missing or non-numeric attribute '{key}'")
        attrs[key] = value
    shapes, dtypes = {}, {}
    for key, item in group.items():
        if isinstance(item, h5py.Dataset):
            shapes[key], dtypes[key] = tuple(item.shape), item.dtype
    for key in ("h",) + PARTICLE_REQUIRED:
        if key not in shapes:
            raise AnalysisError(f"{where}: missing dataset '{key}'")
    if shapes["h"] != (3, 3):
        raise AnalysisError(f"{where}/h has shape {shapes['h']}, expected (3, 3)")
    n = shapes["radius"][0] if len(shapes["radius"]) == 1 else -1
    expected = {"position": (n, 3), "radius": (n,), "velocity": (n, 3), "angular_velocity": (n, 3)}
    present = [k for k in CONTACT_REQUIRED + CONTACT_OPTIONAL if k in shapes]
    c = 0
    if present:
        missing = [k for k in CONTACT_REQUIRED if k not in shapes]
        if missing:
            raise AnalysisError(f"{where}: has contact dataset(s) but not {', '.join(missing)}")
        c = shapes["normal_force"][0] if len(shapes["normal_force"]) == 1 else -1
        expected.update({"pairs": (c, 2), "branch": (c, 3), "normal_force": (c,),
                         "tangential_force": (c, 3), "sliding": (c,)})
    for key, shape in expected.items():
        if key in shapes and shapes[key] != shape:
            raise AnalysisError(f"{where}/{key} has shape {shapes[key]}, expected {shape}")
    return SnapshotInfo(file=file, name=name, number=int(name), step=int(attrs["step"]),
                        time=float(attrs["time"]), eps_dev=float(attrs["eps_dev"]),
                        RF=float(attrs["RF"]), n_particles=int(n), n_contacts=int(c),
                        shapes=shapes, dtypes=dtypes)


def list_snapshots(file):
    """The snapshots of a run file, in order (empty list when it has none)."""
    import h5py

    file = os.fspath(file)
    with _open(file) as h5:
        group = h5.get(GROUP)
        if group is None:
            return []
        if not isinstance(group, h5py.Group):
            raise AnalysisError(f"{file}: /{GROUP} is not a group")
        infos = []
        for name in sorted(group):
            item = group[name]
            if not isinstance(item, h5py.Group) or not NAME_PATTERN.match(name):
                raise AnalysisError(f"{file}: unexpected /{GROUP}/{name} (expected groups NNNNN)")
            infos.append(_info(file, name, item))
    return infos


def read_snapshot(info):
    """Load the arrays of the snapshot described by ``info`` (a ``SnapshotInfo``)."""
    with _open(info.file) as h5:
        g = h5[info.path]

        def get(key, dtype=float):
            return np.asarray(g[key][()], dtype=dtype) if key in g else None

        c = info.n_contacts
        pairs = get("pairs", np.int64) if c else np.zeros((0, 2), np.int64)
        if c and (pairs.min() < 0 or pairs.max() >= info.n_particles):
            raise AnalysisError(f"{info.file}: {info.path}/pairs has indices outside "
                                f"0..{info.n_particles - 1}")
        return Snapshot(
            info=info, h=get("h"), position=get("position"), radius=get("radius"),
            velocity=get("velocity"), pairs=pairs,
            branch=get("branch") if c else np.zeros((0, 3)),
            normal_force=get("normal_force") if c else np.zeros(0),
            sliding=(get("sliding", np.int8) if c else np.zeros(0, np.int8)).astype(bool),
            tangential_force=get("tangential_force") if c else np.zeros((0, 3)))


def select_snapshot(infos, number=None, state=None, rf_min_eps_dev=None):
    """Pick one snapshot by ``number`` (the NNNNN) or by ``state`` (``STATES``).

    ``rf_min``: the snapshot whose eps_dev is closest to ``rf_min_eps_dev``
    (the eps_dev of the series' RF minimum); ties go to the earlier one.
    """
    if not infos:
        raise AnalysisError("no snapshots")
    file = infos[0].file
    if number is not None:
        for info in infos:
            if info.number == number:
                return info
        raise AnalysisError(f"{file}: no snapshot {number} (has "
                            + ", ".join(str(i.number) for i in infos) + ")")
    by_strain = sorted(infos, key=lambda i: (i.eps_dev, i.number))
    if state == "start":
        return by_strain[0]
    if state == "end":
        return by_strain[-1]
    if state == "rf_min":
        if rf_min_eps_dev is None:
            raise AnalysisError(f"{file}: rf_min needs the RF series")
        return min(by_strain, key=lambda i: abs(i.eps_dev - rf_min_eps_dev))
    raise AnalysisError(f"unknown snapshot state {state!r} (use one of {', '.join(STATES)})")


def rf_minimum(file, window):
    """(eps_dev, RF) of the minimum of the run's smoothed RF series (as in the report)."""
    from quicksand_analysis.runs.io import read_run
    from quicksand_analysis.runs.summary import analyze_run

    rf = analyze_run(read_run(file), window).rf
    return rf.min_RF_eps_dev, rf.min_RF
