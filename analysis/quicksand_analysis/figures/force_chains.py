"""Force-chain pictures of a slice through a snapshot (matplotlib, no ParaView).

A *slice* is the slab of thickness ``width`` mean particle diameters,
normal to ``axis`` (x, y or z), through the centre of the periodic cell.
A contact is in the slice when its midpoint (centre of i + branch/2,
wrapped into the cell) is; it is drawn as the segment midpoint -/+ branch/2
projected onto the slab plane. Line width is proportional to the normal
force, scaled per panel so that the panel's mean normal force (over all its
contacts with f_n > 0) is ``LW_MEAN`` points (clipped to ``LW_MIN`` ..
``LW_MAX``; sliding ones at least ``LW_MIN_SLIDING``). Sliding contacts are
red (``SLIDING_COLOR``), the others dark blue (``CONTACT_COLOR``), drawn on
top of the particles whose centres are in the slab (faint circles of their
radius). The loading axis x is vertical.

States (``snapshots.STATES``): ``start`` and ``end`` are the first and last
snapshot; ``rf_min`` is the snapshot closest in eps_dev to the minimum of
the run's RF series, smoothed as in the report (``--smooth``).
"""

import dataclasses
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from quicksand_analysis.atomic import atomic_path  # noqa: E402
from quicksand_analysis.errors import AnalysisError  # noqa: E402
from quicksand_analysis.runs.io import porosity_label  # noqa: E402
from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW  # noqa: E402
from quicksand_analysis.runs.snapshots import (STATE_LABELS, list_snapshots, read_snapshot,  # noqa: E402
                        rf_minimum, select_snapshot)

AXES = {"x": 0, "y": 1, "z": 2}
PLANE = {"x": (1, 2), "y": (2, 0), "z": (1, 0)}
"""Slice axis -> (horizontal, vertical) axes of the picture; x (loading) vertical."""
DEFAULT_AXIS = "y"
DEFAULT_WIDTH = 2.0
SLIDING_COLOR = "#d62728"
CONTACT_COLOR = "#1b2a49"
PARTICLE_EDGE = "#b8b8b8"
OUTLINE_COLOR = "#888888"
LW_MEAN, LW_MIN, LW_MAX = 1.2, 0.4, 6.0
LW_MIN_SLIDING = 0.9
"""Sliding contacts are often weak; they are drawn at least this wide to stay visible."""
PANEL_SIZE = (4.4, 4.9)
DPI = 120
PALETTE_COLORS = 256
MM = 1e3


@dataclasses.dataclass
class SliceView:
    """What a panel draws, in metres, in the picture's (horizontal, vertical) axes."""

    snapshot: object          # snapshots.Snapshot
    axis: str
    width: float              # slab thickness in mean diameters
    mean_diameter: float
    slab: tuple               # (lo, hi) along the slice axis, m
    segments: np.ndarray      # (K, 2, 2)
    normal_force: np.ndarray  # (K,)
    sliding: np.ndarray       # (K,) bool
    centres: np.ndarray       # (M, 2) particles with centre in the slab
    radii: np.ndarray         # (M,)
    outline: np.ndarray       # (4, 2) projection of the cell face
    mean_force: float         # over all contacts of the snapshot with f_n > 0

    @property
    def n_sliding(self):
        return int(self.sliding.sum())


def slice_view(snap, axis=DEFAULT_AXIS, width=DEFAULT_WIDTH):
    """Select the contacts and particles of the slab through the cell centre."""
    if axis not in AXES:
        raise AnalysisError(f"slice axis must be one of x, y, z, got {axis!r}")
    if not width > 0 or not np.isfinite(width):
        raise AnalysisError(f"slice width must be > 0 mean diameters, got {width}")
    k = AXES[axis]
    hv = list(PLANE[axis])
    h = snap.h
    d = 2.0 * float(np.mean(snap.radius)) if snap.radius.size else 0.0
    centre = h @ np.full(3, 0.5)
    half = 0.5 * width * d
    lo, hi = centre[k] - half, centre[k] + half

    mid = snap.position[snap.pairs[:, 0]] + 0.5 * snap.branch
    frac = np.linalg.solve(h, mid.T).T
    mid = (frac - np.floor(frac)) @ h.T
    keep = (mid[:, k] >= lo) & (mid[:, k] <= hi)
    half_branch = 0.5 * snap.branch[keep]
    segments = np.stack([mid[keep] - half_branch, mid[keep] + half_branch], axis=1)[:, :, hv]

    inside = (snap.position[:, k] >= lo) & (snap.position[:, k] <= hi)
    a, b = h[hv, hv[0]], h[hv, hv[1]]
    positive = snap.normal_force[snap.normal_force > 0]
    return SliceView(snapshot=snap, axis=axis, width=float(width), mean_diameter=d,
                     slab=(float(lo), float(hi)), segments=segments,
                     normal_force=snap.normal_force[keep], sliding=snap.sliding[keep],
                     centres=snap.position[inside][:, hv], radii=snap.radius[inside],
                     outline=np.array([[0.0, 0.0], a, a + b, b]),
                     mean_force=float(positive.mean()) if positive.size else 0.0)


def line_widths(force, mean_force, sliding=None):
    """Points per contact: proportional to f_n, LW_MEAN at the mean, clipped to
    LW_MIN .. LW_MAX (LW_MIN_SLIDING .. LW_MAX for sliding contacts)."""
    force = np.asarray(force, dtype=float)
    widths = (np.full(len(force), LW_MIN) if mean_force <= 0
              else np.clip(LW_MEAN * force / mean_force, LW_MIN, LW_MAX))
    if sliding is not None:
        widths[sliding] = np.maximum(widths[sliding], LW_MIN_SLIDING)
    return widths


def _force_text(f):
    if f == 0:
        return "0 N"
    for scale, unit in ((1.0, "N"), (1e-3, "mN"), (1e-6, "uN")):
        if abs(f) >= scale:
            return f"{f / scale:.3g} {unit}"
    return f"{f:.3g} N"


def draw_panel(ax, view, label):
    """Draw one slice on ``ax``; title: ``label``, eps_dev, RF and the slice counts."""
    names = "xyz"
    hv = PLANE[view.axis]
    ax.add_patch(Polygon(view.outline * MM, closed=True, fill=False, edgecolor=OUTLINE_COLOR,
                         linestyle=(0, (4, 3)), linewidth=0.8, zorder=1))
    ax.add_collection(PatchCollection(
        [Circle(c, r) for c, r in zip(view.centres * MM, view.radii * MM)],
        facecolor="#f4f4f4", edgecolor=PARTICLE_EDGE, linewidth=0.5, zorder=2))
    widths = line_widths(view.normal_force, view.mean_force, view.sliding)
    for mask, color, z in ((~view.sliding, CONTACT_COLOR, 3), (view.sliding, SLIDING_COLOR, 4)):
        if mask.any():
            ax.add_collection(LineCollection(view.segments[mask] * MM, linewidths=widths[mask],
                                             colors=color, capstyle="round", zorder=z))
    pts = np.concatenate([view.outline, view.segments.reshape(-1, 2)]) * MM
    pad = 0.6 * view.mean_diameter * MM
    ax.set_xlim(pts[:, 0].min() - pad, pts[:, 0].max() + pad)
    ax.set_ylim(pts[:, 1].min() - pad, pts[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{names[hv[0]]} (mm)")
    ax.set_ylabel(f"{names[hv[1]]} (mm)" + (", loading axis" if hv[1] == 0 else ""))
    ax.tick_params(labelsize=8)
    info = view.snapshot.info
    ax.set_title(f"{label}\neps_dev = {info.eps_dev:.4f}, RF = {info.RF:.3f}\n"
                 f"{len(view.normal_force)} contacts in slice, {view.n_sliding} sliding; "
                 f"mean f_n {_force_text(view.mean_force)}", fontsize=9.5)


def plan_panels(run_file, selections, rf_min=None, window=DEFAULT_WINDOW):
    """[(label, SnapshotInfo)] for ``selections`` = [("state", name) | ("number", K)].

    ``rf_min`` = (eps_dev, RF) of the series minimum; computed from the run
    file (smoothing ``window``) when needed and not given.
    """
    infos = list_snapshots(run_file)
    if not infos:
        raise AnalysisError(f"{run_file}: no /snapshots in the run file (add \"snapshots\": "
                            "{\"at_eps_dev\": [...]} to the run config)")
    panels = []
    for kind, value in selections:
        if kind == "number":
            panels.append((f"snapshot {value}", select_snapshot(infos, number=value)))
            continue
        if value == "rf_min" and rf_min is None:
            rf_min = rf_minimum(run_file, window)
        info = select_snapshot(infos, state=value,
                               rf_min_eps_dev=None if rf_min is None else rf_min[0])
        label = STATE_LABELS.get(value, value)
        if value == "rf_min":
            label = (f"nearest to the RF minimum (series: {rf_min[1]:.3f} "
                     f"at eps_dev {rf_min[0]:.4f})")
        panels.append((label, info))
    return panels


def render_force_chains(run_file, out_png, selections=(("state", "start"), ("state", "rf_min"),
                                                        ("state", "end")),
                        axis=DEFAULT_AXIS, width=DEFAULT_WIDTH, meta=None, rf_min=None,
                        window=DEFAULT_WINDOW):
    """Draw one panel per selection side by side into ``out_png`` (atomically).

    ``meta`` (io.RunMeta) names the run in the title; read from the file when
    not given. Returns the list of ``SliceView`` drawn.
    """
    run_file = os.fspath(run_file)
    panels = plan_panels(run_file, list(selections), rf_min, window)
    if meta is None:
        from quicksand_analysis.runs.io import read_run
        meta = read_run(run_file).meta
    views = [(label, slice_view(read_snapshot(info), axis, width)) for label, info in panels]
    n = len(views)
    wide = n >= 2
    legend_height = 0.5 if wide else 0.8
    fig = plt.figure(figsize=(max(PANEL_SIZE[0] * n, 5.6),
                              PANEL_SIZE[1] + legend_height + (0.5 if wide else 0.75)),
                     constrained_layout=True)
    grid = fig.add_gridspec(2, n, height_ratios=[PANEL_SIZE[1], legend_height])
    for k, (label, view) in enumerate(views):
        draw_panel(fig.add_subplot(grid[0, k]), view, label)
    legend_ax = fig.add_subplot(grid[1, :])
    legend_ax.axis("off")
    d = views[0][1].mean_diameter
    sep = " " if wide else "\n"
    fig.suptitle(f"Force chains: {meta.path}, {porosity_label(meta.porosity)} "
                 f"({os.path.basename(run_file)})\n"
                 f"slice normal to {axis} through the cell centre,{sep}{width:g} mean diameters "
                 f"thick (d = {d * MM:.3g} mm)", fontsize=11)
    handles = [Line2D([], [], color=CONTACT_COLOR, lw=LW_MEAN, label="contact (mean f_n)"),
               Line2D([], [], color=CONTACT_COLOR, lw=3 * LW_MEAN, label="3 x mean f_n"),
               Line2D([], [], color=SLIDING_COLOR, lw=LW_MEAN * 1.5, label="sliding contact"),
               Line2D([], [], color=PARTICLE_EDGE, marker="o", markerfacecolor="#f4f4f4",
                      linestyle="none", markersize=8, label="particle (centre in slice)")]
    legend_ax.legend(handles=handles, loc="center", ncol=4 if wide else 2, fontsize=9,
                     frameon=False, title_fontsize=9,
                     title="line width proportional to the normal force, per panel")
    save_png(fig, out_png)
    return [v for _, v in views]


def save_png(fig, out_png, colors=PALETTE_COLORS):
    """Save ``fig`` atomically as a palette PNG (about 4x smaller than RGBA; the
    pictures are line art). Falls back to matplotlib's RGBA PNG without Pillow."""
    import io

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    with atomic_path(out_png) as tmp:
        try:
            from PIL import Image
        except ImportError:                       # pragma: no cover - Pillow ships with matplotlib
            with open(tmp, "wb") as fh:
                fh.write(buffer.getvalue())
            return
        image = Image.open(io.BytesIO(buffer.getvalue())).convert("RGB")
        palette, indices = _palette(np.asarray(image), colors)
        out = Image.fromarray(indices, mode="P")
        out.putpalette([int(v) for v in palette.reshape(-1)])
        out.save(tmp, format="PNG", optimize=True)


def _palette(rgb, colors):
    """(palette (P, 3) uint8, index image) with the ``colors`` most frequent exact
    colours: white stays white and the line colours stay exact; every other
    (anti-aliased) colour maps to its nearest palette entry."""
    h, w, _ = rgb.shape
    flat = rgb.reshape(-1, 3).astype(np.int64)
    packed = (flat[:, 0] << 16) | (flat[:, 1] << 8) | flat[:, 2]
    values, inverse, counts = np.unique(packed, return_inverse=True, return_counts=True)
    top = np.argsort(-counts, kind="stable")[:colors]
    unique_rgb = np.stack([values >> 16, (values >> 8) & 255, values & 255], axis=1)
    palette = unique_rgb[top]
    nearest = np.empty(len(values), dtype=np.uint8)
    for lo in range(0, len(values), 4096):
        block = unique_rgb[lo:lo + 4096]
        d2 = ((block[:, None, :] - palette[None, :, :]) ** 2).sum(axis=2)
        nearest[lo:lo + 4096] = np.argmin(d2, axis=1)
    return palette.astype(np.uint8), nearest[inverse].reshape(h, w)
