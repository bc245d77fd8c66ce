"""Tests of the Snakemake workflow (workflow/, config/).

Dry runs count jobs per rule from Snakemake's "Job stats" table; an end-to-end run
uses a stand-in engine binary and a stand-in analysis package, so the rules' command
lines are checked without the real engine. Every Snakemake call runs in a temporary
copy of workflow/ and config/ (nothing is written into the repository's results/),
except one dry run from the repository root with --nolock.

    cd /work/main && /usr/bin/python3 -m pytest tests/python/test_workflow.py -q
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = [sys.executable, "-m", "snakemake"]
if shutil.which("/usr/bin/snakemake"):
    SNAKEMAKE = ["/usr/bin/snakemake"]

sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import engine_config as ec  # noqa: E402  (workflow/scripts/engine_config.py)
import study_plan as sp  # noqa: E402  (workflow/scripts/study_plan.py)

DEFAULT_POROSITIES = [0.425, 0.419, 0.414, 0.411, 0.408, 0.405]
ENGINE_KEYS = {"material", "contact", "timestep"}


# ----------------------------------------------------------------------- helpers


def _copy_workflow(dest: Path) -> Path:
    dest.mkdir(parents=True, exist_ok=True)
    # (The analysis package too: the workflow reads the studies' registry from it.)
    for name in ("workflow", "analysis"):
        shutil.copytree(ROOT / name, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copytree(ROOT / "config", dest / "config")
    (dest / "paper").mkdir()
    (dest / "paper" / "claims.yaml").write_text("claims: []\n")  # stand-in for the analysis author's file
    return dest


@pytest.fixture(scope="module")
def wf(tmp_path_factory) -> Path:
    """A pristine copy of the workflow, for dry runs."""
    return _copy_workflow(tmp_path_factory.mktemp("wf"))


def snakemake(workdir: Path, *args: str, check: bool = True, timeout: float = 120) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if not k.startswith("SNAKEMAKE")}
    proc = subprocess.run(
        [*SNAKEMAKE, "--nolock", *args], cwd=workdir, env=env,
        capture_output=True, text=True, timeout=timeout,
    )
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def job_counts(output: str) -> dict[str, int]:
    """rule -> job count, from the 'Job stats:' table of a (dry) run."""
    lines = output.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "Job stats:")
    except StopIteration:
        raise AssertionError(f"no 'Job stats:' table in snakemake output:\n{output}")
    counts = {}
    for line in lines[start + 1:]:
        m = re.match(r"^(\w+)\s+(\d+)\s+\d+\s+\d+\s*$", line)
        if m:
            counts[m.group(1)] = int(m.group(2))
        if line.startswith("total"):
            break
    assert "total" in counts, output
    return counts


def dry_counts(workdir: Path, *args: str) -> dict[str, int]:
    proc = snakemake(workdir, "-n", "--quiet", *args)
    return job_counts(proc.stdout + proc.stderr)


def default_config() -> dict:
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    ec.normalize_config(config)
    ec.check_config(config)
    return ec.apply_defaults(config)


# ------------------------------------------------------------------- dry runs


def test_default_dry_run_has_6_samples_and_12_runs(wf):
    counts = dry_counts(wf)
    assert counts["prepare"] == 6
    assert counts["shear"] == 12
    assert counts["prepare_config"] == 6
    assert counts["run_config"] == 12
    for rule in ("build", "onsets", "figures", "check_order", "report", "all"):
        assert counts[rule] == 1, rule


def test_dry_run_lists_the_expected_files(wf):
    proc = snakemake(wf, "-n")
    out = proc.stdout
    for p in ("0.425", "0.419", "0.414", "0.411", "0.408", "0.405"):
        assert f"results/samples/n{p}.h5" in out
        for path in ("UTC", "UPS"):
            assert f"results/runs/{path}_n{p}.h5" in out
            assert f"results/configs/{path}_n{p}.json" in out
        assert f"results/configs/prepare_n{p}.json" in out
    for target in ("results/bin/dem", "results/onsets.csv", "results/figures", "results/onset_order.ok",
                   "results/report.md", "results/report.html"):
        assert target in out, target
    # the shear command line, as docs/config.md documents it
    assert "results/logs/shear/UTC_n0.425.log" in out


def test_seventh_porosity_on_the_command_line(wf):
    counts = dry_counts(wf, "--config", "porosities=[0.425,0.419,0.414,0.411,0.408,0.405,0.400]")
    assert counts["prepare"] == 7
    assert counts["shear"] == 14


def test_extra_strain_path_via_configfile(wf, tmp_path):
    extra = tmp_path / "extra.yaml"
    extra.write_text("strain_paths:\n  UTE: [-1.0e-4, 5.0e-5, 5.0e-5]\n")
    counts = dry_counts(wf, "--configfile", str(extra))
    assert counts["prepare"] == 6
    assert counts["shear"] == 18
    out = snakemake(wf, "-n", "--configfile", str(extra)).stdout
    assert "results/runs/UTE_n0.405.h5" in out


def test_porosity_labels_keep_needed_decimals(wf):
    out = snakemake(wf, "-n", "--config", "porosities=[0.4255,0.4]").stdout
    assert "results/samples/n0.4255.h5" in out
    assert "results/samples/n0.400.h5" in out
    assert job_counts(out)["prepare"] == 2


def test_ci_config_is_small_and_complete(wf):
    ci = yaml.safe_load((ROOT / "config/ci.yaml").read_text())
    full = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    assert set(full) <= set(ci), f"ci.yaml lacks {set(full) - set(ci)}"
    assert 300 <= sum(ci["particles"]["counts"]) <= 700
    assert len(ci["particles"]["counts"]) == len(ci["particles"]["diameters"])
    proc = snakemake(wf, "-n", "--configfile", "config/ci.yaml")
    counts = job_counts(proc.stdout)
    assert counts["prepare"] == 3 and counts["shear"] == 6
    assert "results/ci/runs/UPS_n0.414.h5" in proc.stdout
    assert "paper/report.md" not in proc.stdout  # CI keeps everything under results/ci


def test_profiles_are_valid(wf):
    default = yaml.safe_load((ROOT / "workflow/profiles/default/config.yaml").read_text())
    assert default["cores"] == 2 and default["printshellcmds"] is True
    assert default["keep-going"] is False and default["rerun-incomplete"] is True
    slurm = yaml.safe_load((ROOT / "workflow/profiles/slurm/config.yaml").read_text())
    for token in ("sbatch", "{threads}", "{resources.mem_mb}", "{resources.runtime}"):
        assert token in slurm["cluster"]
    assert os.access(ROOT / "workflow/profiles/slurm" / slurm["cluster-status"], os.X_OK)
    for profile in ("default", "slurm"):
        counts = dry_counts(wf, "--profile", f"workflow/profiles/{profile}")
        assert counts["shear"] == 12


def test_repo_root_dry_run(tmp_path):
    """`snakemake -n` from the repository root finds workflow/Snakefile by itself."""
    claims = tmp_path / "claims.yaml"
    claims.write_text("claims: []\n")
    counts = dry_counts(ROOT, "--config", f"report={{claims: {claims}}}")
    assert counts["prepare"] == 6 and counts["shear"] == 12


def test_every_rule_declares_log_threads_resources_message():
    for smk in (ROOT / "workflow/rules").glob("*.smk"):
        text = smk.read_text()
        for block in re.split(r"^rule ", text, flags=re.M)[1:]:
            name = block.split(":", 1)[0]
            for directive in ("log:", "threads:", "resources:", "message:"):
                assert f"\n    {directive}" in block, f"rule {name} in {smk.name} lacks {directive}"


# ------------------------------------------------------------- invalid configs


@pytest.mark.parametrize(
    "override, expect",
    [
        (["porosities=[-0.1,0.425]"], ["porosities[0]", "-0.1", "minimum of 0.2", "0.2-0.9"]),
        (["porosities=[0.425,1.0]"], ["porosities[1]", "maximum of 0.9"]),
        (["porosities=[1.2]"], ["porosities[0]", "maximum of 0.9"]),
        (["porosities=[0.425,0.425]"], ["porosities", "more than once"]),
        (["porosities=[]"], ["porosities"]),
        (["strain_paths={UTC: [1.0e-4, -1.0e-4]}"], ["strain_paths.UTC", "too short", "exactly three"]),
        (["strain_paths={UTC: [1.0e-4, 0, 0, 0]}"], ["strain_paths.UTC", "too long", "exactly three"]),
        (["strain_paths={UTC: [a, b, c]}"], ["strain_paths.UTC[0]", "not of type 'number'"]),
        (["eps_dev_end=-0.3"], ["eps_dev_end"]),
        (["threads=0"], ["threads"]),
        (["mean_stress=0"], ["mean_stress"]),
        (["porosity=[0.4]"], ["porosity", "unknown key"]),
        (["engine={contact: {tangential: hooke}}"], ["engine.contact.tangential", "hooke"]),
        (["engine={threads: 4}"], ["engine.threads", "set by the workflow"]),
        (["shear={stop: {eps_dev: 0.1}}"], ["shear.stop", "set by the workflow", "eps_dev_end"]),
        (["engine={prepare: {max_trials: 3}}"], ["engine.prepare", "set by the workflow"]),
        (["particles={diameters: [1.0e-3], counts: [1, 2]}"], ["particles", "1 diameters but 2 counts"]),
    ],
)
def test_invalid_config_fails_with_clear_message(override, expect):
    """The checks the Snakefile runs, in process (fast): every case."""
    import yaml as _yaml

    config = default_config()
    for entry in override:  # what Snakemake's --config does: YAML BaseLoader, merged
        key, value = entry.split("=", 1)
        config = ec.deep_merge(config, {key: _yaml.load(value, Loader=_yaml.BaseLoader)})
    with pytest.raises(ec.ConfigError) as info:
        ec.check_config(ec.normalize_config(config))
    out = str(info.value)
    assert "invalid workflow configuration" in out
    for text in expect:
        assert text in out, f"{text!r} not in:\n{out}"


@pytest.mark.parametrize(
    "override, expect",
    [
        (["porosities=[-0.1,0.425]"], ["porosities[0]", "-0.1", "minimum of 0.2"]),
        (["porosities=[0.425,1.0]"], ["porosities[1]", "maximum of 0.9"]),
        (["strain_paths={UTC: [1.0e-4, -1.0e-4]}"], ["strain_paths.UTC", "too short", "exactly three"]),
        (["engine={threads: 4}"], ["engine.threads", "set by the workflow"]),
    ],
)
def test_invalid_config_stops_snakemake(wf, override, expect):
    """The same checks, through Snakemake: a non-zero exit and the message."""
    proc = snakemake(wf, "-n", "--quiet", "--config", *override, check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0, out
    assert "invalid workflow configuration" in out, out
    for text in expect:
        assert text in out, f"{text!r} not in:\n{out}"


def test_invalid_configfile_fails(wf, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("strain_paths:\n  'bad name': [1.0e-4, 0.0, -1.0e-4]\n")
    proc = snakemake(wf, "-n", "--configfile", str(bad), check=False)
    assert proc.returncode != 0
    assert "strain path name starts with a letter" in proc.stdout + proc.stderr


# ------------------------------------------------------------ engine_config.py


def test_run_json_has_exactly_the_documented_keys():
    config = default_config()
    doc = ec.run_json(config, "UTC", 0.425)
    # the documented run keys, plus the snapshots and measurements the default config's shear block asks for
    assert set(doc) == ENGINE_KEYS | {"control", "stop", "output", "threads", "meta", "snapshots", "measure"}
    assert doc["measure"] == ["fabric"]
    assert doc["snapshots"]["at_eps_dev"][0] == 0.0 and doc["snapshots"]["at_eps_dev"][-1] == 0.30
    assert doc["control"] == {"type": "strain_rate", "rates": [1.0e-4, -5.0e-5, -5.0e-5]}
    assert doc["stop"] == {"eps_dev": 0.30}
    assert doc["output"] == {"every_strain": 1.0e-3, "fine": {"until_eps_dev": 0.01, "every_strain": 1.0e-5}}
    assert doc["threads"] == 1
    assert doc["meta"] == {"path": "UTC", "porosity": 0.425, "sample": "n0.425"}
    assert doc["material"] == {
        "youngs_modulus": 7.0e10, "poisson_ratio": 0.3, "density": 2650,
        "density_scaling": 5.0e12, "friction": 0.5, "damping_ratio": 0.05,
    }
    assert all(isinstance(v, float) for v in doc["material"].values() if v != 2650)
    assert doc["contact"] == {"tangential": "mindlin_deresiewicz"}
    assert doc["timestep"] == {"rayleigh_fraction": 0.2}
    ups = ec.run_json(config, "UPS", 0.405)
    assert ups["control"]["rates"] == [1.0e-4, 0.0, -1.0e-4]
    assert ups["meta"] == {"path": "UPS", "porosity": 0.405, "sample": "n0.405"}
    json.dumps(doc, allow_nan=False)  # plain JSON


def test_prepare_json_has_the_documented_prepare_keys():
    config = default_config()
    doc = ec.prepare_json(config, 0.414)
    # the documented prepare keys, plus the default config's prepare block (+/-0.001)
    assert set(doc) == ENGINE_KEYS | {"particles", "target_porosity", "mean_stress", "seed", "threads", "prepare"}
    assert doc["prepare"] == {"porosity_tolerance": 0.001}
    assert doc["particles"]["counts"] == [2, 20, 220, 870, 1376, 870, 220, 20, 2]
    assert sum(doc["particles"]["counts"]) == 3600
    assert doc["particles"]["diameters"] == pytest.approx([d * 1e-3 for d in (0.25, 0.26, 0.27, 0.28, 0.29, 0.30, 0.31, 0.32, 0.33)])
    assert doc["target_porosity"] == 0.414
    assert doc["mean_stress"] == 1.0e5
    assert doc["threads"] == 1
    assert isinstance(doc["seed"], int) and 0 < doc["seed"] < 2**31


def test_prepare_block_becomes_the_prepare_object():
    config = default_config()
    config["prepare"] = {}
    assert "prepare" not in ec.prepare_json(config, 0.414)
    config["prepare"] = {"friction_min": 0.0, "servo": {"gain": 0.5}}
    doc = ec.prepare_json(config, 0.414)
    assert doc["prepare"] == {"friction_min": 0.0, "servo": {"gain": 0.5}}
    assert "prepare" not in ec.run_json(config, "UTC", 0.414)


def test_shear_block_is_merged_into_run_jsons():
    config = default_config()
    config["shear"] = {"checkpoint": {"every_seconds": 600}, "timestep": {"rayleigh_fraction": 0.1}}
    doc = ec.run_json(config, "UTC", 0.414)
    assert doc["checkpoint"] == {"every_seconds": 600}
    assert doc["timestep"] == {"rayleigh_fraction": 0.1}
    assert doc["material"]["youngs_modulus"] == 7.0e10
    assert "checkpoint" not in ec.prepare_json(config, 0.414)


def test_seeds_are_deterministic_distinct_and_order_independent():
    config = default_config()
    seeds = {p: ec.prepare_json(config, p)["seed"] for p in DEFAULT_POROSITIES}
    assert len(set(seeds.values())) == len(seeds)
    assert seeds == {p: ec.prepare_json(config, p)["seed"] for p in reversed(DEFAULT_POROSITIES)}
    assert seeds[0.425] == ec.sample_seed(1, "0.425")
    config["seed"] = 2
    assert ec.prepare_json(config, 0.425)["seed"] != seeds[0.425]


def test_porosity_label():
    assert ec.porosity_label(0.425) == "0.425"
    assert ec.porosity_label(0.4) == "0.400"
    assert ec.porosity_label(0.4255) == "0.4255"
    assert list(ec.porosity_map([0.425, 0.4255])) == ["0.425", "0.4255"]
    with pytest.raises(ec.ConfigError, match="more than once"):
        ec.porosity_map([0.425, 0.4250])


def test_normalize_config_parses_command_line_strings():
    config = {
        "porosities": "[0.4,0.43]",                       # as the brief warns
        "strain_paths": {"UTC": ["1e-4", "-5e-5", "-5.0e-5"]},  # YAML BaseLoader / 1.1 floats
        "eps_dev_end": "3e-1",
        "build": {"rerun_on_engine_change": "false"},
        "results": "123",
    }
    ec.normalize_config(config)
    assert config["porosities"] == [0.4, 0.43]
    assert config["strain_paths"]["UTC"] == [1e-4, -5e-5, -5e-5]
    assert config["eps_dev_end"] == 0.3
    assert config["build"]["rerun_on_engine_change"] is False
    assert config["results"] == "123"


def test_engine_config_cli_writes_all_jsons(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(ROOT / "workflow/scripts/engine_config.py"), "--configfile", str(ROOT / "config/config.yaml"),
         "--outdir", str(tmp_path)], capture_output=True, text=True, check=True,
    )
    names = sorted(p.name for p in tmp_path.iterdir())
    assert len(names) == 6 + 12, names
    assert json.loads((tmp_path / "UPS_n0.411.json").read_text()) == ec.run_json(default_config(), "UPS", 0.411)
    bad = tmp_path / "bad.yaml"
    bad.write_text("porosities: [1.5]\n")
    proc = subprocess.run(
        [sys.executable, str(ROOT / "workflow/scripts/engine_config.py"), "--configfile", str(ROOT / "config/config.yaml"),
         "--configfile", str(bad), "--outdir", str(tmp_path / "x")], capture_output=True, text=True,
    )
    assert proc.returncode == 2 and "porosities[0]" in proc.stderr


# ------------------------------------------------------- end to end (stand-ins)

FAKE_DEM = r"""#!/bin/sh
# stand-in engine: records its command line, checks the config, writes the output
echo "$*" >> dem_calls.txt
case "$1" in prepare) out=$4 ;; run) out=$6; test -f "$4" || exit 3 ;; *) exit 2 ;; esac
test -f "$2" || { echo "no config $2" >&2; exit 1; }
echo "progress" >&2
echo "$1" > "$out"
"""

FAKE_ANALYSIS = r"""
import os, sys
args = sys.argv[1:]
with open("analysis_calls.txt", "a") as f:
    f.write(" ".join(args) + "\n")
opt = lambda name: args[args.index(name) + 1]
cmd = args[0]
if cmd == "onsets":
    open(opt("-o"), "w").write("run,eps_dev_onset\n")
    open(opt("--intervals"), "w").write("run,porosity,path,start,end\n")
elif cmd == "figures":
    os.makedirs(opt("--outdir"), exist_ok=True)
    open(os.path.join(opt("--outdir"), "fig1.png"), "w").write("png")
elif cmd == "check-order":
    print("onset order as in the paper")
    sys.exit(int(os.environ.get("FAKE_ORDER_FAIL", "0")))
elif cmd == "report":
    open(opt("--md"), "w").write("# report\n")
    open(opt("--html"), "w").write("<h1>report</h1>\n")
"""


def test_end_to_end_with_stand_in_engine(tmp_path):
    wd = _copy_workflow(tmp_path / "e2e")
    dem = wd / "build/bin/dem"
    dem.parent.mkdir(parents=True)
    dem.write_text(FAKE_DEM)
    dem.chmod(0o755)
    # The analysis CLI stood in for (the package's studies registry, which the
    # workflow reads, stays).
    (wd / "analysis/quicksand_analysis/__main__.py").write_text(FAKE_ANALYSIS)

    # the CI config, cut to two samples to keep the test fast
    ci_args = ("--configfile", "config/ci.yaml", "--config", "porosities=[0.410,0.390]")
    snakemake(wd, "-j2", *ci_args)
    R = wd / "results/ci"
    calls = (wd / "dem_calls.txt").read_text().splitlines()
    prepares = sorted(c for c in calls if c.startswith("prepare"))
    runs = sorted(c for c in calls if c.startswith("run"))
    assert prepares == sorted(
        f"prepare results/ci/configs/prepare_n{p}.json -o results/ci/samples/n{p}.h5 --quiet"
        for p in ("0.410", "0.390"))
    assert len(runs) == 4
    assert "run results/ci/configs/UTC_n0.390.json --sample results/ci/samples/n0.390.h5 " \
           "-o results/ci/runs/UTC_n0.390.h5 --threads 1 --resume-if-matching" in runs
    for f in ("onsets.csv", "rf_intervals.csv", "figures/fig1.png", "onset_order.ok", "report.md", "report.html",
              "logs/shear/UPS_n0.390.log", "logs/prepare/n0.410.log", "logs/analysis/report.log"):
        assert (R / f).exists(), f
    assert "onset order as in the paper" in (R / "onset_order.ok").read_text()
    analysis = (wd / "analysis_calls.txt").read_text()
    run_list = " ".join(f"results/ci/runs/{path}_n{p}.h5" for path in ("UTC", "UPS") for p in ("0.410", "0.390"))
    assert f"onsets {run_list} -o results/ci/onsets.csv --intervals results/ci/rf_intervals.csv" in analysis
    assert f"figures {run_list} --outdir results/ci/figures" in analysis
    assert "check-order results/ci/onsets.csv" in analysis
    assert (f"report {run_list} --onsets results/ci/onsets.csv --claims paper/claims.yaml "
            "--figures results/ci/figures --md results/ci/report.md --html results/ci/report.html") in analysis

    ci = yaml.safe_load((wd / "config/ci.yaml").read_text())
    cfg = ec.apply_defaults(ec.normalize_config(ec.deep_merge(default_config(), ci)))
    cfg["porosities"] = [0.410, 0.390]
    assert json.loads((R / "configs/UPS_n0.390.json").read_text()) == sp.run_json(
        cfg, sp.RunSpec("UPS", sp.SampleSpec(0.390)))
    assert json.loads((R / "configs/prepare_n0.410.json").read_text()) == ec.prepare_json(cfg, 0.410)

    # up to date: nothing to do
    out = snakemake(wd, "-n", *ci_args)
    assert "Nothing to be done" in out.stdout + out.stderr

    # a changed stop strain re-runs the shear stage only, not the samples
    counts = dry_counts(wd, *ci_args, "eps_dev_end=0.06")
    assert counts["shear"] == 4 and counts["run_config"] == 4 and "prepare" not in counts

    # an engine source newer than the binary: rebuild, and (by default) redo everything
    src = wd / "engine/src/contact.cpp"
    src.parent.mkdir(parents=True)
    src.write_text("// changed\n")
    future = time.time() + 10
    os.utime(src, (future, future))
    counts = dry_counts(wd, *ci_args)
    assert counts["build"] == 1 and counts["prepare"] == 2 and counts["shear"] == 4
    counts = dry_counts(wd, *ci_args, "build={rerun_on_engine_change: false}")
    assert counts == {"build": 1, "install_engine": 1, "total": 2}
    # a docs file in engine/ is no build input
    src.unlink()
    (wd / "engine/README.md").write_text("docs\n")
    assert "Nothing to be done" in snakemake(wd, "-n", *ci_args).stdout
    # a moved checkout (mtimes kept) is still up to date: no absolute paths in params
    moved = tmp_path / "moved"
    shutil.copytree(wd, moved)
    assert "Nothing to be done" in snakemake(moved, "-n", *ci_args).stdout


def test_failed_order_check_leaves_no_marker(tmp_path):
    wd = _copy_workflow(tmp_path / "e2e")
    dem = wd / "build/bin/dem"
    dem.parent.mkdir(parents=True)
    dem.write_text(FAKE_DEM)
    dem.chmod(0o755)
    # The analysis CLI stood in for (the package's studies registry, which the
    # workflow reads, stays).
    (wd / "analysis/quicksand_analysis/__main__.py").write_text(FAKE_ANALYSIS)
    cfg = "--config", "porosities=[0.425]", "strain_paths={UTC: [1.0e-4, -5.0e-5, -5.0e-5]}"
    env_fail = dict(os.environ, FAKE_ORDER_FAIL="1")
    proc = subprocess.run([*SNAKEMAKE, "-j1", "results/onset_order.ok", *cfg], cwd=wd, env=env_fail,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0
    assert not (wd / "results/onset_order.ok").exists()
    assert (wd / "results/onsets.csv").exists()
    assert (wd / "results/report.md").exists()  # the report is written before the check
