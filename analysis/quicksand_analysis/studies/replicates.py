"""The replicate study: independent samples of the same porosities (other
gas seeds, each calibrated to the target), each set on its own and all of
them together: a claim holds when it holds in k of K sets."""

from quicksand_analysis.studies import Study


def conditions(config, names):
    porosities = names.study_porosities(config, "replicates")
    k = int(names.study_settings(config, "replicates").get("count", 0))
    sets = {r: [names.RunSpec(path, names.SampleSpec(p, replicate=r)) for path in config["strain_paths"]
                for p in porosities] for r in range(1, k + 1)}
    each = [names.Condition("replicates", f"r{r}", f"replicate set {r}", r, {r: sets[r]}) for r in sets]
    return each + ([names.Condition("replicates", "all", f"all {k} replicate sets", 0, sets)] if k > 1 else [])


def figures(result):
    from quicksand_analysis.figures.studies import replicate_bands

    return replicate_bands(result)


STUDY = Study(
    name="replicates",
    axis="independent samples of the same porosities (other gas seeds, each calibrated)",
    target="the claims on independent samples of each porosity",
    conditions=conditions, figures=figures)
