"""Synthetic run files with known answers, written exactly in the engine's layout (docs/file_formats.md).

``paper_like_curves(path, n)`` gives, for the paper's six porosities and two
paths, q/p'/RF curves that satisfy every claim of Gong (2015) by
construction; tests alter single curves (``modify``) to violate one claim.
Known answers: very loose RF = 0.7 + 0.6 exp(-e/tau) crosses 1 at tau ln 2;
medium-loose RF = 1.2 - 0.4 exp(-((e-c)/w)^2) is below 1 on
c -/+ w sqrt(ln 2); Z = RF * 12/(3 - 2 f) is 12/(3 - 2f) at RF = 1.
"""

import json
import math
import os

import h5py
import numpy as np

N_PARTICLES = 3600
P0 = 100e3
VERY_LOOSE = (0.425, 0.419, 0.414)
MEDIUM_LOOSE = (0.411, 0.408, 0.405)
POROSITIES = VERY_LOOSE + MEDIUM_LOOSE
PATHS = ("UTC", "UPS")
STRETCH = {"UTC": 1.0, "UPS": 1.5}           # UPS: later onsets, wider dips
STRENGTH = {"UTC": 1.0, "UPS": 1.2}          # UPS: higher peaks
UPS_RF_OFFSET = 0.02
TAU = {0.425: 0.001, 0.419: 0.002, 0.414: 0.004}
DIP = {0.411: (0.02, 0.010), 0.408: (0.04, 0.012), 0.405: (0.07, 0.012)}   # (centre, width)
PEAK_AT = {0.411: 0.010, 0.408: 0.015, 0.405: 0.020}
F_SLIDING = 0.15
RATES = {"UTC": [1.0e-4, -5.0e-5, -5.0e-5], "UPS": [1.0e-4, 0.0, -1.0e-4]}


def eps_grid(end=0.30, fine_step=1e-5, fine_end=0.01, coarse_step=1e-3):
    """Fine then coarse sampling in eps_dev, like the real runs."""
    fine = np.arange(0.0, fine_end, fine_step)
    coarse = np.arange(fine_end, end + 1e-12, coarse_step)
    return np.concatenate([fine, coarse])


def bump(e, at):
    """Smooth bump, 0 at e = 0, maximum 1 at e = at."""
    return (e / at) * np.exp(1.0 - e / at)


def rf_onset(path, n):
    """Known RF < 1 onset of a paper-like curve (None = never)."""
    s = STRETCH[path]
    off = UPS_RF_OFFSET if path == "UPS" else 0.0
    if n in TAU:
        return TAU[n] * s * math.log(0.6 / (0.3 - off))
    if path == "UPS" and n == 0.405:
        return None
    c, w = DIP[n]
    return s * (c - w * math.sqrt(math.log(0.4 / (0.2 + off))))


def paper_like_curves(path, n, eps=None):
    """dict eps, q, p, RF, f for one paper-like run (Pa)."""
    e = eps_grid() if eps is None else eps
    s, k = STRETCH[path], STRENGTH[path]
    qp = k * (30e3 + 2.5e6 * (0.425 - n))
    rise = 1.0 + 0.06 * bump(e, 0.003)
    if n in VERY_LOOSE:
        q = qp * bump(e, 0.004 * s) + 1e3 * (1.0 - np.exp(-e / 0.001))
        if n == max(VERY_LOOSE):
            p = P0 * (0.02 + 0.98 * np.exp(-e / 0.01))
        else:
            p = P0 * rise * (0.02 + 0.98 * np.exp(-np.maximum(0, e - 0.006) / 0.01))
        rf = 0.7 + 0.6 * np.exp(-e / (TAU[n] * s))
    elif path == "UPS" and n == 0.405:
        q = 300e3 * (1.0 - np.exp(-e / 0.02)) + 200e3 * e
        p = P0 * rise + 2 * P0 * (e / 0.3) ** 2
        rf = 1.3 - 0.05 * (1.0 - np.exp(-e / 0.01))
    else:
        c, w = DIP[n]
        q = qp * bump(e, PEAK_AT[n] * s) + 3 * qp * (e / 0.3) ** 2
        p = P0 * rise * (0.5 + 0.5 * np.exp(-np.maximum(0, e - 0.006) / 0.03)) \
            + 2 * P0 * (e / 0.3) ** 2
        rf = 1.2 - 0.4 * np.exp(-(((e - c * s) / (w * s)) ** 2))
    if path == "UPS":
        rf = rf + UPS_RF_OFFSET
    return {"eps": e, "q": q, "p": p, "RF": rf, "f": np.full_like(e, F_SLIDING)}


def principal_stress(path, p, q):
    """Principal stresses with the given p, q (UTC: s2 = s3; otherwise b = 0.5)."""
    if path == "UTC":
        return p + 2 * q / 3, p - q / 3, p - q / 3
    d = q / math.sqrt(3.0)
    return p + d, p, p - d


def write_run(file, eps, q, p, RF, f=F_SLIDING, *, path="UTC", porosity=0.425,
              meta=True, config=None, drop=(), attrs=None):
    """Write a run file in the engine's layout. Z is derived from RF and f (paper eq. 2)."""
    eps = np.asarray(eps, float)
    n = eps.size
    f = np.broadcast_to(np.asarray(f, float), (n,)).copy()
    RF = np.asarray(RF, float)
    Z = RF * 12.0 / (3.0 - 2.0 * f)
    contacts = np.rint(Z * N_PARTICLES / 2).astype(np.int64)
    ratios = {"UTC": (1.0, -0.5, -0.5), "UPS": (1.0, 0.0, -1.0)}.get(path, (1.0, -0.5, -0.5))
    r = np.asarray(ratios)
    norm = math.sqrt(((r[0] - r[1]) ** 2 + (r[0] - r[2]) ** 2 + (r[1] - r[2]) ** 2) / 3)
    strain = np.outer(eps / norm, r)
    s1, s2, s3 = principal_stress(path, np.asarray(p, float), np.asarray(q, float))
    stress = np.zeros((n, 3, 3))
    stress[:, 0, 0], stress[:, 1, 1], stress[:, 2, 2] = s1, s2, s3
    series = {
        "step": np.arange(n, dtype=np.int64) * 100, "time": eps / 1e-4,
        "strain": strain, "stress": stress, "p": np.asarray(p, float), "q": np.asarray(q, float),
        "eps_dev": eps, "eps_vol": np.zeros(n), "porosity": np.full(n, porosity),
        "contacts": contacts, "sliding": np.rint(f * contacts).astype(np.int64), "Z": Z,
        "Z_mech": Z * 1.01, "f_sliding": f, "RF": RF, "RF_mech": RF * 1.01,
        "kinetic_energy": np.full(n, 1e-12), "unbalanced_force": np.full(n, 1e-3),
        "inertial_number": np.full(n, 0.02),
    }
    if config is None:
        config = {"control": {"type": "strain_rate", "rates": RATES.get(path, RATES["UTC"])},
                  "stop": {"eps_dev": float(eps[-1])}}
        if meta:
            config["meta"] = {"path": path, "porosity": porosity, "sample": f"n{porosity}"}
    with h5py.File(file, "w") as h5:
        grp = h5.create_group("series")
        for name, data in series.items():
            if name not in drop:
                grp.create_dataset(name, data=data)
        h5.attrs["config"] = json.dumps(config)
        h5.attrs["engine_version"] = "0.0.0-synthetic"
        h5.attrs["threads"] = 1
        h5.attrs["wall_seconds"] = 12.5
        for k, v in (attrs or {}).items():
            h5.attrs[k] = v
        final = h5.create_group("final")
        final.attrs["porosity"] = porosity
        final.attrs["mean_stress"] = float(np.asarray(p)[-1])
        final.create_dataset("cell/h", data=np.eye(3) * 0.01)
    return file


def paper_like_set(directory, modify=None, paths=PATHS, porosities=POROSITIES, eps=None):
    """Write one file per (path, porosity); ``modify(path, n, curves)`` may edit curves."""
    files = []
    for path in paths:
        for n in porosities:
            curves = paper_like_curves(path, n, eps)
            if modify is not None:
                modify(path, n, curves)
            file = os.path.join(directory, f"{path}_n{n:.3f}.h5")
            write_run(file, curves["eps"], curves["q"], curves["p"], curves["RF"], curves["f"],
                      path=path, porosity=n)
            files.append(file)
    return files
