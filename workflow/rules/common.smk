# Names and paths shared by every rule. Every sample and run has one name
# (workflow/scripts/study_plan.py): the base experiment's and the studies'
# jobs share files wherever they are the same job.

import glob
import os
import re

import job_estimate as je  # workflow/scripts/job_estimate.py
import study_plan as sp  # workflow/scripts/study_plan.py

R = config["results"].rstrip("/")
BUILD_BIN = "build/bin/dem"
# Jobs run a copy of the engine, so that rebuilding build/ while a long
# pipeline runs cannot change (or crash) a binary in use.
BIN = f"{R}/bin/dem"
PY = config["python"]
# Writes the engine JSONs (also importable: `ec` in the Snakefile). A relative path
# (a rule param: an absolute one would make every job out of date after a move).
ENGINE_CONFIG = os.path.relpath(Path(workflow.basedir) / "scripts" / "engine_config.py")
# The analysis package (analysis/quicksand_analysis), run as a module.
ANALYSIS = f"PYTHONPATH=analysis${{PYTHONPATH:+:$PYTHONPATH}} {PY} -m quicksand_analysis"

POROSITY = ec.porosity_map(config["porosities"])  # label -> float, config order
PATHS = list(config["strain_paths"])  # strain path names, config order
# Every sample and run of the base experiment and of the studies.
STUDIES = [name for name in sp.STUDIES if sp.conditions(config, name)]
SAMPLE_SPECS = sp.all_samples(config, STUDIES)
RUN_SPECS = sp.all_runs(config, STUDIES)

BASE_RUNS = sp.base_runs(config)
SAMPLES = [f"{R}/samples/{name}.h5" for name in dict.fromkeys(r.sample.name for r in BASE_RUNS)]
RUNS = [f"{R}/runs/{r.name}.h5" for r in BASE_RUNS]
S = f"{R}/studies"  # the studies' and the cyclic and drained tests' outputs
ONSETS = f"{R}/onsets.csv"
FIGURES = f"{R}/figures"
ORDER_OK = f"{R}/onset_order.ok"
CLAIMS = config["report"]["claims"]
REPORT_MD = config["report"]["md"]
REPORT_HTML = config["report"]["html"]
N_PARTICLES = sum(config["particles"]["counts"])


def one_of(names):
    return "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True))


wildcard_constraints:
    sample=one_of(SAMPLE_SPECS),
    run=one_of(RUN_SPECS),
    study=one_of(STUDIES) if STUDIES else "(?!)",


MIN_RADIUS = 0.5 * min(float(d) for d in config["particles"]["diameters"])
ASSUMED_NS = float(config["schedule"]["assumed_ns_per_particle_step"])
# Prints the estimate of an engine job when it starts, with the speed the
# engine jobs finished by then have measured (workflow/scripts/job_estimate.py).
ESTIMATE = os.path.relpath(Path(workflow.basedir) / "scripts" / "job_estimate.py")


def estimate_command(name, steps):
    """The shell command that prints a job's estimate before the job's engine starts."""
    return (f"{PY} {ESTIMATE} --results {R} --assumed {ASSUMED_NS:g} --name {name} "
            f"--particles {N_PARTICLES} --steps {steps}")


def runtime_minutes(steps):
    """The engine time of so many steps at the assumed speed, three times over
    and ten minutes more, as a scheduler's time limit (resources.runtime)."""
    return int(10 + 3 * je.seconds(steps, N_PARTICLES, ASSUMED_NS) / 60)


def parallel_slots():
    """Jobs that run side by side: the cores given locally, the job limit on a cluster."""
    try:
        return workflow.cores or 1
    except WorkflowError:  # (cluster mode has no core count)
        return workflow.nodes


def engine_plan(dag, cores):
    """What the engine jobs about to run will cost: their count by rule, their
    steps, and the engine time at the speed known now."""
    jobs = [job for job in dag.needrun_jobs() if "steps" in job.params.keys()]
    if not jobs:
        return "plan: no engine jobs to run"
    by_rule = {}
    for job in jobs:
        by_rule[job.rule.name] = by_rule.get(job.rule.name, 0) + 1
    steps = sum(int(job.params.steps) for job in jobs)
    ns, source = je.speed(R, ASSUMED_NS)
    engine_seconds = je.seconds(steps, N_PARTICLES, ns)
    kinds = ", ".join(f"{n} {rule}" for rule, n in sorted(by_rule.items()))
    return (f"plan: {len(jobs)} engine jobs ({kinds}), {steps:,} steps of {N_PARTICLES:,} spheres: "
            f"~{engine_seconds / 60:.1f} min of engine time at {ns:.0f} ns per particle-step ({source}), "
            f"~{engine_seconds / 60 / max(1, min(cores, len(jobs))):.1f} min with {cores} jobs at a time")


def engine_sources():
    """What the engine binary is built from (source and CMake files only, so that
    editing docs does not rebuild and rerun everything)."""
    pats = ["engine/**/*.cpp", "engine/**/*.cc", "engine/**/*.cxx", "engine/**/*.c",
            "engine/**/*.hpp", "engine/**/*.h", "engine/**/*.ipp", "engine/**/*.inl",
            "engine/**/*.in", "engine/**/CMakeLists.txt", "engine/**/*.cmake",
            "cmake/**/*.cmake", "CMakeLists.txt"]
    return sorted({f for pat in pats for f in glob.glob(pat, recursive=True)})


def engine_binary():
    """Input for jobs that run the engine. With build.rerun_on_engine_change false, a
    rebuilt binary does not make existing samples and runs out of date."""
    return BIN if config["build"]["rerun_on_engine_change"] else ancient(BIN)


def analysis_sources():
    return sorted(glob.glob("analysis/quicksand_analysis/**/*.py", recursive=True))
