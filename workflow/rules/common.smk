# Names and paths shared by every rule. Every sample and run has one name
# (workflow/scripts/study_plan.py): the base experiment's and the studies'
# jobs share files wherever they are the same job.

import functools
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
# The interpreter must import what the analysis imports: checked now, not when
# the first analysis job fails after the engine jobs (workflow/scripts/preflight.py).
_PY_PROBE = preflight.probe_python(PY)
_PY_PROBLEM = preflight.python_problem(PY, _PY_PROBE)
if _PY_PROBLEM:
    raise WorkflowError(_PY_PROBLEM)
# The interpreter running Snakemake writes the engine JSONs and prints the
# jobs' estimates (standard library; h5py where it has it): these commands are
# params of the engine jobs and their configs, so they must not change with
# `python:` (that would redo every sample and run).
SCRIPT_PY = sys.executable
# Writes the engine JSONs (also importable: `ec` in the Snakefile). A relative path
# (a rule param: an absolute one would make every job out of date after a move).
ENGINE_CONFIG = os.path.relpath(Path(workflow.basedir) / "scripts" / "engine_config.py")
# The analysis package, run as a module: the installed one when it is this
# repository's (pip install -e analysis), else this repository's analysis/ put
# on the jobs' PYTHONPATH (through the environment the jobs inherit, so that
# the command, a rule param, is the same either way).
_ANALYSIS_PATH = preflight.analysis_path(_PY_PROBE, Path(workflow.basedir).parent / "analysis")
if _ANALYSIS_PATH and _ANALYSIS_PATH not in os.environ.get("PYTHONPATH", "").split(os.pathsep):
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (_ANALYSIS_PATH, os.environ.get("PYTHONPATH")) if p)
ANALYSIS = f"{PY} -m quicksand_analysis"

POROSITY = ec.porosity_map(config["porosities"])  # label -> float, config order
PATHS = list(config["strain_paths"])  # strain path names, config order
# Every sample and run of the base experiment and of the studies.
STUDIES = [name for name in sp.STUDIES if sp.conditions(config, name)]
_CHANGE_ERRORS = sp.key_change_errors(config, STUDIES)
if _CHANGE_ERRORS:
    raise WorkflowError("invalid workflow configuration: " + _CHANGE_ERRORS[0]
                        + (f" (and {len(_CHANGE_ERRORS) - 1} more)" if len(_CHANGE_ERRORS) > 1 else ""))
SAMPLE_SPECS = sp.all_samples(config, STUDIES)
RUN_SPECS = sp.all_runs(config, STUDIES)



@functools.lru_cache(maxsize=None)
def run_doc(name):
    """The engine JSON of run `name`, built once per workflow process (its
    config file, its step estimate and its disk estimate all read this one)."""
    return sp.run_json(config, RUN_SPECS[name])


@functools.lru_cache(maxsize=None)
def prepare_doc(name):
    """The prepare JSON of sample `name`, built once per workflow process."""
    return sp.prepare_json(config, SAMPLE_SPECS[name])


BASE_RUNS = sp.base_runs(config)
SAMPLES = [f"{R}/samples/{name}.h5" for name in dict.fromkeys(r.sample.name for r in BASE_RUNS)]
RUNS = [f"{R}/runs/{r.name}.h5" for r in BASE_RUNS]
S = f"{R}/studies"  # the studies' and the cyclic and drained tests' outputs
ONSETS = f"{R}/onsets.csv"
RF_INTERVALS = f"{R}/rf_intervals.csv"  # (the RF < 1 intervals, one row each)
FIGURES = f"{R}/figures"
ORDER_OK = f"{R}/onset_order.ok"
CLAIMS = config["report"]["claims"]
# The report goes with its results ("{results}" in the config's paths), so
# that two experiments never write the same report.
REPORT_MD = config["report"]["md"].replace("{results}", R)
REPORT_HTML = config["report"]["html"].replace("{results}", R)
N_PARTICLES = sum(config["particles"]["counts"])


def one_of(names):
    return "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True))


wildcard_constraints:
    sample=one_of(SAMPLE_SPECS),
    run=one_of(RUN_SPECS),
    study=one_of(STUDIES) if STUDIES else "(?!)",


ASSUMED_NS = float(config["schedule"]["assumed_ns_per_particle_step"])
# Prints the estimate of an engine job when it starts, with the speed the
# engine jobs finished by then have measured (workflow/scripts/job_estimate.py).
ESTIMATE = os.path.relpath(Path(workflow.basedir) / "scripts" / "job_estimate.py")


def estimate_command(name):
    """The start of the shell command that prints a job's estimate before the
    job's engine starts (the rule adds the engine, the job and its config):
    the engine that runs the job tells its steps then."""
    return (f"{SCRIPT_PY} {ESTIMATE} --results {R} --assumed {ASSUMED_NS:g} --name {name} "
            f"--particles {N_PARTICLES}")


# The engine jobs, and what `dem estimate` calls their configs.
ENGINE_RULES = {"prepare": "prepare", "shear": "run"}


@functools.lru_cache(maxsize=None)
def told_steps():
    """What the engine tells of every sample's and run's steps, in one call
    (je.Told). It asks build/bin/dem, which the jobs' installed copy is made
    from (else the installed copy). Not a param of any job: the steps are
    advice, and a rebuilt engine must not make finished jobs out of date."""
    dem = next((d for d in (BUILD_BIN, BIN) if je.is_engine(d)), BUILD_BIN)
    runs = {name: run_doc(name) for name in RUN_SPECS}
    radii = {name: ec.min_radius(prepare_doc(RUN_SPECS[name].sample.name)["particles"]) for name in RUN_SPECS}
    return je.engine_steps(dem, runs, {name: prepare_doc(name) for name in SAMPLE_SPECS}, radii)


def steps_of(rule, name):
    """The engine's estimate of the `rule` job (prepare, shear) `name`, or None."""
    return told_steps().of(ENGINE_RULES[rule], name)


# A scheduler's time limit for a job whose steps are not known yet (the
# engine not built when the workflow started): a day.
UNKNOWN_RUNTIME_MINUTES = 24 * 60


def runtime_minutes(steps):
    """The engine time of so many steps at the assumed speed, three times over
    and ten minutes more, as a scheduler's time limit (resources.runtime)."""
    if steps is None:
        return UNKNOWN_RUNTIME_MINUTES
    return int(10 + 3 * je.seconds(steps, N_PARTICLES, ASSUMED_NS) / 60)


def parallel_slots():
    """Jobs that run side by side: the cores given locally, the job limit on a
    cluster. (A dry run's -j N is its job limit, its cores stay 1 unless --cores.)"""
    try:
        cores = workflow.cores or 1
    except WorkflowError:  # (cluster mode has no core count)
        return workflow.nodes
    nodes = workflow.nodes
    return max(cores, nodes) if isinstance(nodes, int) else cores


def engine_plan(dag, cores):
    """What the engine jobs about to run will cost: their count by rule, their
    steps, the engine time at the speed known now, and the disk their files
    take."""
    jobs = [job for job in dag.needrun_jobs() if job.rule.name in ENGINE_RULES]
    if not jobs:
        return "plan: no engine jobs to run"
    by_rule = {}
    for job in jobs:
        by_rule[job.rule.name] = by_rule.get(job.rule.name, 0) + 1
    kinds = ", ".join(f"{n} {rule}" for rule, n in sorted(by_rule.items()))
    disk = je.Disk(R)
    told = told_steps()
    if told.missing:
        return (f"plan: {len(jobs)} engine jobs ({kinds}) of {N_PARTICLES:,} spheres; their steps come from "
                f"the engine (dem estimate), which is {told.missing}: the workflow's build job makes it, or "
                f"`bash tools/build.sh` now, and a dry run then plans the time")
    known = {id(job): dag_job_steps(job) for job in jobs}
    refused = [(job_name(job), told.refused[(ENGINE_RULES[job.rule.name], job_name(job))]) for job in jobs
               if (ENGINE_RULES[job.rule.name], job_name(job)) in told.refused]
    if refused:
        name, why = refused[0]
        return (f"plan: the engine refuses the config of {len(refused)} of the {len(jobs)} engine jobs "
                f"(first: {name}: {why}); they would fail")
    unknown = sum(1 for s in known.values() if s is None)
    steps = sum(s for s in known.values() if s is not None)
    ns, source = je.speed(R, ASSUMED_NS)
    engine_seconds = je.seconds(steps, N_PARTICLES, ns)
    mb = sum(disk.megabytes(*job_files(job, known[id(job)] or 0)) for job in jobs)
    critical = je.seconds(critical_path_steps(jobs, known), N_PARTICLES, ns)
    untold = (f" ({unknown} of them of steps the engine cannot tell before they run, not counted)"
              if unknown else "")
    return (f"plan: {len(jobs)} engine jobs ({kinds}){untold}, {steps:,} steps of {N_PARTICLES:,} spheres: "
            f"~{engine_seconds / 60:.1f} min of engine time at {ns:.0f} ns per particle-step ({source}), "
            f"~{engine_seconds / 60 / max(1, min(cores, len(jobs))):.1f} min with {cores} jobs at a time, "
            f"~{critical / 60:.1f} min with a core for every job (the longest sample-and-run chain); "
            f"disk ~{mb:,.0f} MB in {R}/ ({disk.source})")


def job_name(job):
    """The sample or run an engine job of the DAG makes."""
    return job.wildcards.sample if job.rule.name == "prepare" else job.wildcards.run


def dag_job_steps(job):
    """The engine's estimate of an engine job of the DAG, or None."""
    return steps_of(job.rule.name, job_name(job))


def critical_path_steps(jobs, known):
    """Steps of the longest chain of engine jobs (a sample's preparation, if it
    is to run, then its longest run): what bounds the wall time on a cluster
    with a core for every job. `known`: each job's steps by id (None: not known)."""
    prepares = {job.wildcards.sample: known[id(job)] or 0 for job in jobs if job.rule.name == "prepare"}
    chains = [(known[id(job)] or 0) + prepares.get(RUN_SPECS[job.wildcards.run].sample.name, 0)
              for job in jobs if job.rule.name != "prepare"]
    return max(chains + list(prepares.values()) + [0])


def job_files(job, steps):
    """(kind, modelled bytes) of an engine job's output file."""
    if job.rule.name == "prepare":
        return "sample", je.sample_bytes(N_PARTICLES)
    return "run", je.run_bytes(run_doc(job.wildcards.run), N_PARTICLES, steps)


def plan_in_job_stats():
    """Print the plan under the job table of a dry run too. Snakemake 7 runs
    `onstart` only when jobs really start, but prints DAG.stats() for a dry run
    and a real one alike: the plan is appended to the first table of a DAG.
    False where this Snakemake has no DAG.stats (onstart prints it then)."""
    try:
        from snakemake.dag import DAG
    except ImportError:
        return False
    original = getattr(DAG, "stats", None)
    if original is None:
        return False
    if getattr(original, "quicksand_plan", False):
        return True

    def stats(self, *args, **kwargs):
        lines = original(self, *args, **kwargs)
        if getattr(self, "quicksand_planned", False):
            return lines
        self.quicksand_planned = True
        try:
            return [*lines, engine_plan(self, parallel_slots())]
        except Exception as exc:  # (the plan is advice: it never stops the workflow)
            return [*lines, f"plan: not available ({type(exc).__name__}: {exc})"]

    stats.quicksand_plan = True
    DAG.stats = stats
    return True


PLAN_IN_JOB_STATS = plan_in_job_stats()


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
