"""The loading tests beyond the paper (cyclic, drained): one module each,
registered here.

A loading test runs another loading than the paper's strain paths on the
samples, and has a report of its own. Its module holds all of it: its runs
(``runs``, in the workflow's run vocabulary, as a study's conditions), the
engine's control, stop and output of a run (``loading``), what a run does
for the job's message (``describe``), extra plan entries (``plan_extra``),
its analysis of the plan into tables and figures (``analyze``), the run
result's type and its report blocks. Adding one is its module, a line in
``LOADING_TESTS`` and its config section in the workflow's schema: the
workflow's target (``NAME``), the CLI (``NAME PLAN.json``) and the reports
read this table.
"""

from __future__ import annotations

import dataclasses
from typing import Callable


def _no_extra(config, names, runs_dir):
    return {}


@dataclasses.dataclass(frozen=True)
class LoadingTest:
    name: str
    title: str               # the report's title
    target: str              # what `snakemake -j2 NAME` gives, one line
    paths: tuple             # the run-name codes of its paths (e.g. CTX, CPS)
    runs: Callable           # (config, names) -> [names.RunSpec]
    loading: Callable        # (config, run) -> {"control", "stop", "output"} of the engine's run JSON
    describe: Callable       # (config, run) -> what the run does
    meta: Callable           # (run, doc) -> the run's identity in the JSON's meta
    analyze: Callable        # (plan, settings, outdir, write_csv) -> (results, figures)
    result_type: Callable    # one run's result (a dataclass) from its fields, as result.json keeps them
    blocks: Callable         # (results, settings, figures) -> report blocks
    plan_extra: Callable = _no_extra  # (config, names, runs_dir) -> more of the plan


def _registry():
    from quicksand_analysis.loading_tests import cyclic, drained

    return {t.name: t for t in (cyclic.TEST, drained.TEST)}


def __getattr__(name):
    """LOADING_TESTS (name -> LoadingTest, in the reports' order), built on
    first use: the package's analysis modules import without the tests."""
    if name == "LOADING_TESTS":
        globals()["LOADING_TESTS"] = _registry()
        return globals()["LOADING_TESTS"]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
