"""The strain-rate study: every strain path's rates times each factor, on
replicate sets; whether the two slowest rates that decide each quantity
agree within the sets' scatter, and the claims at the converged rate."""

from quicksand_analysis.lazy import lazy
from quicksand_analysis.studies import Study


def conditions(config, names):
    porosities = names.study_porosities(config, "rate")
    k = int(names.study_settings(config, "rate").get("replicates", 1))
    out = []
    for f, end in names.rate_factors(config):
        label = f"rate x{names.factor_label(f)}" + (f" to eps_dev {end:g}" if end is not None else "")
        out.append(names.Condition("rate", f"x{names.factor_label(f)}", label, f,
                                   names.replicate_sets(config, porosities, k,
                                                        lambda path, p, r, f=f, end=end: names.RunSpec(
                                                            path, names.SampleSpec(p, replicate=r), f,
                                                            eps_dev_end=end)),
                                   eps_dev_end=end))
    return out


def figures(result):
    from quicksand_analysis.studies.evaluate import SMALL_STRAIN
    from quicksand_analysis.figures.studies import (KPA, against_inertial,
                                                   small_strain_by_condition, stress_paths_by_condition)

    figs = stress_paths_by_condition(result, "rate")
    figs["rate_onset_vs_inertial"] = against_inertial(
        result, lambda r: r.onset, "RF < 1 onset, eps_dev (-)",
        "RF < 1 onset against the inertial number (never below 1: not drawn)", log_y=True)
    figs["rate_sliding_vs_inertial"] = against_inertial(
        result, lambda r: r.f_small, f"sliding fraction f at eps_dev {SMALL_STRAIN:g} (-)",
        "Sliding contacts early in the run against the inertial number", log_y=False)
    figs["rate_min_rf_vs_inertial"] = against_inertial(
        result, lambda r: r.min_rf, "minimum RF (-)", "The minimum RF against the inertial number", log_y=False)
    figs["rate_peak_q_vs_inertial"] = against_inertial(
        result, lambda r: r.peak_q * KPA, "peak q (kPa)", "Peak q against the inertial number", log_y=True)
    figs.update(small_strain_by_condition(result, "rate"))
    return figs


def tables(result):
    from quicksand_analysis.studies.agreement import convergence_rows
    from quicksand_analysis.studies.evaluate import transition_rows

    return {"convergence.csv": convergence_rows(result), "transitions.csv": transition_rows(result)}


def extra_column(result):
    from quicksand_analysis.studies.agreement import CONVERGED, converged_column

    return CONVERGED, "at the converged rate", converged_column(result)


STUDY = Study(
    name="rate",
    axis="the strain rate (factors on every strain path's rates; the inertial number follows)",
    target="the claims at every factor on the rates, and at the converged rate",
    conditions=conditions, figures=figures, tables=tables,
    sections=(("Convergence in the rate", lazy("quicksand_analysis.reports.studies", "convergence_blocks")),
              ("Where the response changes class", lazy("quicksand_analysis.reports.studies", "transition_blocks"))),
    extra_column=extra_column, extra_porosities=True)
