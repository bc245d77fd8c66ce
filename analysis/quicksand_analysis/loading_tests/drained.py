"""Drained triaxial compression of the samples at a constant lateral stress
(the samples' mean stress unless given), beside the undrained runs."""

from quicksand_analysis.lazy import lazy
from quicksand_analysis.loading_tests import LoadingTest

PATH = "DTC"


def _settings(config):
    """config.drained, its defaults filled in from the workflow's schema (the one place they live)."""
    return config["drained"]


def runs(config, names):
    d = _settings(config)
    lateral = d["lateral_stress"]
    lateral = None if lateral is None or float(lateral) == float(config["mean_stress"]) else float(lateral)
    return [names.RunSpec(PATH, names.SampleSpec(float(p), replicate=k), lateral_stress=lateral)
            for p in d["porosities"] for k in range(1, int(d["replicates"]) + 1)]


def loading(config, run):
    d = _settings(config)
    lateral = run.lateral_stress if run.lateral_stress is not None else float(config["mean_stress"])
    control = {"type": "drained", "lateral_stress": lateral, "axial_rate": float(d["axial_rate"]),
               "axial_strain": float(d["axial_strain"])}
    return {"control": control, "stop": {}, "output": {"every_steps": int(d["every_steps"])}}


def describe(config, run):
    return f"drained triaxial to axial strain {float(_settings(config)['axial_strain']):g}"


def meta(run, doc):
    return {"lateral_stress": doc["control"]["lateral_stress"]}


def plan_extra(config, names, runs_dir):
    """The base undrained runs of the same porosities, drawn beside the drained ones."""
    porosities = {names.ec.porosity_label(r.sample.porosity) for r in runs(config, names)}
    return {"undrained": [f"{runs_dir}/{r.name}.h5" for r in names.base_runs(config)
                          if names.ec.porosity_label(r.sample.porosity) in porosities]}


def analyze(plan, settings, outdir, write_csv):
    import os

    from quicksand_analysis.loading_tests.drained_analysis import analyze_drained
    from quicksand_analysis.figures.drained import write_drained_figures
    from quicksand_analysis.runs.io import read_run

    results = [analyze_drained(read_run(f)) for f in plan["runs"]]
    figures = write_drained_figures(results, plan.get("undrained", []), os.path.join(outdir, "figures"))
    return results, figures


TEST = LoadingTest(
    name="drained", title="quicksand: drained triaxial tests",
    target="the drained triaxial tests beside the undrained ones",
    paths=(PATH,), runs=runs, loading=loading, describe=describe, meta=meta, analyze=analyze,
    result_type=lazy("quicksand_analysis.loading_tests.drained_analysis", "DrainedRun"),
    blocks=lazy("quicksand_analysis.reports.loading", "drained_blocks"), plan_extra=plan_extra)
