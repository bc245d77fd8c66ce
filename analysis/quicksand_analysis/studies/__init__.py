"""The studies: one module each, registered here.

A study varies the base experiment along one axis. Its module holds all of
it: what it varies (``axis``), its conditions and their runs (``conditions``,
read by the workflow), and what the analysis makes of them beside the claims
matrix and the summary every study gets (``figures``, ``tables``, report
``sections``, an ``extra_column`` of the claims matrix). Adding a study is
its module, a line in ``STUDIES`` below and its entry under ``studies:`` in
the workflow's schema: the workflow's target (``study_NAME``), the CLI and
the reports read this table.

``conditions(config, names)`` gets the workflow's run vocabulary as
``names`` (workflow/scripts/study_plan.py: RunSpec, SampleSpec, Condition,
replicate_sets, ...), so that this package does not import the workflow's
code; it runs in the workflow's process, so a study module imports its
plotting and analysis code inside the functions that use it.
"""

from __future__ import annotations

import dataclasses
from typing import Callable


def _none(result):
    return {}


@dataclasses.dataclass(frozen=True)
class Study:
    name: str
    axis: str                     # what the study varies, for the reports
    target: str                   # what `snakemake -j2 study_NAME` gives, one line
    conditions: Callable          # (config, names) -> [names.Condition]
    figures: Callable             # (result) -> {stem: matplotlib figure}
    tables: Callable = _none      # (result) -> {file name: rows}, beside claims_matrix.csv and summary.csv
    sections: tuple = ()          # ((heading, blocks(result)), ...): report sections after the summary
    extra_column: Callable | None = None  # (result) -> (key, label, [ClaimCell]): another matrix column
    extra_porosities: bool = False  # runs studies.extra_porosities beside the base porosities


def _registry():
    from quicksand_analysis.studies import preparation, rate, replicates, sweep, tangential, timestep

    return {s.name: s for s in (rate.STUDY, replicates.STUDY, tangential.STUDY, preparation.STUDY,
                                timestep.STUDY, sweep.STUDY)}


def __getattr__(name):
    """STUDIES (name -> Study, in the reports' order), built on first use: the
    package's own modules (evaluate, agreement) import without the studies."""
    if name == "STUDIES":
        globals()["STUDIES"] = _registry()
        return globals()["STUDIES"]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
