"""Cycles to liquefaction of cyclic undrained runs (engine loading
``cyclic_undrained``).

A run's series hold every reversal of the axial strain rate (a row each, at
|q| >= q_cyc) besides its regular rows, and ``reversals`` (so far) on every
row. From them:

* the cycle coordinate N of each row, the cycles of the triangular stress
  command the test follows: the first loading to +q_cyc is a quarter cycle,
  each half cycle between the limits half a cycle, and within one N moves
  with the signed q (so a run that flows in its first loading, never
  reaching q_cyc, stays below N = 0.25);
* N_L by each criterion, the first time it is met, interpolated between rows:
  ``strain`` (the double-amplitude axial strain over the current and the
  previous half cycle reaches the threshold; within a half cycle the axial
  strain is monotonic, so the range is exact at every row), ``p`` (p' below a
  fraction of p'_0, the first row's) and ``rf`` (RF below 1, on RF averaged
  over RF_WINDOW outputs: a loose sample starts near RF = 1, and one output's
  fluctuation is not a loss of redundancy; a run whose averaged RF is below 1
  from its first output has no first RF < 1, and says so). A criterion never
  met is NaN, and the run's last N says how far it was followed (a censored
  value).
"""

import dataclasses
import math

import numpy as np

from quicksand_analysis.errors import AnalysisError

RF_WINDOW = 5
"""Outputs in the moving average of RF for the rf criterion."""

CRITERIA = ("strain", "p", "rf")
"""N_L columns: n_l_strain, n_l_p, n_l_rf."""

SAME_CYCLE = 0.25
"""Two criteria met within this many cycles of each other count as together."""


@dataclasses.dataclass
class CyclicRun:
    """One cyclic run's numbers."""

    file: str
    path: str
    porosity: float
    sample: str
    replicate: int
    csr: float
    q_cyc: float
    p0: float
    n_end: float                  # the cycles the run was followed to
    reversals: int
    n_l_strain: float             # NaN: not met by n_end
    n_l_p: float
    n_l_rf: float
    rf_order: str                 # "before", "with", "after" the first of strain and p; "" if none met
    rf_starts_below: bool         # the averaged RF is below 1 from the first output
    first_loading_flow: bool      # liquefied before the first reversal
    steps: int
    wall_seconds: float | None


def loading_settings(run):
    """(csr, path, double_amplitude, p_ratio) of a cyclic run, from its own config."""
    control = run.meta.config.get("control") or {}
    if control.get("type") != "cyclic_undrained":
        raise AnalysisError(f"{run.meta.file}: not a cyclic_undrained run (control.type "
                            f"{control.get('type')!r})")
    liquefaction = control.get("liquefaction") or {}
    return (float(control["csr"]), control.get("path", "triaxial"),
            float(liquefaction.get("double_amplitude", 0.05)), float(liquefaction.get("p_ratio", 0.05)))


def signed_q(df, path):
    """q, positive where the axial stress exceeds the lateral one (compression)."""
    lateral = df["s33"] if path == "plane_strain" else 0.5 * (df["s22"] + df["s33"])
    return np.where(df["s11"].to_numpy() >= lateral.to_numpy(), 1.0, -1.0) * df["q"].to_numpy()


def cycle_coordinate(q_signed, reversals, q_cyc):
    """N of each row: cycles of the triangular stress command (see the module)."""
    q = np.asarray(q_signed, dtype=float)
    r = np.asarray(reversals).astype(int)
    n = np.empty_like(q)
    first = r == 0
    n[first] = np.clip(q[first], 0.0, q_cyc) / (4 * q_cyc)
    later = ~first
    # After reversal r the test heads to +q_cyc when r is even, -q_cyc when odd,
    # from the other limit: 2 q_cyc of travel per half cycle.
    heading = np.where(r[later] % 2 == 0, 1.0, -1.0)
    travelled = np.clip(heading * q[later] + q_cyc, 0.0, 2 * q_cyc)
    n[later] = (q_cyc + 2 * q_cyc * (r[later] - 1) + travelled) / (4 * q_cyc)
    # (Round-off past a limit at a reversal row must not step N back.)
    return np.maximum.accumulate(n)


def double_amplitude(axial, reversals):
    """At each row, the axial strain range over its half cycle and the previous
    one (what the engine's strain criterion measures)."""
    axial = np.asarray(axial, dtype=float)
    r = np.asarray(reversals).astype(int)
    out = np.empty_like(axial)
    lo = hi = axial[0]
    prev_lo = prev_hi = axial[0]
    current = r[0]
    for i, (e, k) in enumerate(zip(axial, r)):
        if k != current:
            # A reversal row: it closes the half cycle and opens the next one.
            lo, hi = min(lo, e), max(hi, e)
            prev_lo, prev_hi = lo, hi
            lo = hi = e
            current = k
        lo, hi = min(lo, e), max(hi, e)
        out[i] = max(hi, prev_hi) - min(lo, prev_lo)
    return out


def first_crossing(n, value, threshold, below):
    """N at which value first reaches threshold (from above if below), linear
    between rows; NaN if never."""
    value = np.asarray(value, dtype=float)
    met = value < threshold if below else value >= threshold
    if not met.any():
        return math.nan
    i = int(np.argmax(met))
    if i == 0:
        return float(n[0])
    v0, v1 = value[i - 1], value[i]
    f = 0.0 if v1 == v0 else (threshold - v0) / (v1 - v0)
    return float(n[i - 1] + min(max(f, 0.0), 1.0) * (n[i] - n[i - 1]))


def moving_average(values, window):
    values = np.asarray(values, dtype=float)
    if window <= 1 or values.size < window:
        return values
    kernel = np.ones(window) / window
    inner = np.convolve(values, kernel, mode="valid")
    pad = window // 2
    return np.concatenate([values[:pad], inner, values[pad + inner.size:]])


def rf_order(n_rf, n_strain, n_p):
    """Where the first RF < 1 falls against the first of the strain and p' criteria."""
    others = [x for x in (n_strain, n_p) if not math.isnan(x)]
    if math.isnan(n_rf) and not others:
        return ""
    if not others:
        return "before"  # (RF < 1 met, liquefaction not within the run)
    first = min(others)
    if math.isnan(n_rf):
        return "after"
    if abs(n_rf - first) <= SAME_CYCLE:
        return "with"
    return "before" if n_rf < first else "after"


def analyze_cyclic(run):
    """The numbers of one cyclic run (a ``Run`` from io.read_run)."""
    csr, path, da, p_ratio = loading_settings(run)
    df = run.data
    if "reversals" not in df:
        raise AnalysisError(f"{run.meta.file}: no /series/reversals (not written by a cyclic run?)")
    p0 = float(df["p"].iloc[0])
    q_cyc = 2 * csr * p0
    rev = df["reversals"].to_numpy()
    n = cycle_coordinate(signed_q(df, path), rev, q_cyc)
    n_strain = first_crossing(n, double_amplitude(df["e1"], rev), da, below=False) if da > 0 else math.nan
    n_p = first_crossing(n, df["p"].to_numpy(), p_ratio * p0, below=True) if p_ratio > 0 else math.nan
    rf = moving_average(df["RF"], RF_WINDOW)
    rf_starts_below = bool(rf[0] < 1.0)
    n_rf = math.nan if rf_starts_below else first_crossing(n, rf, 1.0, below=True)
    met = [x for x in (n_strain, n_p) if not math.isnan(x)]
    cfg_meta = run.meta.config.get("meta") or {}
    return CyclicRun(
        file=run.meta.file, path=run.meta.path, porosity=run.meta.porosity, sample=run.meta.sample,
        replicate=int(cfg_meta.get("replicate", 1)), csr=csr, q_cyc=q_cyc, p0=p0, n_end=float(n[-1]),
        reversals=int(rev[-1]), n_l_strain=n_strain, n_l_p=n_p, n_l_rf=n_rf,
        rf_order="starts below" if rf_starts_below else rf_order(n_rf, n_strain, n_p),
        rf_starts_below=rf_starts_below, first_loading_flow=bool(met) and min(met) < 0.25,
        steps=int(df["step"].iloc[-1]), wall_seconds=run.meta.wall_seconds)


def summary_rows(runs):
    """Per (path, porosity, CSR): each criterion's N_L over the replicates
    (median, min, max of those met; met k of K)."""
    groups = {}
    for r in runs:
        groups.setdefault((r.path, r.porosity, r.csr), []).append(r)
    rows = []
    for (path, porosity, csr), rs in sorted(groups.items(), key=lambda kv: (kv[0][0], -kv[0][1], kv[0][2])):
        row = {"path": path, "porosity": porosity, "csr": csr, "replicates": len(rs),
               "n_end_min": min(r.n_end for r in rs)}
        for c in CRITERIA:
            values = [getattr(r, f"n_l_{c}") for r in rs]
            met = [v for v in values if not math.isnan(v)]
            row[f"n_l_{c}_met"] = len(met)
            row[f"n_l_{c}_median"] = float(np.median(met)) if met else math.nan
            row[f"n_l_{c}_min"] = min(met) if met else math.nan
            row[f"n_l_{c}_max"] = max(met) if met else math.nan
        rows.append(row)
    return rows
