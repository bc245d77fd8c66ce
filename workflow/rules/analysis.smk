# Analysis of all runs with the analysis package (analysis/quicksand_analysis).
# Runs are listed path by path, porosity by porosity, in config order.

rule onsets:
    input:
        runs=RUNS,
        code=analysis_sources(),
    params:
        analysis=ANALYSIS,
    output:
        onsets=ONSETS,
        intervals=RF_INTERVALS,
    log:
        f"{R}/logs/analysis/onsets.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    message:
        f"Finding the RF < 1 onsets of {len(RUNS)} runs -> {{output.onsets}}, {{output.intervals}}"
    shell:
        "{params.analysis} onsets {input.runs} -o {output.onsets} --intervals {output.intervals} > {log} 2>&1"


rule figures:
    input:
        runs=RUNS,
        code=analysis_sources(),
    params:
        analysis=ANALYSIS,
    output:
        directory(FIGURES),
    log:
        f"{R}/logs/analysis/figures.log",
    threads: 1
    resources:
        mem_mb=4000,
        runtime=30,
    message:
        f"Drawing the paper's figures from {len(RUNS)} runs -> {{output}}/"
    shell:
        "{params.analysis} figures {input.runs} --outdir {output} > {log} 2>&1"


rule check_order:
    input:
        onsets=ONSETS,
        code=analysis_sources(),
        # after the report, so that a failed check still leaves the report (which
        # shows the failing claim) before the workflow stops with an error
        report=REPORT_MD,
    params:
        analysis=ANALYSIS,
    output:
        ORDER_OK,
    log:
        f"{R}/logs/analysis/check_order.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    message:
        "Checking the order of the RF < 1 onsets in {input.onsets} -> {output}"
    shell:
        # the marker holds the check's output and exists only if the check passed
        "{params.analysis} check-order {input.onsets} > {log} 2>&1 && cp {log} {output}"
