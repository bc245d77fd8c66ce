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
import hashlib
import json
import math
import os
import re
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
        if err.validator == "additionalProperties" and err.validator_value is False:
            msg += " (unknown key)"
        if err.validator == "propertyNames":
            hint = err.schema.get("propertyNames", {}).get("description", hint)
        line = f"{_where(err.absolute_path)}: {msg}"
        if hint:
            line += f" -- {' '.join(str(hint).split())}"
        lines.append(line)
    return lines


def semantic_errors(config: dict) -> list[str]:
    """Checks a JSON schema cannot express."""
    errors = []
    try:
        porosity_map(config.get("porosities", []))
    except ConfigError as exc:
        errors.append(str(exc))
    for name in config.get("strain_paths", {}) or {}:
        if name == "prepare":
            errors.append("strain_paths.prepare: 'prepare' is reserved (it names the prepare configs); rename the path")
        if name in ("CTX", "CPS", "DTC"):
            errors.append(f"strain_paths.{name}: '{name}' names the cyclic and drained tests' runs; rename the path")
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


def check_config(config: dict, schema: dict | None = None) -> None:
    """Raise ConfigError listing every problem, or return quietly."""
    errors = schema_errors(config, schema)
    if not errors:
        errors = semantic_errors(config)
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
    """The engine's control of a strain path: three principal strain rates, or a
    named loading ({type: ..., its keys}) passed verbatim."""
    if isinstance(value, dict):
        return copy.deepcopy(_plain(value))
    return {"type": "strain_rate", "rates": [float(x) for x in value]}


RATE_KEYS = ("rates", "rate", "axial_rate")
"""The keys of a control that are strain rates (a rate factor scales them)."""


def scale_rates(control: dict, factor: float) -> dict:
    """A copy of a control with every strain rate times factor (nulls kept:
    a mixed control's stress-controlled axes)."""
    out = copy.deepcopy(control)
    for key in RATE_KEYS:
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
