# Sample preparation: one isotropic sample per name (workflow/scripts/study_plan.py):
# the base porosities, and the replicates and protocols the studies ask for.

rule prepare_config:
    output:
        f"{R}/configs/prepare_{{sample}}.json",
    params:
        py=SCRIPT_PY,
        script=ENGINE_CONFIG,
        # the whole JSON is a param: any change of config re-writes it (and so
        # re-runs what depends on it)
        json=lambda wc: ec.compact(prepare_doc(wc.sample)),
    log:
        f"{R}/logs/configs/prepare_{{sample}}.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the prepare config of sample {wildcards.sample} -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


rule prepare:
    input:
        cfg=f"{R}/configs/prepare_{{sample}}.json",
        dem=engine_binary(),
    output:
        f"{R}/samples/{{sample}}.h5",
    log:
        f"{R}/logs/prepare/{{sample}}.log",
    params:
        estimate=lambda wc: estimate_command(f"prepare_{wc.sample}"),
    threads: config["threads"]
    # The preparations gate every shear run: they go first.
    priority: 10
    resources:
        mem_mb=2000,
        runtime=lambda wc: runtime_minutes(steps_of("prepare", wc.sample)),
    message:
        f"Preparing sample {{wildcards.sample}} ({N_PARTICLES} spheres, "
        f"p'={config['mean_stress'] / 1e3:g} kPa) -> {{output}}; log {{log}}"
    shell:
        "{params.estimate} --dem {input.dem} prepare {input.cfg} && {input.dem} prepare {input.cfg} -o {output} --quiet > {log} 2>&1"
