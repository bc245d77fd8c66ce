$schema: "http://json-schema.org/draft-07/schema#"
title: quicksand workflow configuration
description: >
  Configuration of the quicksand workflow (config/config.yaml, extended by
  --configfile and --config). Defaults below are applied by snakemake.utils.validate.
  The `engine` and `prepare` blocks are passed through to the engine verbatim; the
  engine itself validates their contents.
type: object
additionalProperties: false

properties:
  porosities:
    description: target porosities of the samples, one sample each
    type: array
    minItems: 1
    items:
      type: number
      minimum: 0.2
      maximum: 0.9
      description: >
        a porosity is a fraction in the engine's range, 0.2-0.9 (dem prepare's
        target_porosity); the workflow also checks that the preparation can
        reach it (about 0.38-0.43 with the default preparation: config/README.md)

  strain_paths:
    description: >
      strain paths, name -> principal strain rates (e1, e2, e3) in 1/s, or a
      named loading {type: LOADING, its keys} passed verbatim as the run's
      control (`dem models` lists the loadings; their keys: docs/config.md)
    type: object
    minProperties: 1
    propertyNames:
      pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
      description: a strain path name starts with a letter and holds only letters, digits, '_' and '-'
    additionalProperties:
      oneOf:
        - type: array
          minItems: 3
          maxItems: 3
          items: &rate
            type: number
            minimum: -1.0e+3
            maximum: 1.0e+3
            description: a strain rate is a number of 1/s, at most 1e3 in size (the engine's range)
          description: >
            principal strain rates are exactly three numbers (e1, e2, e3), compression
            positive, 1/s, summing to zero (undrained: constant volume)
        - type: object
          required: [rates]
          additionalProperties: false
          properties:
            rates:
              type: array
              minItems: 3
              maxItems: 3
              items: *rate
              description: principal strain rates are exactly three numbers (e1, e2, e3), compression positive, 1/s
            undrained:
              type: boolean
              description: false for rates that change the volume (true, the default, asks that they sum to zero)
          description: "strain rates that change the volume: {rates: [e1, e2, e3], undrained: false}"
        - type: object
          required: [type]
          properties:
            type: {type: string}
          description: "a named loading, e.g. {type: drained, lateral_stress: 1.0e+5}"
          # The engine's loadings, their control keys and their strain-rate keys
          # (engine/src/control/*.cpp, docs/config.md), read by
          # workflow/scripts/engine_config.py before the engine is built; the
          # names and rate_keys are what `dem models --json` lists
          # (tests/python/test_workflow_validation.py keeps them equal).
          # `undrained` is the workflow's own key (see the rates form above).
          x-loadings:
            strain_rate: {required: [], rate_keys: [rates], keys: {rates: null, undrained: null}}
            stress: {required: [target], rate_keys: [], keys: {target: null, servo: &servo [gain, max_rate, integral, stress_tolerance, unbalanced_tolerance, hold_steps, update_every]}}
            mixed: {required: [], rate_keys: [rates], keys: {target: null, rates: null, servo: *servo}}
            none: {required: [], rate_keys: [], keys: {}}
            cyclic_undrained: {required: [csr], rate_keys: [rate], keys: {csr: null, rate: null, path: null, max_cycles: null, liquefaction: [double_amplitude, p_ratio, end]}}
            drained: {required: [lateral_stress], rate_keys: [axial_rate], keys: {lateral_stress: null, axial_rate: null, axial_strain: null, servo: *servo}}

  eps_dev_end:
    description: deviatoric strain at which every shear run stops
    type: number
    exclusiveMinimum: 0
    default: 0.30

  output:
    description: output schedule of the shear runs, passed verbatim as the run config's `output`
    type: object
    minProperties: 1
    default:
      every_strain: 1.0e-3
      fine: {until_eps_dev: 0.01, every_strain: 1.0e-5}
    properties:
      every_strain:
        type: number
        exclusiveMinimum: 0
        description: output interval in deviatoric strain
      every_steps:
        type: integer
        minimum: 1
        description: output interval in time steps
      fine:
        type: object
        additionalProperties: false
        required: [until_eps_dev, every_strain]
        properties:
          until_eps_dev:
            type: number
            minimum: 0
            description: end of the finely recorded start of a run (deviatoric strain)
          every_strain:
            type: number
            exclusiveMinimum: 0
            description: output interval in deviatoric strain during the fine start

  threads:
    description: threads per engine job (prepare and shear), 1-1024 (the engine's range)
    type: integer
    minimum: 1
    maximum: 1024
    default: 1

  seed:
    description: base random seed; each sample's seed is derived from it and its porosity
    type: integer
    minimum: 0
    default: 1

  engine:
    description: passed verbatim into every engine JSON (prepare and run)
    type: object
    default: {}
    properties:
      material: {type: object}
      contact:
        type: object
        properties:
          # (The names `dem models` lists; tests/python/test_models.py checks them.)
          normal:
            enum: [hertz, linear]
            description: the normal contact law
          damping:
            enum: [critical_fraction]
            description: the contact damping law
          tangential:
            enum: [mindlin_deresiewicz, mindlin_noslip, cundall_strack]
            description: the tangential contact law
      timestep: {type: object}

  particles:
    description: sphere size distribution (diameters in m, and exact counts)
    type: object
    additionalProperties: false
    required: [diameters, counts]
    properties:
      diameters:
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, description: a diameter is a positive length in m}
      counts:
        type: array
        minItems: 1
        items: {type: integer, minimum: 1, description: a count is a whole number of at least 1}

  mean_stress:
    description: isotropic mean stress of the prepared samples, Pa
    type: number
    exclusiveMinimum: 0
    default: 1.0e5

  prepare:
    description: >
      the engine's preparation-protocol settings, passed verbatim as the prepare
      JSON's `prepare` object (left out when empty: the engine's defaults)
    type: object
    default: {}

  shear:
    description: >
      extra keys merged verbatim (recursively) into every run JSON, e.g.
      checkpoint: {every_seconds: 600}
    type: object
    default: {}

  shear_timestep:
    description: >
      the shear runs' time step, the engine's timestep object verbatim (e.g.
      {method: stiffness}); null: engine.timestep, which the preparation uses
    type: [object, "null"]
    default: null

  results:
    description: output directory of the workflow (relative to the working directory)
    type: string
    minLength: 1
    default: results

  python:
    description: >
      Python interpreter that runs the analysis package (a name on PATH or a
      path); it must import numpy, pandas, h5py, matplotlib and yaml, which the
      workflow checks before any job (docs/install.md)
    type: string
    minLength: 1
    default: python3

  report:
    description: >
      inputs and outputs of the comparison report; "{results}" in md and html
      is the results directory, so that each experiment's report stays with
      its results
    type: object
    additionalProperties: false
    default: {}
    properties:
      claims: {type: string, minLength: 1, default: paper/claims.yaml}
      md: {type: string, minLength: 1, default: "{results}/report.md"}
      html: {type: string, minLength: 1, default: "{results}/report.html"}

  build:
    description: how the engine is built
    type: object
    additionalProperties: false
    default: {}
    properties:
      cmake_args:
        type: string
        default: "-DCMAKE_BUILD_TYPE=Release"
        description: arguments of the cmake configure step
      target:
        type: string
        default: ""
        description: cmake --build target ("" builds everything)
      threads:
        type: integer
        minimum: 1
        default: 2
        description: parallel compile jobs
      rerun_on_engine_change:
        type: boolean
        default: true
        description: >
          true: a rebuilt engine makes every sample and run out of date (correct, the
          default); false: existing samples and runs are kept after a rebuild

  studies:
    description: >
      studies that vary the base experiment along one axis each, every one a
      target of its own (snakemake -j2 study_rate, study_replicates,
      study_tangential, study_preparation; all of them: studies), with its
      outputs under results/studies/NAME/
    type: object
    additionalProperties: false
    default: {}
    properties:
      extra_porosities:
        description: >
          porosities run by the rate and preparation studies beside the base
          ones, to locate where the response changes class
        type: array
        default: []
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      sweep:
        description: >
          the sweep study: the claims at other values of keys of the experiment,
          one key at a time, against the base values. A key is a dotted path into
          the engine block (material.friction) or, starting with mean_stress,
          particles, prepare, shear or engine, into the config. (A list here is
          read as extra_porosities, as older configs give them.)
        default: {}
        oneOf:
          - type: array
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          - type: object
            additionalProperties: false
            properties:
              keys:
                description: "the keys and their other values, e.g. [{key: material.friction, values: [0.3]}]"
                type: array
                default: []
                items:
                  type: object
                  required: [key, values]
                  additionalProperties: false
                  properties:
                    key: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\.[A-Za-z_][A-Za-z0-9_]*)*$"}
                    values: {type: array, minItems: 1}
                    names:
                      description: the values' names in file names (default from the key and value)
                      type: array
                      items: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9.-]*$"}
              replicates:
                description: replicate sets per value (the base samples are set 1)
                type: integer
                minimum: 1
                default: 1
              agreement:
                description: floors of the comparison with the base values (as the rate study's convergence)
                type: object
                default: {}
      rate:
        type: object
        additionalProperties: false
        default: {}
        properties:
          factors:
            description: >
              factors on every strain path's rates (1 = the base runs); an item
              {factor, eps_dev_end} runs that factor only to eps_dev_end (the
              small-strain prefix of its runs, which are the same bits as far as
              they go)
            type: array
            minItems: 1
            default: [1, 0.3, 0.1]
            items:
              oneOf:
                - {type: number, exclusiveMinimum: 0}
                - type: object
                  required: [factor, eps_dev_end]
                  additionalProperties: false
                  properties:
                    factor: {type: number, exclusiveMinimum: 0}
                    eps_dev_end: {type: number, exclusiveMinimum: 0}
          replicates:
            description: replicate sets per factor (the base samples are set 1)
            type: integer
            minimum: 1
            default: 3
          convergence:
            description: >
              when the two slowest rates agree (per run, medians over replicates):
              RF < 1 onset and peak q within these relative differences, eps_dev
              of the minimum RF within this absolute difference, the same class
            type: object
            additionalProperties: false
            default: {}
            properties:
              onset: {type: number, exclusiveMinimum: 0, default: 0.25}
              peak_q: {type: number, exclusiveMinimum: 0, default: 0.15}
              min_rf_eps_dev: {type: number, exclusiveMinimum: 0, default: 0.02}
      replicates:
        type: object
        additionalProperties: false
        default: {}
        properties:
          count:
            description: replicate sets (independent samples per porosity; the base ones are set 1)
            type: integer
            minimum: 1
            default: 3
      tangential:
        type: object
        additionalProperties: false
        default: {}
        properties:
          laws:
            type: array
            minItems: 1
            default: [mindlin_deresiewicz, mindlin_noslip]
            items: {enum: [mindlin_deresiewicz, mindlin_noslip, cundall_strack]}
          replicates: {type: integer, minimum: 1, default: 1}
      preparation:
        type: object
        additionalProperties: false
        default: {}
        properties:
          protocols:
            description: preparation protocols (prepare.protocol) for the same target porosities
            type: array
            minItems: 1
            default: [arrested, converged]
            items: {enum: [arrested, converged]}
          replicates: {type: integer, minimum: 1, default: 1}
      timestep:
        type: object
        additionalProperties: false
        default: {}
        properties:
          methods:
            description: >
              the time steps compared (each the engine's timestep object, e.g.
              {rayleigh_fraction: 0.2}, {method: stiffness, stiffness: {safety: 0.25}});
              the one equal to the runs' shares their files
            type: array
            minItems: 1
            default: [{rayleigh_fraction: 0.2}, {method: stiffness}, {method: stiffness, stiffness: {safety: 0.25}}]
            items: {type: object}
          replicates: {type: integer, minimum: 1, default: 1}

  cyclic:
    description: >
      cyclic undrained tests (snakemake -j2 cyclic): every CSR on every listed
      porosity's samples (the base samples, and replicates as the replicate
      study's), outputs under results/studies/cyclic/
    type: object
    additionalProperties: false
    default: {}
    properties:
      porosities:
        description: porosities tested (a base porosity reuses its sample)
        type: array
        default: []
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      csr:
        description: cyclic stress ratios q_cyc / (2 p'_0)
        type: array
        default: []
        items: {type: number, exclusiveMinimum: 0}
      replicates:
        description: samples per porosity (the base sample is replicate 1)
        type: integer
        minimum: 1
        default: 1
      path:
        description: triaxial (lateral axes at -rate/2) or plane_strain (axis 2 fixed)
        enum: [triaxial, plane_strain]
        default: triaxial
      rate:
        description: axial strain rate, 1/s, reversed at +-q_cyc
        type: number
        exclusiveMinimum: 0
        default: 1.0e-5
      max_cycles:
        type: integer
        minimum: 1
        default: 30
      liquefaction:
        description: >
          the criteria, each measured (the run goes on until every one is met or
          max_cycles): double-amplitude axial strain, and p' below p_ratio p'_0
        type: object
        additionalProperties: false
        default: {}
        properties:
          double_amplitude: {type: number, minimum: 0, default: 0.05}
          p_ratio: {type: number, minimum: 0, maximum: 1, default: 0.05}
      every_steps:
        description: output interval in steps (every reversal is an output too)
        type: integer
        minimum: 1
        default: 50

  drained:
    description: >
      drained triaxial compression (snakemake -j2 drained): the listed porosities'
      samples at a constant lateral stress, outputs under results/studies/drained/
    type: object
    additionalProperties: false
    default: {}
    properties:
      porosities:
        type: array
        default: []
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      replicates: {type: integer, minimum: 1, default: 1}
      lateral_stress:
        description: the lateral effective stress, Pa (null -- the samples' mean_stress)
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
      axial_rate:
        description: axial strain rate, 1/s
        type: number
        exclusiveMinimum: 0
        default: 1.0e-4
      axial_strain:
        description: the axial (log) strain at which the runs end
        type: number
        exclusiveMinimum: 0
        default: 0.2
      every_steps:
        type: integer
        minimum: 1
        default: 100

  schedule:
    description: how the workflow estimates its engine jobs' times
    type: object
    additionalProperties: false
    default: {}
    properties:
      assumed_ns_per_particle_step:
        type: number
        exclusiveMinimum: 0
        default: 150
        description: >
          the engine's speed assumed for the estimates until an engine job has
          finished in the results directory (then its measured speed is used);
          `dem bench` prints this machine's figure

required: [porosities, strain_paths, particles]
