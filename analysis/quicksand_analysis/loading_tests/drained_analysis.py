"""Drained triaxial compression runs (engine loading ``drained``): the
numbers a drained test is read by.

Axial strain e_a is the series' e1 (log strain, compression positive), the
volumetric strain eps_v the series' eps_vol (compression positive: negative
is dilation). The mobilised friction angle is asin((s1 - s3) / (s1 + s3))
of the principal stresses; at the end of a long enough test q/p' is the
critical-state stress ratio M.
"""

import dataclasses
import math

import numpy as np

from quicksand_analysis.errors import AnalysisError

END_FRACTION = 0.1
"""The last fraction of the axial strain over which end values are averaged."""


@dataclasses.dataclass
class DrainedRun:
    file: str
    porosity: float
    sample: str
    replicate: int
    lateral_stress: float
    axial_strain_end: float
    peak_q: float
    peak_axial_strain: float
    peak_friction_deg: float
    end_q_over_p: float
    end_friction_deg: float
    max_contraction: float        # the largest eps_v (compression positive)
    end_eps_v: float
    end_dilatancy: float          # -d eps_v / d e_a over the last END_FRACTION
    steps: int
    wall_seconds: float | None


def friction_angle_deg(df):
    s = np.sort(np.stack([df["s11"], df["s22"], df["s33"]], axis=1), axis=1)
    s1, s3 = s[:, 2], s[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.degrees(np.arcsin(np.clip((s1 - s3) / (s1 + s3), -1.0, 1.0)))


def analyze_drained(run):
    control = run.meta.config.get("control") or {}
    if control.get("type") != "drained":
        raise AnalysisError(f"{run.meta.file}: not a drained run (control.type {control.get('type')!r})")
    df = run.data
    if "eps_vol" not in df:
        raise AnalysisError(f"{run.meta.file}: no /series/eps_vol")
    e_a, q, p, eps_v = (df[k].to_numpy(dtype=float) for k in ("e1", "q", "p", "eps_vol"))
    phi = friction_angle_deg(df)
    i = int(np.argmax(q))
    end = e_a >= (1.0 - END_FRACTION) * e_a[-1]
    if end.sum() >= 2 and np.ptp(e_a[end]) > 0:
        slope = np.polyfit(e_a[end], eps_v[end], 1)[0]
    else:
        slope = math.nan
    cfg_meta = run.meta.config.get("meta") or {}
    return DrainedRun(
        file=run.meta.file, porosity=run.meta.porosity, sample=run.meta.sample,
        replicate=int(cfg_meta.get("replicate", 1)), lateral_stress=float(control["lateral_stress"]),
        axial_strain_end=float(e_a[-1]), peak_q=float(q[i]), peak_axial_strain=float(e_a[i]),
        peak_friction_deg=float(phi[i]), end_q_over_p=float(np.mean(q[end] / p[end])),
        end_friction_deg=float(np.mean(phi[end])), max_contraction=float(eps_v.max()),
        end_eps_v=float(eps_v[-1]), end_dilatancy=float(-slope), steps=int(df["step"].iloc[-1]),
        wall_seconds=run.meta.wall_seconds)
