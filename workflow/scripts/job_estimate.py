"""How long an engine job will take: the steps it will run, from its engine
JSON, times the particles, times the engine's speed on this machine.

Steps. A strain-rate run to eps_dev stops after eps_dev / (rate of eps_dev x
dt) steps (constant principal rates make eps_dev grow linearly in time).
A preparation's rate-limited stages are
computed the same way (the fast gas compression to gas_porosity, the slow
servo compaction from there to the target porosity) and its creep under the
load is taken as half the compaction again (what the default protocol
measured at 3 600 spheres); the converged protocol needs about two trials.

Speed. ns per particle-step measured by the engine jobs already finished in
the results directory (run files: wall_seconds over steps x particles;
samples: the calibration's seconds over its steps), the median of the most
recent ones; without any, the config's `schedule.assumed_ns_per_particle_step`.
"""

from __future__ import annotations

import glob
import math
import os
import statistics

E_DEFAULT, NU_DEFAULT, RHO_DEFAULT, SCALE_DEFAULT = 7.0e10, 0.3, 2650.0, 5.0e12


# The contact-stiffness time step (timestep.method "stiffness") against the
# Rayleigh time: a CI-size UTC run at the default safety 0.5 stepped at
# 0.37-0.50 T_R (the engine caps it at 0.5 T_R), taking 2 707 steps where
# 0.2 T_R took 6 595.
STIFFNESS_DT_PER_SAFETY = 0.85
STIFFNESS_DT_MAX = 0.5


def rayleigh_dt(engine: dict, min_radius: float) -> float:
    """The engine's time step (docs/physics.md): a fraction of the Rayleigh time
    of the smallest sphere, a fixed dt, or (the contact-stiffness method) the
    fraction of the Rayleigh time its safety factor gives on average."""
    timestep = engine.get("timestep") or {}
    if "dt" in timestep:
        return float(timestep["dt"])
    material = engine.get("material") or {}
    e = float(material.get("youngs_modulus", E_DEFAULT))
    nu = float(material.get("poisson_ratio", NU_DEFAULT))
    rho = float(material.get("density", RHO_DEFAULT)) * float(material.get("density_scaling", SCALE_DEFAULT))
    g = e / (2 * (1 + nu))
    t_r = math.pi * min_radius * math.sqrt(rho / g) / (0.1631 * nu + 0.8766)
    if timestep.get("method") == "stiffness":
        safety = float((timestep.get("stiffness") or {}).get("safety", 0.5))
        return min(STIFFNESS_DT_MAX, STIFFNESS_DT_PER_SAFETY * safety) * t_r
    return float(timestep.get("rayleigh_fraction", 0.2)) * t_r


def deviatoric_rate(rates) -> float:
    """d eps_dev / dt of constant principal strain rates (the paper's eps_dev)."""
    e1, e2, e3 = (float(r) for r in rates)
    return math.sqrt(((e1 - e2) ** 2 + (e1 - e3) ** 2 + (e2 - e3) ** 2) / 3.0)


def run_steps(run: dict, min_radius: float) -> int:
    """Steps of a `dem run` JSON (an estimate where the loading decides when to stop)."""
    dt = rayleigh_dt(run, min_radius)
    control, stop = run.get("control") or {}, run.get("stop") or {}
    if "steps" in stop:
        return int(stop["steps"])
    if "time" in stop:
        return int(math.ceil(float(stop["time"]) / dt))
    kind = control.get("type", "strain_rate")
    if kind in ("strain_rate", "mixed") and "eps_dev" in stop:
        # (A mixed control's servoed axes count as still: a lower bound on the rate.)
        rates = [0.0 if r is None else r for r in control.get("rates", (1e-4, -5e-5, -5e-5))]
        rate = deviatoric_rate(rates)
        return int(math.ceil(float(stop["eps_dev"]) / (rate * dt))) if rate > 0 else 0
    if kind == "drained" and "eps_dev" in stop and "axial_strain" not in control:
        # eps_dev grows about as fast as the axial strain in a drained test.
        return int(math.ceil(float(stop["eps_dev"]) / (abs(float(control.get("axial_rate", 1e-4))) * dt)))
    if kind == "drained" and "axial_strain" in control:
        return int(math.ceil(float(control["axial_strain"]) / (abs(float(control.get("axial_rate", 1e-4))) * dt)))
    if kind == "cyclic_undrained":
        return cyclic_steps(control, dt)
    return 0  # (a loading whose end the estimate cannot tell)


# A cyclic test's half cycles before liquefaction span about this axial
# strain at 100 kPa (the densest default sample's at CSR 0.2: 3e-4), and a
# run needs about this many cycles when it liquefies early.
CYCLIC_HALF_CYCLE_STRAIN = 3e-4
CYCLIC_TYPICAL_CYCLES = 10


def cyclic_steps(control: dict, dt: float) -> int:
    """A rough estimate of a cyclic test's steps: its cycles at small strain
    (up to max_cycles), then the large-strain cycles that reach the double
    amplitude."""
    rate = float(control.get("rate", 1e-5))
    cycles = min(int(control.get("max_cycles", 50)), CYCLIC_TYPICAL_CYCLES)
    double_amplitude = float((control.get("liquefaction") or {}).get("double_amplitude", 0.05))
    strain = cycles * 2 * CYCLIC_HALF_CYCLE_STRAIN + 2 * double_amplitude
    return int(math.ceil(strain / (rate * dt)))


def prepare_steps(prep: dict, min_radius: float) -> int:
    """Steps of a `dem prepare` JSON (all trials)."""
    dt = rayleigh_dt(prep, min_radius)
    p = prep.get("prepare") or {}
    n0 = float(p.get("initial_porosity", 0.65))
    n_gas = float(p.get("gas_porosity", 0.55))
    target = float(prep.get("target_porosity", 0.42))
    gas_rate = float(p.get("gas_rate", 5e-4))
    max_rate = float((p.get("servo") or {}).get("max_rate", 2e-5))
    # Isotropic compression at rate r per axis shrinks the volume by exp(-3 r t).
    gas = math.log((1 - n_gas) / (1 - n0)) / (3 * gas_rate * dt)
    compaction = math.log((1 - target) / (1 - n_gas)) / (3 * max_rate * dt)
    trials = 1 if p.get("compaction_friction") is not None or p.get("protocol", "arrested") == "arrested" else 2
    return int(trials * (max(gas, 0.0) + 1.5 * max(compaction, 0.0)))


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
    import argparse

    ap = argparse.ArgumentParser(description="Print an engine job's time estimate (before the job runs).")
    ap.add_argument("--results", required=True, help="results directory whose finished jobs give the speed")
    ap.add_argument("--assumed", type=float, required=True, help="ns per particle-step without a measurement")
    ap.add_argument("--name", required=True)
    ap.add_argument("--particles", type=int, required=True)
    ap.add_argument("--steps", type=int, required=True)
    a = ap.parse_args(argv)
    ns, source = speed(a.results, a.assumed)
    print(describe(a.name, a.steps, a.particles, ns, source), flush=True)
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
