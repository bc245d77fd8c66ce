# Undrained shear: every strain path on every sample.

rule run_config:
    output:
        f"{R}/configs/{{path}}_n{{porosity}}.json",
    params:
        py=PY,
        script=ENGINE_CONFIG,
        json=lambda wc: ec.compact(ec.run_json(config, wc.path, POROSITY[wc.porosity])),
    log:
        f"{R}/logs/configs/{{path}}_n{{porosity}}.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the {wildcards.path} run config of sample n={wildcards.porosity} -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


def shear_steps(wc):
    return je.run_steps(ec.run_json(config, wc.path, POROSITY[wc.porosity]), MIN_RADIUS)


rule shear:
    input:
        cfg=f"{R}/configs/{{path}}_n{{porosity}}.json",
        sample=f"{R}/samples/n{{porosity}}.h5",
        dem=engine_binary(),
    output:
        f"{R}/runs/{{path}}_n{{porosity}}.h5",
    log:
        f"{R}/logs/shear/{{path}}_n{{porosity}}.log",
    params:
        steps=shear_steps,
        estimate=lambda wc: estimate_command(f"{wc.path}_n{wc.porosity}", shear_steps(wc)),
    threads: config["threads"]
    priority: 5
    resources:
        mem_mb=2000,
        runtime=lambda wc: runtime_minutes(shear_steps(wc)),
    message:
        "Shearing sample n={wildcards.porosity} along {wildcards.path} to "
        f"eps_dev={config['eps_dev_end']:g} -> {{output}}; progress in {{log}}"
    shell:
        # A run stopped part-way (a kill, a full disk) continues from its
        # checkpoint when the job is run again; a checkpoint of other inputs
        # is replaced.
        "{params.estimate} && {input.dem} run {input.cfg} --sample {input.sample} -o {output}"
        " --threads {threads} --resume-if-matching > {log} 2>&1"
