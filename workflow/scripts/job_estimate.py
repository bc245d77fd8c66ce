"""How long an engine job will take: the steps it will run, which the engine
tells (`dem estimate`, from the job's config: the one place that predicts
them), times the particles, times the engine's speed on this machine.

Speed. ns per particle-step measured by the engine jobs already finished in
the results directory (run files: wall_seconds over steps x particles;
samples: the calibration's seconds over its steps), the median of the most
recent ones; without any, the config's `schedule.assumed_ns_per_particle_step`.
"""

from __future__ import annotations

import glob
import json
import os
import statistics
import subprocess


def is_engine(dem: str) -> bool:
    return os.path.isfile(dem) and os.access(dem, os.X_OK)


class Told:
    """What `dem estimate --batch` told of the engine JSONs given: each job's
    steps (None where the engine cannot tell its end before it runs), the
    configs it refused with its one-line reason, or, when it told nothing,
    why not (`missing`)."""

    def __init__(self, steps: dict | None = None, refused: dict | None = None, missing: str = ""):
        self.steps, self.refused, self.missing = steps or {}, refused or {}, missing

    def of(self, job: str, name: str) -> int | None:
        return self.steps.get((job, name))


def engine_steps(dem: str, runs: dict, prepares: dict, min_radius: float | dict) -> Told:
    """`dem estimate --batch` of the runs' and preparations' engine JSONs (by
    name); `min_radius`: the smallest sphere of the runs' samples, one for
    all or by run name (a call for each radius)."""
    radii = min_radius if isinstance(min_radius, dict) else {name: min_radius for name in runs}
    groups = {}
    for name, doc in runs.items():
        groups.setdefault(float(radii[name]), {})[name] = doc
    told = Told()
    for k, (radius, group) in enumerate(sorted(groups.items()) or [(1.0, {})]):
        part = one_batch(dem, group, prepares if k == 0 else {}, radius)
        if part.missing:
            return part
        told.steps.update(part.steps)
        told.refused.update(part.refused)
    return told


def one_batch(dem: str, runs: dict, prepares: dict, min_radius: float) -> Told:
    if not is_engine(dem):
        return Told(missing="not built yet")
    batch = json.dumps({"min_radius": min_radius, "runs": runs, "prepares": prepares})
    try:
        proc = subprocess.run([dem, "estimate", "--batch"], input=batch, capture_output=True, text=True,
                              timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        return Told(missing=f"did not answer ({exc})")
    try:
        answer = json.loads(proc.stdout) if proc.returncode == 0 else None
    except ValueError:
        answer = None
    if not isinstance(answer, dict):
        lines = (proc.stderr or "").strip().splitlines()
        return Told(missing=f"did not answer ({lines[-1] if lines else f'exit {proc.returncode}'})")
    told = Told()
    for job, key in (("run", "runs"), ("prepare", "prepares")):
        estimates = answer.get(key)
        for name, estimate in (estimates.items() if isinstance(estimates, dict) else ()):
            if isinstance(estimate, dict) and "error" in estimate:
                told.refused[(job, name)] = str(estimate["error"])
            elif isinstance(estimate, dict) and isinstance(estimate.get("steps"), int):
                told.steps[(job, name)] = estimate["steps"]
    return told


def job_steps(dem: str, job: str, config: str, sample: str | None = None) -> tuple[int | None, str]:
    """(steps, why none) of one engine job, from its config file (and a run's
    sample), asked of the engine that will run it."""
    command = [dem, "estimate", job, config] + (["--sample", sample] if sample else [])
    try:
        proc = subprocess.run(command, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        return None, f"the engine could not be asked: {exc}"
    if proc.returncode != 0:
        lines = (proc.stderr or proc.stdout).strip().splitlines()
        return None, lines[-1] if lines else f"dem estimate exited with {proc.returncode}"
    try:
        steps = json.loads(proc.stdout).get("steps")
    except (ValueError, AttributeError):
        return None, "dem estimate answered no JSON"
    if isinstance(steps, int):
        return steps, ""
    return None, "its end cannot be told before it runs"


def measured_speed(results: str, newest: int = 6) -> float | None:
    """Median ns per particle-step of the newest finished engine outputs, or None
    (also without h5py: the interpreter running Snakemake may lack it)."""
    try:
        import h5py
    except ImportError:
        return None

    files = glob.glob(os.path.join(results, "**", "*.h5"), recursive=True)
    files = sorted((f for f in files if ".tmp." not in f), key=os.path.getmtime, reverse=True)
    speeds = []
    for path in files:
        if len(speeds) >= newest:
            break
        try:
            with h5py.File(path, "r") as f:
                group = f["final"] if "final" in f else f
                particles = group["particles/radius"].shape[0]
                if "series" in f and "wall_seconds" in f.attrs:
                    steps = int(f["series/step"][-1])
                    seconds = float(f.attrs["wall_seconds"])
                elif "calibration" in f:
                    steps = int(f["calibration/steps"][()].sum())
                    seconds = float(f["calibration/seconds"][()].sum())
                else:
                    continue
        except (OSError, KeyError, ValueError):
            continue
        if steps > 1000 and seconds > 0:
            speeds.append(seconds * 1e9 / (steps * particles))
    return statistics.median(speeds) if speeds else None


def speed(results: str, assumed: float) -> tuple[float, str]:
    """(ns per particle-step, where it comes from)."""
    measured = measured_speed(results)
    if measured is not None:
        return measured, "measured by the engine jobs finished here"
    return assumed, "assumed: schedule.assumed_ns_per_particle_step, no engine job has finished here yet"


def seconds(steps: int, particles: int, ns: float) -> float:
    return steps * particles * ns * 1e-9


# ----------------------------------------------------------------- disk
#
# Bytes of an engine job's file, by the layout of docs/file_formats.md: a
# sample's state per particle (positions, velocities, forces, its share of the
# neighbour pairs and their contact history); a run's series rows, its
# snapshots (particles and contacts) and its final state. The coefficients
# are those of this engine's files (the paper's and the CI config's: a sample
# 890-940 bytes a sphere; a snapshot 80 bytes a sphere and 73 a contact, 1-2
# contacts a sphere, stored gzip-compressed in about 0.8 of that; a series
# row of 33 columns); where engine files have
# already been written in the results directory, their sizes against the
# model correct it (compression, other measurements or contact laws).

SAMPLE_BYTES_PER_PARTICLE = 910.0
SNAPSHOT_BYTES_PER_PARTICLE = 160.0
ROW_BYTES = 264.0
FILE_BYTES = 25e3  # attributes, config text, HDF5's own structures


def output_rows(run: dict, steps: int) -> int:
    """Series rows of a `dem run` JSON (its output schedule against its stop)."""
    out, stop = run.get("output") or {}, run.get("stop") or {}
    if "every_steps" in out or "every_strain" not in out or "eps_dev" not in stop:
        return int(steps / max(1, int(out.get("every_steps", 100)))) + 1
    end = float(stop["eps_dev"])
    fine = out.get("fine") or {}
    until = min(float(fine.get("until_eps_dev", 0.0)), end)
    rows = until / float(fine["every_strain"]) if until > 0 else 0.0
    return int(rows + (end - until) / float(out["every_strain"])) + 1


def snapshot_count(run: dict) -> int:
    at = (run.get("snapshots") or {}).get("at_eps_dev") or []
    end = (run.get("stop") or {}).get("eps_dev")
    return sum(1 for e in at if end is None or float(e) <= float(end))


def sample_bytes(particles: int) -> float:
    return FILE_BYTES + particles * SAMPLE_BYTES_PER_PARTICLE


def run_bytes(run: dict, particles: int, steps: int) -> float:
    return (sample_bytes(particles) + output_rows(run, steps) * ROW_BYTES
            + snapshot_count(run) * particles * SNAPSHOT_BYTES_PER_PARTICLE)


def _modelled(f) -> tuple[str, float] | None:
    """(kind, modelled bytes) of an open engine file, from what it holds."""
    group = f["final"] if "final" in f else f
    particles = group["particles/radius"].shape[0]
    if "series" in f:
        rows = f["series/step"].shape[0]
        snapshots = len(f["snapshots"]) if "snapshots" in f else 0
        return "run", (sample_bytes(particles) + rows * ROW_BYTES
                       + snapshots * particles * SNAPSHOT_BYTES_PER_PARTICLE)
    return "sample", sample_bytes(particles)


class Disk:
    """The disk an engine job's output takes: the model, times the median
    ratio of real to modelled size of the newest files of its kind in the
    results directory (1 without any)."""

    def __init__(self, results: str, newest: int = 6):
        self.ratio = {}
        try:
            import h5py
        except ImportError:
            h5py = None
        files = glob.glob(os.path.join(results, "**", "*.h5"), recursive=True) if h5py else []
        files = sorted((f for f in files if ".tmp." not in f), key=os.path.getmtime, reverse=True)
        ratios = {"run": [], "sample": []}
        for path in files:
            if all(len(r) >= newest for r in ratios.values()):
                break
            try:
                with h5py.File(path, "r") as f:
                    kind, modelled = _modelled(f)
            except (OSError, KeyError, ValueError, TypeError):
                continue
            if len(ratios[kind]) < newest:
                ratios[kind].append(os.path.getsize(path) / modelled)
        self.ratio = {kind: statistics.median(r) for kind, r in ratios.items() if r}
        self.source = ("sizes measured on the files written here" if self.ratio else
                       "estimated from the file layout, no engine file written here yet")

    def megabytes(self, kind: str, modelled: float) -> float:
        return modelled * self.ratio.get(kind, 1.0) / 1e6


def describe(name: str, steps: int, particles: int, ns: float, source: str) -> str:
    return (f"estimate: {name}: {steps:,} steps x {particles:,} spheres x {ns:.0f} ns = "
            f"{seconds(steps, particles, ns):,.0f} s of engine time ({source})")


def main(argv=None) -> int:
    """Print an engine job's estimate as it starts; never fails the job (an
    estimate is advice)."""
    import argparse

    ap = argparse.ArgumentParser(description="Print an engine job's time estimate (before the job runs).")
    ap.add_argument("--results", required=True, help="results directory whose finished jobs give the speed")
    ap.add_argument("--assumed", type=float, required=True, help="ns per particle-step without a measurement")
    ap.add_argument("--name", required=True)
    ap.add_argument("--particles", type=int, required=True)
    ap.add_argument("--dem", required=True, help="the engine that will run the job")
    ap.add_argument("job", choices=("run", "prepare"))
    ap.add_argument("config", help="the job's engine JSON")
    ap.add_argument("--sample", help="a run's sample")
    a = ap.parse_args(argv)
    try:
        steps, why = job_steps(a.dem, a.job, a.config, a.sample)
        if steps is None:
            print(f"estimate: {a.name}: not available ({why})", flush=True)
            return 0
        ns, source = speed(a.results, a.assumed)
        print(describe(a.name, steps, a.particles, ns, source), flush=True)
    except Exception as exc:  # (advice: it never stops the job it comes before)
        print(f"estimate: {a.name}: not available ({type(exc).__name__}: {exc})", flush=True)
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
