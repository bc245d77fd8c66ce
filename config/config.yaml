# quicksand workflow configuration: what a user changes.
# Every key, its type and its default: workflow/schemas/config.schema.yaml.
# Override on the command line, e.g.
#   snakemake -j2 --config 'porosities=[0.425,0.405]' eps_dev_end=0.1
#   snakemake -j2 --configfile my_extra.yaml      # merged recursively over this file
# Adding a porosity or a strain path here adds its jobs and curves; no code change.

# Target porosities of the loose samples (one sample each, 100 kPa isotropic).
# The paper names 0.425, 0.419, 0.414 (very loose) and 0.405 (medium loose, the
# densest); 0.411 and 0.408 are INFERRED (the paper gives six samples but not these
# two values). File names use 3 decimals: results/samples/n0.425.h5 (more decimals
# are kept when a value needs them, e.g. n0.4125).
porosities: [0.425, 0.419, 0.414, 0.411, 0.408, 0.405]

# Strain paths: name -> principal strain rates (e1, e2, e3), 1/s, compression
# positive. Both are undrained (constant volume: the rates sum to zero).
strain_paths:
  UTC: [1.0e-4, -5.0e-5, -5.0e-5]   # undrained triaxial compression
  UPS: [1.0e-4, 0.0, -1.0e-4]       # undrained plane strain

# Each shear run stops at this deviatoric strain (the paper's definition).
eps_dev_end: 0.30

# Output schedule of the shear runs (passed verbatim as the run JSON's `output`):
# every 1e-5 of deviatoric strain up to 0.01 (RF can drop below 1 within
# eps_dev < 0.001), then every 1e-3.
output:
  every_strain: 1.0e-3
  fine:
    until_eps_dev: 0.01
    every_strain: 1.0e-5

# Threads per engine job (prepare and shear). Snakemake runs jobs side by side
# within `-j` cores; results are bit-identical for any thread count.
threads: 1

# Base random seed. Each sample's seed is derived from it and the sample's
# porosity (a hash, so adding a porosity leaves the others' seeds unchanged).
seed: 1

# Passed verbatim into every engine JSON (prepare and run); keys: docs/config.md.
engine:
  material:
    youngs_modulus: 7.0e+10     # Pa
    poisson_ratio: 0.3
    density: 2650               # kg/m^3
    density_scaling: 5.0e+12    # mass and rotational inertia use density * scaling
    friction: 0.5               # during shear
    damping_ratio: 0.05         # contact damping, fraction of critical
  contact:
    tangential: mindlin_deresiewicz   # or mindlin_noslip
  timestep:
    rayleigh_fraction: 0.2      # dt = fraction * Rayleigh time (or {dt: seconds})

# The shear runs' time step (the preparation keeps engine.timestep): from the
# contacts' stiffness, recomputed every 100 steps (docs/config.md); the
# timestep study compares it with the Rayleigh fraction.
shear_timestep: {method: stiffness}

# Size distribution: diameters (m) and exact counts (3600 spheres, the paper's).
particles:
  diameters: [0.25e-3, 0.26e-3, 0.27e-3, 0.28e-3, 0.29e-3, 0.30e-3, 0.31e-3, 0.32e-3, 0.33e-3]
  counts:    [2,       20,      220,     870,     1376,    870,     220,     20,      2]

# Isotropic mean stress of the prepared samples, Pa.
mean_stress: 1.0e+5

# The engine's sample-preparation protocol, passed verbatim as the prepare JSON's
# `prepare` object (keys: see the engine's config reference, e.g. friction_min,
# friction_max, compaction_friction, porosity_tolerance, max_trials, servo: {...}).
# Empty: the engine's defaults (the key is then left out of the JSON).
prepare:
  # The tolerance of the reproduction (each sample within +/-0.001 of its target); the engine's
  # default aims at 0.0005 and costs about one more compaction per sample.
  porosity_tolerance: 0.001

# Extra keys merged verbatim (recursively) into every run JSON, e.g.
#   shear: {checkpoint: {every_seconds: 600}}
# Snapshots (particles and contacts, for ParaView and the force-chain pictures)
# at these deviatoric strains.
shear:
  measure: [fabric]           # extra series columns (dem models lists the measurements)
  snapshots:
    at_eps_dev: [0.0, 0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08, 0.10, 0.15, 0.20, 0.25, 0.30]

# Studies: each varies the base experiment along one axis and is a target of
# its own (snakemake -j2 study_rate, study_replicates, study_tangential,
# study_preparation; all four and a report over them: snakemake -j2 studies).
# Outputs under results/studies/NAME/ (claims_matrix.csv, summary.csv,
# report.md, figures/). `snakemake -j2` alone runs none of them; `snakemake -j2
# studies` runs them all and the cyclic and drained tests below.
studies:
  # Porosities the rate and preparation studies run beside the base ones, to
  # locate where the response changes class.
  extra_porosities: [0.4165, 0.4095, 0.4025]
  rate:
    # Factors on every strain path's rates. The slowest run only to the strains
    # that decide the small-strain quantities (onset, sliding fraction, an early
    # minimum RF or peak): a run's first strains are the same bits whatever its
    # end, and each tenfold slower rate costs tenfold the steps per strain.
    factors:
      - 1
      - 0.1
      - 0.03
      - {factor: 0.01, eps_dev_end: 0.02}
      - {factor: 0.003, eps_dev_end: 0.01}
      - {factor: 0.001, eps_dev_end: 0.004}
    replicates: 3              # sets of independent samples (set 1: the base samples)
    # Two rates agree on a quantity when their medians differ by no more than
    # the replicate sets' scatter; these are the floors where the sets agree
    # closer than that (relative for onset and peak q, absolute in eps_dev).
    convergence: {onset: 0.25, peak_q: 0.15, min_rf_eps_dev: 0.02}
  replicates:
    count: 3
  tangential:
    laws: [mindlin_deresiewicz, mindlin_noslip]
  preparation:
    protocols: [arrested, converged]
  # The time step: the Rayleigh fraction against the contact-stiffness step
  # (engine timestep objects; docs/config.md), on the base samples.
  timestep:
    methods:
      - {rayleigh_fraction: 0.2}
      - {method: stiffness}
      - {method: stiffness, stiffness: {safety: 0.25}}
    replicates: 3              # the replicates' scatter is what two time steps must agree within
  # Other values of keys of the experiment, one key at a time, against the base
  # values: a dotted path into the engine block, or into this file when it starts
  # with mean_stress, particles, prepare, shear or engine. A value that changes
  # the preparation (the engine's material does) gets samples of its own,
  # calibrated to the same porosities.
  sweep:
    keys:
      # A softer particle (Keishing & Hanley 2020: a lower shear modulus cures
      # over-predicted stresses of dense constant-volume samples).
      - {key: material.youngs_modulus, values: [7.0e+9]}
      # The interparticle friction during shear, on the same samples (the run
      # JSONs' shear block; material.friction would prepare samples with it,
      # and the loosest porosities need a compaction friction above 0.3).
      - {key: shear.material.friction, values: [0.3]}
    replicates: 1

# Beyond the paper: cyclic undrained tests (snakemake -j2 cyclic), every CSR on
# each replicate sample of each porosity (replicate 1 is the base sample, 2 and
# 3 the replicate study's), outputs under results/studies/cyclic/. The axial
# strain rate is reversed at q = +-2 CSR p'_0; every liquefaction criterion is
# followed until met or max_cycles (cycles = reversals / 2).
cyclic:
  porosities: [0.425, 0.405]
  csr: [0.04, 0.06, 0.08, 0.12, 0.2, 0.3]
  replicates: 3
  path: triaxial             # or plane_strain
  rate: 1.0e-5               # 1/s
  max_cycles: 30
  liquefaction: {double_amplitude: 0.05, p_ratio: 0.05}
  every_steps: 50            # besides a row at every reversal

# Drained triaxial compression (snakemake -j2 drained) of the same samples at
# the lateral stress `lateral_stress` (null: mean_stress), beside the undrained runs.
drained:
  porosities: [0.425, 0.405]
  replicates: 3
  lateral_stress: null
  axial_rate: 1.0e-4
  axial_strain: 0.2
  every_steps: 100

# Output directory (samples, runs, configs, logs, figures, onsets). Never committed.
results: results

# Python interpreter for the analysis package (analysis/quicksand_analysis): a
# name on PATH or a path. It must import numpy, pandas, h5py, matplotlib and
# yaml (checked before any job); where `python3` on PATH lacks them (a pyenv
# interpreter), give Debian's: --config python=/usr/bin/python3.
python: python3

# The comparison report: the paper's claims in, Markdown and HTML out, beside
# the results ("{results}" is the results directory, so that another
# experiment's report never replaces this one's). To keep the report of the
# default run in paper/ as well, give md: paper/report.md, html: paper/report.html.
report:
  claims: paper/claims.yaml
  md: "{results}/report.md"
  html: "{results}/report.html"

# How the engine binary build/bin/dem is built.
build:
  cmake_args: "-DCMAKE_BUILD_TYPE=Release"
  target: ""                    # "" = everything (cmake --build build)
  threads: 2                    # parallel compile jobs
  # true: rebuilding the engine makes all samples and runs out of date.
  # false: keep existing samples/runs after a rebuild (delete files to redo them).
  rerun_on_engine_change: true
