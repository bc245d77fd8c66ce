#!/usr/bin/python3
"""Side-by-side speed of quicksand and its peers on one sample.

    /usr/bin/python3 bench/compare.py --sample S.h5 [--steps 2000] [--threads 1 2]
        [--warm 50] [--repeat 3] [--codes quicksand lammps liggghts yade]
        [--workdir DIR] [--dem build/bin/dem] [--timeout 300] [--replicate K]

Exports the sample (bench/export_sample.py) into WORKDIR, then for each thread
count runs every available code on it for --warm steps and times the next
--steps steps of constant-volume UTC shearing, with each code's own timer:
  quicksand  `dem bench --sample S --steps N --threads T` (its warm-up is 50 steps)
  LAMMPS     `lmp -in in.bench`, "Loop time of X on P procs for N steps";
             T > 1: `mpirun -np T` (Debian's LAMMPS has no OPENMP package)
  LIGGGHTS   `liggghts -in in.bench`, the same line; T > 1: `mpirun -np T`
  YADE       `yade -j T -n -x bench.py`, time.time() around O.run(N, True)
A code whose binary is missing is skipped with a note. Every run is repeated
--repeat times, interleaved across codes, and the fastest is kept (the machine
may be shared: the load average is printed before and after). The table gives
ns per particle-step, steps/s and the time ratio peer/quicksand (> 1: quicksand
is faster), plus each code's pressure at the start as a check that the exported
state and units are right (about 100 kPa for a prepared sample; LIGGGHTS reads
an orthogonalised box, see bench/README.md). Logs stay in WORKDIR.
--replicate K runs every code on the sample tiled K x K x K (quicksand: `dem
bench --replicate K`; the peers: the export's tiles, export_sample.py), the
peers' side of the scaling run (bench/scaling.sh).
"""

import argparse
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import export_sample  # noqa: E402

LOOP = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)


def load_avg():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, cwd, env, timeout, log):
    """Runs cmd; returns (rc, output, wall s, cpu s of the whole process tree)."""
    t0, c0 = time.time(), child_cpu()
    try:
        out = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, timeout=timeout)
        text, rc = out.stdout, out.returncode
    except subprocess.TimeoutExpired as e:
        text = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        text, rc = text + f"\n[compare.py: timed out after {timeout} s]\n", -1
    with open(log, "w") as f:
        f.write("$ " + " ".join(cmd) + "\n" + text)
    return rc, text, time.time() - t0, child_cpu() - c0


def first_thermo_pressure(text):
    """kPa in the first thermo row after the header (step 0 of the warm-up run)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        cols = line.split()
        if cols[:1] == ["Step"]:
            for name in ("v_pkPa", "pkPa"):
                if name in cols and i + 1 < len(lines):
                    try:
                        return float(lines[i + 1].split()[cols.index(name)])
                    except (IndexError, ValueError):
                        return None
    return None


class Code:
    name = ""
    how = ""

    def __init__(self, a):
        pass

    def available(self):
        return True

    def missing(self):
        return ""


class Quicksand(Code):
    def __init__(self, a, law):
        self.dem = a.dem
        self.sample = os.path.abspath(a.sample)
        self.law = law
        # The first law is the reference of the ratios; others get their own rows.
        self.name = "quicksand" if law == a.quicksand_tangential[0] else f"qs:{LAW_SHORT.get(law, law)}"

    def available(self):
        return os.access(self.dem, os.X_OK)

    def missing(self):
        return f"{self.dem} not built (cmake --build build)"

    def measure(self, a, wd, threads, rep):
        cmd = [self.dem, "bench", "--sample", self.sample, "--steps", str(a.steps), "--threads", str(threads),
               "--tangential", self.law, "--replicate", str(a.replicate)]
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        log = os.path.join(wd, f"log.quicksand.{self.law}.T{threads}.{rep}")
        rc, text, wall, cpu = run(cmd, wd, env, a.timeout, log)
        m = re.search(r"ns_per_particle_step (\S+)\s+steps_per_s (\S+)", text)
        if rc != 0 or not m:
            return None, f"failed (rc {rc}): {text.strip().splitlines()[-1] if text.strip() else ''}"
        self.how = f"OpenMP {threads}"
        n = int(re.search(r"particles (\d+)", text).group(1))
        ns = float(m.group(1))
        res = dict(ns=ns, steps_per_s=float(m.group(2)), particles=n, p0=None, cpu_share=cpu / (wall * threads))
        # With two or more threads `dem bench` also measures how far apart
        # its cores were: on a VM that changes from run to run, and the
        # two-thread figure with it.
        c2c = re.search(r"core_to_core_ns (\S+)", text)
        if c2c:
            res["core_to_core_ns"] = float(c2c.group(1))
        return res, None


LAW_SHORT = dict(mindlin_deresiewicz="MD", mindlin_noslip="noslip")


class LammpsLike(Code):
    binary = ""
    script = ""

    def available(self):
        return shutil.which(self.binary) is not None

    def missing(self):
        return f"`{self.binary}` not on PATH (apt-get install {self.package})"

    def measure(self, a, wd, threads, rep):
        cmd = [self.binary, "-in", self.script, "-var", "nsteps", str(a.steps), "-var", "warm", str(a.warm),
               "-log", "none", *self.extra]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        if threads > 1:
            mpirun = shutil.which("mpirun")
            if not mpirun:
                return None, "mpirun missing (apt-get install openmpi-bin)"
            cmd = [mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(threads), *cmd]
            env.update(OMPI_MCA_btl_vader_single_copy_mechanism="none")
        self.how = f"MPI {threads}" if threads > 1 else "serial"
        log = os.path.join(wd, f"log.{self.script}.T{threads}.{rep}")
        rc, text, wall, cpu = run(cmd, wd, env, a.timeout, log)
        loops = LOOP.findall(text)
        if rc != 0 or len(loops) < 2:
            err = [l for l in text.splitlines() if "ERROR" in l]
            return None, f"failed (rc {rc}): {err[0] if err else 'no timed Loop line'}"
        secs, procs, steps, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2]), int(loops[-1][3])
        if procs != threads:  # (mpirun may start fewer processes than asked for)
            return None, f"failed: ran on {procs} procs, not {threads}"
        return dict(ns=secs * 1e9 / (steps * atoms), steps_per_s=steps / secs, particles=atoms,
                    p0=first_thermo_pressure(text), cpu_share=cpu / (wall * threads)), None


class Lammps(LammpsLike):
    name, binary, package = "LAMMPS", "lmp", "lammps"
    script = "in.lammps"

    def __init__(self, a):
        self.extra = ["-var", "newton", a.lammps_newton]


class LammpsHertzHistory(LammpsLike):
    """LAMMPS's fastest Hertz style: pair gran/hertz/history (constant
    coefficients, the no-slip history spring)."""
    name, binary, package = "LAMMPS h/h", "lmp", "lammps"
    script = "in.hertz_history"

    def __init__(self, a):
        self.extra = []


class Liggghts(LammpsLike):
    name, binary, package = "LIGGGHTS", "liggghts", "liggghts"
    script = "in.liggghts"

    def __init__(self, a):
        self.extra = []


class LiggghtsHertzStiffness(LammpsLike):
    """LIGGGHTS's counterpart of gran/hertz/history: model hertz/stiffness."""
    name, binary, package = "LIGGGHTS h/s", "liggghts", "liggghts"
    script = "in.hertz_stiffness"

    def __init__(self, a):
        self.extra = []


class Yade(Code):
    name = "YADE"

    def available(self):
        return shutil.which("yade") is not None

    def missing(self):
        return "`yade` not on PATH (apt-get install yade)"

    def measure(self, a, wd, threads, rep):
        cmd = ["yade", "-j", str(threads), "-n", "-x", "yade_bench.py"]
        env = dict(os.environ, BENCH_STEPS=str(a.steps), BENCH_WARM=str(a.warm), OMP_NUM_THREADS=str(threads))
        self.how = f"OpenMP {threads}"
        rc, text, wall, cpu = run(cmd, wd, env, a.timeout, os.path.join(wd, f"log.yade.T{threads}.{rep}"))
        m = re.search(r"BENCH yade wall (\S+) s for (\d+) steps with (\d+) spheres threads (\d+)", text)
        if not m:
            tail = text.strip().splitlines()[-1] if text.strip() else ""
            return None, f"failed (rc {rc}): {tail}"
        p0 = re.search(r"BENCH step 1 pressure_kPa (\S+)", text)
        secs, steps, n = float(m.group(1)), int(m.group(2)), int(m.group(3))
        if int(m.group(4)) != threads:
            self.how = f"OpenMP {m.group(4)} (asked {threads})"
        return dict(ns=secs * 1e9 / (steps * n), steps_per_s=steps / secs, particles=n,
                    p0=float(p0.group(1)) if p0 else None, cpu_share=cpu / (wall * threads)), None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sample", required=True)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warm", type=int, default=50, help="untimed steps before the timed ones (quicksand: 50)")
    ap.add_argument("--threads", type=int, nargs="+", default=[1])
    ap.add_argument("--repeat", type=int, default=3, help="runs per code and thread count; the fastest is kept")
    ap.add_argument("--codes", nargs="+", default=["quicksand", "lammps", "liggghts", "yade"],
                    choices=["quicksand", "lammps", "liggghts", "yade"])
    ap.add_argument("--workdir", help="export and logs (default: a new temporary directory)")
    ap.add_argument("--dem", default=os.path.join(ROOT, "build", "bin", "dem"))
    ap.add_argument("--timeout", type=float, default=300, help="seconds per single run")
    ap.add_argument("--lammps-newton", default="on", choices=["on", "off"])
    ap.add_argument("--quicksand-tangential", nargs="+", default=["mindlin_deresiewicz"],
                    choices=["mindlin_deresiewicz", "mindlin_noslip"],
                    help="quicksand's tangential law(s); the first is the reference of the ratios "
                         "(mindlin_noslip is the law closest to the peers', bench/README.md)")
    ap.add_argument("--replicate", type=int, default=1, metavar="K",
                    help="every code runs the sample tiled K x K x K (K = 8: 1.84M spheres for the paper's)")
    ap.add_argument("--json", help="also write the results here")
    a = ap.parse_args()
    if not os.path.exists(a.sample):
        sys.exit(f"compare: {a.sample} does not exist")
    if not 1 <= a.replicate <= 64:  # (dem bench's range; checked before any export is written)
        sys.exit(f"compare: --replicate must be between 1 and 64, got {a.replicate}")

    wd = os.path.abspath(a.workdir or tempfile.mkdtemp(prefix="qs_compare_"))
    os.makedirs(wd, exist_ok=True)
    params = export_sample.export(a.sample, wd, [1e-4, -5e-5, -5e-5], a.replicate)
    peers = os.path.join(HERE, "peers")
    shutil.copy(os.path.join(peers, "lammps", "in.bench"), os.path.join(wd, "in.lammps"))
    shutil.copy(os.path.join(peers, "liggghts", "in.bench"), os.path.join(wd, "in.liggghts"))
    shutil.copy(os.path.join(peers, "lammps", "in.hertz_history"), os.path.join(wd, "in.hertz_history"))
    shutil.copy(os.path.join(peers, "liggghts", "in.hertz_stiffness"), os.path.join(wd, "in.hertz_stiffness"))
    shutil.copy(os.path.join(peers, "yade", "bench.py"), os.path.join(wd, "yade_bench.py"))

    load0 = load_avg()
    tiled = f" (the sample tiled {a.replicate}^3)" if a.replicate > 1 else ""
    print(f"compare: {params['particles']} spheres{tiled}, {a.steps} timed steps after {a.warm} warm-up, "
          f"dt {params['dt']:.4g} s, skin {params['skin']:.3g} m, best of {a.repeat}; workdir {wd}")
    print(f"compare: load average {load0} on {os.cpu_count()} cores before")

    # Each peer with its Hertz styles: the material-law one (the physics
    # quicksand runs) and the constant-coefficient one (the fastest).
    makers = dict(lammps=[Lammps, LammpsHertzHistory], liggghts=[Liggghts, LiggghtsHertzStiffness], yade=[Yade])
    codes = []
    for c in a.codes:
        if c == "quicksand":
            codes += [Quicksand(a, law) for law in a.quicksand_tangential]
        else:
            codes += [make(a) for make in makers[c]]
    notes = []
    for c in codes:
        if not c.available():
            notes.append(f"{c.name}: skipped, {c.missing()}")
    codes = [c for c in codes if c.available()]

    best = {}   # (name, threads) -> result
    every_ns = {}  # (name, threads) -> ns of every run, for the spread
    errors = {}
    for threads in a.threads:
        for rep in range(a.repeat):
            for c in codes:
                if (c.name, threads) in errors:
                    continue
                res, err = c.measure(a, wd, threads, rep)
                if err:
                    errors[(c.name, threads)] = err
                    continue
                res["how"] = c.how
                key = (c.name, threads)
                every_ns.setdefault(key, []).append(res["ns"])
                if key not in best or res["ns"] < best[key]["ns"]:
                    best[key] = res
    load1 = load_avg()

    print()
    print(f"{'code':<10} {'threads':>7}  {'parallel':<10} {'ns/particle-step':>16} {'steps/s':>9} "
          f"{'x quicksand':>11} {'p0 kPa':>7} {'cpu%':>5} {'median':>7} {'max':>7}")
    rows = []
    for threads in a.threads:
        ref = best.get(("quicksand", threads))
        for c in codes:
            key = (c.name, threads)
            if key in errors:
                print(f"{c.name:<10} {threads:>7}  {errors[key]}")
                continue
            r = best[key]
            ratio = r["ns"] / ref["ns"] if ref else float("nan")
            p0 = f"{r['p0']:.1f}" if r.get("p0") is not None else "-"
            runs = sorted(every_ns[key])
            median = statistics.median(runs)
            print(f"{c.name:<10} {threads:>7}  {r['how']:<10} {r['ns']:>16.1f} {r['steps_per_s']:>9.1f} "
                  f"{ratio:>11.2f} {p0:>7} {100 * r['cpu_share']:>5.0f} {median:>7.1f} {runs[-1]:>7.1f}")
            rows.append(dict(code=c.name, threads=threads, **r, ratio_to_quicksand=ratio, ns_every_run=runs,
                             ns_median=median))
    # The headline: each quicksand row against the fastest peer row.
    for threads in a.threads:
        peers = [(r["ns"], name) for (name, t), r in best.items() if t == threads and not name.startswith(("quicksand", "qs:"))]
        if not peers:
            continue
        fastest_ns, fastest = min(peers)
        for c in codes:
            if isinstance(c, Quicksand) and (c.name, threads) in best:
                ns = best[(c.name, threads)]["ns"]
                print(f"fastest peer on {threads} thread(s): {fastest} {fastest_ns:.1f} ns/particle-step; "
                      f"{c.name} ({c.law}) {ns:.1f}: {fastest_ns / ns:.2f}x")
    for (name, threads), r in sorted(best.items()):
        if "core_to_core_ns" in r:
            notes.append(f"{name} on {threads} threads: its cores were {r['core_to_core_ns']:.0f} ns apart in the "
                         f"kept run (one-way time of a cache line between threads 0 and 1; every line a step "
                         f"shares between threads pays it)")
    if a.warm != 50 and "quicksand" in a.codes:
        notes.append(f"quicksand: `dem bench` always warms up 50 steps (the peers {a.warm})")
    for n in notes:
        print("note: " + n)
    print(f"compare: load average {load1} after. cpu% = the run's CPU time / (wall x threads), whole process "
          f"with start-up; well below 100 means the machine was shared and the numbers are not comparable. "
          f"median, max: ns/particle-step over the {a.repeat} runs (the table keeps the fastest; a wide spread "
          f"says other work shared the machine's cores or memory meanwhile)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dict(sample=os.path.abspath(a.sample), replicate=a.replicate, steps=a.steps, warm=a.warm,
                           repeat=a.repeat, load_before=load0, load_after=load1, results=rows, notes=notes,
                           errors={f"{k[0]}/{k[1]}": v for k, v in errors.items()}), f, indent=1)


if __name__ == "__main__":
    main()
