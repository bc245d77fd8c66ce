"""The cyclic tests' figures (PNG + PDF, the style of Figures 1-7).

==========================  ===================================================
``cyclic_csr_nl``           CSR against N_L (log N) by porosity, one panel per
                            criterion (strain, p'); open markers at the cycles a
                            run was followed to when the criterion was not met
``cyclic_butterfly``        one run per porosity: q-p' (the butterfly) and the
                            q-e_a loops
``cyclic_rf``               RF against the cycle number N, with RF = 1, every
                            CSR of each porosity's first replicate
==========================  ===================================================
"""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from quicksand_analysis.loading_tests.cyclic_analysis import cycle_coordinate, signed_q  # noqa: E402
from quicksand_analysis.figures.paper import STYLE, save_figure, porosity_colors  # noqa: E402
from quicksand_analysis.runs.io import porosity_label, read_run  # noqa: E402

KPA = 1e-3
CRITERION_LABELS = {"strain": "double-amplitude axial strain {}", "p": "p' below {} of p'_0"}


def csr_nl(results, double_amplitude, p_ratio):
    colors = porosity_colors([r.porosity for r in results])
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.2), constrained_layout=True, sharey=True)
    thresholds = {"strain": f"{100 * double_amplitude:g} %", "p": f"{100 * p_ratio:g} %"}
    for ax, criterion in zip(axes, ("strain", "p")):
        for n in sorted(colors, reverse=True):
            rs = [r for r in results if r.porosity == n]
            met = [(getattr(r, f"n_l_{criterion}"), r.csr) for r in rs if not math.isnan(getattr(r, f"n_l_{criterion}"))]
            censored = [(r.n_end, r.csr) for r in rs if math.isnan(getattr(r, f"n_l_{criterion}"))]
            if met:
                x, y = zip(*met)
                ax.plot(x, y, "o", color=colors[n], label=porosity_label(n))
                medians = sorted({csr: np.median([m for m, c in met if c == csr]) for csr in set(y)}.items())
                ax.plot([m for _, m in medians], [c for c, _ in medians], "-", color=colors[n], alpha=0.7)
            if censored:
                x, y = zip(*censored)
                ax.plot(x, y, ">", mfc="none", color=colors[n],
                        label=None if met else f"{porosity_label(n)} (not met)")
        ax.set_xscale("log")
        ax.set_xlabel("cycles to liquefaction N_L")
        ax.set_title(CRITERION_LABELS[criterion].format(thresholds[criterion]))
    axes[0].set_ylabel("CSR = q_cyc / (2 p'_0)")
    axes[0].legend()
    fig.suptitle("Cyclic resistance: CSR against cycles to liquefaction (open: not met by the run's end)")
    return fig


def _example(results, porosity):
    """The run of a porosity to draw: the lowest CSR that liquefied by either
    criterion (the most cycles to look at), else the highest CSR."""
    rs = sorted((r for r in results if r.porosity == porosity and r.replicate == 1), key=lambda r: r.csr)
    liquefied = [r for r in rs if not (math.isnan(r.n_l_strain) and math.isnan(r.n_l_p))]
    return (liquefied or rs[::-1] or [None])[0]


def butterfly(results):
    porosities = sorted({r.porosity for r in results}, reverse=True)
    fig, axes = plt.subplots(2, len(porosities), figsize=(4.6 * len(porosities), 7.4), squeeze=False,
                             constrained_layout=True)
    for col, n in enumerate(porosities):
        r = _example(results, n)
        if r is None:
            continue
        df = read_run(r.file).data
        q = signed_q(df, "plane_strain" if r.path == "CPS" else "triaxial") * KPA
        axes[0, col].plot(df["p"] * KPA, q, lw=0.8)
        axes[0, col].set_xlabel("p' (kPa)")
        axes[0, col].set_title(f"{porosity_label(n)}, CSR {r.csr:g}")
        axes[1, col].plot(100 * df["e1"], q, lw=0.8)
        axes[1, col].set_xlabel("axial strain e_a (%)")
        for ax in axes[:, col]:
            for sign in (1, -1):
                ax.axhline(sign * r.q_cyc * KPA, color="0.5", lw=0.6, ls=":")
    axes[0, 0].set_ylabel("q (kPa), + compression")
    axes[1, 0].set_ylabel("q (kPa), + compression")
    fig.suptitle("Cyclic undrained paths: q-p' (the butterfly) and q-e_a loops")
    return fig


def rf_by_cycle(results):
    porosities = sorted({r.porosity for r in results}, reverse=True)
    fig, axes = plt.subplots(1, len(porosities), figsize=(4.6 * len(porosities), 3.8), squeeze=False,
                             constrained_layout=True, sharey=True)
    for ax, n in zip(axes[0], porosities):
        rs = sorted((r for r in results if r.porosity == n and r.replicate == 1), key=lambda r: r.csr)
        shades = plt.get_cmap("plasma")(np.linspace(0.0, 0.8, max(1, len(rs))))
        for r, color in zip(rs, shades):
            df = read_run(r.file).data
            cycles = cycle_coordinate(signed_q(df, "plane_strain" if r.path == "CPS" else "triaxial"),
                                      df["reversals"], r.q_cyc)
            ax.plot(np.maximum(cycles, 1e-3), df["RF"], color=color, lw=0.9, label=f"CSR {r.csr:g}")
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_xlabel("cycle N")
        ax.set_title(porosity_label(n))
        ax.legend()
    axes[0, 0].set_ylabel("RF = Z (3 - 2f) / 12")
    fig.suptitle("Redundancy factor through the cycles (RF = 1 dashed)")
    return fig


def write_cyclic_figures(results, double_amplitude, p_ratio, outdir):
    """Draw and save the figures; [(png path, caption)]."""
    os.makedirs(outdir, exist_ok=True)
    out = []
    if not results:
        return out
    with plt.rc_context(STYLE):
        for stem, fig in (("cyclic_csr_nl", csr_nl(results, double_amplitude, p_ratio)),
                          ("cyclic_butterfly", butterfly(results)), ("cyclic_rf", rf_by_cycle(results))):
            title = fig._suptitle.get_text()
            save_figure(fig, outdir, stem)
            out.append((os.path.join(outdir, f"{stem}.png"), title))
    return out
