"""The preparation study: the claims for each preparation protocol at the
same target porosities, and the samples' structure at the start of shear."""

from quicksand_analysis.lazy import lazy
from quicksand_analysis.studies import Study


def conditions(config, names):
    porosities = names.study_porosities(config, "preparation")
    settings = names.study_settings(config, "preparation")
    k = int(settings.get("replicates", 1))
    return [names.Condition("preparation", protocol, f"{protocol} preparation", protocol,
                            names.replicate_sets(config, porosities, k,
                                                 lambda path, p, r, protocol=protocol: names.RunSpec(
                                                     path, names.SampleSpec(p, protocol=protocol, replicate=r))))
            for protocol in settings.get("protocols", [])]


def figures(result):
    from quicksand_analysis.figures.studies import preparation_structure, side_by_side

    figs = side_by_side(result, "preparation")
    figs.update(preparation_structure(result))
    return figs


def tables(result):
    from quicksand_analysis.studies.evaluate import transition_rows

    return {"transitions.csv": transition_rows(result)}


STUDY = Study(
    name="preparation",
    axis="the preparation protocol, for the same target porosities",
    target="the claims for each protocol at the same porosities",
    conditions=conditions, figures=figures, tables=tables,
    sections=(("Where the response changes class", lazy("quicksand_analysis.reports.studies", "transition_blocks")),),
    extra_porosities=True)
