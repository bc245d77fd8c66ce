"""The studies' registry (analysis/quicksand_analysis/studies/) is the one
table the workflow, the CLI and the reports read: every registered study has
its schema entry, its row in README's table of targets, a workflow target,
figures and a report section; every claim check declares its deciding
number."""

import os

import pytest
import yaml

from quicksand_analysis import claims
from quicksand_analysis.studies import STUDIES
from quicksand_analysis.studies.evaluate import evaluate_study
from quicksand_analysis.figures.studies import write_study_figures
from quicksand_analysis.reports.studies import write_study_report
from test_studies import CLAIMS, ROOT, plan, sets  # noqa: F401  (sets: the replicate sets' fixture)
from test_workflow import snakemake, wf  # noqa: F401  (wf: a copy of the workflow)

SCHEMA = os.path.join(ROOT, "workflow", "schemas", "config.schema.yaml")


def test_every_study_has_its_schema_entry_and_readme_row():
    with open(SCHEMA, encoding="utf-8") as fh:
        studies = yaml.safe_load(fh)["properties"]["studies"]["properties"]
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as fh:
        readme = fh.read()
    for name in STUDIES:
        assert name in studies, f"study {name}: no studies.{name} in the schema"
        assert f"| `study_{name}` |" in readme, f"study {name}: no row in README's table of study targets"


def test_every_study_is_a_workflow_target(wf):  # noqa: F811
    listed = snakemake(wf, "-l").stdout.split()
    for name in STUDIES:
        assert f"study_{name}" in listed


@pytest.mark.parametrize("name", list(STUDIES))
def test_every_study_draws_its_figures_and_writes_its_report_sections(name, sets, tmp_path):  # noqa: F811
    result = evaluate_study(plan(name, [("a", 1.0, [sets["ok1"], sets["ok2"]]),
                                        ("b", 0.5, [sets["ok3"], sets["late"]])]), CLAIMS)
    figures = write_study_figures(STUDIES[name].figures, result, str(tmp_path / "figures"))
    assert figures and all(os.path.exists(png) for png, _ in figures)
    md = tmp_path / "report.md"
    write_study_report(result, STUDIES[name], figures, str(md), None)
    text = md.read_text()
    assert f"Study: {name}" in text and STUDIES[name].axis in text
    for heading, _ in STUDIES[name].sections:
        assert heading in text
    for file, rows in STUDIES[name].tables(result).items():
        assert rows, f"study {name}: {file} has no rows"


def test_every_claim_declares_its_deciding_number():
    used = {c["check"]["function"] for c in claims.load_claims(CLAIMS)[1]}
    assert used <= set(claims.CHECKS)
    for name in claims.CHECKS:
        assert claims.DECIDING.get(name, "").strip(), f"check {name} says nothing of its deciding number"


def test_a_check_without_a_deciding_number_is_refused():
    with pytest.raises(TypeError, match="deciding number"):
        claims.check(deciding="  ")
    with pytest.raises(TypeError):
        claims.check()(lambda analyses: None)  # (the keyword is required)


def test_every_loading_test_has_its_schema_entry_target_and_cli(wf):  # noqa: F811
    from quicksand_analysis.__main__ import build_parser
    from quicksand_analysis.loading_tests import LOADING_TESTS

    with open(SCHEMA, encoding="utf-8") as fh:
        sections = yaml.safe_load(fh)["properties"]
    listed = snakemake(wf, "-l").stdout.split()
    commands = build_parser()._subparsers._group_actions[0].choices
    codes = [code for t in LOADING_TESTS.values() for code in t.paths]
    assert len(codes) == len(set(codes)), "two loading tests share a run-name code"
    for name, test in LOADING_TESTS.items():
        assert name in sections, f"loading test {name}: no {name}: section in the schema"
        assert name in listed, f"loading test {name}: no workflow target"
        assert name in commands, f"loading test {name}: no CLI subcommand"
        assert test.title and test.target
