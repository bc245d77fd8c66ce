"""Cyclic undrained tests: every CSR on each replicate sample of each
porosity; the axial strain rate reversed at q = +-2 CSR p'_0; N_L by every
liquefaction criterion, the CSR-N_L curves."""

from quicksand_analysis.loading_tests import LoadingTest

PATHS = {"triaxial": "CTX", "plane_strain": "CPS"}


def _settings(config):
    return config.get("cyclic") or {}


def runs(config, names):
    c = _settings(config)
    path = PATHS[c.get("path", "triaxial")]
    return [names.RunSpec(path, names.SampleSpec(float(p), replicate=k), csr=float(csr))
            for p in c.get("porosities", []) for k in range(1, int(c.get("replicates", 1)) + 1)
            for csr in c.get("csr", [])]


def loading(config, run):
    c = _settings(config)
    liquefaction = {"double_amplitude": 0.05, "p_ratio": 0.05, **(c.get("liquefaction") or {})}
    path = next(k for k, v in PATHS.items() if v == run.path)
    control = {"type": "cyclic_undrained", "csr": run.csr, "rate": float(c.get("rate", 1e-5)), "path": path,
               "max_cycles": int(c.get("max_cycles", 30)), "liquefaction": {**liquefaction, "end": "all"}}
    return {"control": control, "stop": {}, "output": {"every_steps": int(c.get("every_steps", 50))}}


def describe(config, run):
    c = _settings(config)
    return f"cyclic undrained {c.get('path', 'triaxial')} at CSR {run.csr:g}, up to {c.get('max_cycles', 30)} cycles"


def meta(run, doc):
    return {"csr": run.csr}


def analyze(plan, settings, outdir, write_csv):
    import os

    from quicksand_analysis.loading_tests.cyclic_analysis import analyze_cyclic, summary_rows
    from quicksand_analysis.figures.cyclic import write_cyclic_figures
    from quicksand_analysis.runs.io import read_run

    results = [analyze_cyclic(read_run(f)) for f in plan["runs"]]
    write_csv(os.path.join(outdir, "summary.csv"), summary_rows(results))
    liquefaction = settings.get("liquefaction") or {}
    figures = write_cyclic_figures(results, float(liquefaction.get("double_amplitude", 0.05)),
                                   float(liquefaction.get("p_ratio", 0.05)), os.path.join(outdir, "figures"))
    return results, figures


def blocks(results, settings, figures):
    from quicksand_analysis.reports.loading import cyclic_blocks

    return cyclic_blocks(results, settings, figures)


def _result_type():
    from quicksand_analysis.loading_tests.cyclic_analysis import CyclicRun

    return CyclicRun


TEST = LoadingTest(
    name="cyclic", title="quicksand: cyclic undrained tests",
    target="the cyclic undrained tests: N_L by criterion, the CSR-N_L curves, the report",
    paths=tuple(PATHS.values()), runs=runs, loading=loading, describe=describe, meta=meta,
    analyze=analyze, result_type=_result_type(), blocks=blocks)
