"""Figures 5-7 show where RF goes below 1: a log-strain panel (Figure 7's
panels are log in strain), each run's onset marked on its curve where the
onset table puts it, porosities told apart by line style as well as colour.

    /usr/bin/python3 -m pytest tests/python/test_figures_onsets.py -q
"""

import matplotlib.pyplot as plt
import numpy as np
import pytest

import synthetic_runs as S
from quicksand_analysis.figures import paper as figures
from quicksand_analysis.runs.io import read_runs
from quicksand_analysis.runs.summary import analyze_run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return read_runs(S.paper_like_set(str(tmp_path_factory.mktemp("figs"))))


def onset_markers(ax):
    return {line.get_gid(): line for line in ax.lines if (line.get_gid() or "").startswith("onset ")}


@pytest.mark.parametrize("path", ["UTC", "UPS"])
def test_rf_figures_have_a_log_strain_panel_with_every_onset_marked(runs, path):
    colors = figures.porosity_colors([r.meta.porosity for r in runs])
    fig = figures._plot_path(figures.FigureSpec("x", "redundancy_factor", path, ""), runs, colors)
    linear, log = fig.axes
    assert linear.get_xscale() == "linear" and log.get_xscale() == "log"
    lo, hi = log.get_xlim()
    assert 0 < lo < 1e-5 and hi >= 0.30  # (from the first fine output to the end)
    mine = [r for r in runs if r.meta.path == path]
    for ax in (linear, log):
        markers = onset_markers(ax)
        for run in mine:
            onset = analyze_run(run).rf.onset_eps_dev  # (what onsets.csv says)
            gid = f"onset {path} {run.meta.porosity!r}"
            if onset is None:
                assert gid not in markers
                continue
            (x,), (y,) = markers[gid].get_data()
            assert x == pytest.approx(onset) and y == 1.0, gid
            assert onset == pytest.approx(S.rf_onset(path, run.meta.porosity), rel=0.05)
    # No eps_dev = 0 on the log panel (it would be clipped to its edge, a flat stretch).
    for line in log.lines:
        x = np.asarray(line.get_xdata(), dtype=float)
        if x.size > 2:  # (the curves; the RF = 1 line spans the axes in their own coordinates)
            assert (x > 0).all()
    # Each porosity has a line style of its own, not only a shade.
    curves = [line for line in linear.lines if len(line.get_xdata()) > 2]
    assert len(curves) == len(mine)
    styles = {str(getattr(line, "_unscaled_dash_pattern", line.get_linestyle())) for line in curves}
    assert len(styles) == len(mine), styles
    plt.close(fig)


def test_an_onset_at_the_first_output_is_drawn_at_the_log_axis_edge(tmp_path):
    def below_from_start(path, n, c):
        if n == 0.425:
            c["RF"] = np.minimum(c["RF"], 0.9)

    runs = read_runs(S.paper_like_set(str(tmp_path), below_from_start, paths=("UTC",)))
    colors = figures.porosity_colors([r.meta.porosity for r in runs])
    fig = figures._plot_path(figures.FigureSpec("x", "redundancy_factor", "UTC", ""), runs, colors)
    log = fig.axes[1]
    (x,), _ = onset_markers(log)["onset UTC 0.425"].get_data()
    assert x == pytest.approx(log.get_xlim()[0])
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "n = 0.425, RF < 1 from the start" in labels
    plt.close(fig)


def test_figure_7_is_log_in_strain_with_each_paths_onset(runs):
    colors = figures.porosity_colors([r.meta.porosity for r in runs])
    fig = figures._plot_comparison(runs, colors)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == 6 and all(ax.get_xscale() == "log" for ax in visible)
    marked = set()
    for ax in visible:
        marked |= set(onset_markers(ax))
    expected = {f"onset {r.meta.path} {r.meta.porosity!r}" for r in runs
                if analyze_run(r).rf.onset_eps_dev is not None}
    assert marked == expected and len(expected) == 11  # (UPS n = 0.405 never crosses)
    plt.close(fig)
