# The tests beyond the paper (config `cyclic:` and `drained:`), each a target:
#   snakemake -j2 cyclic      # every CSR on the listed porosities' samples
#   snakemake -j2 drained     # drained triaxial compression of the listed samples
# Their runs are named like the others (workflow/scripts/study_plan.py) and
# use the base samples (and the replicate study's); outputs go to
# results/studies/cyclic/ and results/studies/drained/.

LOADING_TESTS = [name for name in sp.LOADING_TESTS if sp.loading_runs(config, name)]


wildcard_constraints:
    test=one_of(LOADING_TESTS) if LOADING_TESTS else "(?!)",


def loading_run_files(wc):
    plan = sp.loading_plan_json(config, wc.test, f"{R}/runs")
    return plan["runs"] + plan.get("undrained", [])


rule loading_plan:
    output:
        f"{S}/{{test}}/plan.json",
    params:
        py=SCRIPT_PY,
        script=ENGINE_CONFIG,
        json=lambda wc: ec.compact(sp.loading_plan_json(config, wc.test, f"{R}/runs")),
    log:
        f"{R}/logs/studies/{{test}}_plan.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the plan of the {wildcards.test} tests -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


rule loading_analysis:
    input:
        plan=f"{S}/{{test}}/plan.json",
        runs=loading_run_files,
        code=analysis_sources(),
    params:
        analysis=ANALYSIS,
        outdir=lambda wc: f"{S}/{wc.test}",
    output:
        runs=f"{S}/{{test}}/runs.csv",
        result=f"{S}/{{test}}/result.json",
        md=f"{S}/{{test}}/report.md",
        html=f"{S}/{{test}}/report.html",
    log:
        f"{R}/logs/studies/{{test}}.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    message:
        "Analysing the {wildcards.test} tests -> {output.md}"
    shell:
        "{params.analysis} {wildcards.test} {input.plan} --outdir {params.outdir} > {log} 2>&1"


def loading_outputs(name):
    return [f"{S}/{name}/{f}" for f in ("runs.csv", "report.md", "report.html")] if name in LOADING_TESTS else []
