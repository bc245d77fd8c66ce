#!/usr/bin/env python3
"""Engine JSON configs for the quicksand workflow.

Importable functions (used by the Snakefile and the tests) and a thin CLI.

From the workflow config (config/config.yaml, see workflow/schemas/config.schema.yaml)
this module builds, per job, the JSON the engine reads (docs/config.md):

* prepare JSON (``dem prepare``), one per porosity::

      <engine block, verbatim>                      material, contact, timestep, ...
      particles        = config.particles           {diameters, counts}
      target_porosity  = the porosity (float)
      mean_stress      = config.mean_stress
      seed             = sample_seed(config.seed, label)
      threads          = config.threads
      prepare          = config.prepare             only when non-empty: the engine's
                                                    preparation-protocol settings

* run JSON (``dem run``), one per strain path and porosity::

      <engine block, verbatim>
      control = {type: strain_rate, rates: config.strain_paths[PATH]}
                (a path given as a mapping {type: LOADING, ...}: that mapping,
                verbatim, e.g. {type: drained, lateral_stress: 1.0e+5})
      stop    = {eps_dev: config.eps_dev_end}
      output  = config.output (verbatim)
      threads = config.threads
      meta    = {path: PATH, porosity: P, sample: "n<label>"}
      <shear block, merged recursively on top>      e.g. checkpoint: {every_seconds: 600}

The porosity label (``0.425``) names every file of a sample: see porosity_label().

CLI::

    engine_config.py [--configfile config/config.yaml ...] [--outdir results/configs]
                                    # write every JSON of a config (for a look by hand)
    engine_config.py --configfile config/config.yaml --print UTC_n0.425.json
    engine_config.py --write OUT.json --doc '{...}'   # what the workflow's rules run
"""

from __future__ import annotations

import argparse
import copy
import difflib
import functools
import hashlib
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Iterable

HERE = Path(__file__).resolve().parent
SCHEMA = HERE.parent / "schemas" / "config.schema.yaml"

# Keys the workflow itself sets in the engine JSON; the verbatim blocks may not set them.
PREPARE_KEYS = ("particles", "target_porosity", "mean_stress", "seed", "threads", "prepare")
RUN_KEYS = ("control", "stop", "output", "threads", "meta")
RESERVED_IN_ENGINE = tuple(sorted(set(PREPARE_KEYS) | set(RUN_KEYS)))
RESERVED_IN_SHEAR = RUN_KEYS
# ... and where in the workflow config they come from.
WHERE_SET = {
    "particles": "particles", "target_porosity": "porosities", "mean_stress": "mean_stress",
    "seed": "seed", "threads": "threads", "prepare": "prepare", "control": "strain_paths",
    "stop": "eps_dev_end", "output": "output",
}
# Top-level config keys holding strings: never coerced to numbers.
STRING_KEYS = ("results", "python")

_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class ConfigError(ValueError):
    """An invalid workflow configuration; the message says what and where."""


# --------------------------------------------------------------------------- naming


def porosity_label(p: float) -> str:
    """Name of a porosity in file names and wildcards.

    Three decimals (``0.425``, ``0.400``); more when the value needs them
    (``0.4255``), so two different porosities never share a name.
    """
    p = float(p)
    if not math.isfinite(p):
        raise ConfigError(f"porosity {p!r} is not a finite number")
    for decimals in range(3, 18):
        s = f"{p:.{decimals}f}"
        if float(s) == p:
            return s
    return repr(p)


def porosity_map(porosities: Iterable[float]) -> dict[str, float]:
    """label -> porosity, in config order; error when two porosities share a label."""
    out: dict[str, float] = {}
    for p in porosities:
        label = porosity_label(p)
        if label in out:
            if out[label] == float(p):
                raise ConfigError(f"porosities: {p!r} is listed more than once; list each porosity once")
            raise ConfigError(
                f"porosities: {out[label]!r} and {p!r} both give sample name "
                f"'n{label}'; list each porosity once"
            )
        out[label] = float(p)
    return out


def sample_name(label: str) -> str:
    return f"n{label}"


def min_radius(particles: dict) -> float:
    """The smallest sphere of a prepare JSON's `particles` (sizes of count 0 make none)."""
    return 0.5 * min(float(d) for d, n in zip(particles["diameters"], particles["counts"]) if int(n) > 0)


def sample_seed(base_seed: int, label: str) -> int:
    """Deterministic per-sample seed from the base seed and the porosity label.

    A hash (not the list index), so adding, removing or reordering porosities
    leaves the other samples' seeds, and so their files, unchanged. 31 bits, > 0.
    """
    digest = hashlib.sha256(f"quicksand:{int(base_seed)}:{label}".encode()).digest()
    return int.from_bytes(digest[:4], "little") % (2**31 - 1) + 1


# ------------------------------------------------------------------ config handling


def _coerce(value: Any) -> Any:
    """Undo string-typing of nested values (from --config's YAML BaseLoader, or YAML
    1.1 floats such as 1e-4 that PyYAML reads as strings)."""
    if isinstance(value, dict):
        return {k: _coerce(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_coerce(v) for v in value]
    if isinstance(value, str):
        s = value.strip()
        if _NUMBER.match(s):
            return int(s) if re.fullmatch(r"[-+]?\d+", s) else float(s)
        low = s.lower()
        if low in ("true", "false"):
            return low == "true"
        if low in ("null", "~"):
            return None
    return value


def normalize_config(config: dict) -> dict:
    """Normalise a config in place (and return it).

    ``--config porosities=[0.4,0.43]`` arrives as a string or as a list of strings;
    such values are parsed as YAML and numbers/booleans inside are restored.
    """
    import yaml

    for key in list(config):
        value = config[key]
        if key in STRING_KEYS:
            continue
        if isinstance(value, str) and value.strip()[:1] in ("[", "{"):
            try:
                value = yaml.safe_load(value)
            except yaml.YAMLError as exc:
                raise ConfigError(f"{key}: cannot parse {config[key]!r} as YAML ({exc})")
        if isinstance(value, (dict, list, str)):
            value = _coerce(value)
        config[key] = value
    return config


def _plain(obj: Any) -> Any:
    """OrderedDicts and tuples to plain dicts and lists (for JSON and jsonschema)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    return obj


def load_schema(path: Path | str = SCHEMA) -> dict:
    import yaml

    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def _where(path: Iterable[Any]) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "(top level)"


def _closest(err):
    """For a value that matches none of a oneOf's choices, the error of the
    choice of its own kind (an array's against the array choice), which says
    what is wrong with it."""
    import jsonschema

    if err.validator not in ("oneOf", "anyOf") or not err.context:
        return err
    kind = {list: "array", dict: "object"}.get(type(err.instance))
    branches = [i for i, choice in enumerate(err.validator_value) if choice.get("type") == kind]
    if isinstance(err.instance, dict):  # of two mapping forms, the one whose required keys it has
        having = [i for i in branches if all(k in err.instance for k in err.validator_value[i].get("required", []))]
        branches = having or branches
    same_kind = [e for e in err.context if e.relative_schema_path and e.relative_schema_path[0] in branches]
    return _closest(jsonschema.exceptions.best_match(same_kind or err.context))


def schema_errors(config: dict, schema: dict | None = None) -> list[str]:
    """One readable line per schema violation: 'key.path: problem (hint)'."""
    import jsonschema

    schema = load_schema() if schema is None else schema
    validator_cls = jsonschema.validators.validator_for(schema)
    validator = validator_cls(schema)
    lines = []
    for err in sorted(validator.iter_errors(_plain(config)), key=lambda e: list(map(str, e.absolute_path))):
        err = _closest(err)
        hint = err.schema.get("description") if isinstance(err.schema, dict) else None
        msg = err.message
        if err.validator == "additionalProperties" and err.validator_value is False and isinstance(err.instance, dict):
            known = list((err.schema.get("properties") or {}))
            for key in sorted(k for k in err.instance if k not in known):
                lines.append(unknown_key_line(list(err.absolute_path), str(key), known))
            continue
        if err.validator == "propertyNames":
            hint = err.schema.get("propertyNames", {}).get("description", hint)
        line = f"{_where(err.absolute_path)}: {msg}"
        if hint:
            line += f" -- {' '.join(str(hint).split())}"
        lines.append(line)
    return lines


def unknown_key_line(parent: list, key: str, known: Iterable[str]) -> str:
    """'report.mdd: unknown key; did you mean 'md'? (the keys here: ...)'."""
    known = list(known)
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    line = f"{_where([*parent, key])}: unknown key"
    if close:
        line += f"; did you mean '{close[0]}'?"
    return line + f" (the keys {'of ' + _where(parent) if parent else 'at the top level'}: {', '.join(known)})"


# ------------------------------------------------------------ the engine's ranges

# The engine's converged porosity-against-compaction-friction curve (its
# built-in prepare.prior, engine/src/config/run_config.cpp; a test keeps the two
# equal): (mu_c, porosity) at 3 600 spheres of the paper's material.
PRIOR_CURVE = ((0.05, 0.386), (0.10, 0.397), (0.15, 0.405), (0.20, 0.4118), (0.30, 0.4195),
               (0.40, 0.4245), (0.50, 0.4265))
FRICTION_MIN, SHEAR_FRICTION, POROSITY_TOLERANCE = 0.05, 0.5, 0.0005  # the engine's defaults
# How far a sample may land beyond the curve at the ends of the friction range:
# the scatter of one compaction between seeds (at mu_c 0.05 and 0.5 the
# default protocol gave 0.3851 and 0.4268 at 3 600 spheres, 0.3826-0.3858 and
# 0.4288 at 505, against the curve's 0.386 and 0.4265).
TRIAL_SCATTER = 0.003


def _curve_at(curve, mu: float) -> float:
    """The curve at mu: linear between its points, its end segment's slope below
    its first point, flat above its last (porosity saturates in mu_c)."""
    if mu >= curve[-1][0]:
        return curve[-1][1]
    k = 1
    while k + 1 < len(curve) and curve[k][0] < mu:
        k += 1
    (m0, n0), (m1, n1) = curve[k - 1], curve[k]
    return n0 + (mu - m0) * (n1 - n0) / (m1 - m0)


def reachable_porosities(config: dict) -> tuple[float, float, str]:
    """(lowest, highest, why): the target porosities `dem prepare` can reach
    with the config's preparation settings: the converged curve (prepare.prior,
    else the engine's) between prepare.friction_min and friction_max (default:
    the shearing friction) or at a fixed compaction_friction, widened by the
    calibration's tolerance (prepare.porosity_tolerance) and a trial's scatter.
    A target within the scatter of an end may still be refused by the engine,
    after its first trial."""
    prep = config.get("prepare") or {}
    material = (config.get("engine") or {}).get("material") or {}
    curve = sorted(tuple(map(float, row)) for row in prep.get("prior") or PRIOR_CURVE)
    if prep.get("compaction_friction") is not None:
        lo_mu = hi_mu = float(prep["compaction_friction"])
        how = f"prepare.compaction_friction {lo_mu:g}"
    else:
        lo_mu = float(prep.get("friction_min", FRICTION_MIN))
        hi_mu = float(prep.get("friction_max", material.get("friction", SHEAR_FRICTION)))
        how = f"compaction friction {lo_mu:g}-{hi_mu:g} (prepare.friction_min/friction_max)"
    margin = float(prep.get("porosity_tolerance", POROSITY_TOLERANCE)) + TRIAL_SCATTER
    lo, hi = _curve_at(curve, lo_mu) - margin, _curve_at(curve, hi_mu) + margin
    source = "prepare.prior" if prep.get("prior") else "the engine's porosity-friction curve"
    return lo, hi, f"{how} on {source}"


def _engine_models_json(dem: str | os.PathLike) -> dict | None:
    """`dem models --json` as it prints it, or None when the binary is not
    built (or fails)."""
    if not os.access(dem, os.X_OK):
        return None
    try:
        out = subprocess.run([str(dem), "models", "--json"], capture_output=True, text=True, timeout=30, check=True)
        return json.loads(out.stdout)
    except (OSError, subprocess.SubprocessError, ValueError):
        return None


def engine_models(dem: str | os.PathLike) -> dict | None:
    """`dem models --json` as name lists by kind, or None (not built, or fails)."""
    models = _engine_models_json(dem)
    try:
        return None if models is None else {kind: [e["name"] for e in entries] for kind, entries in models.items()}
    except (KeyError, TypeError, AttributeError):
        return None


def engine_rate_keys(dem: str | os.PathLike) -> dict | None:
    """Loading name -> its strain-rate keys, as `dem models --json` lists them, or None."""
    models = _engine_models_json(dem)
    try:
        return None if models is None else {e["name"]: list(e["rate_keys"]) for e in models["control.type"]}
    except (KeyError, TypeError):
        return None


def schema_loadings(schema: dict) -> dict:
    """The schema's table of loadings: name -> {keys: {key: subkeys or None}, required: [...]}."""
    branches = schema["properties"]["strain_paths"]["additionalProperties"]["oneOf"]
    return next(b["x-loadings"] for b in branches if "x-loadings" in b)


def _suggest(word: str, choices: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""


def cell_limits(config: dict) -> tuple[float, float] | None:
    """(edge of the smallest sample's cubic cell, the engine's interaction
    range 2 r_max + skin), m, or None when the config does not tell."""
    particles = config.get("particles") or {}
    try:
        d = [float(x) for x in particles["diameters"]]
        c = [int(x) for x in particles["counts"]]
        n_min = min(float(p) for p in config["porosities"])
    except (KeyError, TypeError, ValueError):
        return None
    if len(d) != len(c) or not sum(c) or not 0 < n_min < 1:
        return None
    solid = sum(k * math.pi * x ** 3 / 6 for x, k in zip(d, c))
    skin = float(((config.get("engine") or {}).get("neighbor") or {}).get("skin_fraction", 0.1))
    mean_d = sum(x * k for x, k in zip(d, c)) / sum(c)
    return (solid / (1 - n_min)) ** (1 / 3), max(d) + skin * mean_d


def _rates_errors(where: str, rates, undrained: bool, config: dict | None = None) -> list[str]:
    """Rates without a deviatoric part never reach the eps_dev stop; an
    undrained path keeps the volume; the cell must stay wider than twice the
    interaction range until the stop (the engine's run-end check)."""
    if not isinstance(rates, list) or len(rates) != 3 or not all(isinstance(r, (int, float)) for r in rates):
        return []
    rates = [float(r) for r in rates]
    shown = "[" + ", ".join(f"{r:g}" for r in rates) + "]"
    if all(r == 0 for r in rates):
        return [f"{where}: the rates {shown} are all zero: the run would never reach eps_dev_end; "
                "give a rate on at least one axis"]
    total, scale = sum(rates), max(abs(r) for r in rates)
    if undrained and abs(total) > 1e-9 * scale:
        return [f"{where}: the rates {shown} sum to {total:g}, not 0: an undrained path keeps the volume "
                "(e1 + e2 + e3 = 0); for one that does not, write {rates: " + shown + ", undrained: false}"]
    e1, e2, e3 = rates
    dev_rate = math.sqrt(((e1 - e2) ** 2 + (e1 - e3) ** 2 + (e2 - e3) ** 2) / 3.0)
    if dev_rate == 0:
        return [f"{where}: the rates {shown} are equal on every axis: eps_dev never grows, the run would "
                "never reach eps_dev_end"]
    limits = cell_limits(config or {})
    end = (config or {}).get("eps_dev_end", 0.30)
    if limits and isinstance(end, (int, float)):
        edge, reach = limits
        narrowest = edge * math.exp(-max(rates) * float(end) / dev_rate)
        if narrowest < 2 * reach:
            return [f"{where}: the rates {shown} shrink the cell to {narrowest * 1e3:.3g} mm by eps_dev_end "
                    f"{float(end):g}, below twice the interaction range ({2 * reach * 1e3:.3g} mm): the engine "
                    "refuses the run; a smaller eps_dev_end or a larger sample"]
    return []


def strain_path_errors(name: str, value, loadings: dict, names: list[str], source: str,
                       config: dict | None = None) -> list[str]:
    """A strain path's mistakes the engine would refuse only when its run starts
    (or never: a run that cannot end)."""
    where = f"strain_paths.{name}"
    if isinstance(value, list):
        return _rates_errors(where, value, True, config)
    if not isinstance(value, dict):
        return []
    if "type" not in value:  # {rates: [...], undrained: false}
        return _rates_errors(f"{where}.rates", value.get("rates"), value.get("undrained", True) is not False, config)
    kind = value["type"]
    if kind not in names:
        return [f"{where}.type: '{kind}' is not a loading{_suggest(str(kind), names)} "
                f"(the loadings, {source}: {', '.join(names)})"]
    spec = loadings.get(kind)
    if spec is None:  # (a loading the binary has and the schema does not list yet)
        return []
    errors = []
    keys = spec.get("keys") or {}
    allowed = ["type", *keys]
    meant = set()  # (a required key misspelt is said once, as the misspelling)
    for key, sub in value.items():
        if key not in allowed:
            meant.update(difflib.get_close_matches(key, allowed, n=1, cutoff=0.6))
            errors.append(f"{where}.{key}: not a key of the '{kind}' loading{_suggest(key, allowed)} "
                          f"(its keys: {', '.join(allowed)}; docs/config.md)")
        elif keys.get(key) and isinstance(sub, dict):
            for subkey in sub:
                if subkey not in keys[key]:
                    errors.append(f"{where}.{key}.{subkey}: not a key of '{key}'{_suggest(subkey, keys[key])} "
                                  f"(its keys: {', '.join(keys[key])})")
    for key in spec.get("required") or []:
        if key not in value and key not in meant:
            errors.append(f"{where}: the '{kind}' loading needs '{key}' (docs/config.md)")
    if kind == "none":
        errors.append(f"{where}: the 'none' loading holds the cell fixed: the run would never reach eps_dev_end")
    if kind == "strain_rate" and "rates" in value:
        rates = value["rates"]
        if isinstance(rates, list) and any(isinstance(r, (int, float)) and abs(r) > 1e3 for r in rates):
            errors.append(f"{where}.rates: a strain rate is at most 1e3 1/s in size (the engine's range)")
        errors += _rates_errors(f"{where}.rates", rates, value.get("undrained", True) is not False, config)
    if "undrained" in value and not isinstance(value["undrained"], bool):
        errors.append(f"{where}.undrained: true or false")
    if kind == "drained" and value.get("axial_rate") == 0:
        errors.append(f"{where}.axial_rate: must not be zero (the run would never end)")
    return errors


def porosity_errors(config: dict) -> list[str]:
    """Every porosity a sample is prepared at, inside what the preparation reaches.
    With a fixed prepare.compaction_friction the engine makes one trial and aims
    at no porosity (the target only names the sample): nothing to refuse."""
    if (config.get("prepare") or {}).get("compaction_friction") is not None:
        return []
    lo, hi, why = reachable_porosities(config)
    lists = [("porosities", config.get("porosities"))]
    for section in ("cyclic", "drained"):
        lists.append((f"{section}.porosities", (config.get(section) or {}).get("porosities")))
    studies = config.get("studies") or {}
    lists.append(("studies.extra_porosities", studies.get("extra_porosities")))
    if isinstance(studies.get("sweep"), list):  # (older configs' extra porosities)
        lists.append(("studies.sweep", studies["sweep"]))
    errors = []
    for where, values in lists:
        for i, p in enumerate(values or []):
            if isinstance(p, (int, float)) and not lo <= p <= hi:
                errors.append(f"{where}[{i}]: {p:g} is beyond what the preparation can reach: "
                              f"{lo:.3f}-{hi:.3f} with {why} (docs/physics.md, 'Sample preparation'); "
                              "a wider prepare.friction_min/friction_max or a measured prepare.prior reaches further")
    return errors


def semantic_errors(config: dict, models: dict | None = None, schema: dict | None = None) -> list[str]:
    """Checks a JSON schema cannot express. ``models``: `dem models --json`'s
    names (engine_models()); without them the schema's list of loadings."""
    errors = []
    try:
        porosity_map(config.get("porosities", []))
    except ConfigError as exc:
        errors.append(str(exc))
    errors += porosity_errors(config)
    loadings = schema_loadings(load_schema() if schema is None else schema)
    if models and models.get("control.type"):
        names, source = models["control.type"], "dem models --json"
    else:
        names, source = list(loadings), "the workflow schema's list"
    for name, value in (config.get("strain_paths") or {}).items():
        errors += strain_path_errors(name, value, loadings, names, source, config)
    from study_plan import LOADING_PATHS  # (the loading tests' run-name codes; it imports this module)

    for name in config.get("strain_paths", {}) or {}:
        if name == "prepare":
            errors.append("strain_paths.prepare: 'prepare' is reserved (it names the prepare configs); rename the path")
        if name in LOADING_PATHS:
            errors.append(f"strain_paths.{name}: '{name}' names the {LOADING_PATHS[name].name} tests' runs; "
                          "rename the path")
    particles = config.get("particles") or {}
    d, c = particles.get("diameters", []), particles.get("counts", [])
    if isinstance(d, list) and isinstance(c, list) and len(d) != len(c):
        errors.append(f"particles: {len(d)} diameters but {len(c)} counts; give one count per diameter")
    for block, reserved in (("engine", RESERVED_IN_ENGINE), ("shear", RESERVED_IN_SHEAR)):
        value = config.get(block) or {}
        if isinstance(value, dict):
            for key in reserved:
                if key in value:
                    errors.append(
                        f"{block}.{key}: set by the workflow, not in the '{block}' block"
                        + (f" (use the top-level config key '{WHERE_SET[key]}')" if key in WHERE_SET else "")
                    )
    return errors


def check_config(config: dict, schema: dict | None = None, models: dict | None = None) -> None:
    """Raise ConfigError listing every problem (one line when there is one), or
    return quietly."""
    schema = load_schema() if schema is None else schema
    errors = schema_errors(config, schema)
    if not errors:
        errors = semantic_errors(config, models, schema)
    if len(errors) == 1:
        raise ConfigError(f"invalid workflow configuration: {errors[0]}")
    if errors:
        raise ConfigError(
            "invalid workflow configuration:\n  - " + "\n  - ".join(errors)
        )


def apply_defaults(config: dict, schema: dict | None = None) -> dict:
    """Fill in the schema defaults (what snakemake.utils.validate does) -- for the CLI."""
    schema = load_schema() if schema is None else schema

    def fill(inst: dict, sch: dict) -> None:
        for key, sub in (sch.get("properties") or {}).items():
            if "default" in sub and key not in inst:
                inst[key] = copy.deepcopy(sub["default"])
            if isinstance(inst.get(key), dict) and sub.get("type") == "object":
                fill(inst[key], sub)

    fill(config, schema)
    return config


def deep_merge(base: dict, extra: dict) -> dict:
    """A copy of base with extra merged in recursively (extra wins)."""
    out = copy.deepcopy(_plain(base))
    for key, value in _plain(extra).items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


# ------------------------------------------------------------------ engine JSON


def prepare_json(config: dict, porosity: float) -> dict:
    """The ``dem prepare`` config of one sample."""
    label = porosity_label(porosity)
    doc = copy.deepcopy(_plain(config.get("engine") or {}))
    doc.update(
        {
            "particles": {
                "diameters": [float(x) for x in config["particles"]["diameters"]],
                "counts": [int(x) for x in config["particles"]["counts"]],
            },
            "target_porosity": float(porosity),
            "mean_stress": float(config["mean_stress"]),
            "seed": sample_seed(config["seed"], label),
            "threads": int(config["threads"]),
        }
    )
    if config.get("prepare"):
        doc["prepare"] = copy.deepcopy(_plain(config["prepare"]))
    return doc


def path_control(value) -> dict:
    """The engine's control of a strain path: three principal strain rates
    (``[e1, e2, e3]`` or ``{rates: [...], undrained: false}``), or a named
    loading ({type: ..., its keys}) passed verbatim. ``undrained`` is the
    workflow's (the validation's), never the engine's."""
    if isinstance(value, dict):
        control = copy.deepcopy(_plain(value))
        control.pop("undrained", None)
        if "type" not in control:
            return {"type": "strain_rate", "rates": [float(x) for x in control["rates"]]}
        return control
    return {"type": "strain_rate", "rates": [float(x) for x in value]}


@functools.lru_cache(maxsize=1)
def _default_loadings() -> dict:
    return schema_loadings(load_schema())


@functools.lru_cache(maxsize=None)
def default_law(kind: str = "tangential") -> str:
    """The engine's default contact law of `kind` (normal, tangential): the
    first the schema lists, in the engine's registry order (`dem models`:
    "the first is the default"; test_models keeps them equal)."""
    contact = load_schema()["properties"]["engine"]["properties"]["contact"]["properties"]
    return contact[kind]["enum"][0]


def rate_keys(control_type: str, schema: dict | None = None) -> list[str]:
    """The keys of a loading's control that are strain rates (a rate factor
    scales them): the engine's, as the schema's table of loadings lists them."""
    loadings = _default_loadings() if schema is None else schema_loadings(schema)
    if control_type not in loadings:
        raise ConfigError(f"control.type {control_type!r}: not a loading the workflow knows ({', '.join(loadings)})")
    return list(loadings[control_type].get("rate_keys") or [])


def scale_rates(control: dict, factor: float) -> dict:
    """A copy of a control with every strain rate times factor (nulls kept:
    a mixed control's stress-controlled axes)."""
    out = copy.deepcopy(control)
    for key in rate_keys(out.get("type", "strain_rate")):
        value = out.get(key)
        if isinstance(value, list):
            out[key] = [None if v is None else float(v) * factor for v in value]
        elif isinstance(value, (int, float)):
            out[key] = float(value) * factor
    return out


def run_json(config: dict, path: str, porosity: float) -> dict:
    """The ``dem run`` config of strain path ``path`` on sample ``porosity``."""
    if path not in config["strain_paths"]:
        raise ConfigError(f"strain path {path!r} is not in strain_paths")
    label = porosity_label(porosity)
    doc = copy.deepcopy(_plain(config.get("engine") or {}))
    doc.update(
        {
            "control": path_control(config["strain_paths"][path]),
            "stop": {"eps_dev": float(config["eps_dev_end"])},
            "output": copy.deepcopy(_plain(config["output"])),
            "threads": int(config["threads"]),
            "meta": {"path": path, "porosity": float(porosity), "sample": sample_name(label)},
        }
    )
    return deep_merge(doc, config.get("shear") or {})


def loading_run_json(config: dict, path: str, porosity: float, loading: dict) -> dict:
    """A run JSON of another loading than a strain path (its control, stop and
    output given), on sample ``porosity``."""
    label = porosity_label(porosity)
    doc = copy.deepcopy(_plain(config.get("engine") or {}))
    doc.update(copy.deepcopy(loading))
    doc.update({"threads": int(config["threads"]),
                "meta": {"path": path, "porosity": float(porosity), "sample": sample_name(label)}})
    shear = copy.deepcopy(_plain(config.get("shear") or {}))
    shear.pop("snapshots", None)  # (spaced in eps_dev, which a cyclic test goes back and forth in)
    return deep_merge(doc, shear)


def dumps(doc: dict) -> str:
    return json.dumps(doc, indent=2, sort_keys=False) + "\n"


def compact(doc: dict) -> str:
    """One-line JSON (for command lines)."""
    return json.dumps(doc, separators=(",", ":"))


def write_json(path: str | os.PathLike, doc: dict) -> None:
    """Write atomically (temp file + rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(dumps(doc))
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def all_jsons(config: dict) -> dict[str, dict]:
    """file name -> JSON for every job of a config."""
    out = {}
    pmap = porosity_map(config["porosities"])
    for label, p in pmap.items():
        out[f"prepare_{sample_name(label)}.json"] = prepare_json(config, p)
    for path in config["strain_paths"]:
        for label, p in pmap.items():
            out[f"{path}_{sample_name(label)}.json"] = run_json(config, path, p)
    return out


# ---------------------------------------------------------------------------- CLI


def load_config(configfiles: list[str]) -> dict:
    """Merge YAML config files the way Snakemake does (recursively, later wins)."""
    import yaml

    config: dict = {}
    for name in configfiles:
        with open(name, encoding="utf-8") as f:
            config = deep_merge(config, yaml.safe_load(f) or {})
    normalize_config(config)
    check_config(config)
    return apply_defaults(config)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Write the engine JSON configs of a workflow config.")
    ap.add_argument(
        "--configfile", action="append",
        help="YAML config (repeatable, merged in order; default config/config.yaml)",
    )
    ap.add_argument("--outdir", help="where to write (default: <results>/configs)")
    ap.add_argument("--print", dest="show", metavar="NAME", help="print one JSON (e.g. UTC_n0.425.json) instead")
    ap.add_argument("--write", metavar="PATH", help="write the JSON given with --doc to PATH (what the workflow's rules do)")
    ap.add_argument("--doc", metavar="JSON", help="JSON text for --write")
    args = ap.parse_args(argv)
    if args.write:
        if args.doc is None:
            ap.error("--write needs --doc")
        try:
            write_json(args.write, json.loads(args.doc))
        except (ValueError, OSError) as exc:
            print(f"engine_config: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {args.write}")
        return 0
    try:
        config = load_config(args.configfile or ["config/config.yaml"])
        docs = all_jsons(config)
    except (ConfigError, OSError) as exc:
        print(f"engine_config: {exc}", file=sys.stderr)
        return 2
    if args.show:
        if args.show not in docs:
            print(f"engine_config: no config named {args.show}; have {', '.join(docs)}", file=sys.stderr)
            return 2
        sys.stdout.write(dumps(docs[args.show]))
        return 0
    outdir = Path(args.outdir or Path(config["results"]) / "configs")
    for name, doc in docs.items():
        write_json(outdir / name, doc)
        print(outdir / name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
