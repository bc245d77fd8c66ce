"""XDMF sidecar, force-chain pictures and the report's force-chain section.

Synthetic run files get ``/snapshots/NNNNN`` groups (docs/file_formats.md) of a
simple-cubic lattice of n^3 spheres in a slightly sheared periodic cell. Every
particle touches its +x, +y, +z neighbours (periodic images across the
boundary; the bottom layer's x contacts reach below the cell, so their
midpoints must be wrapped). x contacts carry large normal forces (vertical
force chains), y and z contacts small ones; which contacts slide is chosen
per test. With spacing a (d = a / 0.99) the slab through the cell centre of
0.8 mean diameters normal to y holds exactly the x and z contacts of the
middle lattice plane (2 n^2 contacts) and its n^2 particles.
"""

import os
import re
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

import synthetic_runs as S
from quicksand_analysis.__main__ import main
from quicksand_analysis.figures.paper import figure_plan
from quicksand_analysis.figures.force_chains import (CONTACT_COLOR, SLIDING_COLOR, plan_panels,
                                             slice_view)
from quicksand_analysis.runs.snapshots import list_snapshots, read_snapshot

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLAIMS = os.path.join(ROOT, "paper", "claims.yaml")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
N_SIDE = 5
RADIUS = 1e-4
SPACING = 2 * RADIUS * 0.99
SNAP_EPS = (0.0, 0.001, 0.01, 0.02, 0.05)
N_FIGURES = len(figure_plan(["UTC", "UPS"]))   # the paper's 7 figures
SMALL_GRID = np.concatenate([np.arange(0, 0.01, 2e-4), np.arange(0.01, 0.3001, 5e-3)])


def lattice_snapshot(n=N_SIDE, seed=0, sliding="z"):
    """Arrays of one snapshot; ``sliding``: which contacts slide ("z", "all", "none")."""
    rng = np.random.default_rng(seed)
    length = n * SPACING
    h = np.array([[length, 0.03 * length, 0.01 * length],
                  [0.0, length, 0.0],
                  [0.0, 0.0, length]])
    idx = np.array([(i, j, k) for i in range(n) for j in range(n) for k in range(n)])
    number = {tuple(t): m for m, t in enumerate(idx)}
    position = ((idx + [0.1, 0.5, 0.5]) / n) @ h.T      # x contacts of the bottom layer cross
    pairs, branch, force, slide = [], [], [], []
    for m, t in enumerate(idx):
        for axis in range(3):
            u = t.copy()
            u[axis] = (u[axis] + 1) % n
            j = number[tuple(u)]
            b = h[:, axis] / n
            i_, j_, b_ = (m, j, b) if m < j else (j, m, -b)
            pairs.append((i_, j_))
            branch.append(b_)
            force.append((10.0 if axis == 0 else 1.0) * (1 + 0.5 * rng.random()))
            slide.append({"z": axis == 2, "all": True, "none": False}[sliding])
    c = len(pairs)
    return {"h": h, "position": position, "radius": np.full(len(idx), RADIUS),
            "velocity": rng.normal(size=(len(idx), 3)) * 1e-6,
            "angular_velocity": rng.normal(size=(len(idx), 3)),
            "pairs": np.array(pairs, dtype=np.int64), "branch": np.array(branch),
            "normal_force": np.array(force), "tangential_force": rng.normal(size=(c, 3)) * 0.1,
            "sliding": np.array(slide, dtype=np.int8)}


def add_snapshots(file, eps=SNAP_EPS, rf=None, sliding="z", contacts=True):
    """Append /snapshots/NNNNN groups (layout of docs/file_formats.md) to a run file."""
    rf = [1.1 - 0.05 * k for k in range(len(eps))] if rf is None else rf
    with h5py.File(file, "a") as h5:
        for k, (e, r) in enumerate(zip(eps, rf)):
            g = h5.create_group(f"snapshots/{k:05d}")
            g.attrs["step"] = np.int64(1000 * k)
            g.attrs["time"] = float(e / 1e-4)
            g.attrs["eps_dev"] = float(e)
            g.attrs["RF"] = float(r)
            for name, data in lattice_snapshot(seed=k, sliding=sliding).items():
                if contacts or name in ("h", "position", "radius", "velocity",
                                        "angular_velocity"):
                    g.create_dataset(name, data=data)
    return file


def write_dip_run(file, dip_at=0.012):
    """A run whose RF series has its minimum at ``dip_at``, with snapshots."""
    e = SMALL_GRID
    c = S.paper_like_curves("UTC", 0.411, e)
    rf = 1.2 - 0.5 * np.exp(-(((e - dip_at) / 0.003) ** 2))
    S.write_run(str(file), e, c["q"], c["p"], rf, c["f"], path="UTC", porosity=0.411)
    return add_snapshots(str(file))


@pytest.fixture
def snap_run(tmp_path):
    return write_dip_run(tmp_path / "UTC_n0.411.h5")


# ---- XDMF -------------------------------------------------------------------------

NUMBER_TYPES = {("Float", "8"): "f8", ("Float", "4"): "f4", ("Int", "8"): "i8",
                ("Int", "4"): "i4", ("Char", "1"): "i1", ("UChar", "1"): "u1"}


def check_data_items(xdmf_file):
    """Every DataItem: HDF ones exist with the stated Dimensions and number type,
    inline XML ones have as many values as their Dimensions say. Returns the
    HDF references as {(file, path): shape}."""
    root = ET.parse(xdmf_file).getroot()
    base = os.path.dirname(os.path.abspath(xdmf_file))
    refs = {}
    items = list(root.iter("DataItem"))
    assert items
    for item in items:
        dims = tuple(int(d) for d in item.get("Dimensions").split())
        kind = NUMBER_TYPES[(item.get("NumberType"), item.get("Precision"))]
        if item.get("Format") == "XML":
            assert len(item.text.split()) == int(np.prod(dims)), item.text
            continue
        assert item.get("Format") == "HDF"
        name, path = item.text.strip().split(":", 1)
        file = os.path.normpath(os.path.join(base, name))
        with h5py.File(file, "r") as h5:
            assert path in h5, (file, path)
            assert h5[path].shape == dims, (path, h5[path].shape, dims)
            assert h5[path].dtype == np.dtype(kind), (path, h5[path].dtype, kind)
        refs[(os.path.basename(file), path)] = dims
    return root, refs


def test_xdmf_valid_and_every_reference_exists(snap_run, tmp_path, capsys):
    assert main(["xdmf", snap_run]) == 0
    xdmf = tmp_path / "UTC_n0.411.xdmf"
    companion = tmp_path / "UTC_n0.411.contacts.h5"
    assert str(xdmf) in capsys.readouterr().out and companion.is_file()
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]
    root, refs = check_data_items(xdmf)
    assert root.tag == "Xdmf" and root.get("Version").startswith("3")

    infos = list_snapshots(snap_run)
    domain = root.find("Domain")
    collections = domain.findall("Grid")
    assert [g.get("Name") for g in collections] == ["particles", "contacts", "cell"]
    for coll in collections:
        assert coll.get("GridType") == "Collection" and coll.get("CollectionType") == "Temporal"
        steps = coll.findall("Grid")
        assert [float(g.find("Time").get("Value")) for g in steps] == [i.eps_dev for i in infos]

    n, c = N_SIDE ** 3, 3 * N_SIDE ** 3
    for grid, info in zip(collections[0].findall("Grid"), infos):
        topo = grid.find("Topology")
        assert topo.get("TopologyType") == "Polyvertex" and topo.get("NumberOfElements") == str(n)
        attrs = {a.get("Name"): a for a in grid.findall("Attribute")}
        assert attrs["radius"].get("Center") == "Node"
        assert attrs["velocity"].get("AttributeType") == "Vector"
        # particle data are referenced in the run file itself, not copied
        pos = grid.find("Geometry/DataItem").text
        assert pos == f"UTC_n0.411.h5:{info.path}/position"
        assert refs[("UTC_n0.411.h5", f"{info.path}/radius")] == (n,)
        assert float(attrs["eps_dev"].find("DataItem").text) == info.eps_dev
    for grid, info in zip(collections[1].findall("Grid"), infos):
        topo = grid.find("Topology")
        assert topo.get("TopologyType") == "Polyline" and topo.get("NodesPerElement") == "2"
        assert topo.get("NumberOfElements") == str(c)
        attrs = {a.get("Name"): a for a in grid.findall("Attribute")}
        for name in ("normal_force", "sliding"):
            assert attrs[name].get("Center") == "Cell"
            assert attrs[name].find("DataItem").text == f"UTC_n0.411.h5:{info.path}/{name}"

    # the companion's line end points: centre of i and centre of i + branch
    snap = read_snapshot(infos[2])
    with h5py.File(companion, "r") as h5:
        pts = h5[f"{infos[2].path}/contact_points"][()]
        conn = h5[f"{infos[2].path}/contact_connectivity"][()]
        ids = h5[f"{infos[2].path}/particle_ids"][()]
    assert np.allclose(pts[:, 0], snap.position[snap.pairs[:, 0]])
    assert np.allclose(pts[:, 1] - pts[:, 0], snap.branch)
    lengths = np.linalg.norm(pts[:, 1] - pts[:, 0], axis=1)
    assert lengths.max() < 1.1 * SPACING            # no line jumps across the cell
    assert conn.max() == 2 * c - 1 and np.array_equal(ids, np.arange(n))


def test_xdmf_elsewhere_time_option_and_empty_contacts(tmp_path):
    run = S.write_run(str(tmp_path / "UPS_n0.425.h5"), *[S.paper_like_curves("UPS", 0.425,
                      SMALL_GRID)[k] for k in ("eps", "q", "p", "RF", "f")], path="UPS",
                      porosity=0.425)
    add_snapshots(run, contacts=False)
    out = tmp_path / "views" / "ups.xdmf"
    assert main(["xdmf", run, "-o", str(out), "--time", "time"]) == 0
    assert (tmp_path / "views" / "ups.contacts.h5").is_file()
    root, refs = check_data_items(out)            # resolves ../UPS_n0.425.h5
    assert ("UPS_n0.425.h5", "/snapshots/00000/position") in refs
    times = [float(t.get("Value")) for t in root.iter("Time")]
    assert times[:len(SNAP_EPS)] == [e / 1e-4 for e in SNAP_EPS]
    contacts = root.find("Domain").findall("Grid")[1].findall("Grid")
    assert {g.find("Topology").get("TopologyType") for g in contacts} == {"NoTopology"}


def test_xdmf_errors_exit_2(tmp_path, capsys):
    c = S.paper_like_curves("UTC", 0.425, SMALL_GRID)
    bare = S.write_run(str(tmp_path / "UTC_n0.425.h5"), c["eps"], c["q"], c["p"], c["RF"])
    assert main(["xdmf", bare]) == 2
    assert "no /snapshots" in capsys.readouterr().err
    repeated = S.write_run(str(tmp_path / "UTC_n0.405.h5"), c["eps"], c["q"], c["p"], c["RF"])
    add_snapshots(repeated, eps=(0.0, 0.01, 0.01))
    assert main(["xdmf", repeated]) == 2
    assert "not strictly increasing" in capsys.readouterr().err
    assert not (tmp_path / "UTC_n0.405.xdmf").exists()
    with h5py.File(repeated, "a") as h5:
        del h5["snapshots/00001/radius"]
    assert main(["xdmf", repeated, "--time", "time"]) == 2
    assert "/snapshots/00001: missing dataset 'radius'" in capsys.readouterr().err


# ---- force chains -----------------------------------------------------------------

def test_slice_selects_the_slab_through_the_centre(snap_run):
    snap = read_snapshot(list_snapshots(snap_run)[0])
    thin = slice_view(snap, "y", 0.8)
    assert len(thin.normal_force) == 2 * N_SIDE ** 2          # x and z contacts of one plane
    assert len(thin.radii) == N_SIDE ** 2
    assert thin.n_sliding == N_SIDE ** 2                      # its z contacts
    seg = thin.segments
    assert np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1).max() < 1.1 * SPACING
    # midpoints are wrapped into the cell: inside the projected cell face (+ the y shear)
    face = np.column_stack([thin.outline[1], thin.outline[3]])
    coeffs = np.linalg.solve(face, seg.mean(axis=1).T)
    assert coeffs.min() > -0.03 and coeffs.max() < 1.03
    wide = slice_view(snap, "y", 2.0)                         # 3 planes + 2 layers of y contacts
    assert len(wide.normal_force) == 3 * 2 * N_SIDE ** 2 + 2 * N_SIDE ** 2
    assert thin.mean_force == pytest.approx(snap.normal_force.mean())


def test_rf_min_is_the_snapshot_closest_to_the_series_minimum(tmp_path):
    (label, info), = plan_panels(write_dip_run(tmp_path / "UTC_n0.411.h5", 0.012),
                                 [("state", "rf_min")])
    assert info.eps_dev == 0.01 and "RF minimum" in label
    (_, info), = plan_panels(write_dip_run(tmp_path / "UTC_n0.408.h5", 0.018),
                             [("state", "rf_min")])
    assert info.eps_dev == 0.02
    panels = plan_panels(str(tmp_path / "UTC_n0.411.h5"),
                         [("state", "start"), ("state", "end"), ("number", 3)])
    assert [i.number for _, i in panels] == [0, 4, 3]


def _pixels(png):
    import matplotlib.image as mpimg

    rgb = (mpimg.imread(png)[..., :3] * 255).round().astype(int)
    non_white = int((rgb.min(axis=2) < 235).sum())

    def near(hex_color, tol=40):
        target = np.array([int(hex_color[k:k + 2], 16) for k in (1, 3, 5)])
        return int((np.abs(rgb - target).max(axis=2) <= tol).sum())

    return rgb.shape[0] * rgb.shape[1], non_white, near(SLIDING_COLOR), near(CONTACT_COLOR)


def test_force_chain_png_is_a_picture(snap_run, tmp_path):
    png = tmp_path / "fc.png"
    assert main(["force-chains", snap_run, "--at", "rf_min", "-o", str(png)]) == 0
    data = png.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 5_000
    total, non_white, red, blue = _pixels(png)
    assert non_white > 0.05 * total and blue > 2_000
    # the same slice without sliding contacts: red only in the legend
    calm = tmp_path / "calm.h5"
    write_dip_run(calm)
    with h5py.File(calm, "a") as h5:
        for g in h5["snapshots"].values():
            g["sliding"][...] = 0
    png2 = tmp_path / "calm.png"
    assert main(["force-chains", str(calm), "--at", "rf_min", "-o", str(png2)]) == 0
    _, _, red_calm, blue_calm = _pixels(png2)
    assert red > 1_000 and red > 5 * red_calm
    assert blue_calm > blue                                 # the same contacts, now blue


def test_force_chain_cli_options(snap_run, tmp_path, capsys):
    png = tmp_path / "three.png"
    assert main(["force-chains", snap_run, "--snapshot", "0", "4", "--slice-axis", "z",
                 "--slice-width", "1.5", "-o", str(png)]) == 0
    assert png.read_bytes().startswith(PNG_MAGIC)
    assert main(["force-chains", snap_run, "--snapshot", "9", "-o", str(png)]) == 2
    assert "no snapshot 9" in capsys.readouterr().err
    assert main(["force-chains", snap_run, "--slice-width", "0", "-o", str(png)]) == 2
    assert main(["force-chains", snap_run, "--at", "middle", "-o", str(png)]) == 2
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]


# ---- report -----------------------------------------------------------------------

@pytest.fixture(scope="module")
def snapshot_set(tmp_path_factory):
    d = tmp_path_factory.mktemp("with_snapshots")
    files = S.paper_like_set(str(d), porosities=(0.425, 0.414, 0.405), eps=SMALL_GRID)
    for f in files:
        add_snapshots(f, sliding="z")
    return files


def _report(files, tmp_path):
    figs = tmp_path / "figs"
    assert main(["figures", *files, "--outdir", str(figs)]) == 0
    md, html = tmp_path / "paper" / "report.md", tmp_path / "paper" / "report.html"
    assert main(["report", *files, "--claims", CLAIMS, "--figures", str(figs),
                 "--md", str(md), "--html", str(html)]) == 0
    return md.read_text(), html.read_text(), md.parent


def test_report_shows_force_chains_of_loosest_and_densest(snapshot_set, tmp_path):
    text, page, md_dir = _report(snapshot_set, tmp_path)
    assert "## Force chains" in text
    chains = re.findall(r"!\[[^]]*\]\((force_chains/[^)]+\.png)\)", text)
    assert sorted(chains) == sorted(f"force_chains/force_chains_{p}_n{n}.png"
                                    for p in ("UTC", "UPS") for n in ("0.425", "0.405"))
    for rel in chains:
        assert (md_dir / rel).read_bytes().startswith(PNG_MAGIC)
    assert page.count("data:image/png;base64,") == N_FIGURES + 4
    assert "Force chains, UPS n = 0.405" in page and "<h2>Force chains</h2>" in page
    assert not re.search(r"https?://", page)


def test_report_notes_runs_without_snapshots(tmp_path):
    d = tmp_path / "mixed"
    d.mkdir()
    files = S.paper_like_set(str(d), porosities=(0.425, 0.405), eps=SMALL_GRID)
    for f in files:
        if not f.endswith("UPS_n0.405.h5"):
            add_snapshots(f)
    text, page, _ = _report(files, tmp_path)
    assert page.count("data:image/png;base64,") == N_FIGURES + 3
    assert "Not pictured (no snapshots in the run file): UPS n = 0.405" in text

    bare = tmp_path / "bare"
    bare.mkdir()
    files = S.paper_like_set(str(bare), porosities=(0.425, 0.405), eps=SMALL_GRID)
    text, page, _ = _report(files, bare)
    assert page.count("data:image/png;base64,") == N_FIGURES
    assert "No force-chain pictures: the run files of UTC n = 0.425" in text
    assert not (bare / "paper" / "force_chains").exists()
