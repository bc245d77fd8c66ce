"""Command line: ``python3 -m quicksand_analysis SUBCOMMAND`` (PYTHONPATH=analysis).

Subcommands::

  onsets RUN.h5 [RUN.h5 ...] -o onsets.csv [--intervals rf_intervals.csv] [--smooth 2e-4]
  figures RUN.h5 [RUN.h5 ...] --outdir DIR
  report RUN.h5 [RUN.h5 ...] [--onsets onsets.csv] --claims paper/claims.yaml
         --figures DIR --md report.md --html report.html [--smooth W]
  check-order onsets.csv
  same-results DIR_A DIR_B [--under samples runs ...]
  study PLAN.json --claims paper/claims.yaml --outdir DIR [--smooth W]
  studies-report DIR [DIR ...] --md report.md --html report.html
  cyclic PLAN.json --outdir DIR     N_L table, figures, report of cyclic runs
  drained PLAN.json --outdir DIR    table, figure, report of drained runs
  xdmf RUN.h5 [-o RUN.xdmf] [--time eps_dev|time]
  force-chains RUN.h5 [--snapshot K ... | --at start|rf_min|end ...] -o PNG
         [--slice-axis y] [--slice-width 2] [--smooth W]

Exit codes: 0 success; 1 check-order found a violation, or same-results a
difference (one line on stderr naming it); 2 bad input (one line on stderr, no traceback); 3 internal
error (one line; set QUICKSAND_DEBUG=1 for the traceback). Every output is
written atomically.
"""

import argparse
import os
import sys

from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.runs.smoothing import DEFAULT_WINDOW

PROG = "quicksand_analysis"


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line usage error (exit 2)."""

    def error(self, message):
        raise AnalysisError(f"{self.prog}: {message} (see --help)")


def _window(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be finite and >= 0, got {text}")
    return value


def cmd_onsets(args):
    from quicksand_analysis.atomic import write_text
    from quicksand_analysis.runs.io import read_runs
    from quicksand_analysis.runs.summary import analysis_table, analyze_runs, intervals_table, table_to_csv

    analyses = analyze_runs(read_runs(args.runs), args.smooth)
    intervals = args.intervals or os.path.join(os.path.dirname(args.output), "rf_intervals.csv")
    write_text(intervals, table_to_csv(intervals_table(analyses)))
    try:
        write_text(args.output, table_to_csv(analysis_table(analyses)))
    except BaseException:
        os.remove(intervals)  # (the two tables together or neither: no partial output)
        raise
    return 0


def cmd_figures(args):
    from quicksand_analysis.figures.paper import make_figures
    from quicksand_analysis.runs.io import read_runs

    make_figures(read_runs(args.runs), args.outdir)
    return 0


def cmd_report(args):
    from quicksand_analysis.claims import evaluate_claims, load_claims
    from quicksand_analysis.runs.io import read_runs
    from quicksand_analysis.reports.paper import write_report
    from quicksand_analysis.runs.summary import (analysis_table, analyze_runs,
                                                compare_tables, read_table, table_smoothing)

    if not (args.md or args.html):
        raise AnalysisError("report: give --md and/or --html")
    load_claims(args.claims)                  # fail early on a bad claims file
    runs = read_runs(args.runs)
    window = args.smooth
    given = None
    if args.onsets:
        given = read_table(args.onsets)
        csv_window = table_smoothing(given, args.onsets)
        if window is not None and window != csv_window:
            raise AnalysisError(f"{args.onsets}: made with --smooth {csv_window:g}, "
                                f"report asked for {window:g}")
        window = csv_window
    window = DEFAULT_WINDOW if window is None else window
    analyses = analyze_runs(runs, window)
    if given is not None:
        compare_tables(analysis_table(analyses), given, args.onsets)
    results = evaluate_claims(analyses, args.claims)
    write_report(analyses, results, args.figures, args.md, args.html, window,
                 force_chains_dir=args.force_chains)
    return 0


def cmd_check_order(args):
    from quicksand_analysis.runs.order_check import order_summary, order_violations
    from quicksand_analysis.runs.summary import read_table

    table = read_table(args.onsets)
    violations = order_violations(table)
    if violations:
        extra = f" (+{len(violations) - 1} more)" if len(violations) > 1 else ""
        print(f"{PROG}: check-order: {violations[0]}{extra}", file=sys.stderr)
        return 1
    print(order_summary(table))
    return 0


def cmd_same_results(args):
    from quicksand_analysis.same_results import differences

    found = differences(args.dir_a, args.dir_b, args.under)
    if found:
        extra = f" (+{len(found) - 1} more)" if len(found) > 1 else ""
        print(f"{PROG}: same-results: {found[0]}{extra}", file=sys.stderr)
        return 1
    print(f"{args.dir_a} and {args.dir_b}: the same results")
    return 0


def _write_csv(file, rows, columns=None):
    import pandas as pd

    from quicksand_analysis.atomic import write_text
    write_text(file, pd.DataFrame(rows, columns=columns).to_csv(index=False))


def cmd_study(args):
    from quicksand_analysis.claims import load_claims
    from quicksand_analysis.studies import STUDIES
    from quicksand_analysis.studies.evaluate import (MATRIX_COLUMNS, derived_matrix_rows, evaluate_study,
                                                    load_plan, matrix_rows, summary_rows)
    from quicksand_analysis.figures.studies import write_study_figures
    from quicksand_analysis.reports.studies import extra_column, save_result, write_study_report

    load_claims(args.claims)
    plan = load_plan(args.plan)
    result = evaluate_study(plan, args.claims, args.smooth)
    out = args.outdir
    os.makedirs(out, exist_ok=True)
    if result.study not in STUDIES:
        raise AnalysisError(f"{args.plan}: unknown study {result.study!r}; the studies are {', '.join(STUDIES)}")
    study = STUDIES[result.study]
    extra = extra_column(result, study)
    extra_rows = derived_matrix_rows(result, extra[1], extra[2]) if extra else []
    _write_csv(os.path.join(out, "claims_matrix.csv"), matrix_rows(result) + extra_rows, list(MATRIX_COLUMNS))
    _write_csv(os.path.join(out, "summary.csv"), summary_rows(result))
    for name, rows in study.tables(result).items():
        _write_csv(os.path.join(out, name), rows)
    figures = write_study_figures(study.figures, result, os.path.join(out, "figures"))
    save_result(result, os.path.join(out, "result.json"))
    write_study_report(result, study, figures, os.path.join(out, "report.md"), os.path.join(out, "report.html"))
    return 0


def _loading_plan(file, test):
    from quicksand_analysis.studies.evaluate import read_plan_json

    plan = read_plan_json(file)
    if not isinstance(plan, dict) or plan.get("study") != test or not isinstance(plan.get("runs"), list):
        raise AnalysisError(f"{file}: not a {test} plan (keys study = {test!r}, runs)")
    return plan


def cmd_loading_test(args):
    import dataclasses

    from quicksand_analysis.reports.loading import save_loading_result, write_loading_report
    from quicksand_analysis.loading_tests import LOADING_TESTS

    test = LOADING_TESTS[args.command]
    plan = _loading_plan(args.plan, test.name)
    settings = plan.get("settings") or {}
    out = args.outdir
    os.makedirs(out, exist_ok=True)
    results, figures = test.analyze(plan, settings, out, _write_csv)
    _write_csv(os.path.join(out, "runs.csv"), [dataclasses.asdict(r) for r in results])
    save_loading_result(test.name, settings, results, figures, os.path.join(out, "result.json"))
    write_loading_report(test.title, test.blocks(results, settings, figures), os.path.join(out, "report.md"),
                         os.path.join(out, "report.html"))
    return 0


def cmd_studies_report(args):
    from quicksand_analysis.reports.studies import load_result, write_combined_report

    results, figures = [], {}
    for d in args.dirs:
        r = load_result(os.path.join(d, "result.json"))
        results.append(r)
        fig_dir = os.path.join(d, "figures")
        figures[r.study] = [(os.path.join(fig_dir, f), f[:-4]) for f in sorted(os.listdir(fig_dir))
                            if f.endswith(".png")] if os.path.isdir(fig_dir) else []
    from quicksand_analysis.loading_tests import LOADING_TESTS
    from quicksand_analysis.reports.loading import load_loading_result
    from quicksand_analysis.studies import STUDIES

    beyond = [block for d in args.loadings
              for block in load_loading_result(os.path.join(d, "result.json"), LOADING_TESTS)[1]]
    write_combined_report(results, STUDIES, figures, args.md, args.html, beyond)
    return 0


def cmd_xdmf(args):
    from quicksand_analysis.figures.xdmf import write_xdmf

    xdmf, companion = write_xdmf(args.run, args.output, args.time)
    print(f"{xdmf} (+ {companion})")
    return 0


def cmd_force_chains(args):
    from quicksand_analysis.figures.force_chains import render_force_chains

    if args.snapshot is not None:
        selections = [("number", k) for k in args.snapshot]
    else:
        selections = [("state", s) for s in (args.at or ("start", "rf_min", "end"))]
    render_force_chains(args.run, args.output, selections, axis=args.slice_axis,
                        width=args.slice_width, window=args.smooth)
    return 0


def _positive(text):
    value = _window(text)
    if value == 0:
        raise argparse.ArgumentTypeError("must be > 0")
    return value


def build_parser():
    parser = _Parser(prog=f"python3 -m {PROG}",
                     description="Analysis of quicksand DEM run files (Gong 2015 reproduction).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("onsets", help="RF<1 onsets and classes of runs -> CSV")
    p.add_argument("runs", nargs="+", metavar="RUN.h5")
    p.add_argument("-o", "--output", required=True, metavar="onsets.csv")
    p.add_argument("--intervals", metavar="rf_intervals.csv",
                   help="the RF < 1 intervals, one row each (default: rf_intervals.csv beside -o)")
    p.add_argument("--smooth", type=_window, default=DEFAULT_WINDOW, metavar="W",
                   help=f"moving-average width in eps_dev (default {DEFAULT_WINDOW:g}; 0 = raw)")
    p.set_defaults(func=cmd_onsets)

    p = sub.add_parser("figures", help="Figures 1-7 (PNG + PDF) into a directory")
    p.add_argument("runs", nargs="+", metavar="RUN.h5")
    p.add_argument("--outdir", required=True, metavar="DIR")
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("report", help="comparison report (Markdown + self-contained HTML)")
    p.add_argument("runs", nargs="+", metavar="RUN.h5")
    p.add_argument("--onsets", metavar="onsets.csv",
                   help="onset table to use; must match the run files (its smoothing is used)")
    p.add_argument("--claims", required=True, metavar="claims.yaml")
    p.add_argument("--figures", required=True, metavar="DIR", help="output dir of 'figures'")
    p.add_argument("--md", metavar="report.md")
    p.add_argument("--html", metavar="report.html")
    p.add_argument("--smooth", type=_window, default=None, metavar="W",
                   help="smoothing width when no --onsets is given "
                        f"(default {DEFAULT_WINDOW:g})")
    p.add_argument("--force-chains", metavar="DIR", default=None,
                   help="where the force-chain PNGs go (default: force_chains/ next to "
                        "--md, else next to --html)")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("check-order", help="exit 1 unless RF<1 onsets are ordered by porosity")
    p.add_argument("onsets", metavar="onsets.csv")
    p.set_defaults(func=cmd_check_order)

    from quicksand_analysis.same_results import DEFAULT_UNDER
    p = sub.add_parser("same-results", help="exit 1 unless two results directories hold the same "
                                            "samples, runs and tables (wall-clock fields aside)")
    p.add_argument("dir_a", metavar="DIR_A")
    p.add_argument("dir_b", metavar="DIR_B")
    p.add_argument("--under", nargs="+", default=list(DEFAULT_UNDER), metavar="SUBDIR",
                   help=f"subdirectories compared (default: {' '.join(DEFAULT_UNDER)}; "
                        "onsets.csv at the top is compared too)")
    p.set_defaults(func=cmd_same_results)

    p = sub.add_parser("study", help="a study's claims matrix, tables, figures and report from its plan")
    p.add_argument("plan", metavar="PLAN.json")
    p.add_argument("--claims", required=True, metavar="claims.yaml")
    p.add_argument("--outdir", required=True, metavar="DIR")
    p.add_argument("--smooth", type=_window, default=DEFAULT_WINDOW, metavar="W",
                   help=f"moving-average width in eps_dev (default {DEFAULT_WINDOW:g})")
    p.set_defaults(func=cmd_study)

    p = sub.add_parser("studies-report", help="one report over several studies (their output directories)")
    p.add_argument("dirs", nargs="+", metavar="DIR")
    p.add_argument("--loadings", nargs="*", default=[], metavar="DIR",
                   help="output directories of the cyclic and drained tests, reported after the studies")
    p.add_argument("--md", required=True, metavar="report.md")
    p.add_argument("--html", required=True, metavar="report.html")
    p.set_defaults(func=cmd_studies_report)

    from quicksand_analysis.loading_tests import LOADING_TESTS
    for test in LOADING_TESTS.values():
        p = sub.add_parser(test.name, help=test.target)
        p.add_argument("plan", metavar="PLAN.json", help="the workflow's plan: {study, settings, runs, ...}")
        p.add_argument("--outdir", required=True, metavar="DIR")
        p.set_defaults(func=cmd_loading_test)

    p = sub.add_parser("xdmf", help="XDMF sidecar of a run file's snapshots (for ParaView)")
    p.add_argument("run", metavar="RUN.h5")
    p.add_argument("-o", "--output", metavar="RUN.xdmf",
                   help="default: RUN.xdmf next to the run file (companion RUN.contacts.h5)")
    p.add_argument("--time", choices=("eps_dev", "time"), default="eps_dev",
                   help="what ParaView's time axis is (default eps_dev)")
    p.set_defaults(func=cmd_xdmf)

    from quicksand_analysis.runs.snapshots import STATES
    p = sub.add_parser("force-chains", help="force-chain picture of a slice (PNG)")
    p.add_argument("run", metavar="RUN.h5")
    which = p.add_mutually_exclusive_group()
    which.add_argument("--snapshot", type=int, nargs="+", metavar="K",
                       help="snapshot number(s) NNNNN, one panel each")
    which.add_argument("--at", choices=STATES, nargs="+", metavar="STATE",
                       help="start, rf_min (closest to the RF minimum of the series) and/or "
                            "end, one panel each (default: all three)")
    p.add_argument("-o", "--output", required=True, metavar="PNG")
    p.add_argument("--slice-axis", choices=("x", "y", "z"), default="y",
                   help="normal of the slice (default y)")
    p.add_argument("--slice-width", type=_positive, default=2.0, metavar="D",
                   help="slice thickness in mean diameters (default 2)")
    p.add_argument("--smooth", type=_window, default=DEFAULT_WINDOW, metavar="W",
                   help=f"RF smoothing for rf_min (default {DEFAULT_WINDOW:g}, as the report)")
    p.set_defaults(func=cmd_force_chains)
    return parser


def main(argv=None):
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except AnalysisError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"{PROG}: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug, not bad input: still one line unless debugging
        if os.environ.get("QUICKSAND_DEBUG"):
            raise
        print(f"{PROG}: internal error: {type(exc).__name__}: {exc} "
              "(set QUICKSAND_DEBUG=1 for a traceback)", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
