"""The time-step study: the claims and deciding quantities under each time
step (engine timestep objects), each against the first listed."""

import json

from quicksand_analysis.studies import Study
from quicksand_analysis.studies.compare import against_first_section, against_first_tables


def conditions(config, names):
    porosities = names.study_porosities(config, "timestep")
    settings = names.study_settings(config, "timestep")
    k = int(settings.get("replicates", 1))
    default = names.runs_timestep(config)
    out = []
    for ts in settings.get("methods", []):
        ts = dict(ts)
        spec = None if ts == default else json.dumps(ts, sort_keys=True)
        tag = names.timestep_tag(ts)
        out.append(names.Condition("timestep", tag, f"time step {tag}", ts,
                                   names.replicate_sets(config, porosities, k,
                                                        lambda path, p, r, spec=spec: names.RunSpec(
                                                            path, names.SampleSpec(p, replicate=r),
                                                            timestep=spec))))
    return out


def figures(result):
    from quicksand_analysis.figures.studies import side_by_side, small_strain_by_condition, timestep_over_run

    figs = side_by_side(result, "timestep")
    figs.update(small_strain_by_condition(result, "timestep"))
    figs.update(timestep_over_run(result))
    return figs


STUDY = Study(
    name="timestep",
    axis="the time step (a fraction of the Rayleigh time, or the contacts' stiffness step), same samples",
    target="the claims and deciding quantities under each time step",
    conditions=conditions, figures=figures, tables=against_first_tables,
    sections=(("Does the time step decide the result?", against_first_section("Each time step", "time steps")),))
