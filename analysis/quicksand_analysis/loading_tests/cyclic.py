"""Cyclic undrained tests: every CSR on each replicate sample of each
porosity; the axial strain rate reversed at q = +-2 CSR p'_0; N_L by every
liquefaction criterion, the CSR-N_L curves."""

from quicksand_analysis.lazy import lazy
from quicksand_analysis.loading_tests import LoadingTest

PATHS = {"triaxial": "CTX", "plane_strain": "CPS"}


def _settings(config):
    """config.cyclic, its defaults filled in from the workflow's schema (the one place they live)."""
    return config["cyclic"]


def runs(config, names):
    c = _settings(config)
    return [names.RunSpec(PATHS[c["path"]], names.SampleSpec(float(p), replicate=k), csr=float(csr))
            for p in c["porosities"] for k in range(1, int(c["replicates"]) + 1) for csr in c["csr"]]


def loading(config, run):
    c = _settings(config)
    path = next(k for k, v in PATHS.items() if v == run.path)
    control = {"type": "cyclic_undrained", "csr": run.csr, "rate": float(c["rate"]), "path": path,
               "max_cycles": int(c["max_cycles"]), "liquefaction": {**c["liquefaction"], "end": "all"}}
    return {"control": control, "stop": {}, "output": {"every_steps": int(c["every_steps"])}}


def describe(config, run):
    c = _settings(config)
    return f"cyclic undrained {c['path']} at CSR {run.csr:g}, up to {c['max_cycles']} cycles"


def meta(run, doc):
    return {"csr": run.csr}


def analyze(plan, settings, outdir, write_csv):
    import os

    from quicksand_analysis.figures.cyclic import write_cyclic_figures
    from quicksand_analysis.loading_tests.cyclic_analysis import analyze_cyclic, loading_settings, summary_rows
    from quicksand_analysis.runs.io import read_run

    runs = [read_run(f) for f in plan["runs"]]
    results = [analyze_cyclic(run) for run in runs]
    write_csv(os.path.join(outdir, "summary.csv"), summary_rows(results))
    if not runs:
        return results, []
    # The criteria the figures mark: the runs' own, as each run file records them.
    _, _, double_amplitude, p_ratio = loading_settings(runs[0])
    figures = write_cyclic_figures(results, double_amplitude, p_ratio, os.path.join(outdir, "figures"))
    return results, figures


TEST = LoadingTest(
    name="cyclic", title="quicksand: cyclic undrained tests",
    target="the cyclic undrained tests: N_L by criterion, the CSR-N_L curves, the report",
    paths=tuple(PATHS.values()), runs=runs, loading=loading, describe=describe, meta=meta,
    analyze=analyze, result_type=lazy("quicksand_analysis.loading_tests.cyclic_analysis", "CyclicRun"),
    blocks=lazy("quicksand_analysis.reports.loading", "cyclic_blocks"))
