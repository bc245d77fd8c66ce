# The studies (config `studies:`; one module each in
# analysis/quicksand_analysis/studies/): each varies the base experiment along
# one axis, and each is a target of its own (the Snakefile makes them):
#   snakemake -j2 study_rate | study_replicates | study_tangential | study_preparation
#                 | study_timestep | study_sweep
#   snakemake -j2 studies        # all of them, the cyclic and drained tests
#                                # (rules/loading_tests.smk), and results/studies/report.md
# Their samples and runs are named like the base experiment's
# (workflow/scripts/study_plan.py) and shared with it wherever they are the
# same job; their outputs go to results/studies/NAME/.


def study_run_files(wc):
    return [f"{R}/runs/{r.name}.h5" for c in sp.conditions(config, wc.study) for r in c.runs()]


rule study_plan:
    output:
        f"{S}/{{study}}/plan.json",
    params:
        py=PY,
        script=ENGINE_CONFIG,
        json=lambda wc: ec.compact(sp.plan_json(config, wc.study, f"{R}/runs")),
    log:
        f"{R}/logs/studies/{{study}}_plan.log",
    threads: 1
    resources:
        mem_mb=100,
        runtime=1,
    message:
        "Writing the plan of study {wildcards.study} -> {output}"
    shell:
        "{params.py} {params.script:q} --write {output} --doc {params.json:q} > {log} 2>&1"


rule study_analysis:
    input:
        plan=f"{S}/{{study}}/plan.json",
        runs=study_run_files,
        claims=CLAIMS,
        code=analysis_sources(),
    params:
        analysis=ANALYSIS,
        outdir=lambda wc: f"{S}/{wc.study}",
    output:
        matrix=f"{S}/{{study}}/claims_matrix.csv",
        summary=f"{S}/{{study}}/summary.csv",
        result=f"{S}/{{study}}/result.json",
        md=f"{S}/{{study}}/report.md",
        html=f"{S}/{{study}}/report.html",
    log:
        f"{R}/logs/studies/{{study}}.log",
    threads: 1
    resources:
        mem_mb=8000,
        runtime=60,
    message:
        "Checking every claim under every condition of study {wildcards.study} -> {output.matrix}"
    shell:
        "{params.analysis} study {input.plan} --claims {input.claims} --outdir {params.outdir} > {log} 2>&1"


def study_outputs(name):
    return [f"{S}/{name}/{f}" for f in ("claims_matrix.csv", "report.md", "report.html")]


rule studies_report:
    input:
        results=expand(f"{S}/{{study}}/result.json", study=STUDIES),
        loadings=expand(f"{S}/{{test}}/result.json", test=LOADING_TESTS),
        code=analysis_sources(),
    params:
        analysis=ANALYSIS,
        dirs=" ".join(f"{S}/{name}" for name in STUDIES),
        loadings=" ".join(f"{S}/{name}" for name in LOADING_TESTS),
    output:
        md=f"{S}/report.md",
        html=f"{S}/report.html",
    log:
        f"{R}/logs/studies/report.log",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    message:
        "Writing the report over the studies -> {output.md}"
    shell:
        "{params.analysis} studies-report {params.dirs} --loadings {params.loadings} --md {output.md}"
        " --html {output.html} > {log} 2>&1"
