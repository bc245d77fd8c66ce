"""The contact-law study: the claims with each tangential law, on the same samples."""

from quicksand_analysis.studies import Study


def conditions(config, names):
    porosities = names.study_porosities(config, "tangential")
    settings = names.study_settings(config, "tangential")
    k = int(settings.get("replicates", 1))
    default = (config.get("engine") or {}).get("contact", {}).get("tangential", names.ec.default_law("tangential"))
    return [names.Condition("tangential", names.law_tag(law), law, law,
                            names.replicate_sets(config, porosities, k,
                                                 lambda path, p, r, law=law: names.RunSpec(
                                                     path, names.SampleSpec(p, replicate=r),
                                                     law=None if law == default else law)))
            for law in settings.get("laws", [])]


def figures(result):
    from quicksand_analysis.figures.studies import side_by_side

    return side_by_side(result, "tangential")


STUDY = Study(
    name="tangential",
    axis="the tangential contact law, on the same samples",
    target="the claims with each tangential law",
    conditions=conditions, figures=figures)
