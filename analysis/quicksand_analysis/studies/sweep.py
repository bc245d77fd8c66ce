"""The sweep study: the claims at other values of any key of the experiment
(the engine's material, contact or damping keys, the mean stress, the size
distribution), each against the base values.

Settings: ``keys: [{key: material.friction, values: [0.3]}, ...]`` (and,
for values whose made-up file names would be a hash, ``names`` for them) and
``replicates``. A key is a dotted path into the workflow config when its
first part is one of the config's own keys (``mean_stress``, ``particles``,
``prepare``, ``shear``, ``engine``), else into the ``engine`` block (so
``material.youngs_modulus`` is ``engine.material.youngs_modulus``). A value
that changes the preparation (the engine's material does) gets samples of
its own, calibrated to the same porosities from the same gas seeds; one
that changes only the shear runs (a key under ``shear``, merged into the run
JSONs alone, e.g. ``shear.material.friction``) the base samples."""

from quicksand_analysis.studies import Study
from quicksand_analysis.studies.compare import against_first_section, against_first_tables

BASE = "base"


def conditions(config, names):
    settings = names.study_settings(config, "sweep")
    porosities = names.study_porosities(config, "sweep")
    k = int(settings.get("replicates", 1))
    base = names.Condition("sweep", BASE, "the config's values", None, names.replicate_sets(
        config, porosities, k, lambda path, p, r: names.RunSpec(path, names.SampleSpec(p, replicate=r))))
    out = [base]
    for item in settings.get("keys") or []:
        key, tags = item["key"], item.get("names") or []
        for i, value in enumerate(item.get("values", [])):
            change = names.KeyChange(key, value, tags[i] if i < len(tags) else None)
            if change.is_base(config):
                continue
            out.append(names.Condition("sweep", change.tag, f"{key} = {change.shown}", {key: value},
                                       names.replicate_sets(config, porosities, k,
                                                            lambda path, p, r, change=change:
                                                            change.run(config, path, p, r))))
    return out if len(out) > 1 else []


def figures(result):
    from quicksand_analysis.figures.studies import side_by_side

    return side_by_side(result, "sweep")


STUDY = Study(
    name="sweep",
    axis="the value of one key of the experiment at a time (studies.sweep.keys), against the base values",
    target="the claims at other values of any key of the experiment",
    conditions=conditions, figures=figures, tables=against_first_tables,
    sections=(("What each value changes", against_first_section("Each value", "values")),))
