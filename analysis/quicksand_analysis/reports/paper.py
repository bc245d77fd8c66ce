"""The comparison report: Markdown (figures linked) and self-contained HTML.

Both are rendered from one list of blocks, so they say the same thing. The
HTML embeds the PNG figures as base64 data URIs and uses inline CSS only:
it needs no network to build or to open.
"""

import base64
import html
import os

from quicksand_analysis import __version__
from quicksand_analysis.atomic import write_text
from quicksand_analysis.runs.classify import THRESHOLDS
from quicksand_analysis.errors import AnalysisError
from quicksand_analysis.figures.paper import figure_plan
from quicksand_analysis.runs.io import path_sort_key, porosity_label
from quicksand_analysis.runs.onsets import RF_THRESHOLD, format_intervals
from quicksand_analysis.runs.order_check import order_summary, order_violations
from quicksand_analysis.runs.summary import analysis_table

TITLE = ("Reproduction report: Gong (2015), DEM Simulations of Granular Soils under "
         "Undrained Triaxial Compression and Plane Strain")

CRITERIA_TEXT = {
    "PEAK_DROP_MIN": "a peak needs q to fall at least this fraction below it afterwards",
    "PEAK_MIN_REL_P0": "peaks below this fraction of the initial p' are start-up noise",
    "RECOVERY_MIN": "temporary liquefaction: max q after the minimum exceeds the minimum "
                    "by at least this fraction of the peak",
    "RESIDUAL_MAX": "liquefaction: the minimum q after the peak is at most this fraction "
                    "of the peak (small steady value)",
    "P_RISE_WINDOW": "p' 'first rises' is judged over eps_dev up to this",
    "P_RISE_MIN": "p' first rises if its maximum there exceeds the initial p' by more "
                  "than this fraction",
}


def _kpa(v):
    return "" if v is None else f"{v / 1e3:.1f}"


def _num(v, fmt=".4g", none="never"):
    return none if v is None else format(v, fmt)


def _figure_files(paths, figures_dir):
    """(png path, caption) for every planned figure; error if one is missing."""
    out = []
    for spec in figure_plan(paths):
        png = os.path.join(figures_dir, f"{spec.stem}.png")
        if not os.path.isfile(png) or os.path.getsize(png) == 0:
            raise AnalysisError(f"{figures_dir}: missing {spec.stem}.png; run the figures "
                                "step on the same run files first")
        out.append((png, spec.caption))
    return out


FORCE_CHAINS_DIR = "force_chains"
"""Default directory of the force-chain PNGs, next to the Markdown (or HTML) report."""


def force_chain_runs(analyses):
    """The runs pictured: the loosest and the densest sample of every path."""
    chosen = []
    for path in sorted({a.path for a in analyses}, key=path_sort_key):
        runs = sorted((a for a in analyses if a.path == path), key=lambda a: -a.porosity)
        chosen += [runs[0]] + ([runs[-1]] if len(runs) > 1 else [])
    return chosen


def force_chain_blocks(analyses, out_dir):
    """The "Force chains" section: render the pictures into ``out_dir``, return blocks.

    For each pictured run with snapshots: one PNG, panels start / nearest to
    the RF minimum of the smoothed series (as in the tables) / end. Runs
    without snapshots are listed in a note; nothing is drawn then.
    """
    from quicksand_analysis.figures.force_chains import DEFAULT_AXIS, DEFAULT_WIDTH, LW_MEAN, render_force_chains
    from quicksand_analysis.figures.paper import safe_name
    from quicksand_analysis.runs.snapshots import list_snapshots

    blocks = [("h2", "Force chains"), ("p",
        "Contacts in a slab normal to "
        f"{DEFAULT_AXIS}, {DEFAULT_WIDTH:g} mean particle diameters thick, through the cell "
        "centre, projected onto the slab plane (loading axis x vertical), for the loosest "
        "and the densest sample of each path at three states: the first snapshot, the "
        "snapshot closest to the minimum of the smoothed RF series, and the last snapshot. "
        "Line width is proportional to the normal force (scaled per panel: the panel's "
        f"mean normal force is drawn {LW_MEAN:g} pt wide); red lines are sliding contacts, "
        "dark blue the others; faint circles are the particles whose centres are in the "
        "slab.")]
    missing, made = [], 0
    for a in force_chain_runs(analyses):
        if not list_snapshots(a.meta.file):
            missing.append(a)
            continue
        png = os.path.join(out_dir, f"force_chains_{safe_name(a.path)}_n{a.porosity:.3f}.png")
        render_force_chains(a.meta.file, png, meta=a.meta,
                            rf_min=(a.rf.min_RF_eps_dev, a.rf.min_RF))
        blocks.append(("figure", png,
                       f"Force chains, {a.path} {porosity_label(a.porosity)}: start, nearest "
                       f"snapshot to the RF minimum ({a.rf.min_RF:.3f} at eps_dev "
                       f"{a.rf.min_RF_eps_dev:.4f}), end. Red: sliding contacts."))
        made += 1
    if missing:
        names = ", ".join(f"{a.path} {porosity_label(a.porosity)}" for a in missing)
        hint = ("Snapshots are stored when the run config has \"snapshots\": "
                "{\"at_eps_dev\": [...]} (docs/file_formats.md).")
        blocks.append(("p", (f"No force-chain pictures: the run files of {names} have no "
                             "snapshots. " if not made else
                             f"Not pictured (no snapshots in the run file): {names}. ") + hint))
    return blocks


def build_blocks(analyses, results, figures, window, force_chains=()):
    """The report as blocks: (kind, ...) with kind in h1/h2/h3/p/list/table/figure.

    ``force_chains``: the blocks of ``force_chain_blocks`` (after the figures)."""
    table = analysis_table(analyses)
    violations = order_violations(table)
    passed = sum(r.passed is True for r in results)
    failed = sum(r.passed is False for r in results)
    untested = sum(r.passed is None for r in results)
    paths = sorted({a.path for a in analyses}, key=path_sort_key)
    porosities = sorted({a.porosity for a in analyses}, reverse=True)
    versions = sorted({a.meta.engine_version or "unknown" for a in analyses})

    blocks = [("h1", TITLE), ("h2", "Summary"), ("list", [
        f"{len(analyses)} runs: strain paths {', '.join(paths)}; porosities "
        + ", ".join(f"{n:.3f}" for n in porosities) + ".",
        f"Claims reproduced: {passed} of {len(results)} ({failed} not reproduced"
        + (f", {untested} not testable on these runs" if untested else "") + ")"
        + (": not reproduced " + ", ".join(r.id for r in results if r.passed is False)
           if failed else "") + ".",
        "RF < 1 onset order: " + ("; ".join(violations) if violations
                                  else order_summary(table)) + ".",
        f"Engine version(s): {', '.join(versions)}; analysis: quicksand_analysis {__version__}.",
    ])]

    blocks += [("h2", "Runs"), ("table",
        ["path", "porosity", "initial p' (kPa)", "peak q (kPa)", "peak at eps_dev", "class",
         "RF<1 onset (eps_dev)", "min RF", "Z at onset", "wall time (s)"],
        [[a.path, f"{a.porosity:.3f}", _kpa(a.cls.p0), _kpa(a.cls.peak_q),
          f"{a.cls.peak_eps_dev:.4f}", a.cls.label, _num(a.rf.onset_eps_dev),
          f"{a.rf.min_RF:.3f}", _num(a.rf.Z_at_onset, ".3f", "-"),
          _num(a.meta.wall_seconds, ".0f", "-")] for a in analyses])]

    onset_rows = []
    for a in sorted(analyses, key=lambda a: (path_sort_key(a.path), -a.porosity)):
        onset = _num(a.rf.onset_eps_dev) + (" (RF < 1 at the start)" if a.rf.starts_below else "")
        onset_rows.append([a.path, f"{a.porosity:.3f}", onset,
                           format_intervals(a.rf.intervals) or "none",
                           "yes" if a.rf.regains_RF1 else "no",
                           f"{a.rf.min_RF:.3f} at {a.rf.min_RF_eps_dev:.4f}"])
    blocks += [("h2", "RF < 1 onsets"), ("p",
        f"Onset = first crossing of RF below {RF_THRESHOLD:g}, linearly interpolated in "
        f"eps_dev, on RF smoothed by a centered moving average of width {window:g} in "
        "eps_dev; 'never' = RF stays >= 1 (ordered as latest)."), ("table",
        ["path", "porosity", "onset (eps_dev)", "eps_dev ranges with RF < 1",
         "regains RF >= 1", "min RF (at eps_dev)"], onset_rows)]

    blocks += [("h2", "The paper's claims"), ("table",
        ["claim", "section", "paper says", "our numbers", "reproduced"],
        [[r.id, r.section, r.quote, r.summary, r.verdict] for r in results])]

    blocks.append(("h2", "Figures"))
    blocks += [("figure", png, caption) for png, caption in figures]
    blocks += list(force_chains)

    blocks += [("h2", "Criteria"), ("list", [
        f"Smoothing: centered moving average of width {window:g} in eps_dev (the window "
        "shrinks symmetrically at the ends; linear data are unchanged), applied to RF, Z, q "
        "and p' before any onset, minimum or class is computed. Figures show raw series.",
        f"RF < 1 onset: first down-crossing of RF = {RF_THRESHOLD:g}, linear interpolation "
        "between the bracketing samples; a run starting below 1 has its onset at its first "
        "output; Z at onset is the smoothed Z interpolated at the same point.",
        "Classes from q(eps_dev): no flow (no peak-drop), liquefaction (peak-drop, no "
        "recovery, small residual), temporary liquefaction (peak-drop then recovery), strain "
        "softening (peak-drop, no recovery, residual not small).",
    ] + [f"{name} = {value:g}: {CRITERIA_TEXT[name]}" for name, value in THRESHOLDS.items()]
      + [f"{r.id}: {r.function}(" + ", ".join(f"{k}={v}" for k, v in r.params.items()) + ")"
         for r in results])]

    blocks += [("h2", "Run files"), ("list", [a.meta.file for a in analyses])]
    return blocks


# ---- Markdown -------------------------------------------------------------------

def _md_cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks, md_dir):
    lines = []
    for block in blocks:
        kind = block[0]
        if kind == "h1":
            lines += [f"# {block[1]}", ""]
        elif kind == "h2":
            lines += [f"## {block[1]}", ""]
        elif kind == "h3":
            lines += [f"### {block[1]}", ""]
        elif kind == "p":
            lines += [block[1], ""]
        elif kind == "list":
            lines += [f"- {item}" for item in block[1]] + [""]
        elif kind == "table":
            headers, rows = block[1], block[2]
            lines.append("| " + " | ".join(_md_cell(h) for h in headers) + " |")
            lines.append("|" + "---|" * len(headers))
            lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
            lines.append("")
        elif kind == "figure":
            rel = os.path.relpath(block[1], md_dir).replace(os.sep, "/")
            lines += [f"![{block[2]}]({rel})", "", f"*{block[2]}*", ""]
    return "\n".join(lines)


# ---- HTML -----------------------------------------------------------------------

CSS = """
body { font-family: Georgia, 'DejaVu Serif', serif; max-width: 72rem; margin: 2rem auto;
       padding: 0 1rem; color: #222; line-height: 1.45; }
h1 { font-size: 1.6rem; } h2 { border-bottom: 1px solid #ccc; margin-top: 2rem; }
table { border-collapse: collapse; margin: 1rem 0; font-size: 0.9rem; }
th, td { border: 1px solid #bbb; padding: 0.3rem 0.5rem; vertical-align: top; text-align: left; }
th { background: #eee; }
td.yes { background: #d9f2d9; font-weight: bold; }
td.no { background: #f8d7d7; font-weight: bold; }
figure { margin: 1.5rem 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-style: italic; }
"""


def _html_cell(text):
    cls = {"yes": " class=\"yes\"", "no": " class=\"no\""}.get(str(text), "")
    return f"<td{cls}>{html.escape(str(text))}</td>"


def render_html(blocks):
    body = []
    title = TITLE
    for block in blocks:
        kind = block[0]
        if kind == "h1":
            title = block[1]
            body.append(f"<h1>{html.escape(block[1])}</h1>")
        elif kind in ("h2", "h3"):
            body.append(f"<{kind}>{html.escape(block[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{html.escape(block[1])}</p>")
        elif kind == "list":
            body.append("<ul>" + "".join(f"<li>{html.escape(i)}</li>" for i in block[1]) + "</ul>")
        elif kind == "table":
            head = "".join(f"<th>{html.escape(h)}</th>" for h in block[1])
            rows = "".join("<tr>" + "".join(_html_cell(c) for c in row) + "</tr>"
                           for row in block[2])
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
        elif kind == "figure":
            with open(block[1], "rb") as fh:
                data = base64.b64encode(fh.read()).decode("ascii")
            cap = html.escape(block[2])
            body.append(f'<figure><img alt="{cap}" src="data:image/png;base64,{data}">'
                        f"<figcaption>{cap}</figcaption></figure>")
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


def write_report(analyses, results, figures_dir, md_path, html_path, window,
                 force_chains_dir=None):
    """Write the Markdown and HTML reports (each atomically).

    The force-chain PNGs go to ``force_chains_dir`` (default ``force_chains/``
    next to the Markdown report, else next to the HTML one); the Markdown
    links them, the HTML embeds them."""
    figures = _figure_files([a.path for a in analyses], figures_dir)
    if force_chains_dir is None:
        anchor = md_path or html_path
        force_chains_dir = os.path.join(os.path.dirname(os.path.abspath(anchor)),
                                        FORCE_CHAINS_DIR)
    chains = force_chain_blocks(analyses, force_chains_dir)
    blocks = build_blocks(analyses, results, figures, window, chains)
    if md_path:
        md_dir = os.path.dirname(os.path.abspath(md_path))
        write_text(md_path, render_markdown(blocks, md_dir))
    if html_path:
        write_text(html_path, render_html(blocks))
