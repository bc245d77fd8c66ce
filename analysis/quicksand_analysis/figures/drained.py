"""The drained tests' figure (PNG + PDF): q and eps_v against the axial
strain by porosity, the undrained triaxial runs of the same samples beside
them (``drained_response``)."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from quicksand_analysis.figures.paper import STYLE, save_figure, porosity_colors  # noqa: E402
from quicksand_analysis.runs.io import porosity_label, read_run  # noqa: E402

KPA = 1e-3


def drained_response(drained, undrained):
    colors = porosity_colors([r.porosity for r in drained])
    fig, axes = plt.subplots(1, 3, figsize=(14.0, 4.2), constrained_layout=True)
    for r in drained:
        df = read_run(r.file).data
        label = porosity_label(r.porosity) + (f" r{r.replicate}" if r.replicate > 1 else "")
        style = "-" if r.replicate == 1 else ":"
        axes[0].plot(100 * df["e1"], df["q"] * KPA, style, color=colors[r.porosity], label=label)
        axes[1].plot(100 * df["e1"], 100 * df["eps_vol"], style, color=colors[r.porosity], label=label)
    for run in undrained:
        if run.meta.porosity in colors and run.meta.path == "UTC":
            df = run.data
            axes[2].plot(100 * df["e1"], df["q"] * KPA, color=colors[run.meta.porosity],
                         label=porosity_label(run.meta.porosity))
    axes[0].set_ylabel("q (kPa)")
    axes[0].set_title("drained: deviatoric stress")
    axes[1].set_ylabel("volumetric strain eps_v (%), + contraction")
    axes[1].axhline(0.0, color="0.5", lw=0.6)
    axes[1].set_title("drained: volume change")
    axes[2].set_yscale("log")
    axes[2].set_ylabel("q (kPa)")
    axes[2].set_title("undrained (UTC), the same samples")
    for ax in axes:
        ax.set_xlabel("axial strain e_a (%)")
        ax.legend()
    fig.suptitle("Drained triaxial compression beside the undrained response")
    return fig


def write_drained_figures(drained, undrained_files, outdir):
    """Draw and save the figure; [(png path, caption)]."""
    os.makedirs(outdir, exist_ok=True)
    if not drained:
        return []
    undrained = [read_run(f) for f in undrained_files]
    with plt.rc_context(STYLE):
        fig = drained_response(drained, undrained)
        title = fig._suptitle.get_text()
        save_figure(fig, outdir, "drained_response")
    return [(os.path.join(outdir, "drained_response.png"), title)]
