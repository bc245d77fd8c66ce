"""Figures, report and the command line, end to end on synthetic runs."""

import os
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import synthetic_runs as S
from quicksand_analysis.__main__ import main
from quicksand_analysis.atomic import atomic_path
from quicksand_analysis.figures.paper import figure_plan
from quicksand_analysis.runs.io import read_runs

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLAIMS = os.path.join(ROOT, "paper", "claims.yaml")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SMALL_GRID = np.concatenate([np.arange(0, 0.01, 2e-4), np.arange(0.01, 0.3001, 5e-3)])


@pytest.fixture(scope="module")
def small_set(tmp_path_factory):
    """Two porosities on UTC and UPS plus one on a path the paper does not have."""
    d = tmp_path_factory.mktemp("small")
    files = S.paper_like_set(str(d), porosities=(0.425, 0.405), eps=SMALL_GRID)
    c = S.paper_like_curves("UTC", 0.411, SMALL_GRID)
    files.append(S.write_run(str(d / "DTC_n0.411.h5"), c["eps"], c["q"], c["p"], c["RF"],
                             c["f"], path="DTC", porosity=0.411))
    return files


def test_figure_plan_names():
    stems = [s.stem for s in figure_plan(["UPS", "UTC"])]
    assert stems == ["fig1_stress_path_UTC", "fig2_stress_path_UPS",
                     "fig3_deviatoric_stress_UTC", "fig4_deviatoric_stress_UPS",
                     "fig5_redundancy_factor_UTC", "fig6_redundancy_factor_UPS",
                     "fig7_rf_comparison"]
    odd = [s.stem for s in figure_plan(["UTC", "my path"])]
    assert "extra_stress_path_my_path" in odd and "fig2_stress_path_UPS" not in odd


def test_figures_are_written(small_set, tmp_path):
    out = tmp_path / "figs"
    assert main(["figures", *small_set, "--outdir", str(out)]) == 0
    plan = figure_plan(["UTC", "UPS", "DTC"])
    assert len(plan) == 10
    for spec in plan:
        png = (out / f"{spec.stem}.png").read_bytes()
        assert png.startswith(PNG_MAGIC) and len(png) > 10_000
        assert (out / f"{spec.stem}.pdf").read_bytes().startswith(b"%PDF")
    assert (out / "figures.json").exists()
    assert not [p for p in os.listdir(out) if ".tmp" in p]


def test_onsets_check_order_report(small_set, tmp_path, capsys):
    csv = tmp_path / "onsets.csv"
    assert main(["onsets", *small_set, "-o", str(csv), "--smooth", "0"]) == 0
    table = pd.read_csv(csv)
    for col in ("path", "porosity", "onset_eps_dev", "min_RF", "regains_RF1", "Z_at_onset",
                "class", "peak_q", "peak_eps_dev", "smooth_window"):
        assert col in table.columns
    assert len(table) == 5 and (table.smooth_window == 0).all()
    ups405 = table[(table.path == "UPS") & (table.porosity == 0.405)].iloc[0]
    assert np.isnan(ups405.onset_eps_dev) and ups405["class"] == "no flow"

    assert main(["check-order", str(csv)]) == 0
    assert "ordered" in capsys.readouterr().out

    figs = tmp_path / "figs"
    assert main(["figures", *small_set, "--outdir", str(figs)]) == 0
    md, html = tmp_path / "paper" / "report.md", tmp_path / "paper" / "report.html"
    assert main(["report", *small_set, "--onsets", str(csv), "--claims", CLAIMS,
                 "--figures", str(figs), "--md", str(md), "--html", str(html)]) == 0
    text = md.read_text()
    assert "| C1-p-rise |" in text and "smoothing" in text.lower()
    for rel in re.findall(r"!\[[^]]*\]\(([^)]+)\)", text):
        assert not os.path.isabs(rel) and (md.parent / rel).is_file()
    page = html.read_text()
    assert page.count("data:image/png;base64,") == 10
    assert not re.search(r"https?://", page)
    assert "<style>" in page and "C10-ups-more-resistant" in page
    assert "Claims reproduced: 10 of 10 (0 not reproduced)" in page


def test_report_rejects_a_stale_onset_table(small_set, tmp_path, capsys):
    csv = tmp_path / "onsets.csv"
    assert main(["onsets", *small_set, "-o", str(csv)]) == 0
    table = pd.read_csv(csv)
    table.loc[0, "onset_eps_dev"] = 0.123
    table.to_csv(csv, index=False)
    figs = tmp_path / "figs"
    main(["figures", *small_set, "--outdir", str(figs)])
    md = tmp_path / "r.md"
    assert main(["report", *small_set, "--onsets", str(csv), "--claims", CLAIMS,
                 "--figures", str(figs), "--md", str(md)]) == 2
    assert "regenerate" in capsys.readouterr().err and not md.exists()
    # figures missing -> clean error too
    assert main(["report", *small_set, "--claims", CLAIMS, "--figures", str(tmp_path / "none"),
                 "--md", str(md)]) == 2
    assert "missing fig1_stress_path_UTC.png" in capsys.readouterr().err


def test_check_order_violation_exit_code(tmp_path, capsys):
    csv = tmp_path / "onsets.csv"
    pd.DataFrame({"path": ["UTC", "UTC"], "porosity": [0.425, 0.405],
                  "onset_eps_dev": [0.05, 0.01]}).to_csv(csv, index=False)
    assert main(["check-order", str(csv)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "n=0.425" in err and "n=0.405" in err
    pd.DataFrame({"path": ["UTC"], "porosity": [0.4]}).to_csv(csv, index=False)
    assert main(["check-order", str(csv)]) == 2
    assert "missing column(s) onset_eps_dev" in capsys.readouterr().err


def test_bad_inputs_give_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "UTC_n0.425.h5"
    bad.write_text("garbage")
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "analysis"))
    out = tmp_path / "o.csv"
    for args in (["onsets", str(bad), "-o", str(out)],
                 ["onsets", str(tmp_path / "missing.h5"), "-o", str(out)],
                 ["onsets", str(bad)],
                 ["onsets", str(bad), "-o", str(out), "--smooth", "-1"],
                 ["frobnicate"]):
        proc = subprocess.run([sys.executable, "-m", "quicksand_analysis", *args], env=env,
                              capture_output=True, text=True, cwd=tmp_path)
        assert proc.returncode == 2, (args, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
        assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_atomic_path_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.csv"
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            open(tmp, "w").write("partial")
            raise RuntimeError("killed")
    assert os.listdir(tmp_path) == []


def test_runs_are_read_in_paper_order(small_set):
    """UTC, UPS, then other paths; loosest first within a path; whatever the argument order."""
    labels = [r.meta.label for r in read_runs(list(reversed(small_set)))]
    assert labels == ["UTC n = 0.425", "UTC n = 0.405", "UPS n = 0.425", "UPS n = 0.405",
                      "DTC n = 0.411"]


def test_stress_figures_get_a_zoom_panel_when_the_dense_paths_dwarf_the_loose(tmp_path):
    """When the densest path reaches many times p'_0 (as the real dense samples'
    MPa), Figures 1-4 get a second panel at the scale of p'_0 where the loose
    samples' paths are read, and their first panel's stress axes turn
    logarithmic; a set whose paths all read at full scale (the paper-like
    set) does not. (RF figures always have two: linear and log strain.)"""
    import matplotlib.pyplot as plt

    from quicksand_analysis.figures import paper as figures

    def dense_to_mpa(path, n, c):
        if n == 0.405:
            c["q"], c["p"] = 30 * c["q"], 30 * c["p"] - 29 * S.P0

    for directory, modify, zoomed in (("plain", None, False), ("mpa", dense_to_mpa, True)):
        d = tmp_path / directory
        d.mkdir()
        runs = read_runs(S.paper_like_set(str(d), modify))
        colors = figures.porosity_colors([r.meta.porosity for r in runs])
        for kind in ("stress_path", "deviatoric_stress", "redundancy_factor"):
            fig = figures._plot_path(figures.FigureSpec("x", kind, "UTC", ""), runs, colors)
            panels = 2 if zoomed or kind == "redundancy_factor" else 1
            assert len(fig.axes) == panels, (directory, kind)
            if panels == 2 and kind != "redundancy_factor":
                assert fig.axes[1].get_ylim()[1] == pytest.approx(2.0 * S.P0 / 1e3, rel=0.01)
                assert fig.axes[0].get_yscale() == "symlog"
            plt.close(fig)
