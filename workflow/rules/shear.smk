# Shear runs: every run by name (workflow/scripts/study_plan.py), the base
# experiment's (every strain path on every base sample), the studies', and
# the cyclic and drained tests'.

rule run_config:
    output:
        f"{R}/configs/{{run}}.json",
    params:
        py=SCRIPT_PY,
        script=ENGINE_CONFIG,
        json=lambda wc: ec.compact(run_doc(wc.run)),
    log:
        f"{R}/logs/configs/{{run}}.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the run config {wildcards.run} -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


rule shear:
    input:
        cfg=f"{R}/configs/{{run}}.json",
        sample=lambda wc: f"{R}/samples/{RUN_SPECS[wc.run].sample.name}.h5",
        dem=engine_binary(),
    output:
        f"{R}/runs/{{run}}.h5",
    log:
        f"{R}/logs/shear/{{run}}.log",
    params:
        estimate=lambda wc: estimate_command(wc.run),
        what=lambda wc: sp.describe_run(config, RUN_SPECS[wc.run]),
    threads: config["threads"]
    priority: 5
    resources:
        mem_mb=2000,
        runtime=lambda wc: runtime_minutes(steps_of("shear", wc.run)),
    message:
        "Shearing {input.sample}: {params.what} -> {output}; progress in {log}"
    shell:
        # A run stopped part-way (a kill, a full disk) continues from its
        # checkpoint when the job is run again; a checkpoint of other inputs
        # is replaced.
        "{params.estimate} --dem {input.dem} run {input.cfg} --sample {input.sample} && {input.dem} run {input.cfg} --sample {input.sample} -o {output}"
        " --threads {threads} --resume-if-matching > {log} 2>&1"
