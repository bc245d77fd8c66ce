"""bench/export_sample.py's tiles (--replicate K), the peers' side of the
scaling run: the tiled export must be the same packing in a K times larger
cell (K^3 times every contact, with the same overlaps) moving with the same
affine field (a copy's lab-frame velocity exceeds its original's by L times
the distance between them), read back from the LAMMPS data file."""
import sys

import numpy as np
import pytest

from engine_samples import DEM, ROOT, prepare_sample

sys.path.insert(0, str(ROOT / "bench"))
import export_sample  # noqa: E402

pytestmark = pytest.mark.skipif(not DEM.exists(), reason="engine not built (tools/build.sh)")

RATES = [1e-4, -5e-5, -5e-5]  # compression positive


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    return prepare_sample(tmp_path_factory.mktemp("sample"), [0.28e-3, 0.29e-3, 0.30e-3], [40, 80, 40], seed=3)


def read_lammps_data(path):
    """Box matrix (columns: cell vectors), diameters, positions and velocities by atom id."""
    lines = path.read_text().splitlines()
    box = np.zeros((3, 3))
    sections = {}
    for k, line in enumerate(lines):
        cols = line.split()
        if cols[-2:] in (["xlo", "xhi"], ["ylo", "yhi"], ["zlo", "zhi"]):
            axis = "xyz".index(cols[-1][0])
            box[axis, axis] = float(cols[1]) - float(cols[0])
        elif cols[-3:] == ["xy", "xz", "yz"]:
            box[0, 1], box[0, 2], box[1, 2] = (float(c) for c in cols[:3])
        elif line in ("Atoms", "Velocities"):
            sections[line] = k + 2
    n = int(lines[2].split()[0])
    atoms = np.array([lines[sections["Atoms"] + i].split() for i in range(n)], dtype=float)
    vel = np.array([lines[sections["Velocities"] + i].split() for i in range(n)], dtype=float)
    assert (atoms[:, 0] == vel[:, 0]).all()
    return box, atoms[:, 2], atoms[:, 4:7], vel[:, 1:4]


def touching_overlaps(box, diameter, x):
    """The overlaps of every touching pair under the minimum image, sorted."""
    s = np.linalg.solve(box, x.T).T
    found = []
    for i in range(len(x) - 1):
        ds = s[i + 1:] - s[i]
        ds -= np.round(ds)
        dist = np.linalg.norm(ds @ box.T, axis=1)
        overlap = 0.5 * (diameter[i] + diameter[i + 1:]) - dist
        found.append(overlap[overlap > 0])
    return np.sort(np.concatenate(found))


@pytest.fixture(scope="module")
def exports(sample, tmp_path_factory):
    out = {}
    for k in (1, 2):
        d = tmp_path_factory.mktemp(f"export{k}")
        params = export_sample.export(str(sample), str(d), RATES, k)
        out[k] = (params, read_lammps_data(d / "data.lammps"))
    return out


def test_tiles_hold_every_contact_k_cubed_times_with_its_overlap(exports):
    p1, (box1, d1, x1, _) = exports[1]
    p2, (box2, d2, x2, _) = exports[2]
    assert p2["particles"] == 8 * p1["particles"] == len(d2)
    np.testing.assert_allclose(box2, 2 * box1, rtol=1e-14, atol=0)
    base = touching_overlaps(box1, d1, x1)
    tiled = touching_overlaps(box2, d2, x2)
    assert len(base) > p1["particles"]  # a packing at 100 kPa, not a gas
    assert len(tiled) == 8 * len(base)
    # The overlaps are ~1e-7 m from positions ~1e-3 m apart: agreement to
    # 1e-12 m is the round-off of the positions, far below any overlap.
    np.testing.assert_allclose(tiled, np.repeat(base, 8), rtol=0, atol=1e-12)
    assert p2["dt"] == p1["dt"] and p2["skin"] == p1["skin"]


def fluctuation_velocity(box, x, v, lam):
    """v - L (x - c): the velocity about the affine field of a box deformed about its centre c."""
    return v - (x - 0.5 * np.diag(box)) * lam


def test_tiles_move_with_the_cells_affine_field(exports):
    p1, (box1, _, x1, v1) = exports[1]
    _, (box2, _, x2, v2) = exports[2]
    n = p1["particles"]
    lam = np.array(p1["velocity_gradient_diag"])
    base = fluctuation_velocity(box1, x1, v1, lam)
    tiled = fluctuation_velocity(box2, x2, v2, lam)
    scale = np.abs(base).max()
    assert scale > 0  # (a prepared sample keeps its fluctuations)
    # Tile t of sphere i is entry t n + i: the same fluctuation in every
    # tile, so the lab-frame velocities differ by the field between them.
    for t in range(8):
        np.testing.assert_allclose(tiled[t * n:(t + 1) * n], base, rtol=0, atol=1e-9 * scale)
    assert np.abs(v2 - tiled).max() > 1e3 * 1e-9 * scale  # (the field is not negligible here)


def test_a_factor_below_one_is_refused(sample, tmp_path):
    with pytest.raises(SystemExit, match="--replicate must be >= 1"):
        export_sample.export(str(sample), str(tmp_path), RATES, 0)
