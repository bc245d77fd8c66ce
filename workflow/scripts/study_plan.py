"""Which samples and runs the base experiment and each study need, by name.

Every sample and every run has one name, and one file: a study that needs a
run the base experiment (or another study) also needs shares its file, so
no job runs twice.

Samples, ``results/samples/{sample}.h5``::

    n0.425                 the base sample (seed from the porosity)
    n0.425_r2              replicate 2: another gas seed, calibrated to the same porosity
    n0.425_converged       another preparation protocol, the base sample's gas
    n0.425_converged_r2    both

Runs, ``results/runs/{run}.h5``::

    UTC_n0.425             a strain path on a sample, at the config's rates and law
    UTC_n0.425_r2_x0.3     ... on replicate 2, the rates times 0.3
    UTC_n0.425_mindlin-noslip   ... with another tangential law

A study is a list of conditions (one value of its axis each); a condition
holds replicate sets (k = 1..K, the base sample first), and a set holds one
run per strain path and porosity: the runs the paper's claims are checked on.
"""

from __future__ import annotations

import copy
import dataclasses

import engine_config as ec

STUDIES = ("rate", "replicates", "tangential", "preparation")
DEFAULT_PROTOCOL = "arrested"


# ------------------------------------------------------------------ names


def factor_label(factor: float) -> str:
    """0.3 -> "0.3", 1 -> "1" (shortest exact)."""
    return ec.porosity_label(factor).rstrip("0").rstrip(".") if factor != int(factor) else str(int(factor))


def law_tag(law: str) -> str:
    return law.replace("_", "-")


@dataclasses.dataclass(frozen=True)
class SampleSpec:
    porosity: float
    protocol: str = DEFAULT_PROTOCOL
    replicate: int = 1

    @property
    def name(self) -> str:
        name = ec.sample_name(ec.porosity_label(self.porosity))
        if self.protocol != DEFAULT_PROTOCOL:
            name += f"_{self.protocol}"
        if self.replicate > 1:
            name += f"_r{self.replicate}"
        return name


@dataclasses.dataclass(frozen=True)
class RunSpec:
    path: str
    sample: SampleSpec
    rate_factor: float = 1.0
    law: str | None = None  # None: the config's

    @property
    def name(self) -> str:
        name = f"{self.path}_{self.sample.name}"
        if self.rate_factor != 1.0:
            name += f"_x{factor_label(self.rate_factor)}"
        if self.law is not None:
            name += f"_{law_tag(self.law)}"
        return name


@dataclasses.dataclass
class Condition:
    """One value of a study's axis: its replicate sets of runs."""

    study: str
    key: str            # in file and column names, e.g. "x0.3"
    label: str          # for people, e.g. "rate x0.3"
    value: object       # the axis value (a factor, a law, a protocol, a replicate number)
    sets: dict          # replicate k -> [RunSpec], one per path and porosity

    def runs(self):
        return [r for runs in self.sets.values() for r in runs]


# ------------------------------------------------------------- the plan


def _study(config: dict, name: str) -> dict:
    return (config.get("studies") or {}).get(name) or {}


def study_porosities(config: dict, name: str) -> list[float]:
    """The base porosities, and for the rate and preparation studies the sweep
    that locates where the response changes class."""
    base = [float(p) for p in config["porosities"]]
    if name in ("rate", "preparation"):
        extra = [float(p) for p in (config.get("studies") or {}).get("sweep", [])]
        base += [p for p in extra if all(ec.porosity_label(p) != ec.porosity_label(b) for b in base)]
    return base


def _sets(config, porosities, replicates, make):
    paths = list(config["strain_paths"])
    return {k: [make(path, p, k) for path in paths for p in porosities] for k in range(1, replicates + 1)}


def conditions(config: dict, name: str) -> list[Condition]:
    """The conditions of study `name` (empty when the config has no such study)."""
    s = _study(config, name)
    if name == "rate":
        porosities, k = study_porosities(config, name), int(s.get("replicates", 1))
        return [Condition(name, f"x{factor_label(f)}", f"rate x{factor_label(f)}", float(f),
                          _sets(config, porosities, k,
                                lambda path, p, r, f=f: RunSpec(path, SampleSpec(p, replicate=r), float(f))))
                for f in s.get("factors", [])]
    if name == "replicates":
        porosities, k = study_porosities(config, name), int(s.get("count", 0))
        return [Condition(name, f"r{r}", f"replicate set {r}", r,
                          {r: [RunSpec(path, SampleSpec(p, replicate=r)) for path in config["strain_paths"]
                               for p in porosities]})
                for r in range(1, k + 1)]
    if name == "tangential":
        porosities, k = study_porosities(config, name), int(s.get("replicates", 1))
        default = (config.get("engine") or {}).get("contact", {}).get("tangential", "mindlin_deresiewicz")
        return [Condition(name, law_tag(law), law, law,
                          _sets(config, porosities, k,
                                lambda path, p, r, law=law: RunSpec(path, SampleSpec(p, replicate=r),
                                                                    law=None if law == default else law)))
                for law in s.get("laws", [])]
    if name == "preparation":
        porosities, k = study_porosities(config, name), int(s.get("replicates", 1))
        return [Condition(name, protocol, f"{protocol} preparation", protocol,
                          _sets(config, porosities, k,
                                lambda path, p, r, protocol=protocol: RunSpec(
                                    path, SampleSpec(p, protocol=protocol, replicate=r))))
                for protocol in s.get("protocols", [])]
    raise ec.ConfigError(f"unknown study {name!r}; the studies are {', '.join(STUDIES)}")


def base_runs(config: dict) -> list[RunSpec]:
    return [RunSpec(path, SampleSpec(float(p))) for path in config["strain_paths"] for p in config["porosities"]]


def all_runs(config: dict, studies=STUDIES) -> dict[str, RunSpec]:
    """name -> RunSpec of the base experiment and of the given studies."""
    out = {r.name: r for r in base_runs(config)}
    for name in studies:
        for c in conditions(config, name):
            out.update({r.name: r for r in c.runs()})
    return out


def all_samples(config: dict, studies=STUDIES) -> dict[str, SampleSpec]:
    return {r.sample.name: r.sample for r in all_runs(config, studies).values()}


# -------------------------------------------------------------- the JSONs


def prepare_json(config: dict, sample: SampleSpec) -> dict:
    """The base prepare JSON, with a replicate's own seed and the sample's protocol."""
    doc = ec.prepare_json(config, sample.porosity)
    if sample.replicate > 1:
        doc["seed"] = ec.sample_seed(config["seed"], f"{ec.porosity_label(sample.porosity)}:r{sample.replicate}")
    if sample.protocol != DEFAULT_PROTOCOL:
        doc.setdefault("prepare", {})["protocol"] = sample.protocol
    return doc


def run_json(config: dict, run: RunSpec) -> dict:
    """The base run JSON of the run's path, with the study's changes, and the
    run's identity in meta (the analysis reads it)."""
    doc = ec.run_json(config, run.path, run.sample.porosity)
    control = doc["control"]
    if run.rate_factor != 1.0:
        control["rates"] = [r * run.rate_factor for r in control["rates"]]
    if run.law is not None:
        doc.setdefault("contact", {})["tangential"] = run.law
    doc["meta"].update({"sample": run.sample.name, "replicate": run.sample.replicate,
                        "protocol": run.sample.protocol, "rate_factor": run.rate_factor,
                        "tangential": doc.get("contact", {}).get("tangential", "mindlin_deresiewicz")})
    return doc


def plan_json(config: dict, name: str, runs_dir: str) -> dict:
    """What the analysis of study `name` reads: its conditions, their replicate
    sets and run files, and the study's settings."""
    return {
        "study": name,
        "settings": copy.deepcopy(_study(config, name)),
        "conditions": [
            {"key": c.key, "label": c.label, "value": c.value,
             "sets": {str(k): [f"{runs_dir}/{r.name}.h5" for r in runs] for k, runs in c.sets.items()}}
            for c in conditions(config, name)],
    }
