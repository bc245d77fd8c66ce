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
    UTC_n0.425_x0.01_to0.02 ... stopped at eps_dev 0.02 (a slow rate's small-strain prefix)
    UTC_n0.425_mindlin-noslip   ... with another tangential law
    UTC_n0.425_dt-stiffness0.25 ... with another time step than the runs' (shear_timestep)
    UTC_n0.425_friction0.3 ... with another value of a key (the sweep study; a sample
                           n0.425_youngs-modulus7e9 where the value changes the preparation)
    CTX_n0.425_csr0.1      a cyclic undrained triaxial test at CSR 0.1 (CPS: plane strain)
    DTC_n0.425             a drained triaxial compression (DTC_n0.425_p200kPa: another
                           lateral stress than the samples' mean stress)

A study is a list of conditions (one value of its axis each); a condition
holds replicate sets (k = 1..K, the base sample first), and a set holds one
run per strain path and porosity: the runs the paper's claims are checked on.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import sys

import engine_config as ec

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                "analysis"))
from quicksand_analysis.loading_tests import LOADING_TESTS  # noqa: E402  (each loading test's module)
from quicksand_analysis.studies import STUDIES as REGISTRY  # noqa: E402  (each study's module)

STUDIES = tuple(REGISTRY)
DEFAULT_PROTOCOL = "arrested"
# The loadings beyond the paper's strain paths (each a config section of its
# own), by the run-name code of their paths.
LOADING_PATHS = {code: test for test in LOADING_TESTS.values() for code in test.paths}


# ------------------------------------------------------------------ names


def factor_label(factor: float) -> str:
    """0.3 -> "0.3", 1 -> "1" (shortest exact)."""
    return ec.porosity_label(factor).rstrip("0").rstrip(".") if factor != int(factor) else str(int(factor))


def law_tag(law: str) -> str:
    return law.replace("_", "-")


def runs_timestep(config: dict) -> dict:
    """The shear runs' time step: shear_timestep, else the engine's (which the
    preparation keeps)."""
    chosen = config.get("shear_timestep") or (config.get("engine") or {}).get("timestep") or {}
    return copy.deepcopy(dict(chosen))


def timestep_tag(timestep: dict) -> str:
    """{rayleigh_fraction: 0.2} -> "rayleigh0.2"; {method: stiffness} -> "stiffness0.5"
    (the engine's default safety 0.5); {dt: 0.01} -> "dt0.01"."""
    if timestep.get("method") == "stiffness":
        s = timestep.get("stiffness") or {}
        tag = f"stiffness{factor_label(float(s.get('safety', 0.5)))}"
        if "every_steps" in s:
            tag += f"-every{int(s['every_steps'])}"
        return tag
    if "dt" in timestep:
        return f"dt{float(timestep['dt']):g}"
    return f"rayleigh{factor_label(float(timestep.get('rayleigh_fraction', 0.2)))}"


@dataclasses.dataclass(frozen=True)
class SampleSpec:
    porosity: float
    protocol: str = DEFAULT_PROTOCOL
    replicate: int = 1
    change: str | None = None  # JSON of a KeyChange that changes the preparation

    @property
    def name(self) -> str:
        name = ec.sample_name(ec.porosity_label(self.porosity))
        if self.protocol != DEFAULT_PROTOCOL:
            name += f"_{self.protocol}"
        if self.change is not None:
            name += f"_{KeyChange.from_json(self.change).tag}"
        if self.replicate > 1:
            name += f"_r{self.replicate}"
        return name


@dataclasses.dataclass(frozen=True)
class RunSpec:
    path: str
    sample: SampleSpec
    rate_factor: float = 1.0
    law: str | None = None  # None: the config's
    csr: float | None = None  # a cyclic test's
    lateral_stress: float | None = None  # a drained test's, when not the samples' mean stress
    timestep: str | None = None  # JSON of the engine's timestep when not the runs' (shear_timestep)
    eps_dev_end: float | None = None  # where the run stops, when not the config's eps_dev_end
    change: str | None = None  # JSON of a KeyChange (another value of a key of the experiment)

    @property
    def name(self) -> str:
        name = f"{self.path}_{self.sample.name}"
        if self.rate_factor != 1.0:
            name += f"_x{factor_label(self.rate_factor)}"
        if self.law is not None:
            name += f"_{law_tag(self.law)}"
        if self.csr is not None:
            name += f"_csr{factor_label(self.csr)}"
        if self.lateral_stress is not None:
            name += f"_p{factor_label(self.lateral_stress / 1e3)}kPa"
        if self.timestep is not None:
            name += f"_dt-{timestep_tag(json.loads(self.timestep))}"
        if self.change is not None and self.sample.change is None:
            name += f"_{KeyChange.from_json(self.change).tag}"
        if self.eps_dev_end is not None:
            name += f"_to{factor_label(self.eps_dev_end)}"
        return name


@dataclasses.dataclass
class Condition:
    """One value of a study's axis: its replicate sets of runs."""

    study: str
    key: str            # in file and column names, e.g. "x0.3"
    label: str          # for people, e.g. "rate x0.3"
    value: object       # the axis value (a factor, a law, a protocol, a replicate number)
    sets: dict          # replicate k -> [RunSpec], one per path and porosity
    eps_dev_end: float | None = None  # where its runs stop, when not the config's eps_dev_end

    def runs(self):
        return [r for runs in self.sets.values() for r in runs]


# ------------------------------------------------------------- the plan


def study_settings(config: dict, name: str) -> dict:
    settings = (config.get("studies") or {}).get(name)
    return settings if isinstance(settings, dict) else {}  # (a list at sweep: older configs' extra porosities)


def extra_porosities(config: dict) -> list[float]:
    """studies.extra_porosities (a list at studies.sweep, as older configs
    give them, is read as these)."""
    studies = config.get("studies") or {}
    extra = studies.get("extra_porosities")
    if extra is None and isinstance(studies.get("sweep"), list):
        extra = studies["sweep"]
    return [float(p) for p in extra or []]


def study_porosities(config: dict, name: str) -> list[float]:
    """The base porosities, and for the studies that locate where the response
    changes class (Study.extra_porosities) the extra ones."""
    base = [float(p) for p in config["porosities"]]
    if name in REGISTRY and REGISTRY[name].extra_porosities:
        base += [p for p in extra_porosities(config)
                 if all(ec.porosity_label(p) != ec.porosity_label(b) for b in base)]
    return base


def replicate_sets(config, porosities, replicates, make):
    """replicate k -> [make(path, porosity, k)] for every strain path and porosity."""
    paths = list(config["strain_paths"])
    return {k: [make(path, p, k) for path in paths for p in porosities] for k in range(1, replicates + 1)}


def rate_factors(config: dict) -> list[tuple[float, float | None]]:
    """The rate study's (factor, eps_dev_end) pairs. A factor is a number, or
    {factor, eps_dev_end} for a slow rate run only as far as its small-strain
    quantities: a run's first strains are the same bits whatever its end, so the
    prefix costs eps_dev_end / config.eps_dev_end of the whole run. None: the
    config's eps_dev_end."""
    full = float(config["eps_dev_end"])
    out = []
    for item in study_settings(config, "rate").get("factors", []):
        if isinstance(item, dict):
            end = item.get("eps_dev_end")
            end = None if end is None or float(end) >= full else float(end)
            out.append((float(item["factor"]), end))
        else:
            out.append((float(item), None))
    return out


CONFIG_KEYS = ("mean_stress", "particles", "prepare", "shear", "engine")
"""A changed key starting with one of these is a path into the workflow
config; any other, into its engine block."""


@dataclasses.dataclass(frozen=True)
class KeyChange:
    """Another value of one key of the experiment (the sweep study's axis)."""

    key: str      # dotted, e.g. material.friction (engine.material.friction) or mean_stress
    value: object
    name: str | None = None  # in file names, instead of one made from the key and value

    @property
    def path(self) -> list[str]:
        parts = self.key.split(".")
        return parts if parts[0] in CONFIG_KEYS else ["engine", *parts]

    @property
    def shown(self) -> str:
        return f"{self.value:g}" if isinstance(self.value, (int, float)) else json.dumps(self.value)

    @property
    def tag(self) -> str:
        """In file names: the given name, else friction0.3, youngs-modulus7e9, or the
        key's last part and a short hash of a list or object value."""
        if self.name:
            return self.name
        last = self.path[-1].replace("_", "-")
        if isinstance(self.value, (int, float)):
            mantissa, exponent = f"{float(self.value):.12e}".split("e")
            text = min(f"{self.value:g}", f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}", key=len)
        else:
            text = ec.sample_seed(0, json.dumps(self.value, sort_keys=True)) % 10**6
        return f"{last}{text}"

    def to_json(self) -> str:
        return json.dumps({"key": self.key, "value": self.value, "name": self.name}, sort_keys=True)

    @staticmethod
    def from_json(text: str) -> "KeyChange":
        d = json.loads(text)
        return KeyChange(d["key"], d["value"], d.get("name"))

    def apply(self, config: dict) -> dict:
        """A copy of the config with the key set to the value."""
        out = copy.deepcopy(config)
        node = out
        for part in self.path[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[self.path[-1]] = copy.deepcopy(self.value)
        return out

    def is_base(self, config: dict) -> bool:
        node = config
        for part in self.path:
            if not isinstance(node, dict) or part not in node:
                return False
            node = node[part]
        return node == self.value

    def run(self, config: dict, path: str, porosity: float, replicate: int) -> "RunSpec":
        """The run on `path` with this value, on the base sample where the
        value leaves the preparation as it is."""
        sample = SampleSpec(porosity, replicate=replicate)
        changed = SampleSpec(porosity, replicate=replicate, change=self.to_json())
        if prepare_json(config, changed) != prepare_json(config, sample):
            sample = changed
        return RunSpec(path, sample, change=self.to_json())


def key_change_errors(config: dict, studies=STUDIES) -> list[str]:
    """What the dry run refuses in a changed key's config (the porosities its
    preparation cannot reach), one line each naming the study and the value."""
    errors = []
    for name in studies:
        samples = {}
        for r in (r for c in conditions(config, name) for r in c.runs() if r.sample.change):
            samples.setdefault(r.sample.change, {})[r.sample.porosity] = None
        for text, porosities in sorted(samples.items()):
            change = KeyChange.from_json(text)
            # (Only the porosities this value prepares samples at.)
            changed = {**change.apply(config), "porosities": list(porosities), "cyclic": {}, "drained": {},
                       "studies": {}}
            errors += [f"studies.{name}: with {change.key} = {change.shown}, {e}" for e in ec.porosity_errors(changed)]
    return errors


def conditions(config: dict, name: str) -> list[Condition]:
    """The conditions of study `name` (empty when the config has no such study)."""
    if name not in REGISTRY:
        raise ec.ConfigError(f"unknown study {name!r}; the studies are {', '.join(STUDIES)}")
    return REGISTRY[name].conditions(config, sys.modules[__name__])


def base_runs(config: dict) -> list[RunSpec]:
    return [RunSpec(path, SampleSpec(float(p))) for path in config["strain_paths"] for p in config["porosities"]]


def loading_runs(config: dict, name: str) -> list[RunSpec]:
    """The runs of loading test `name` (empty when its config section lists none)."""
    return LOADING_TESTS[name].runs(config, sys.modules[__name__])


def all_runs(config: dict, studies=STUDIES) -> dict[str, RunSpec]:
    """name -> RunSpec of the base experiment, of the given studies, and of the
    cyclic and drained tests."""
    out = {r.name: r for r in base_runs(config)}
    for name in studies:
        for c in conditions(config, name):
            out.update({r.name: r for r in c.runs()})
    for name in LOADING_TESTS:
        out.update({r.name: r for r in loading_runs(config, name)})
    return out


def all_samples(config: dict, studies=STUDIES) -> dict[str, SampleSpec]:
    return {r.sample.name: r.sample for r in all_runs(config, studies).values()}


# -------------------------------------------------------------- the JSONs


def prepare_json(config: dict, sample: SampleSpec) -> dict:
    """The base prepare JSON, with a replicate's own seed, the sample's protocol
    and its changed key."""
    if sample.change is not None:
        config = KeyChange.from_json(sample.change).apply(config)
    doc = ec.prepare_json(config, sample.porosity)
    if sample.replicate > 1:
        doc["seed"] = ec.sample_seed(config["seed"], f"{ec.porosity_label(sample.porosity)}:r{sample.replicate}")
    if sample.protocol != DEFAULT_PROTOCOL:
        doc.setdefault("prepare", {})["protocol"] = sample.protocol
    return doc


def run_json(config: dict, run: RunSpec) -> dict:
    """The base run JSON of the run's path, with the study's changes, and the
    run's identity in meta (the analysis reads it)."""
    if run.change is not None:
        config = KeyChange.from_json(run.change).apply(config)
    if run.path in LOADING_PATHS:
        test = LOADING_PATHS[run.path]
        doc = ec.loading_run_json(config, run.path, run.sample.porosity, test.loading(config, run))
        doc["meta"].update(test.meta(run, doc))
    else:
        doc = ec.run_json(config, run.path, run.sample.porosity)
    if config.get("shear_timestep"):
        doc["timestep"] = runs_timestep(config)
    if run.timestep is not None:
        doc["timestep"] = json.loads(run.timestep)
    if run.rate_factor != 1.0:
        doc["control"] = ec.scale_rates(doc["control"], run.rate_factor)
    if run.law is not None:
        doc.setdefault("contact", {})["tangential"] = run.law
    if run.eps_dev_end is not None:
        doc["stop"]["eps_dev"] = run.eps_dev_end
    doc["meta"].update({"sample": run.sample.name, "replicate": run.sample.replicate,
                        "protocol": run.sample.protocol, "rate_factor": run.rate_factor,
                        "tangential": doc.get("contact", {}).get("tangential", ec.default_law("tangential")),
                        "timestep": timestep_tag(doc.get("timestep") or {})})
    return doc


def loading_plan_json(config: dict, name: str, runs_dir: str) -> dict:
    """What the analysis of loading test `name` reads: its settings, its run
    files, and what else its module adds (the drained tests: the base
    undrained runs beside them)."""
    plan = {"study": name, "settings": copy.deepcopy(config.get(name) or {}),
            "runs": [f"{runs_dir}/{r.name}.h5" for r in loading_runs(config, name)]}
    plan.update(LOADING_TESTS[name].plan_extra(config, sys.modules[__name__], runs_dir))
    return plan


def describe_run(config: dict, run: RunSpec) -> str:
    """What a run does, for the job's message."""
    if run.path in LOADING_PATHS:
        return LOADING_PATHS[run.path].describe(config, run)
    end = run.eps_dev_end if run.eps_dev_end is not None else float(config["eps_dev_end"])
    return f"along {run.path} to eps_dev={end:g}"


def plan_json(config: dict, name: str, runs_dir: str) -> dict:
    """What the analysis of study `name` reads: its conditions, their replicate
    sets and run files, the study's settings, and the porosities the paper's
    claims are checked on (the base experiment's: a sweep's porosities, closer
    together than the replicates scatter, locate the change of class but would
    make the order claims a test of noise)."""
    return {
        "study": name,
        "settings": copy.deepcopy(study_settings(config, name)),
        "claim_porosities": [float(p) for p in config["porosities"]],
        "conditions": [
            {"key": c.key, "label": c.label, "value": c.value, "eps_dev_end": c.eps_dev_end,
             "sets": {str(k): [f"{runs_dir}/{r.name}.h5" for r in runs] for k, runs in c.sets.items()}}
            for c in conditions(config, name)],
    }
