"""Checks the Snakefile runs before any job, beside the config's validation
(engine_config.py): the command line and the analysis interpreter.

* A target swallowed by ``--configfile``. Snakemake 7 reads every word after
  ``--configfile`` as a config file, so ``snakemake -n --configfile
  config/ci.yaml studies`` loads a file named ``studies``. The repository root
  holds one such file per target (see TARGET_KEY); its key tells the Snakefile
  that a target was taken for a config file, and the error says how to write
  the command.
* The interpreter of ``python:`` must import what the analysis and the
  workflow's scripts import; without it every analysis job would fail after
  the engine jobs, hours later.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import subprocess
from pathlib import Path

# The key of the root's target stand-ins (files named like the targets).
TARGET_KEY = "quicksand_target_not_a_config_file"
# What the analysis package and the workflow's scripts run by `python:` import.
NEEDED_MODULES = ("numpy", "pandas", "h5py", "matplotlib", "yaml")
DEBIAN_PYTHON = "/usr/bin/python3"


def swallowed_targets(configfiles) -> list[str]:
    """The --configfile arguments that are the root's target stand-ins."""
    import yaml

    out = []
    for name in configfiles or []:
        try:
            with open(name, encoding="utf-8") as f:
                doc = yaml.safe_load(f)
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(doc, dict) and TARGET_KEY in doc:
            out.append(str(name))
    return out


def target_first_message(argv: list[str], swallowed: list[str]) -> str:
    """One line: the command as it should have been written (``swallowed``:
    the stand-ins' paths, as Snakemake resolved them)."""
    paths = {os.path.abspath(p) for p in swallowed}
    targets = [w for w in argv[1:] if os.path.abspath(w) in paths and not w.startswith("-")]
    targets = targets or [os.path.basename(p) for p in swallowed]
    words = [w for w in argv[1:] if w not in targets]
    # Right after `snakemake`: after any option, one that takes a list (--quiet,
    # --config, -R, ...) would swallow it again.
    fixed = ["snakemake", *targets, *words]
    dashed = ["snakemake", *words, "--", *targets]
    names = ", ".join(f"'{t}'" for t in targets)
    return (f"snakemake read the target {names} as a config file (--configfile takes every word after it): "
            f"write the target first, `{shlex.join(fixed)}` (or end the files with --: `{shlex.join(dashed)}`)")


def probe_python(python: str) -> dict | None:
    """What `python` can import: {"missing": [...], "analysis": origin of
    quicksand_analysis or None, "executable": ...}; None if it does not run."""
    code = (
        "import importlib.util, json, sys\n"
        "missing = [m for m in sys.argv[1:] if importlib.util.find_spec(m) is None]\n"
        "spec = importlib.util.find_spec('quicksand_analysis')\n"
        "print(json.dumps({'missing': missing, 'analysis': spec.origin if spec else None,"
        " 'executable': sys.executable}))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    try:
        out = subprocess.run([python, "-c", code, *NEEDED_MODULES], capture_output=True, text=True,
                             timeout=60, env=env)
        return json.loads(out.stdout) if out.returncode == 0 else None
    except (OSError, subprocess.SubprocessError, ValueError):
        return None


def python_problem(python: str, probe: dict | None) -> str | None:
    """One line when `python` cannot run the analysis, naming what it lacks
    and what to do; None when it can."""
    found = shutil.which(python) or python
    if probe is None:
        return (f"python: '{python}' does not run (not on PATH or not an interpreter); set the config's "
                f"python to one that imports {', '.join(NEEDED_MODULES)} (docs/install.md)")
    if not probe["missing"]:
        return None
    hint = "install them there (docs/install.md) or set another interpreter"
    if os.path.realpath(found) != os.path.realpath(DEBIAN_PYTHON):
        other = probe_python(DEBIAN_PYTHON) if os.path.exists(DEBIAN_PYTHON) else None
        if other is not None and not other["missing"]:
            hint = f"{DEBIAN_PYTHON} has them: --config python={DEBIAN_PYTHON}, or install them there (docs/install.md)"
    return (f"python: '{python}' ({found}) cannot import {', '.join(probe['missing'])}, which the analysis "
            f"needs; {hint}")


def analysis_path(probe: dict, analysis_dir: Path) -> str | None:
    """The directory to put on PYTHONPATH for the analysis jobs: None when the
    interpreter imports this repository's package itself (pip install -e
    analysis), else this repository's analysis/ -- the code the rules track,
    never another copy installed elsewhere."""
    origin = probe.get("analysis") if probe else None
    package = (analysis_dir / "quicksand_analysis").resolve()
    if origin and Path(origin).resolve().parent == package:
        return None
    return str(analysis_dir.resolve())
