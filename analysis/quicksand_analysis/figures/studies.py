"""The studies' figures (PNG + PDF, the style of Figures 1-7): the kinds of
figure a study draws what its axis changes with. Which of them each study
draws is its module's (studies/NAME.py, ``figures``):

=======================================  ===========================================
``stress_paths_by_condition``            q-p' under every condition, loosest and densest sample
``against_inertial``                     a run quantity against the inertial number, replicate ranges
``small_strain_by_condition``            f, Z and RF over the first 1 % under each condition (log strain)
``timestep_over_run``                    the step each condition takes over the run
``replicate_bands``                      RF(eps_dev): median and range over replicates
``side_by_side``                         q and RF, one line style per condition
``preparation_structure``                Z and rattler fractions at the start, per condition
=======================================  ===========================================

Stress axes are in kPa on a logarithmic scale where the loose samples' tens
of kPa and the dense ones' MPa share a panel.
"""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

from quicksand_analysis.figures.paper import STYLE, save_figure, porosity_colors  # noqa: E402
from quicksand_analysis.runs.io import path_sort_key, porosity_label, read_run  # noqa: E402
from quicksand_analysis.studies.evaluate import group_runs  # noqa: E402

KPA = 1e-3
LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1)))


def _paths(result):
    return sorted({r.path for r in result.runs}, key=path_sort_key)


def _porosities(result):
    return sorted({r.porosity for r in result.runs}, reverse=True)


def _files(result, condition, path, porosity):
    return [r.file for r in group_runs(result).get((condition, path, porosity), [])]


def _first_run(result, condition, path, porosity):
    files = _files(result, condition, path, porosity)
    return read_run(files[0]) if files else None


def _grid(nrows, ncols, **kw):
    return plt.subplots(nrows, ncols, figsize=(4.4 * ncols, 3.6 * nrows + 0.6), squeeze=False,
                        constrained_layout=True, **kw)


def _log_q(ax):
    ax.set_yscale("log")
    ax.set_ylim(bottom=1.0)


def stress_paths_by_condition(result, stem_prefix):
    """q-p' of the loosest and the densest sample of each path, one curve per condition."""
    porosities = _porosities(result)
    chosen = [porosities[0], porosities[-1]] if len(porosities) > 1 else porosities
    paths = _paths(result)
    fig, axes = _grid(len(paths), len(chosen))
    for i, path in enumerate(paths):
        for j, n in enumerate(chosen):
            ax = axes[i][j]
            for k, cond in enumerate(result.conditions):
                run = _first_run(result, cond["key"], path, n)
                if run is None:
                    continue
                ax.plot(run.data["p"] * KPA, run.data["q"] * KPA, linestyle=LINESTYLES[k % len(LINESTYLES)],
                        label=cond["label"])
            ax.set(title=f"{path}, {porosity_label(n)}", xlabel="p' (kPa)", ylabel="q (kPa)")
            ax.set_xscale("log")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            _log_q(ax)
            ax.legend(fontsize=8)
    fig.suptitle("Stress paths (replicate set 1; log axes)")
    return {f"{stem_prefix}_stress_paths": fig}


def against_inertial(result, quantity, ylabel, title, log_y):
    paths = _paths(result)
    colors = porosity_colors(_porosities(result))
    fig, axes = _grid(1, len(paths))
    groups = group_runs(result)
    for ax, path in zip(axes[0], paths):
        for n in _porosities(result):
            xs, ys, lo, hi = [], [], [], []
            for cond in result.conditions:
                runs = groups.get((cond["key"], path, n), [])
                values = [quantity(r) for r in runs]
                values = [v for v in values if v is not None and math.isfinite(v)]
                if not runs or not values:
                    continue
                xs.append(float(np.median([r.inertial_start for r in runs])))
                ys.append(float(np.median(values)))
                lo.append(ys[-1] - min(values))
                hi.append(max(values) - ys[-1])
            if xs:
                order = np.argsort(xs)
                ax.errorbar(np.array(xs)[order], np.array(ys)[order],
                            yerr=[np.array(lo)[order], np.array(hi)[order]], marker="o", capsize=3,
                            color=colors[n], label=porosity_label(n))
        ax.set_xscale("log")
        if log_y:
            ax.set_yscale("log")
        ax.set(title=path, xlabel="inertial number at the start, I (-)", ylabel=ylabel)
    # One legend beside the panels: inside, nine porosities hide the curves.
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        axes[0][-1].legend(handles, labels, loc="center left", bbox_to_anchor=(1.02, 0.5),
                           fontsize=8, title="median, range\nover replicates", title_fontsize=8)
    fig.suptitle(title)
    return fig


def small_strain_by_condition(result, stem_prefix, until=0.01):
    """f, Z and RF over the first `until` of eps_dev (log axis) for the loosest
    and the densest sample, one line style per condition (replicate set 1)."""
    porosities = _porosities(result)
    chosen = [porosities[0], porosities[-1]] if len(porosities) > 1 else porosities
    paths = _paths(result)
    keys = (("f_sliding", "sliding fraction f (-)"), ("Z", "Z (-)"), ("RF", "RF (-)"))
    fig, axes = _grid(len(keys), len(chosen) * len(paths), sharex=True)
    columns = [(path, n) for n in chosen for path in paths]
    for j, (path, n) in enumerate(columns):
        for k, cond in enumerate(result.conditions):
            run = _first_run(result, cond["key"], path, n)
            if run is None:
                continue
            d = run.data[(run.data["eps_dev"] > 0) & (run.data["eps_dev"] <= until)]
            for i, (key, _) in enumerate(keys):
                axes[i][j].plot(d["eps_dev"], d[key], linestyle=LINESTYLES[k % len(LINESTYLES)],
                                label=cond["label"])
        for i, (key, ylabel) in enumerate(keys):
            ax = axes[i][j]
            ax.set_xscale("log")
            if key == "RF":
                ax.axhline(1.0, color="0.25", linewidth=1.0, linestyle=(0, (4, 2)))
            ax.set(ylabel=ylabel)
        axes[0][j].set_title(f"{path}, {porosity_label(n)}")
        axes[-1][j].set_xlabel("eps_dev (-)")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle(f"The first {until:g} of strain under each condition (log strain; replicate set 1)")
    return {f"{stem_prefix}_small_strain": fig}


def timestep_over_run(result):
    """dt against eps_dev under each condition, loosest and densest sample."""
    porosities = _porosities(result)
    chosen = [porosities[0], porosities[-1]] if len(porosities) > 1 else porosities
    paths = _paths(result)
    fig, axes = _grid(1, len(paths), sharey=True)
    for ax, path in zip(axes[0], paths):
        for k, cond in enumerate(result.conditions):
            for n in chosen:
                run = _first_run(result, cond["key"], path, n)
                if run is None or "dt" not in run.data:
                    continue
                ax.plot(run.data["eps_dev"], run.data["dt"], linestyle=LINESTYLES[k % len(LINESTYLES)],
                        label=f"{cond['label']}, {porosity_label(n)}")
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set(title=path, xlabel="eps_dev (-, linear below 0.01)", ylabel="dt (s)")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle("The time step over the run (loosest and densest sample)")
    return {"timestep_dt": fig}


def _common_grid(runs_data, key):
    end = min(float(d["eps_dev"].iloc[-1]) for d in runs_data)
    grid = np.concatenate([np.linspace(0.0, min(0.01, end), 200), np.linspace(min(0.01, end), end, 300)[1:]])
    return grid, np.array([np.interp(grid, d["eps_dev"], d[key]) for d in runs_data])


def replicate_bands(result, key="RF", ylabel="RF (-)", stem="replicates_rf_bands"):
    """Per porosity and path: the median curve and the min-max band over every
    run of the study at that path and porosity (its replicate sets)."""
    porosities = _porosities(result)
    paths = _paths(result)
    ncols = min(3, len(porosities))
    nrows = math.ceil(len(porosities) / ncols)
    fig, axes = _grid(nrows, ncols, sharex=True)
    by_key = {}
    for r in result.runs:
        by_key.setdefault((r.path, r.porosity), []).append(r.file)
    for ax, n in zip(axes.flat, porosities):
        for k, path in enumerate(paths):
            files = list(dict.fromkeys(by_key.get((path, n), [])))  # (a run in several conditions once)
            if not files:
                continue
            data = [read_run(f).data for f in files]
            grid, values = _common_grid(data, key)
            ax.fill_between(grid, values.min(axis=0), values.max(axis=0), alpha=0.25, color=f"C{k}")
            ax.plot(grid, np.median(values, axis=0), color=f"C{k}", label=f"{path} ({len(files)} runs)")
        if key == "RF":
            ax.axhline(1.0, color="0.25", linewidth=1.0, linestyle=(0, (4, 2)))
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set(title=porosity_label(n), xlabel="eps_dev (-, linear below 0.01)", ylabel=ylabel)
        ax.legend(fontsize=8)
    for ax in list(axes.flat)[len(porosities):]:
        ax.set_visible(False)
    fig.suptitle(f"{ylabel.split(' ')[0]} over replicates: median and range")
    return {stem: fig}


def side_by_side(result, stem_prefix):
    """q and RF against eps_dev per porosity, one line style per condition."""
    porosities = _porosities(result)
    paths = _paths(result)
    colors = porosity_colors(porosities)
    figs = {}
    for kind, key, ylabel in (("q", "q", "q (kPa)"), ("rf", "RF", "RF (-)")):
        fig, axes = _grid(1, len(paths), sharey=True)
        for ax, path in zip(axes[0], paths):
            for k, cond in enumerate(result.conditions):
                for n in porosities:
                    run = _first_run(result, cond["key"], path, n)
                    if run is None:
                        continue
                    y = run.data[key] * (KPA if key == "q" else 1.0)
                    ax.plot(run.data["eps_dev"], y, color=colors[n], linestyle=LINESTYLES[k % len(LINESTYLES)],
                            label=f"{cond['label']}, {porosity_label(n)}" if k == 0 or n == porosities[0] else None)
            if key == "q":
                _log_q(ax)
            else:
                ax.axhline(1.0, color="0.25", linewidth=1.0, linestyle=(0, (4, 2)))
            ax.set_xscale("symlog", linthresh=0.01)
            ax.set(title=path, xlabel="eps_dev (-, linear below 0.01)", ylabel=ylabel)
        handles, labels = axes[0][0].get_legend_handles_labels()
        axes[0][-1].legend(handles, labels, fontsize=6, ncol=1 + len(labels) // 8)
        fig.suptitle(" vs ".join(c["label"] for c in result.conditions) + " (line style), replicate set 1")
        figs[f"{stem_prefix}_{kind}"] = fig
    return figs


def preparation_structure(result):
    """Z and the rattler fraction at the start of the runs, per protocol and porosity."""
    fig, axes = _grid(1, 2)
    for k, cond in enumerate(result.conditions):
        runs = [r for r in result.runs if r.condition == cond["key"] and r.path == _paths(result)[0]]
        by_n = {}
        for r in runs:
            by_n.setdefault(r.porosity, []).append(r)
        ns = sorted(by_n)
        for ax, attr, label in ((axes[0][0], "z_start", "Z at the start (-)"),
                                (axes[0][1], "rattlers_start", "rattler fraction at the start (-)")):
            med = [np.nanmedian([getattr(r, attr) for r in by_n[n]]) for n in ns]
            ax.plot(ns, med, marker="os^v"[k % 4], linestyle=LINESTYLES[k % len(LINESTYLES)], label=cond["label"])
            ax.set(xlabel="porosity n (-)", ylabel=label)
    for ax in axes[0]:
        ax.legend(fontsize=8)
    fig.suptitle("The samples' structure at equal porosity")
    return {"preparation_structure": fig}


def write_study_figures(draw, result, outdir):
    """Draw (`draw`: the study's figures, result -> {stem: figure}) and save
    the study's figures; [(png path, caption)]."""
    os.makedirs(outdir, exist_ok=True)
    out = []
    with plt.rc_context(STYLE):
        for stem, fig in draw(result).items():
            title = fig._suptitle.get_text() if fig._suptitle is not None else stem
            save_figure(fig, outdir, stem)
            out.append((os.path.join(outdir, f"{stem}.png"), title))
    return out

