"""Figures 1-7 of Gong (2015) from run files, as PNG and PDF.

File stems (``figure_plan``), each written as ``STEM.png`` and ``STEM.pdf``:

====================================  =========================================
``fig1_stress_path_UTC``              q vs p' under UTC (paper Figure 1)
``fig2_stress_path_UPS``              q vs p' under UPS (Figure 2)
``fig3_deviatoric_stress_UTC``        q vs eps_dev under UTC (Figure 3)
``fig4_deviatoric_stress_UPS``        q vs eps_dev under UPS (Figure 4)
``fig5_redundancy_factor_UTC``        RF vs eps_dev under UTC, RF = 1 line (Figure 5)
``fig6_redundancy_factor_UPS``        the same under UPS (Figure 6)
``fig7_rf_comparison``                RF of every path, one panel per porosity (Figure 7)
``extra_{kind}_{PATH}``               kinds stress_path, deviatoric_stress,
                                      redundancy_factor for any other path name
====================================  =========================================

Figures of a paper path are made only when runs of that path exist; fig7 is
always made. A stress figure whose dense samples reach many times the
initial p' gets a second panel at the scale of the initial p' (the loose
samples' paths), and its first panel's stress axes turn logarithmic above a
tenth of p'_0, so that every porosity reads there too. An RF figure has a
second panel on a logarithmic strain axis, where the RF < 1 onsets (3e-6 to
3e-4 in the paper's runs, the first pixel of a linear axis) are read; each
curve's onset (``onsets.rf_summary``, the onset table's) is marked on it.
Figure 7's panels are logarithmic in strain throughout. ``figures.json``
(written last) lists what was made. Stresses are plotted in kPa; curves are
the raw series (no smoothing); colours and line styles are by porosity and
consistent across all figures (Figure 7: line style by path).
"""

import dataclasses
import json
import math
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quicksand_analysis.atomic import atomic_path, write_text  # noqa: E402
from quicksand_analysis.runs.io import path_sort_key, porosity_label  # noqa: E402
from quicksand_analysis.runs.onsets import RF_THRESHOLD  # noqa: E402
from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW  # noqa: E402

KPA = 1e-3
FORMATS = ("png", "pdf")
PNG_DPI = 200
FIGSIZE = (6.4, 4.6)
MANIFEST = "figures.json"

KINDS = {
    "stress_path": ("Stress path under {path}", "p' (kPa)", "q (kPa)"),
    "deviatoric_stress": ("Evolution of deviatoric stress under {path}",
                          "Deviatoric strain, eps_dev (-)", "q (kPa)"),
    "redundancy_factor": ("Evolution of redundancy factor under {path}",
                          "Deviatoric strain, eps_dev (-)", "Redundancy factor, RF (-)"),
}
PAPER_NUMBERS = {("stress_path", "UTC"): 1, ("stress_path", "UPS"): 2,
                 ("deviatoric_stress", "UTC"): 3, ("deviatoric_stress", "UPS"): 4,
                 ("redundancy_factor", "UTC"): 5, ("redundancy_factor", "UPS"): 6}
COMPARISON_STEM = "fig7_rf_comparison"
PATH_STYLES = {"UTC": "-", "UPS": "--"}
OTHER_STYLES = (":", "-.", (0, (5, 1, 1, 1, 1, 1)))
POROSITY_STYLES = ("-", (0, (6, 2)), (0, (1, 1.5)), (0, (6, 1.5, 1, 1.5)), (0, (3, 1.5)),
                   (0, (6, 1.5, 1, 1.5, 1, 1.5)), (0, (10, 2)))
"""Line styles by porosity (loosest first), so that neighbouring porosities
differ in more than a shade of colour (and in print)."""
ONSET_MARKERS = ("o", "s", "^", "D", "v", "P", "X")
PATH_MARKERS = {"UTC": "o", "UPS": "s"}

STYLE = {"font.size": 11, "axes.titlesize": 12, "legend.fontsize": 9,
         "lines.linewidth": 1.4, "axes.grid": True, "grid.alpha": 0.3}
"""Readable when printed: 11 pt text on a 6.4 in wide figure."""


@dataclasses.dataclass(frozen=True)
class FigureSpec:
    stem: str
    kind: str             # a key of KINDS, or "rf_comparison"
    path: str | None      # strain path, None for the comparison
    caption: str


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def figure_plan(paths):
    """The figures made for runs on ``paths`` (strain-path names), in report order."""
    paths = sorted(set(paths), key=path_sort_key)
    paper, extra = [], []
    for kind, (title, _, _) in KINDS.items():
        for path in paths:
            number = PAPER_NUMBERS.get((kind, path.upper()))
            caption = title.format(path=path)
            if number:
                paper.append((number, FigureSpec(f"fig{number}_{kind}_{safe_name(path)}", kind, path,
                                                 f"Figure {number}. {caption}.")))
            else:
                extra.append(FigureSpec(f"extra_{kind}_{safe_name(path)}", kind, path,
                                        f"Extra. {caption}."))
    comparison = FigureSpec(COMPARISON_STEM, "rf_comparison", None,
                            "Figure 7. Comparison of evolution of redundancy factor under "
                            + " and ".join(paths) + ".")
    return [s for _, s in sorted(paper, key=lambda t: t[0])] + [comparison] + extra


def porosity_colors(porosities):
    """Porosity -> colour, same for every figure (darkest = loosest)."""
    values = sorted(set(porosities), reverse=True)
    cmap = plt.get_cmap("viridis")
    shades = np.linspace(0.0, 0.85, len(values)) if len(values) > 1 else [0.0]
    return {n: cmap(s) for n, s in zip(values, shades)}


def porosity_styles(porosities):
    """Porosity -> (line style, onset marker), loosest first, the same in every figure."""
    values = sorted(set(porosities), reverse=True)
    return {n: (POROSITY_STYLES[k % len(POROSITY_STYLES)], ONSET_MARKERS[k % len(ONSET_MARKERS)])
            for k, n in enumerate(values)}


def path_styles(paths):
    other = iter(OTHER_STYLES * (1 + len(paths)))
    return {p: PATH_STYLES.get(p.upper()) or next(other)
            for p in sorted(set(paths), key=path_sort_key)}


def rf_onset(run, window=DEFAULT_WINDOW):
    """A run's RF < 1 onset (eps_dev), as the onset table has it; None if none."""
    from quicksand_analysis.runs.summary import analyze_run

    try:
        return analyze_run(run, window).rf.onset_eps_dev
    except Exception:  # (a run the analysis refuses is drawn without its onset)
        return None


def _log_strain_limits(runs):
    """x limits of a log-strain axis: the first positive output to the end."""
    firsts, ends = [], []
    for run in runs:
        x = run.data["eps_dev"].to_numpy(dtype=float)
        positive = x[np.isfinite(x) & (x > 0)]
        if positive.size:
            firsts.append(positive.min())
            ends.append(positive.max())
    if not firsts:
        return None
    return min(firsts) / 1.5, max(ends) * 1.05


def _curve(run, kind):
    df = run.data
    if kind == "stress_path":
        return df["p"].to_numpy() * KPA, df["q"].to_numpy() * KPA
    if kind == "deviatoric_stress":
        return df["eps_dev"].to_numpy(), df["q"].to_numpy() * KPA
    return df["eps_dev"].to_numpy(), df["RF"].to_numpy()


def _rf_line(ax):
    ax.axhline(1.0, color="0.25", linewidth=1.0, linestyle=(0, (4, 2)), zorder=1)


ZOOM_STRESS = 2.0
"""The zoom panel of a stress figure spans this many times the initial p'."""
ZOOM_WHEN = 4.0
"""... and is drawn when the stresses reach this many times its span."""


def _zoom_span(kind, runs):
    """The stress span (kPa) of a zoom panel on the loose samples' paths, or None
    when every curve reads well at full scale."""
    if kind == "redundancy_factor" or not runs:
        return None
    p0 = float(np.median([r.data["p"].iloc[0] for r in runs])) * KPA
    top = max(float(r.data["q"].max()) * KPA for r in runs)
    span = ZOOM_STRESS * p0
    return span if p0 > 0 and top > ZOOM_WHEN * span else None


def _decade_ticks(axis, linthresh, top):
    """0 and the decades from the linear threshold up, as plain numbers (the
    symlog default crowds 0 and 10^0 inside the linear part)."""
    from matplotlib.ticker import FixedLocator, FuncFormatter

    first = math.ceil(math.log10(linthresh))
    ticks = [0.0] + [10.0 ** k for k in range(first, math.floor(math.log10(max(top, linthresh))) + 1)]
    axis.set_major_locator(FixedLocator(ticks))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))


def _plot_path(spec, runs, colors, window=DEFAULT_WINDOW):
    title, xlabel, ylabel = KINDS[spec.kind]
    mine = sorted((r for r in runs if r.meta.path == spec.path), key=lambda r: -r.meta.porosity)
    styles = porosity_styles([r.meta.porosity for r in runs])
    span = _zoom_span(spec.kind, mine)
    rf = spec.kind == "redundancy_factor"
    logx = _log_strain_limits(mine) if rf else None
    if span is None and logx is None:
        fig, ax = plt.subplots(figsize=FIGSIZE, constrained_layout=True)
        axes = [ax]
    else:
        # The dense samples reach MPa; the loose ones' paths, tens of kPa,
        # get a panel of their own at the scale of the initial p'. RF's
        # onsets lie within eps_dev 1e-3: a panel on a log strain axis.
        fig, axes = plt.subplots(1, 2, figsize=(2 * FIGSIZE[0], FIGSIZE[1]), constrained_layout=True)
    onsets = {id(run): rf_onset(run, window) for run in mine} if rf else {}
    for k, ax in enumerate(axes):
        on_log = logx is not None and k == 1
        for run in mine:
            x, y = _curve(run, spec.kind)
            if on_log:  # (a log axis would clip eps_dev = 0 to its edge: a flat stretch that is not there)
                x, y = x[x > 0], y[x > 0]
            n = run.meta.porosity
            line, marker = styles[n]
            onset = onsets.get(id(run))
            label = porosity_label(n)
            if onset is not None and onset <= float(run.data["eps_dev"].iloc[0]):
                label += ", RF < 1 from the start"
            ax.plot(x, y, color=colors[n], linestyle=line, label=label)
            if onset is not None:
                # (an onset at the first output, eps_dev 0, is drawn at the log axis' left edge)
                at = max(onset, logx[0]) if on_log else onset
                ax.plot([at], [RF_THRESHOLD], linestyle="none", marker=marker, markersize=7,
                        markerfacecolor=colors[n], markeredgecolor="black", markeredgewidth=0.8,
                        zorder=5, clip_on=False, gid=f"onset {spec.path} {n!r}")
        if rf:
            _rf_line(ax)
        else:
            ax.set_ylim(bottom=0)
        ax.set_xlim(left=0)
        ax.set(title=title.format(path=spec.path), xlabel=xlabel, ylabel=ylabel)
    axes[0].legend(title="porosity" + (" (markers: RF < 1 onset)" if onsets else ""), loc="best")
    if logx is not None:
        log = axes[1]
        log.set_xscale("log")
        log.set_xlim(*logx)
        log.set_xlabel(xlabel + ", log scale")
        log.set_title(f"{title.format(path=spec.path)}: the RF < 1 onsets")
    elif span is not None:
        full, zoom = axes
        # Logarithmic above a tenth of p'_0: every porosity's path reads at full scale.
        p0 = span / ZOOM_STRESS
        full.set_yscale("symlog", linthresh=0.1 * p0, linscale=0.5)
        full.set_ylim(bottom=0)
        _decade_ticks(full.yaxis, 0.1 * p0, full.get_ylim()[1])
        if spec.kind == "stress_path":
            full.set_xscale("symlog", linthresh=0.1 * p0, linscale=0.5)
            full.set_xlim(left=0)
            _decade_ticks(full.xaxis, 0.1 * p0, full.get_xlim()[1])
        full.set_title(f"{title.format(path=spec.path)} (log above {0.1 * p0:.0f} kPa)")
        zoom.set_ylim(0, span)
        if spec.kind == "stress_path":
            zoom.set_xlim(0, span)
        else:
            zoom.set_xscale("symlog", linthresh=1e-3)
            zoom.set_xlim(0, max(float(r.data["eps_dev"].max()) for r in mine))
            zoom.set_xlabel(xlabel + ", linear below 1e-3")
        what = "q and p'" if spec.kind == "stress_path" else "q"
        zoom.set_title(f"{title.format(path=spec.path)}: {what} up to {span:.0f} kPa")
    return fig


def _plot_comparison(runs, colors, window=DEFAULT_WINDOW):
    samples = {}
    for r in runs:                        # one panel per sample, as labelled in legends
        samples.setdefault(porosity_label(r.meta.porosity), []).append(r)
    porosities = sorted(samples, reverse=True)
    styles = path_styles([r.meta.path for r in runs])
    markers = {p: PATH_MARKERS.get(p.upper(), ONSET_MARKERS[(k + 2) % len(ONSET_MARKERS)])
               for k, p in enumerate(styles)}
    # Later paths' onset markers smaller, so that an onset shared by two paths shows both.
    sizes = {p: max(4.0, 8.0 - 2.5 * k) for k, p in enumerate(styles)}
    logx = _log_strain_limits(runs)
    ncols = min(3, len(porosities))
    nrows = math.ceil(len(porosities) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.4 * nrows + 0.6),
                             sharex=True, sharey=True, squeeze=False, constrained_layout=True)
    for ax, label in zip(axes.flat, porosities):
        for run in sorted(samples[label], key=lambda r: path_sort_key(r.meta.path)):
            x, y = _curve(run, "redundancy_factor")
            if logx is not None:
                x, y = x[x > 0], y[x > 0]
            ax.plot(x, y, color=colors[run.meta.porosity], linestyle=styles[run.meta.path],
                    label=run.meta.path)
            onset = rf_onset(run, window)
            if onset is not None:
                ax.plot([max(onset, logx[0]) if logx else onset], [RF_THRESHOLD], linestyle="none",
                        marker=markers[run.meta.path], clip_on=False,
                        markersize=sizes[run.meta.path], markerfacecolor=colors[run.meta.porosity], markeredgecolor="black",
                        markeredgewidth=0.8, zorder=5, gid=f"onset {run.meta.path} {run.meta.porosity!r}")
        _rf_line(ax)
        ax.set_title(label)
        ax.legend(loc="best")
    for ax in axes[-1, :]:
        ax.set_xlabel("eps_dev (-), log scale")
    for ax in axes[:, 0]:
        ax.set_ylabel("RF (-)")
    for ax in list(axes.flat)[len(porosities):]:
        ax.set_visible(False)
    if logx is not None:
        axes[0, 0].set_xscale("log")
        axes[0, 0].set_xlim(*logx)
    else:
        axes[0, 0].set_xlim(left=0)
    fig.suptitle("Redundancy factor: " + " vs ".join(styles) + " (markers: RF < 1 onsets)")
    return fig


def save_figure(fig, outdir, stem):
    files = []
    for fmt in FORMATS:
        final = os.path.join(outdir, f"{stem}.{fmt}")
        metadata = {"Software": None} if fmt == "png" else {"Creator": None, "Producer": None,
                                                              "CreationDate": None}
        with atomic_path(final) as tmp:
            fig.savefig(tmp, format=fmt, dpi=PNG_DPI, metadata=metadata)
        files.append(os.path.basename(final))
    plt.close(fig)
    return files


def make_figures(runs, outdir):
    """Write every figure of ``figure_plan`` for ``runs`` into ``outdir``; return the manifest."""
    os.makedirs(outdir, exist_ok=True)
    colors = porosity_colors([r.meta.porosity for r in runs])
    entries = []
    for spec in figure_plan([r.meta.path for r in runs]):
        with plt.rc_context(STYLE):
            fig = (_plot_comparison(runs, colors) if spec.kind == "rf_comparison"
                   else _plot_path(spec, runs, colors))
        entries.append({"stem": spec.stem, "caption": spec.caption,
                        "files": save_figure(fig, outdir, spec.stem)})
    manifest = {"figures": entries, "runs": [r.meta.file for r in runs]}
    write_text(os.path.join(outdir, MANIFEST), json.dumps(manifest, indent=2) + "\n")
    return manifest
