"""The dry run refuses what the engine would refuse (or never finish), before
any job: one line naming the key and what is allowed. And what a dry run
tells before anything is spent: the plan (jobs, steps, engine minutes,
disk), where the report goes, whether the interpreter can run the analysis,
and a target swallowed by --configfile.

    /usr/bin/python3 -m pytest tests/python/test_workflow_validation.py -q
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = ["/usr/bin/snakemake"] if shutil.which("/usr/bin/snakemake") else [sys.executable, "-m", "snakemake"]
DEM = ROOT / "build" / "bin" / "dem"

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import engine_config as ec  # noqa: E402
import study_plan as sp  # noqa: E402
import job_estimate as je  # noqa: E402
import preflight  # noqa: E402

SCHEMA = ec.load_schema()
# The Snakefile's named rules, and the targets it makes for every registered study and loading test.
TARGETS = re.findall(r"^rule (\w+):", (ROOT / "workflow" / "Snakefile").read_text(), flags=re.M) + \
    [f"study_{name}" for name in sp.STUDIES] + list(sp.LOADING_TESTS)


def config_with(**changes) -> dict:
    """The default config with top-level keys replaced (as --config does)."""
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    config.update(changes)
    return ec.normalize_config(config)


def refusal(config: dict, models: dict | None = None) -> str:
    with pytest.raises(ec.ConfigError) as info:
        ec.check_config(config, SCHEMA, models)
    return str(info.value)


# ------------------------------------------------------- in process: every case

MISTAKES = [
    # (what, changes, the text the one line must hold)
    ("a porosity beyond the engine's range", {"porosities": [0.425, 0.95]},
     ["porosities[1]", "0.95", "maximum of 0.9", "0.2-0.9"]),
    ("a porosity below it", {"porosities": [0.1]}, ["porosities[0]", "0.1", "minimum of 0.2"]),
    ("a porosity the preparation cannot reach", {"porosities": [0.425, 0.7]},
     ["porosities[1]", "0.7", "beyond what the preparation can reach", "0.382-0.430", "friction"]),
    ("one just beyond the loosest reachable", {"porosities": [0.435]}, ["porosities[0]", "0.382-0.430"]),
    ("a cyclic test's porosity", {"cyclic": {"porosities": [0.6], "csr": [0.1]}},
     ["cyclic.porosities[0]", "0.6", "0.382-0.430"]),
    ("threads beyond the engine's limit", {"threads": 100000}, ["threads", "100000", "maximum of 1024"]),
    ("rates that change the volume, not declared", {"strain_paths": {"UTX": [1.0e-4, 0.0, 0.0]}},
     ["strain_paths.UTX", "sum to 0.0001, not 0", "undrained: false"]),
    ("a named strain_rate path that changes the volume", {"strain_paths": {"UTX": {"type": "strain_rate", "rates": [1.0e-4, 1.0e-4, 0]}}},
     ["strain_paths.UTX.rates", "sum to 0.0002", "undrained: false"]),
    ("all-zero rates (a run that never ends)", {"strain_paths": {"UTC": [0, 0, 0]}},
     ["strain_paths.UTC", "all zero", "never reach eps_dev_end"]),
    ("all-zero rates, declared drained", {"strain_paths": {"Z": {"rates": [0, 0, 0], "undrained": False}}},
     ["strain_paths.Z.rates", "all zero"]),
    ("equal rates (no deviatoric part)", {"strain_paths": {"ISO": {"rates": [1.0e-4, 1.0e-4, 1.0e-4], "undrained": False}}},
     ["strain_paths.ISO.rates", "equal on every axis", "never reach eps_dev_end"]),
    ("a path that shrinks the cell below the interaction range", {"strain_paths": {"C": {"rates": [1.0e-4, 1.0e-4, 0.99e-4], "undrained": False}}},
     ["strain_paths.C.rates", "shrink the cell to", "below twice the interaction range"]),
    ("a rate beyond the engine's range", {"strain_paths": {"UTC": [1.0e4, -5.0e3, -5.0e3]}},
     ["strain_paths.UTC[0]", "maximum of 1000.0", "at most 1e3"]),
    ("a misspelt loading", {"strain_paths": {"DRN": {"type": "drainedd", "lateral_stress": 1.0e5}}},
     ["strain_paths.DRN.type", "'drainedd' is not a loading", "did you mean 'drained'?",
      "cyclic_undrained, drained"]),
    ("a misspelt loading key", {"strain_paths": {"DRN": {"type": "drained", "lateral_stres": 1.0e5}}},
     ["strain_paths.DRN.lateral_stres", "did you mean 'lateral_stress'?", "its keys: type, lateral_stress"]),
    ("a misspelt servo key", {"strain_paths": {"DRN": {"type": "drained", "lateral_stress": 1.0e5, "servo": {"gian": 0.3}}}},
     ["strain_paths.DRN.servo.gian", "did you mean 'gain'?"]),
    ("a loading without its required key", {"strain_paths": {"CY": {"type": "cyclic_undrained"}}},
     ["strain_paths.CY", "needs 'csr'"]),
    ("a fixed cell (a run that never ends)", {"strain_paths": {"F": {"type": "none"}}},
     ["strain_paths.F", "never reach eps_dev_end"]),
    ("a drained path with no axial rate", {"strain_paths": {"D": {"type": "drained", "lateral_stress": 1.0e5, "axial_rate": 0}}},
     ["strain_paths.D.axial_rate", "must not be zero"]),
    ("a misspelt top-level key", {"porosity": [0.42]}, ["porosity: unknown key", "did you mean 'porosities'?"]),
    ("a misspelt nested key", {"report": {"mdd": "x.md"}}, ["report.mdd: unknown key", "did you mean 'md'?"]),
    ("undrained given as a word", {"strain_paths": {"X": {"rates": [1.0e-4, 0, 0], "undrained": "no"}}},
     ["strain_paths.X.undrained", "not of type 'boolean'"]),
]


@pytest.mark.parametrize("what, changes, expect", MISTAKES, ids=[m[0] for m in MISTAKES])
def test_each_mistake_is_refused_in_one_line_naming_the_key(what, changes, expect):
    config = config_with(**{k: v for k, v in changes.items() if k != "porosities"})
    if "porosities" in changes:
        config["porosities"] = changes["porosities"]
    out = refusal(config)
    assert out.startswith("invalid workflow configuration: ") and "\n" not in out, out
    for text in expect:
        assert text in out, f"{text!r} not in: {out}"


@pytest.mark.parametrize("changes", [
    {},
    {"porosities": [0.425, 0.386, 0.400]},
    {"strain_paths": {"UTC": [1.0e-4, -5.0e-5, -5.0e-5], "AX": {"rates": [1.0e-4, 0, 0], "undrained": False}}},
    {"strain_paths": {"UTE": {"type": "strain_rate", "rates": [-1.0e-4, 5.0e-5, 5.0e-5]}}},
    {"strain_paths": {"DRN": {"type": "drained", "lateral_stress": 1.0e5, "servo": {"gain": 0.3}}}},
    {"strain_paths": {"CY": {"type": "cyclic_undrained", "csr": 0.1, "liquefaction": {"end": "all"}}}},
    {"threads": 1024},
    {"prepare": {"friction_max": 1.0, "prior": [[0.1, 0.40], [1.0, 0.46]]}, "porosities": [0.45]},
], ids=["default", "reachable", "declared-drained", "named", "drained", "cyclic", "thread-limit", "own-prior"])
def test_a_correct_config_passes(changes):
    config = config_with(**changes)
    ec.check_config(config, SCHEMA)


def test_the_rates_form_reaches_the_engine_as_a_strain_rate_control():
    assert ec.path_control({"rates": [1.0e-4, 0, 0], "undrained": False}) == \
        {"type": "strain_rate", "rates": [1.0e-4, 0.0, 0.0]}
    assert ec.path_control({"type": "strain_rate", "rates": [1.0e-4, 0, 0], "undrained": False}) == \
        {"type": "strain_rate", "rates": [1.0e-4, 0, 0]}


def test_loading_names_come_from_the_engine_when_it_is_built():
    """With `dem models --json`'s names the check uses them (and says so); a
    loading only the schema knows is then refused."""
    config = config_with(strain_paths={"D": {"type": "drained", "lateral_stress": 1.0e5}})
    models = {"control.type": ["strain_rate", "stress", "mixed", "none", "cyclic_undrained"]}
    out = refusal(config, models)
    assert "strain_paths.D.type" in out and "(the loadings, dem models --json: strain_rate," in out
    assert "the workflow schema's list" in refusal(config_with(strain_paths={"D": {"type": "x"}}))


def test_the_reachable_range_follows_the_preparation_settings():
    lo, hi, why = ec.reachable_porosities({})
    assert (round(lo, 4), round(hi, 4)) == (0.3825, 0.4300) and "0.05-0.5" in why
    lo, hi, _ = ec.reachable_porosities({"prepare": {"porosity_tolerance": 0.001}})
    assert (lo, hi) == (pytest.approx(0.382), pytest.approx(0.4305))
    lo, hi, _ = ec.reachable_porosities({"prepare": {"friction_max": 0.2}})
    assert hi == pytest.approx(0.4118 + 0.0035)
    lo, hi, why = ec.reachable_porosities({"prepare": {"compaction_friction": 0.3}})
    assert lo == pytest.approx(0.4195 - 0.0035) and hi == pytest.approx(0.4195 + 0.0035)
    # A fixed compaction friction aims at no porosity (one trial; the target names
    # the sample): the dry run refuses none (the engine refuses none either).
    fixed = {"porosities": [0.42, 0.41], "prepare": {"compaction_friction": 0.3}}
    assert ec.porosity_errors(fixed) == []
    assert ec.porosity_errors({"porosities": [0.42, 0.41]}) == []
    assert ec.porosity_errors({"porosities": [0.7]}) != []


# ------------------------------------------------ the workflow's copy of the engine's

def _engine_source(path: str) -> str:
    return (ROOT / "engine" / path).read_text()


def test_the_prior_curve_is_the_engines():
    text = _engine_source("src/config/run_config.cpp")
    block = re.search(r"measured\{(.*?)\};", text, flags=re.S).group(1)
    pairs = tuple((float(a), float(b)) for a, b in re.findall(r"\{\s*([\d.]+)\s*,\s*([\d.]+)\s*\}", block))
    assert pairs == ec.PRIOR_CURVE


def test_the_schema_ranges_are_the_engines():
    config_cpp = _engine_source("src/config/run_config.cpp")
    lo, hi = map(float, re.search(r'optional_number\("target_porosity", ([\d.]+), ([\d.]+)\)', config_cpp).groups())
    items = SCHEMA["properties"]["porosities"]["items"]
    assert (items["minimum"], items["maximum"]) == (lo, hi)
    top = int(re.search(r'r\.integer\("threads", threads, 1, (\d+)\)', config_cpp).group(1))
    assert SCHEMA["properties"]["threads"]["maximum"] == top
    rate = float(re.search(r'numbers\("rates", 3, -([\d.e+]+), ([\d.e+]+)\)', _engine_source("src/control/strain_rate.cpp")).group(1))
    assert SCHEMA["properties"]["strain_paths"]["additionalProperties"]["oneOf"][0]["items"]["maximum"] == rate


def test_the_schema_lists_the_engines_loadings_and_their_documented_keys():
    loadings = ec.schema_loadings(SCHEMA)
    doc = (ROOT / "docs" / "config.md").read_text()
    for name, spec in loadings.items():
        assert f'"{name}"' in doc, name
        for key, sub in spec["keys"].items():
            if key != "undrained":  # (the workflow's own key)
                assert f"`control.{key}" in doc, (name, key)
            for subkey in sub or []:
                assert subkey in doc, (name, key, subkey)
    if DEM.exists():
        models = ec.engine_models(DEM)
        assert models is not None and list(loadings) == models["control.type"]
        # The strain-rate keys a rate factor scales: the engine's own list.
        assert {name: spec["rate_keys"] for name, spec in loadings.items()} == ec.engine_rate_keys(DEM)


# ------------------------------------------------------------ through Snakemake


def _workdir(dest: Path, dem: str | None = None) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    # (The analysis package too: the workflow reads the studies' registry from it.)
    for name in ("workflow", "analysis"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copytree(ROOT / "config", dest / "config")
    (dest / "paper").mkdir()
    (dest / "paper" / "claims.yaml").write_text("claims: []\n")
    for target in TARGETS:
        if (ROOT / target).exists():  # (a missing one: test_every_target_has_its_stand_in)
            shutil.copy(ROOT / target, dest / target)
    if dem is not None:
        (dest / "build" / "bin").mkdir(parents=True)
        (dest / "build" / "bin" / "dem").write_text(dem)
        (dest / "build" / "bin" / "dem").chmod(0o755)
    return dest


@pytest.fixture(scope="module")
def wd(tmp_path_factory) -> Path:
    return _workdir(tmp_path_factory.mktemp("validation"))


def snakemake(workdir: Path, *args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    env = {k: v for k, v in (env or os.environ).items() if not k.startswith("SNAKEMAKE")}
    return subprocess.run([*SNAKEMAKE, "--nolock", *args], cwd=workdir, env=env,
                          capture_output=True, text=True, timeout=180)


def the_error_line(proc: subprocess.CompletedProcess) -> str:
    """The message Snakemake prints under 'WorkflowError in file ...': one line."""
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out
    assert "Traceback" not in out, out
    lines = out.splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("WorkflowError"))
    assert lines[k + 2].lstrip().startswith("File "), out  # (the message is the one line between)
    return lines[k + 1]


@pytest.mark.parametrize("config, expect", [
    ("porosities=[0.425,0.95]", ["porosities[1]", "maximum of 0.9"]),
    ("porosities=[0.425,0.7]", ["porosities[1]", "beyond what the preparation can reach"]),
    ("threads=100000", ["threads", "maximum of 1024"]),
    ("strain_paths={UTC: [0, 0, 0]}", ["strain_paths.UTC", "all zero"]),
    ("strain_paths={UTX: [1.0e-4, 0, 0]}", ["strain_paths.UTX", "not 0", "undrained: false"]),
    ("strain_paths={DRN: {type: drainedd, lateral_stress: 1.0e+5}}", ["strain_paths.DRN.type", "did you mean 'drained'?"]),
])
def test_snakemake_dry_run_refuses_before_any_job(wd, config, expect):
    proc = snakemake(wd, "-n", "--config", config)
    line = the_error_line(proc)
    assert line.startswith("invalid workflow configuration: "), line
    for text in expect:
        assert text in line, line
    assert "Job stats" not in proc.stdout + proc.stderr


def test_without_the_engine_the_schema_names_the_loadings_and_says_so(wd):
    assert not (wd / "build/bin/dem").exists()
    proc = snakemake(wd, "-n", "--quiet", "--config", "strain_paths={DRN: {type: drained, lateral_stress: 1.0e+5}}")
    assert proc.returncode == 0, proc.stderr
    assert "build/bin/dem is not built yet" in proc.stderr and "workflow schema's list" in proc.stderr


def test_with_the_engine_its_models_name_the_loadings(tmp_path):
    models = {"control.type": [{"name": n, "description": "-"} for n in ("strain_rate", "stress", "mixed", "none")]}
    fake = f"#!/bin/sh\n[ \"$1 $2\" = 'models --json' ] && echo '{json.dumps(models)}'\n"
    work = _workdir(tmp_path / "w", dem=fake)
    proc = snakemake(work, "-n", "--config", "strain_paths={DRN: {type: drained, lateral_stress: 1.0e+5}}")
    line = the_error_line(proc)
    assert "strain_paths.DRN.type" in line and "dem models --json: strain_rate, stress, mixed, none" in line


def test_a_target_after_configfile_gets_the_target_first_form(wd):
    proc = snakemake(wd, "-n", "--configfile", "config/ci.yaml", "studies")
    line = the_error_line(proc)
    assert "read the target 'studies' as a config file" in line
    assert "`snakemake studies --nolock -n --configfile config/ci.yaml`" in line
    assert "`snakemake --nolock -n --configfile config/ci.yaml -- studies`" in line
    assert "FileNotFoundError" not in proc.stdout + proc.stderr
    # ... and the forms it gives work, also after an option that takes a list
    proc = snakemake(wd, "-n", "--quiet", "--configfile", "config/ci.yaml", "studies")
    line = the_error_line(proc)
    assert "`snakemake studies --nolock -n --quiet --configfile config/ci.yaml`" in line
    for args in (("studies", "-n", "--quiet", "--configfile", "config/ci.yaml"),
                 ("-n", "--quiet", "--configfile", "config/ci.yaml", "--", "studies")):
        proc = snakemake(wd, *args)
        assert proc.returncode == 0 and "study_analysis" in proc.stdout, proc.stdout + proc.stderr


def test_every_target_has_its_stand_in():
    for target in TARGETS:
        assert preflight.swallowed_targets([str(ROOT / target)]) == [str(ROOT / target)], \
            f"{target}: add the stand-in file {target} at the repository root (see 'studies')"


@pytest.fixture(scope="module")
def wd_built(tmp_path_factory) -> Path:
    """A work directory with this checkout's engine: the plan asks it for the steps."""
    if not DEM.exists():
        pytest.skip("engine not built (tools/build.sh)")
    work = _workdir(tmp_path_factory.mktemp("built"))
    (work / "build" / "bin").mkdir(parents=True)
    (work / "build" / "bin" / "dem").symlink_to(DEM)
    return work


def test_the_plan_is_printed_under_a_dry_run(wd_built):
    wd = wd_built
    proc = snakemake(wd, "-n", "-j2", "--configfile", "config/ci.yaml")
    assert proc.returncode == 0, proc.stderr
    plan = [line for line in proc.stdout.splitlines() if line.startswith("plan:")]
    assert len(plan) == 1, proc.stdout
    m = re.match(r"plan: 9 engine jobs \(3 prepare, 6 shear\), ([\d,]+) steps of 505 spheres: "
                 r"~[\d.]+ min of engine time at \d+ ns .*, ~[\d.]+ min with 2 jobs at a time, "
                 r"~[\d.]+ min with a core for every job \(the longest sample-and-run chain\); "
                 r"disk ~(\d+) MB in results/ci/ \(estimated from the file layout", plan[0])
    assert m, plan[0]
    # the CI variant's files took 7.7 MB (3 samples of 0.48-0.50 MB, 6 runs of 0.92-1.13 MB)
    assert 6 <= int(m.group(2)) <= 9
    # the steps are the engine's: its estimate of each job, summed
    CI = ec.load_config([str(ROOT / "config" / "config.yaml"), str(ROOT / "config" / "ci.yaml")])
    base = sp.base_runs(CI)  # (what the default target runs)
    runs = {spec.name: sp.run_json(CI, spec) for spec in base}
    samples = {spec.sample.name: sp.prepare_json(CI, spec.sample) for spec in base}
    told = je.engine_steps(str(DEM), runs, samples, ec.min_radius(CI["particles"]))
    assert int(m.group(1).replace(",", "")) == sum(told.steps.values())
    quiet = snakemake(wd, "-n", "--quiet", "--configfile", "config/ci.yaml")
    assert "plan: 9 engine jobs" in quiet.stdout


def test_the_plan_says_when_the_engine_is_not_built_yet(wd):
    proc = snakemake(wd, "-n", "-j2", "--configfile", "config/ci.yaml")
    assert proc.returncode == 0, proc.stderr
    plan = [line for line in proc.stdout.splitlines() if line.startswith("plan:")]
    assert plan and plan[0].startswith("plan: 9 engine jobs (3 prepare, 6 shear) of 505 spheres; their steps come "
                                       "from the engine (dem estimate), which is not built yet"), plan


def test_disk_model_against_the_engines_files():
    """The model against the sizes of this engine's files (snapshots
    compressed): the paper's samples 3.23-3.38 MB and UTC runs 10.2 MB (n =
    0.425) and 13.5 MB (n = 0.405; 15 snapshots, 1 291 rows), the CI
    config's samples 0.48-0.50 MB and runs 0.92-1.13 MB (6 snapshots, 146
    rows)."""
    assert je.sample_bytes(3600) / 1e6 == pytest.approx(3.31, rel=0.03)
    paper = {"stop": {"eps_dev": 0.30}, "output": {"every_strain": 1e-3, "fine": {"until_eps_dev": 0.01, "every_strain": 1e-5}},
             "snapshots": {"at_eps_dev": [0.0, 0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08, 0.10,
                                          0.15, 0.20, 0.25, 0.30]}}
    assert je.output_rows(paper, 40000) == 1291
    assert 10.2 <= je.run_bytes(paper, 3600, 40000) / 1e6 <= 13.5
    ci = {"stop": {"eps_dev": 0.05}, "output": {"every_strain": 1e-3, "fine": {"until_eps_dev": 0.005, "every_strain": 5e-5}},
          "snapshots": {"at_eps_dev": [0.0, 0.001, 0.005, 0.01, 0.02, 0.05]}}
    assert je.output_rows(ci, 10000) == 146
    assert 0.92 <= je.run_bytes(ci, 505, 10000) / 1e6 <= 1.13


def test_the_report_goes_with_the_results_directory(wd, tmp_path):
    other = tmp_path / "other"
    proc = snakemake(wd, "-n", "--config", f"results={other}", "mean_stress=2e5")
    assert proc.returncode == 0, proc.stderr
    assert f"{other}/report.md" in proc.stdout and f"{other}/report.html" in proc.stdout
    assert "paper/report" not in proc.stdout and " results/report.md" not in proc.stdout
    default = snakemake(wd, "-n")
    assert "results/report.md" in default.stdout and "paper/report" not in default.stdout
    kept = snakemake(wd, "-n", "--config", "report={md: paper/report.md, html: paper/report.html}")
    assert "paper/report.md" in kept.stdout  # (kept in paper/ when the config says so)


def test_an_interpreter_without_the_packages_stops_the_dry_run(wd, tmp_path):
    bare = tmp_path / "bare-python"
    bare.write_text("#!/bin/sh\nexec /usr/bin/python3 -I -S \"$@\"\n")  # (no site packages)
    bare.chmod(0o755)
    line = the_error_line(snakemake(wd, "-n", "--config", f"python={bare}"))
    assert line.startswith(f"python: '{bare}'") and "cannot import numpy, pandas, h5py, matplotlib" in line
    assert "/usr/bin/python3 has them: --config python=/usr/bin/python3" in line
    line = the_error_line(snakemake(wd, "-n", "--config", "python=/nonexistent/python3"))
    assert line.startswith("python: '/nonexistent/python3' does not run")


def test_the_analysis_runs_from_this_repository_unless_installed_from_it(tmp_path):
    analysis = ROOT / "analysis"
    assert preflight.analysis_path({"analysis": None}, analysis) == str(analysis)
    elsewhere = tmp_path / "site" / "quicksand_analysis" / "__init__.py"
    assert preflight.analysis_path({"analysis": str(elsewhere)}, analysis) == str(analysis)
    mine = analysis / "quicksand_analysis" / "__init__.py"
    assert preflight.analysis_path({"analysis": str(mine)}, analysis) is None


def test_another_analysis_interpreter_redoes_no_engine_job(tmp_path):
    """`python:` runs the analysis only: the engine jobs' commands (their JSON
    writer and estimate, Snakemake params) do not name it, so changing it
    re-runs the analysis and no sample or run."""
    from test_workflow import FAKE_ANALYSIS, FAKE_DEM

    work = _workdir(tmp_path / "w", dem=FAKE_DEM)
    (work / "analysis" / "quicksand_analysis" / "__main__.py").write_text(FAKE_ANALYSIS)
    args = ("--configfile", "config/ci.yaml", "--config", "porosities=[0.410,0.390]")
    proc = snakemake(work, "-j2", *args)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    other = tmp_path / "other-python"
    other.write_text("#!/bin/sh\nexec /usr/bin/python3 \"$@\"\n")
    other.chmod(0o755)
    proc = snakemake(work, "-n", "--quiet", *args, f"python={other}")
    jobs = dict(re.findall(r"^(\w+)\s+(\d+)\s+\d+\s+\d+\s*$", proc.stdout, flags=re.M))
    assert proc.returncode == 0 and jobs, proc.stdout + proc.stderr
    assert not {"prepare_config", "run_config", "prepare", "shear"} & set(jobs), jobs
    assert "onsets" in jobs


def test_the_workflow_asks_the_engine_for_the_steps(tmp_path):
    """One `dem estimate --batch` per sample size for every job
    (test_engine_estimate.py holds the estimates against the steps the runs
    take); a refused config is named with the engine's reason; without an
    engine that answers, no steps rather than a guess, and why."""
    if not DEM.exists():
        pytest.skip("engine not built (tools/build.sh)")
    run = {"control": {"type": "strain_rate", "rates": [1.0e-4, -5.0e-5, -5.0e-5]}, "stop": {"eps_dev": 0.05},
           "timestep": {"dt": 0.05}}
    servo = {"control": {"type": "stress", "target": [1e5, 1e5, 1e5]}, "stop": {"converged": True}}
    rayleigh = {**run, "timestep": {"rayleigh_fraction": 0.2}}
    runs = {"utc": run, "small": rayleigh, "large": rayleigh, "servo": servo, "bad": {"control": {"type": "x"}}}
    told = je.engine_steps(str(DEM), runs, {}, {"utc": 1e-4, "small": 1e-4, "large": 2e-4, "servo": 1e-4, "bad": 1e-4})
    # eps_dev / (its rate x dt): the deviatoric rate of [1e-4, -5e-5, -5e-5] is 1.5e-4 sqrt(2/3)
    assert abs(told.of("run", "utc") - 0.05 / (1.5e-4 * (2 / 3) ** 0.5 * 0.05)) <= 1
    # the Rayleigh step grows with the smallest sphere
    assert told.of("run", "small") == pytest.approx(2 * told.of("run", "large"), abs=1)
    assert told.of("run", "servo") is None and ("run", "servo") not in told.refused
    assert "control.type" in told.refused[("run", "bad")] and told.of("run", "bad") is None
    fake = tmp_path / "dem"
    fake.write_text("#!/bin/sh\necho 'no such command' >&2\nexit 3\n")
    fake.chmod(0o755)
    assert je.engine_steps(str(fake), {"utc": run}, {}, 1e-4).missing == "did not answer (no such command)"
    assert je.engine_steps(str(tmp_path / "none"), {"utc": run}, {}, 1e-4).missing == "not built yet"
