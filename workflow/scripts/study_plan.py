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

import engine_config as ec

STUDIES = ("rate", "replicates", "tangential", "preparation", "timestep")
DEFAULT_PROTOCOL = "arrested"
# The loadings beyond the paper's strain paths, each a config section of its own.
CYCLIC_PATHS = {"triaxial": "CTX", "plane_strain": "CPS"}
DRAINED_PATH = "DTC"
LOADING_PATHS = (*CYCLIC_PATHS.values(), DRAINED_PATH)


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
    csr: float | None = None  # a cyclic test's
    lateral_stress: float | None = None  # a drained test's, when not the samples' mean stress
    timestep: str | None = None  # JSON of the engine's timestep when not the runs' (shear_timestep)
    eps_dev_end: float | None = None  # where the run stops, when not the config's eps_dev_end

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


def rate_factors(config: dict) -> list[tuple[float, float | None]]:
    """The rate study's (factor, eps_dev_end) pairs. A factor is a number, or
    {factor, eps_dev_end} for a slow rate run only as far as its small-strain
    quantities: a run's first strains are the same bits whatever its end, so the
    prefix costs eps_dev_end / config.eps_dev_end of the whole run. None: the
    config's eps_dev_end."""
    full = float(config["eps_dev_end"])
    out = []
    for item in _study(config, "rate").get("factors", []):
        if isinstance(item, dict):
            end = item.get("eps_dev_end")
            end = None if end is None or float(end) >= full else float(end)
            out.append((float(item["factor"]), end))
        else:
            out.append((float(item), None))
    return out


def conditions(config: dict, name: str) -> list[Condition]:
    """The conditions of study `name` (empty when the config has no such study)."""
    s = _study(config, name)
    if name == "rate":
        porosities, k = study_porosities(config, name), int(s.get("replicates", 1))
        out = []
        for f, end in rate_factors(config):
            label = f"rate x{factor_label(f)}" + (f" to eps_dev {end:g}" if end is not None else "")
            out.append(Condition(name, f"x{factor_label(f)}", label, f,
                                 _sets(config, porosities, k,
                                       lambda path, p, r, f=f, end=end: RunSpec(
                                           path, SampleSpec(p, replicate=r), f, eps_dev_end=end)),
                                 eps_dev_end=end))
        return out
    if name == "replicates":
        # Each set on its own (how far one sample set is from another), then
        # all of them together: a claim holds when it holds in k of K sets.
        porosities, k = study_porosities(config, name), int(s.get("count", 0))
        sets = {r: [RunSpec(path, SampleSpec(p, replicate=r)) for path in config["strain_paths"] for p in porosities]
                for r in range(1, k + 1)}
        each = [Condition(name, f"r{r}", f"replicate set {r}", r, {r: sets[r]}) for r in sets]
        return each + ([Condition(name, "all", f"all {k} replicate sets", 0, sets)] if k > 1 else [])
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
    if name == "timestep":
        porosities, k = study_porosities(config, name), int(s.get("replicates", 1))
        default = runs_timestep(config)
        out = []
        for ts in s.get("methods", []):
            ts = dict(ts)
            spec = None if ts == default else json.dumps(ts, sort_keys=True)
            out.append(Condition(name, timestep_tag(ts), f"time step {timestep_tag(ts)}", ts,
                                 _sets(config, porosities, k,
                                       lambda path, p, r, spec=spec: RunSpec(path, SampleSpec(p, replicate=r),
                                                                             timestep=spec))))
        return out
    raise ec.ConfigError(f"unknown study {name!r}; the studies are {', '.join(STUDIES)}")


def base_runs(config: dict) -> list[RunSpec]:
    return [RunSpec(path, SampleSpec(float(p))) for path in config["strain_paths"] for p in config["porosities"]]


def cyclic_runs(config: dict) -> list[RunSpec]:
    """Every CSR on every replicate of every porosity of config `cyclic`."""
    c = config.get("cyclic") or {}
    path = CYCLIC_PATHS[c.get("path", "triaxial")]
    return [RunSpec(path, SampleSpec(float(p), replicate=k), csr=float(csr))
            for p in c.get("porosities", []) for k in range(1, int(c.get("replicates", 1)) + 1)
            for csr in c.get("csr", [])]


def drained_runs(config: dict) -> list[RunSpec]:
    """Every replicate of every porosity of config `drained`."""
    d = config.get("drained") or {}
    lateral = d.get("lateral_stress")
    lateral = None if lateral is None or float(lateral) == float(config["mean_stress"]) else float(lateral)
    return [RunSpec(DRAINED_PATH, SampleSpec(float(p), replicate=k), lateral_stress=lateral)
            for p in d.get("porosities", []) for k in range(1, int(d.get("replicates", 1)) + 1)]


LOADING_RUNS = {"cyclic": cyclic_runs, "drained": drained_runs}


def all_runs(config: dict, studies=STUDIES) -> dict[str, RunSpec]:
    """name -> RunSpec of the base experiment, of the given studies, and of the
    cyclic and drained tests."""
    out = {r.name: r for r in base_runs(config)}
    for name in studies:
        for c in conditions(config, name):
            out.update({r.name: r for r in c.runs()})
    for runs in LOADING_RUNS.values():
        out.update({r.name: r for r in runs(config)})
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


def loading_json(config: dict, run: RunSpec) -> dict:
    """The engine's control, stop and output of a cyclic or drained run."""
    if run.path in CYCLIC_PATHS.values():
        c = config.get("cyclic") or {}
        liquefaction = {"double_amplitude": 0.05, "p_ratio": 0.05, **(c.get("liquefaction") or {})}
        path = next(k for k, v in CYCLIC_PATHS.items() if v == run.path)
        control = {"type": "cyclic_undrained", "csr": run.csr, "rate": float(c.get("rate", 1e-5)), "path": path,
                   "max_cycles": int(c.get("max_cycles", 30)), "liquefaction": {**liquefaction, "end": "all"}}
        return {"control": control, "stop": {}, "output": {"every_steps": int(c.get("every_steps", 50))}}
    d = config.get("drained") or {}
    lateral = run.lateral_stress if run.lateral_stress is not None else float(config["mean_stress"])
    control = {"type": "drained", "lateral_stress": lateral, "axial_rate": float(d.get("axial_rate", 1e-4)),
               "axial_strain": float(d.get("axial_strain", 0.2))}
    return {"control": control, "stop": {}, "output": {"every_steps": int(d.get("every_steps", 100))}}


def run_json(config: dict, run: RunSpec) -> dict:
    """The base run JSON of the run's path, with the study's changes, and the
    run's identity in meta (the analysis reads it)."""
    if run.path in LOADING_PATHS:
        doc = ec.loading_run_json(config, run.path, run.sample.porosity, loading_json(config, run))
        doc["meta"].update({"csr": run.csr} if run.csr is not None else {"lateral_stress": doc["control"]["lateral_stress"]})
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
                        "tangential": doc.get("contact", {}).get("tangential", "mindlin_deresiewicz"),
                        "timestep": timestep_tag(doc.get("timestep") or {})})
    return doc


def loading_plan_json(config: dict, name: str, runs_dir: str) -> dict:
    """What the analysis of the cyclic or drained tests reads: their settings and
    run files (and, for the drained tests, the base undrained runs beside them)."""
    runs = LOADING_RUNS[name](config)
    plan = {"study": name, "settings": copy.deepcopy(config.get(name) or {}),
            "runs": [f"{runs_dir}/{r.name}.h5" for r in runs]}
    if name == "drained":
        porosities = {ec.porosity_label(r.sample.porosity) for r in runs}
        plan["undrained"] = [f"{runs_dir}/{r.name}.h5" for r in base_runs(config)
                             if ec.porosity_label(r.sample.porosity) in porosities]
    return plan


def describe_run(config: dict, run: RunSpec) -> str:
    """What a run does, for the job's message."""
    if run.path in CYCLIC_PATHS.values():
        c = config.get("cyclic") or {}
        return f"cyclic undrained {c.get('path', 'triaxial')} at CSR {run.csr:g}, up to {c.get('max_cycles', 30)} cycles"
    if run.path == DRAINED_PATH:
        d = config.get("drained") or {}
        return f"drained triaxial to axial strain {float(d.get('axial_strain', 0.2)):g}"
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
        "settings": copy.deepcopy(_study(config, name)),
        "claim_porosities": [float(p) for p in config["porosities"]],
        "conditions": [
            {"key": c.key, "label": c.label, "value": c.value, "eps_dev_end": c.eps_dev_end,
             "sets": {str(k): [f"{runs_dir}/{r.name}.h5" for r in runs] for k, runs in c.sets.items()}}
            for c in conditions(config, name)],
    }
