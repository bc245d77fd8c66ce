"""XDMF (v3) sidecar of a run file's snapshots, for ParaView (and VisIt).

``write_xdmf(RUN.h5)`` writes ``RUN.xdmf`` next to the run file plus a small
companion ``RUN.contacts.h5``; opening ``RUN.xdmf`` in ParaView (Xdmf3
reader) shows every snapshot as one time step. The domain holds three
temporal collections, in this order (the reader's output blocks 0, 1, 2):

``particles``  Polyvertex grid, one vertex per particle at ``position``; node
               attributes ``radius`` (for Point Gaussian / Glyph spheres),
               ``velocity``, ``angular_velocity``.
``contacts``   Polyline grid, one 2-point line per contact from the centre of
               i to the centre of i + ``branch`` (j's periodic image, so
               lines never jump across the cell); cell attributes
               ``normal_force``, ``sliding`` (0/1), ``tangential_force``.
``cell``       The periodic cell (one hexahedron, from ``h``).

Each grid also carries grid (field) attributes ``eps_dev``, ``RF``,
``time``, ``step``. The time value of a step is the snapshot's ``eps_dev``
(``time="eps_dev"``, default) or its physical ``time``.

Particle and contact data are referenced in place in the run file (nothing
is copied). What the run file does not store is written to the companion:
the contact line end points (C x 2 x 3, computed from ``position`` and
``branch``) and the explicit connectivity that XDMF readers need
(``particle_ids`` 0..N-1, ``contact_connectivity`` C x 2): the Xdmf3 reader
builds cells only from a topology's connectivity array. The cell corners are
inline (8 points). Both files are written atomically (the companion first).
"""

import os
import xml.etree.ElementTree as ET

import numpy as np

from quicksand_analysis import __version__
from quicksand_analysis.atomic import atomic_path, write_text
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.snapshots import list_snapshots, read_snapshot

TIME_KEYS = ("eps_dev", "time")
COMPANION_SUFFIX = ".contacts.h5"
UNIT_CUBE = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                      [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
"""Corners of the unit cube in VTK hexahedron order."""


def default_paths(run_file, xdmf_path=None):
    """(xdmf, companion) paths: ``RUN.xdmf`` and ``RUN.contacts.h5`` by default."""
    run_file = os.fspath(run_file)
    xdmf_path = os.fspath(xdmf_path) if xdmf_path else os.path.splitext(run_file)[0] + ".xdmf"
    stem = os.path.splitext(xdmf_path)[0]
    return xdmf_path, stem + COMPANION_SUFFIX


def _number_type(dtype):
    dtype = np.dtype(dtype)
    kinds = {"f": "Float", "i": "Int", "u": "UInt"}
    if dtype.kind not in kinds:
        raise AnalysisError(f"cannot describe dtype {dtype} in XDMF")
    name = kinds[dtype.kind]
    if dtype.itemsize == 1:
        name = {"Int": "Char", "UInt": "UChar"}[name]
    return name, str(dtype.itemsize)


def _dims(shape):
    return " ".join(str(int(d)) for d in shape)


def _hdf_item(parent, file_ref, path, shape, dtype):
    number, precision = _number_type(dtype)
    item = ET.SubElement(parent, "DataItem", Dimensions=_dims(shape), NumberType=number,
                         Precision=precision, Format="HDF")
    item.text = f"{file_ref}:{path}"
    return item


def _xml_item(parent, values, dtype):
    values = np.asarray(values, dtype=dtype)
    number, precision = _number_type(values.dtype)
    item = ET.SubElement(parent, "DataItem", Dimensions=_dims(values.shape or (1,)),
                         NumberType=number, Precision=precision, Format="XML")
    flat = values.reshape(-1)
    item.text = " ".join(repr(float(v)) if values.dtype.kind == "f" else str(int(v)) for v in flat)
    return item


def _attribute(grid, name, kind, center):
    return ET.SubElement(grid, "Attribute", Name=name, AttributeType=kind, Center=center)


def _grid_fields(grid, info):
    for name, value, dtype in (("eps_dev", info.eps_dev, float), ("RF", info.RF, float),
                               ("time", info.time, float), ("step", info.step, np.int64)):
        _xml_item(_attribute(grid, name, "Scalar", "Grid"), [value], dtype)


def _ref(target, xdmf_dir):
    """How the XDMF names an HDF5 file: relative to the XDMF's directory."""
    rel = os.path.relpath(os.path.abspath(target), xdmf_dir)
    if ":" in rel:
        raise AnalysisError(f"{target}: XDMF cannot reference a file name with ':'")
    return rel.replace(os.sep, "/")


def _write_companion(path, run_file, snapshots):
    """The computed arrays (end points, connectivity), one group per snapshot."""
    import h5py

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["source"] = os.path.basename(run_file)
            h5.attrs["written_by"] = f"quicksand_analysis {__version__} (xdmf)"
            h5.attrs["description"] = ("contact_points: centre of i and centre of i + branch; "
                                       "connectivity arrays for the XDMF sidecar")
            for snap in snapshots:
                g = h5.create_group(snap.info.path)
                g.create_dataset("particle_ids", data=np.arange(snap.info.n_particles,
                                                                dtype=np.int32))
                if snap.info.n_contacts:
                    g.create_dataset("contact_points", data=snap.contact_points())
                    g.create_dataset("contact_connectivity", data=np.arange(
                        2 * snap.info.n_contacts, dtype=np.int32).reshape(-1, 2))


def _uniform(parent, name, time_value):
    grid = ET.SubElement(parent, "Grid", Name=name, GridType="Uniform")
    ET.SubElement(grid, "Time", Value=repr(float(time_value)))
    return grid


def _particles_grid(parent, info, time_value, run_ref, comp_ref):
    grid = _uniform(parent, "particles", time_value)
    n = info.n_particles
    topo = ET.SubElement(grid, "Topology", TopologyType="Polyvertex", NumberOfElements=str(n),
                         NodesPerElement="1")
    _hdf_item(topo, comp_ref, f"{info.path}/particle_ids", (n,), np.int32)
    geom = ET.SubElement(grid, "Geometry", GeometryType="XYZ")
    _hdf_item(geom, run_ref, f"{info.path}/position", info.shapes["position"],
              info.dtypes["position"])
    for name, kind in (("radius", "Scalar"), ("velocity", "Vector"),
                       ("angular_velocity", "Vector")):
        if name in info.shapes:
            _hdf_item(_attribute(grid, name, kind, "Node"), run_ref, f"{info.path}/{name}",
                      info.shapes[name], info.dtypes[name])
    _grid_fields(grid, info)


def _contacts_grid(parent, info, time_value, run_ref, comp_ref):
    grid = _uniform(parent, "contacts", time_value)
    c = info.n_contacts
    if c == 0:
        # No contacts: an empty grid (the reader makes an empty block for this step).
        ET.SubElement(grid, "Topology", TopologyType="NoTopology", NumberOfElements="0")
        _grid_fields(grid, info)
        return
    topo = ET.SubElement(grid, "Topology", TopologyType="Polyline", NumberOfElements=str(c),
                         NodesPerElement="2")
    _hdf_item(topo, comp_ref, f"{info.path}/contact_connectivity", (c, 2), np.int32)
    geom = ET.SubElement(grid, "Geometry", GeometryType="XYZ")
    _hdf_item(geom, comp_ref, f"{info.path}/contact_points", (c, 2, 3), np.float64)
    for name, kind in (("normal_force", "Scalar"), ("sliding", "Scalar"),
                       ("tangential_force", "Vector")):
        if name in info.shapes:
            _hdf_item(_attribute(grid, name, kind, "Cell"), run_ref, f"{info.path}/{name}",
                      info.shapes[name], info.dtypes[name])
    _grid_fields(grid, info)


def _cell_grid(parent, info, time_value, h):
    grid = _uniform(parent, "cell", time_value)
    topo = ET.SubElement(grid, "Topology", TopologyType="Hexahedron", NumberOfElements="1",
                         NodesPerElement="8")
    _xml_item(topo, np.arange(8).reshape(1, 8), np.int32)
    geom = ET.SubElement(grid, "Geometry", GeometryType="XYZ")
    _xml_item(geom, UNIT_CUBE @ np.asarray(h).T, np.float64)
    _grid_fields(grid, info)


def build_xdmf(run_file, snapshots, xdmf_path, companion_path, time="eps_dev"):
    """The XDMF document (an ElementTree) for ``snapshots`` (list of ``Snapshot``)."""
    if time not in TIME_KEYS:
        raise AnalysisError(f"--time must be one of {', '.join(TIME_KEYS)}, got {time!r}")
    values = [getattr(s.info, time) for s in snapshots]
    if any(b <= a for a, b in zip(values, values[1:])):
        other = [k for k in TIME_KEYS if k != time][0]
        raise AnalysisError(f"{run_file}: snapshot {time} values are not strictly increasing "
                            f"({', '.join(f'{v:g}' for v in values)}); try --time {other}")
    xdmf_dir = os.path.dirname(os.path.abspath(xdmf_path))
    run_ref, comp_ref = _ref(run_file, xdmf_dir), _ref(companion_path, xdmf_dir)
    root = ET.Element("Xdmf", Version="3.0")
    domain = ET.SubElement(root, "Domain", Name=os.path.basename(run_file))
    ET.SubElement(domain, "Information", Name="quicksand",
                  Value=f"snapshots of {run_ref}; time value = {time}; written by "
                        f"quicksand_analysis {__version__}")
    collections = {name: ET.SubElement(domain, "Grid", Name=name, GridType="Collection",
                                       CollectionType="Temporal")
                   for name in ("particles", "contacts", "cell")}
    for snap, value in zip(snapshots, values):
        _particles_grid(collections["particles"], snap.info, value, run_ref, comp_ref)
        _contacts_grid(collections["contacts"], snap.info, value, run_ref, comp_ref)
        _cell_grid(collections["cell"], snap.info, value, snap.h)
    ET.indent(root, space="  ")
    return ET.ElementTree(root)


def write_xdmf(run_file, xdmf_path=None, time="eps_dev"):
    """Write the XDMF sidecar and its companion; return (xdmf path, companion path)."""
    run_file = os.fspath(run_file)
    infos = list_snapshots(run_file)
    if not infos:
        raise AnalysisError(f"{run_file}: no /snapshots in the run file (add \"snapshots\": "
                            "{\"at_eps_dev\": [...]} to the run config)")
    xdmf_path, companion_path = default_paths(run_file, xdmf_path)
    if os.path.abspath(companion_path) == os.path.abspath(run_file):
        raise AnalysisError(f"{xdmf_path}: its companion would overwrite the run file")
    snapshots = [read_snapshot(info) for info in infos]
    tree = build_xdmf(run_file, snapshots, xdmf_path, companion_path, time)
    _write_companion(companion_path, run_file, snapshots)
    text = ET.tostring(tree.getroot(), encoding="unicode")
    write_text(xdmf_path, '<?xml version="1.0" encoding="utf-8"?>\n' + text + "\n")
    return xdmf_path, companion_path
