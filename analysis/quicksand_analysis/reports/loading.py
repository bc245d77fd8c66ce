"""The report sections of the tests beyond the paper: cyclic resistance
(results/studies/cyclic/) and the drained response (results/studies/drained/).

Each test's numbers are saved in its ``result.json`` (read back by the report
over all studies) and written as CSV tables; the statements are decided on
the measured N_L, never assumed:

* N_L falls with CSR: for each porosity, the median N_L (the first of the
  strain and p' criteria; a run that met neither counts as at least the
  cycles it was followed to) does not rise from one CSR to the next larger;
* N_L falls with porosity: at each CSR tested on two porosities or more, the
  looser sample's median N_L is not above the denser one's;
* the first RF < 1 before, with (within a quarter cycle) or after the
  first liquefaction criterion, counted over the runs.
"""

import dataclasses
import json
import math
import os

import numpy as np

from quicksand_analysis.atomic import write_text
from quicksand_analysis.loading_tests.cyclic_analysis import CRITERIA, SAME_CYCLE, summary_rows
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.reports.paper import render_html, render_markdown

KPA = 1e-3


def _g(v, fmt=".3g"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, fmt)


def first_liquefaction(r):
    """(N_L by the first of the strain and p' criteria, met?)."""
    met = [x for x in (r.n_l_strain, r.n_l_p) if not math.isnan(x)]
    return (min(met), True) if met else (r.n_end, False)


def _median_first(runs):
    values = [first_liquefaction(r) for r in runs]
    return float(np.median([v for v, _ in values])), all(m for _, m in values)


def _groups(results):
    out = {}
    for r in results:
        out.setdefault((r.porosity, r.csr), []).append(r)
    return out


def trend_with_csr(results):
    """[(porosity, holds: bool|None, text)]: N_L does not rise with CSR."""
    groups = _groups(results)
    out = []
    for n in sorted({r.porosity for r in results}, reverse=True):
        csrs = sorted(c for (p, c) in groups if p == n)
        medians = [(c, *_median_first(groups[(n, c)])) for c in csrs]
        text = ", ".join(f"CSR {c:g}: {_g(m)}{'' if met else '+'}" for c, m, met in medians)
        if len(medians) < 2:
            out.append((n, None, text))
            continue
        holds = True
        for (c0, m0, met0), (c1, m1, met1) in zip(medians, medians[1:]):
            # A larger CSR liquefying later contradicts the trend only where it
            # was met (a censored larger-CSR value is only a lower bound).
            if met1 and m1 > m0 + 1e-9:
                holds = False
        out.append((n, holds, text))
    return out


def trend_with_porosity(results):
    """[(csr, holds: bool|None, text)]: looser samples liquefy no later."""
    groups = _groups(results)
    out = []
    for c in sorted({r.csr for r in results}):
        ns = sorted((p for (p, cc) in groups if cc == c), reverse=True)  # loosest first
        medians = [(n, *_median_first(groups[(n, c)])) for n in ns]
        text = ", ".join(f"n {n:.3f}: {_g(m)}{'' if met else '+'}" for n, m, met in medians)
        if len(medians) < 2:
            out.append((c, None, text))
            continue
        holds = all(not (met0 and m0 > m1 + 1e-9) for (_, m0, met0), (_, m1, _) in zip(medians, medians[1:]))
        out.append((c, holds, text))
    return out


def rf_order_counts(results):
    counts = {"before": 0, "with": 0, "after": 0, "starts below": 0}
    for r in results:
        if r.rf_order:
            counts[r.rf_order] += 1
    return counts


def _verdict(holds):
    return "undetermined (one value)" if holds is None else ("yes" if holds else "no")


def cyclic_blocks(results, settings, figures):
    da = float((settings.get("liquefaction") or {}).get("double_amplitude", 0.05))
    p_ratio = float((settings.get("liquefaction") or {}).get("p_ratio", 0.05))
    blocks = [("h2", "Cyclic resistance (cyclic undrained tests)"),
              ("p", f"Constant-volume cyclic {settings.get('path', 'triaxial')} tests, the axial strain rate "
                    f"({_g(float(settings.get('rate', 1e-5)))} 1/s) reversed at q = +-q_cyc = +-2 CSR p'_0, "
                    f"followed to {settings.get('max_cycles', 30)} cycles at most. N counts the cycles of the "
                    "triangular stress command (the first loading to +q_cyc is a quarter cycle). N_L by "
                    f"double-amplitude axial strain {100 * da:g} %, by p' below {100 * p_ratio:g} % of p'_0, and "
                    "the first RF < 1 (RF averaged over 5 outputs); '-' where a run did not meet it, "
                    "'+' a lower bound (the cycles it was followed to).")]
    if not results:
        return blocks + [("p", "No cyclic runs in the config (cyclic.porosities and cyclic.csr).")]
    rows = []
    for s in summary_rows(results):
        cells = [f"{s['porosity']:.3f}", _g(s["csr"]), str(s["replicates"])]
        for c in CRITERIA:
            k = s[f"n_l_{c}_met"]
            cells.append("-" if k == 0 else f"{_g(s[f'n_l_{c}_median'])} [{_g(s[f'n_l_{c}_min'])}-"
                                            f"{_g(s[f'n_l_{c}_max'])}] ({k}/{s['replicates']})")
        cells.append(_g(s["n_end_min"]))
        rows.append(cells)
    blocks += [("h3", "N_L by porosity and CSR (median [min-max] (replicates that met it))"),
               ("table", ["porosity", "CSR", "runs", "N_L strain", "N_L p'", "first RF < 1", "followed to N"],
                rows)]
    blocks += [("h3", "Does N_L fall with CSR?"),
               ("list", [f"n = {n:.3f}: {_verdict(h)} (median N_L {t})" for n, h, t in trend_with_csr(results)]),
               ("h3", "Does N_L fall with porosity (looser liquefies sooner)?"),
               ("list", [f"CSR {c:g}: {_verdict(h)} ({t})" for c, h, t in trend_with_porosity(results)])]
    counts = rf_order_counts(results)
    blocks += [("h3", "The first RF < 1 against liquefaction"),
               ("p", f"Over {sum(counts.values())} runs where either was met: RF < 1 first came before the first "
                     f"liquefaction criterion in {counts['before']}, with it (within {SAME_CYCLE:g} cycles) in "
                     f"{counts['with']}, after it in {counts['after']}; RF was below 1 from the start in "
                     f"{counts['starts below']}.")]
    flow = sorted({(r.porosity, r.csr) for r in results if r.first_loading_flow})
    if flow:
        blocks.append(("p", "Flow in the first loading (q never reached q_cyc: liquefied before N = 0.25): "
                            + ", ".join(f"n {n:.3f} at CSR {c:g}" for n, c in flow) + "."))
    runs = [[f"{r.porosity:.3f}", str(r.replicate), _g(r.csr), _g(r.q_cyc * KPA), _g(r.n_l_strain), _g(r.n_l_p),
             _g(r.n_l_rf), r.rf_order or "-", _g(r.n_end), f"{r.steps:,}", _g(r.wall_seconds, ".0f")]
            for r in sorted(results, key=lambda r: (-r.porosity, r.csr, r.replicate))]
    blocks += [("h3", "Every run"),
               ("table", ["porosity", "replicate", "CSR", "q_cyc (kPa)", "N_L strain", "N_L p'", "first RF < 1",
                          "RF order", "followed to N", "steps", "wall (s)"], runs)]
    blocks += [("figure", png, caption) for png, caption in figures]
    return blocks


def drained_blocks(results, settings, figures):
    blocks = [("h2", "Drained response (drained triaxial compression)"),
              ("p", "The lateral effective stress held by the servo, the axial strain rate constant; eps_v "
                    "compression positive (negative: dilation). Friction angles asin((s1 - s3) / (s1 + s3)); "
                    "end values over the last 10 % of the axial strain.")]
    if not results:
        return blocks + [("p", "No drained runs in the config (drained.porosities).")]
    rows = [[f"{r.porosity:.3f}", str(r.replicate), _g(r.lateral_stress * KPA), _g(r.peak_q * KPA),
             _g(100 * r.peak_axial_strain), _g(r.peak_friction_deg), _g(r.end_friction_deg), _g(r.end_q_over_p),
             _g(100 * r.max_contraction), _g(100 * r.end_eps_v), _g(r.end_dilatancy), _g(100 * r.axial_strain_end),
             f"{r.steps:,}", _g(r.wall_seconds, ".0f")]
            for r in sorted(results, key=lambda r: (-r.porosity, r.replicate))]
    blocks.append(("table", ["porosity", "replicate", "lateral (kPa)", "peak q (kPa)", "e_a at peak (%)",
                             "peak phi (deg)", "end phi (deg)", "end q/p'", "max contraction (%)", "end eps_v (%)",
                             "end dilatancy -deps_v/de_a", "e_a end (%)", "steps", "wall (s)"], rows))
    blocks += [("figure", png, caption) for png, caption in figures]
    return blocks


# ------------------------------------------------------------- persistence

def save_loading_result(test, settings, results, figures, file):
    doc = {"test": test, "settings": settings, "runs": [dataclasses.asdict(r) for r in results],
           "figures": [[os.path.basename(p), c] for p, c in figures]}
    write_text(file, json.dumps(doc, indent=1, default=float) + "\n")


def load_loading_result(file, tests):
    """(test, blocks) of a saved loading test's result (figures beside it);
    `tests`: name -> loading_tests.LoadingTest."""
    try:
        with open(file, encoding="utf-8") as fh:
            d = json.load(fh)
    except FileNotFoundError:
        raise AnalysisError(f"{file}: no such file (run the test first)") from None
    test = tests[d["test"]]
    fig_dir = os.path.join(os.path.dirname(file), "figures")
    figures = [(os.path.join(fig_dir, name), caption) for name, caption in d["figures"]]
    return d["test"], test.blocks([test.result_type(**r) for r in d["runs"]], d["settings"], figures)


def write_loading_report(title, blocks, md, html):
    blocks = [("h1", title)] + blocks
    write_text(md, render_markdown(blocks, os.path.dirname(os.path.abspath(md))))
    write_text(html, render_html(blocks))
