# Sample preparation: one loose sample per porosity, isotropic at mean_stress.

rule prepare_config:
    output:
        f"{R}/configs/prepare_n{{porosity}}.json",
    params:
        py=PY,
        script=ENGINE_CONFIG,
        # the whole JSON is a param: any change of config re-writes it (and so
        # re-runs what depends on it)
        json=lambda wc: ec.compact(ec.prepare_json(config, POROSITY[wc.porosity])),
    log:
        f"{R}/logs/configs/prepare_n{{porosity}}.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the prepare config of sample n={wildcards.porosity} -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


def prepare_steps(wc):
    return je.prepare_steps(ec.prepare_json(config, POROSITY[wc.porosity]), MIN_RADIUS)


rule prepare:
    input:
        cfg=f"{R}/configs/prepare_n{{porosity}}.json",
        dem=engine_binary(),
    output:
        f"{R}/samples/n{{porosity}}.h5",
    log:
        f"{R}/logs/prepare/n{{porosity}}.log",
    params:
        steps=prepare_steps,
        estimate=lambda wc: estimate_command(f"prepare_n{wc.porosity}", prepare_steps(wc)),
    threads: config["threads"]
    # The preparations gate every shear run: they go first.
    priority: 10
    resources:
        mem_mb=2000,
        runtime=lambda wc: runtime_minutes(prepare_steps(wc)),
    message:
        f"Preparing sample n={{wildcards.porosity}} ({N_PARTICLES} spheres, "
        f"p'={config['mean_stress'] / 1e3:g} kPa) -> {{output}}; log {{log}}"
    shell:
        "{params.estimate} && {input.dem} prepare {input.cfg} -o {output} --quiet > {log} 2>&1"
