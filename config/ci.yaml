# Small, fast variant of config/config.yaml for CI and smoke tests:
#   snakemake -j2 --configfile config/ci.yaml
# A complete config (every key set). Note that Snakemake merges --configfile files
# recursively over config/config.yaml: lists and scalars here replace the defaults,
# while mappings are merged key by key (a strain path only in config.yaml would
# still run; one added here is extra).
# Everything goes under results/ci, the report included, so CI never touches the
# full-size results.

# Three of the paper's porosities: the loosest, a very loose and the densest
# (a 505-sphere sample spans porosity ~0.38 to ~0.43 with the preparation
# protocol). CI checks the pipeline end to end and the onset ordering on them.
porosities: [0.425, 0.414, 0.405]

strain_paths:
  UTC: [1.0e-4, -5.0e-5, -5.0e-5]
  UPS: [1.0e-4, 0.0, -1.0e-4]

# Short runs: long enough to see RF cross 1 and the start of flow.
eps_dev_end: 0.05

output:
  every_strain: 1.0e-3
  fine:
    until_eps_dev: 0.005
    every_strain: 5.0e-5

threads: 1
seed: 1

engine:
  material:
    youngs_modulus: 7.0e+10
    poisson_ratio: 0.3
    density: 2650
    density_scaling: 5.0e+12
    friction: 0.5
    damping_ratio: 0.05
  contact:
    tangential: mindlin_deresiewicz
  timestep:
    rayleigh_fraction: 0.2
shear_timestep: {method: stiffness}

# The paper's distribution scaled by 0.14 (505 spheres; the two 0.25/0.33 mm
# spheres round to none and are dropped).
particles:
  diameters: [0.26e-3, 0.27e-3, 0.28e-3, 0.29e-3, 0.30e-3, 0.31e-3, 0.32e-3]
  counts:    [3,       31,      122,     193,     122,     31,      3]

mean_stress: 1.0e+5
# Small samples calibrate less precisely: aim for +/-0.001 (the documented limit; the
# full config keeps the engine's default of 0.0005).
prepare:
  porosity_tolerance: 0.001
shear:
  snapshots:
    at_eps_dev: [0.0, 0.001, 0.005, 0.01, 0.02, 0.05]

# Every study, small: two rates, two replicate sets, one sweep porosity.
studies:
  extra_porosities: [0.4095]
  rate:
    factors: [1, 0.5, 0.25]     # two slower factors: the convergence verdict has a pair to judge
    replicates: 2
    convergence: {onset: 0.25, peak_q: 0.15, min_rf_eps_dev: 0.02}
  replicates:
    count: 2
  tangential:
    laws: [mindlin_deresiewicz, mindlin_noslip]
  preparation:
    protocols: [arrested, converged]
  timestep:
    methods: [{rayleigh_fraction: 0.2}, {method: stiffness}]
    replicates: 2
  sweep:
    keys: [{key: shear.material.friction, values: [0.3]}, {key: material.youngs_modulus, values: [7.0e+9]}]

# The tests beyond the paper, small: two CSRs on the loosest and the densest
# sample for a few cycles, and a short drained run of each.
cyclic:
  porosities: [0.425, 0.405]
  csr: [0.05, 0.15]
  replicates: 1
  path: triaxial
  rate: 1.0e-5
  max_cycles: 4
  liquefaction: {double_amplitude: 0.05, p_ratio: 0.05}
  every_steps: 50
drained:
  porosities: [0.425, 0.405]
  replicates: 1
  lateral_stress: null
  axial_rate: 1.0e-4
  axial_strain: 0.02
  every_steps: 100

results: results/ci
python: python3

report:
  claims: paper/claims.yaml
  md: "{results}/report.md"
  html: "{results}/report.html"

build:
  cmake_args: "-DCMAKE_BUILD_TYPE=Release"
  target: ""
  threads: 2
  rerun_on_engine_change: true
