"""The studies' reports: one per study, and one over all of them that opens
with "Which claims hold, under what" (every claim under every condition).

Rendered from blocks by report.render_markdown / render_html, like the base
report; a study's numbers are read back from its ``result.json``.
"""

import dataclasses
import json
import math
import os

from quicksand_analysis.atomic import write_text
from quicksand_analysis.claims import DECIDING
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.reports.paper import render_html, render_markdown
from quicksand_analysis.studies.agreement import CONVERGED, against_first_rows, convergence_rows
from quicksand_analysis.studies.evaluate import ClaimCell, RunNumbers, StudyResult, summary_rows, transition_rows

PAPER_TRANSITIONS = (
    "The paper: liquefaction for n >= 0.414 and temporary liquefaction for n <= 0.411 on both paths "
    "(the change between 0.414 and 0.411); no flow only for n = 0.405 under UPS (between 0.408 and 0.405).")


# ------------------------------------------------------------- persistence


def save_result(result, file):
    write_text(file, json.dumps(dataclasses.asdict(result), indent=1, default=float) + "\n")


def load_result(file):
    try:
        with open(file, encoding="utf-8") as fh:
            d = json.load(fh)
    except FileNotFoundError:
        raise AnalysisError(f"{file}: no such file (run the study first)") from None
    return StudyResult(study=d["study"], settings=d["settings"], conditions=d["conditions"],
                       runs=[RunNumbers(**r) for r in d["runs"]], cells=[ClaimCell(**c) for c in d["cells"]],
                       claims=[tuple(c) for c in d["claims"]])


# ------------------------------------------------------------------ format


def _g(v, fmt=".3g"):
    if isinstance(v, str):
        return v
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def _range(row, q, fmt=".3g", scale=1.0):
    med, lo, hi = (row[f"{q}_{s}"] for s in ("median", "min", "max"))
    if any(isinstance(v, float) and math.isnan(v) for v in (med, lo, hi)):
        return "-"
    text = format(med * scale, fmt)
    return text if row["sets"] == 1 or lo == hi else f"{text} [{lo * scale:{fmt}}-{hi * scale:{fmt}}]"


def _cell(c):
    if c.condition == CONVERGED:
        return ("yes" if c.holds else "no") + f" ({_g(c.value)})" if c.holds is not None else (
            "not converged" if c.summary.startswith("not converged") else "n/a")
    if c.holds is None:
        return "n/a"
    verdict = "yes" if c.holds else "no"
    value = _g(c.value)
    return f"{verdict} {c.held}/{c.tested} ({value})" if c.tested > 1 else f"{verdict} ({value})"


# ------------------------------------------------------------------ blocks


def extra_column(result, study):
    """(key, label, [ClaimCell]) of the study's extra matrix column, or None
    (`study`: the result's studies.Study, or None)."""
    return study.extra_column(result) if study is not None and study.extra_column is not None else None


def matrix_blocks(results, studies):
    """Claims x conditions over one or several studies (with a study's extra
    column, e.g. the rate study's at the converged rate; `studies`: name ->
    studies.Study)."""
    columns, cells = [], {}
    for r in results:
        columns += [(r, c) for c in r.conditions]
        extra = extra_column(r, studies.get(r.study))
        if extra:
            key, label, extra_cells = extra
            columns.append((r, {"key": key, "label": label}))
            cells.update({(r.study, c.claim, c.condition): c for c in extra_cells})
        cells.update({(r.study, c.claim, c.condition): c for c in r.cells})
    claims = results[0].claims
    header = ["claim"] + [c["label"] if len(results) == 1 else f"{r.study}: {c['label']}" for r, c in columns]
    rows = []
    for claim_id, _, _ in claims:
        rows.append([claim_id] + [_cell(cells[(r.study, claim_id, c["key"])])
                                  if (r.study, claim_id, c["key"]) in cells else "-" for r, c in columns])
    functions = {cid: fn for cid, _, fn in claims}
    deciding = [f"{cid}: {DECIDING.get(fn, '')}" for cid, fn in functions.items()]
    return [("table", header, rows),
            ("p", "A cell: whether the claim holds (in k of K replicate sets: it holds under the condition "
                  "when it holds in more than half), and in brackets the median over the sets of the "
                  "number that decides it:"),
            ("list", deciding)]


def failing_everywhere_blocks(results):
    """Every claim that fails under every condition, with the numbers of the
    condition that came closest (the checks' own statement of what fails)."""
    blocks = []
    for claim_id, quote, function in results[0].claims:
        cells = [c for r in results for c in r.cells if c.claim == claim_id and c.holds is not None]
        if not cells or any(c.holds for c in cells):
            continue
        values = [c.value for c in cells if not math.isnan(c.value)]
        spread = f"{min(values):.3g} to {max(values):.3g}" if values else "-"
        best = max(cells, key=lambda c: c.held / max(c.tested, 1))
        fails = best.summary.split("| FAILS:", 1)[-1].strip() if "| FAILS:" in best.summary else best.summary
        blocks.append(("p", f"{claim_id} fails under all {len(cells)} conditions: "
                            f"{DECIDING.get(function, 'its deciding number')} {spread}. "
                            f"Under {best.condition} ({best.held}/{best.tested} sets): {fails}"))
    if not blocks:
        blocks = [("p", "Every claim holds under at least one condition.")]
    return blocks


def summary_blocks(result):
    rows = summary_rows(result)
    labels = {c["key"]: c["label"] for c in result.conditions}
    table = [[labels[r["condition"]], r["path"], f"{r['porosity']:.4g}", r["sets"], r["class"],
              r["classes"] if r["sets"] > 1 else "", _range(r, "onset"), _range(r, "peak_q", ".4g", 1e-3),
              _range(r, "min_rf", ".3f"), _range(r, "min_rf_eps_dev", ".3g"), _range(r, "inertial_start", ".2g"),
              _range(r, "f_small", ".2f"), _range(r, "z_start", ".3f"), _range(r, "rattlers_start", ".3f"),
              _range(r, "fabric_start", ".3f")]
             for r in rows]
    return [("table", ["condition", "path", "porosity", "sets", "class", "classes (count)", "RF < 1 onset",
                       "peak q (kPa)", "min RF", "at eps_dev", "I at start", "f at eps_dev 5e-4",
                       "Z at start", "rattlers at start", "fabric a_d at start"], table),
            ("p", "Median over the replicate sets, their range in brackets; class: the majority class "
                  "(ties go to the more liquefiable one); RF < 1 onset '-': RF stays >= 1 in every set.")]


def agreement_items(rows, what_differs="differ"):
    """Per quantity: in how many (path, porosity) the two conditions agree
    within the replicates' scatter, and the numbers where they do not."""
    by_quantity = {}
    for r in rows:
        by_quantity.setdefault(r["quantity"], []).append(r)
    items = []
    for quantity, rs in by_quantity.items():
        ok = sum(1 for r in rs if r["agree"] is True)
        open_ = sum(1 for r in rs if r["agree"] is None)
        pairs = sorted({(r["reference"], r["other"]) for r in rs})
        between = " and ".join(pairs[0]) if len(pairs) == 1 else "; ".join(" and ".join(p) for p in pairs) + ","
        items.append(f"{quantity}: {between} agree in {ok} of {len(rs)} (path, porosity)"
                     + (f", {open_} undecided (a run stops before it)" if open_ else "")
                     + ("" if ok + open_ == len(rs) else f"; they {what_differs} for " + "; ".join(
                         f"{r['path']} n={r['porosity']:.4g} ({_g(r['at_reference'])} vs {_g(r['at_other'])}"
                         + (f", allowed {_g(r['allowed'])} by {r['basis']}" if r["quantity"] != "class" else "")
                         + ")" for r in rs if r["agree"] is False)))
    return items


VERDICT = {True: "yes", False: "no", None: "undecided"}


def agreement_table(rows):
    """One row per path, porosity and quantity; the two conditions named in
    the header when every row compares the same two, else on each row."""
    same = len({(r["reference"], r["other"]) for r in rows}) == 1
    table = [[r["path"], f"{r['porosity']:.4g}", r["quantity"]] + ([] if same else [r["reference"], r["other"]])
             + [_g(r["at_reference"]), _g(r["at_other"]), _g(r["difference"]), _g(r["allowed"]),
                VERDICT[r["agree"]], r["basis"]] for r in rows]
    names = [rows[0]["reference"], rows[0]["other"]] if same else ["faster", "slower", "at faster", "at slower"]
    return ("table", ["path", "porosity", "quantity", *names, "difference", "allowed", "agree", "by"], table)


def against_first_blocks(result, floors_key, each, what):
    """Each condition against the first listed (agreement.against_first_rows);
    `each` names one condition ("Each time step"), `what` them all ("time steps")."""
    rows = against_first_rows(result, floors_key)
    if not rows:
        return [("p", f"The comparison needs two {what} or more.")]
    blocks = [("p", f"{each} against the first listed, per path and porosity: the deciding "
                    "quantities agree when their medians over the replicate sets differ by no more than the "
                    "sets' scatter (or the floor, where they scatter less).")]
    for other in dict.fromkeys(r["other"] for r in rows):
        rs = [r for r in rows if r["other"] == other]
        blocks += [("list", agreement_items(rs)), agreement_table(rs)]
    return blocks


def convergence_blocks(result):
    rows = convergence_rows(result)
    if not rows:
        return [("p", "Convergence needs two rates or more.")]
    slowest = rows[0]["slowest"]
    stopped = [c for c in result.conditions if c.get("eps_dev_end") is not None]
    blocks = [("p", "Per quantity, the two slowest rates that decide it: a quantity has converged for a path "
                    "and porosity when their medians over the replicate sets differ by no more than the sets' "
                    "scatter (or the floor, where they scatter less)."
                    + (" Runs stopped early (" + ", ".join(c["label"] for c in stopped) + ") decide only what "
                       "lies well within their strain: the onset (one not reached by the end counts as that end "
                       "or later), the sliding fraction, a minimum RF or peak q already passed; never the class."
                       if stopped else ""))]
    blocks += [("list", agreement_items(rows, "have not converged")), agreement_table(rows)]
    # The base results (factor 1) beside the slowest rate run to the end.
    base = [c for c in result.conditions if float(c["value"]) == 1.0]
    full = [c["key"] for c in sorted(result.conditions, key=lambda c: float(c["value"]))
            if c.get("eps_dev_end") is None]
    slowest = full[0] if full else slowest
    if base and base[0]["key"] != slowest:
        from quicksand_analysis.studies.evaluate import group_runs, majority_class
        groups = group_runs(result)
        notes = []
        for (cond, path, n), runs in groups.items():
            if cond != base[0]["key"] or (slowest, path, n) not in groups:
                continue
            slow = groups[(slowest, path, n)]
            if majority_class(runs) != majority_class(slow):
                notes.append(f"{path} n={n:.4g}: {majority_class(runs)} at the base rate, "
                             f"{majority_class(slow)} at {slowest}")
        blocks.append(("p", "The base results (the paper's rate) beside the slowest rate: "
                            + ("; ".join(notes) + " (not converged in class)." if notes
                               else "the same class in every run.")))
    return blocks


def transition_blocks(result):
    rows = transition_rows(result)
    labels = {c["key"]: c["label"] for c in result.conditions}
    table = [[labels[r["condition"]], r["path"], f"{r['looser']:.4g} ({r['looser_class']})",
              f"{r['denser']:.4g} ({r['denser_class']})", r["sets"]] for r in rows]
    return [("table", ["condition", "path", "looser side", "denser side", "sets"], table),
            ("p", "Where the majority class changes between adjacent porosities (loosest first). "
                  + PAPER_TRANSITIONS)]


def study_blocks(result, study, figures):
    """The report of one study (`study`: its studies.Study)."""
    blocks = [("h2", f"Study: {result.study}"),
              ("p", f"Varied: {study.axis}. Conditions: "
                    + ", ".join(c["label"] for c in result.conditions) + "; "
                    f"{len(result.runs)} runs.")]
    blocks += [("h3", "Which claims hold, under what")] + matrix_blocks([result], {study.name: study})
    blocks += [("h3", "Runs by condition")] + summary_blocks(result)
    for heading, section in study.sections:
        blocks += [("h3", heading)] + section(result)
    blocks += [("figure", png, caption) for png, caption in figures]
    return blocks


def write_study_report(result, study, figures, md, html):
    blocks = [("h1", f"quicksand study: {result.study}")] + study_blocks(result, study, figures)
    _write(blocks, md, html)


def write_combined_report(results, studies, figures_by_study, md, html, beyond=()):
    """All studies (`studies`: name -> studies.Study, in the reports' order):
    the matrix over every condition first, then each study, then the tests
    beyond the paper (their report blocks)."""
    results = sorted(results, key=lambda r: list(studies).index(r.study))
    blocks = [("h1", "Which of Gong (2015)'s claims hold, and under what"),
              ("p", "Every claim of paper/claims.yaml checked under every condition of every study "
                    "(each study varies the base experiment along one axis)."),
              ("h2", "Which claims hold, under what")] + matrix_blocks(results, studies)
    blocks += [("h2", "Claims that fail under every condition")] + failing_everywhere_blocks(results)
    for r in results:
        blocks += study_blocks(r, studies[r.study], figures_by_study.get(r.study, []))
    if beyond:
        blocks += [("h1", "Beyond the paper: cyclic and drained loading")] + list(beyond)
    _write(blocks, md, html)


def _write(blocks, md, html):
    if md:
        write_text(md, render_markdown(blocks, os.path.dirname(os.path.abspath(md))))
    if html:
        write_text(html, render_html(blocks))

