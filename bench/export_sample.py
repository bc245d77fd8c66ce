#!/usr/bin/python3
"""Export a quicksand sample (HDF5) as input data for the peer codes.

    /usr/bin/python3 bench/export_sample.py SAMPLE.h5 OUTDIR [--rates 1e-4 -5e-5 -5e-5] [--replicate K]

Writes into OUTDIR:
  data.lammps    LAMMPS data file, atom_style sphere (id type diameter density x y z)
                 plus a Velocities section; triclinic box when the cell has
                 off-diagonal terms (see "Cell" below)
  data.liggghts  the same for LIGGGHTS (atom_style granular, same columns), but
                 always an orthogonal box (LIGGGHTS 3.8 makes no ghost atoms in
                 a triclinic one): the cell's off-diagonal terms are dropped
  params.lmp     LAMMPS/LIGGGHTS `variable` lines (material, dt, skin, rates,
                 box centre), read with `include` by the peer input scripts
  yade.txt       YADE input: a header with the cell matrix h (columns = cell
                 vectors), then one row per sphere: x y z r vx vy vz wx wy wz
  params.json    every derived number, for YADE and for compare.py

Units SI. The physics parameters are quicksand's defaults (docs/physics.md):
E = 70 GPa, nu = 0.3, density 2650 x 5e12, mu = 0.5, 5 % of critical damping,
dt = 0.2 Rayleigh time of the smallest sphere, skin = 0.1 mean diameter.

Cell. LAMMPS and LIGGGHTS need an upper-triangular cell matrix (a along x, b in
the xy plane). The cell h is QR-factorised, h = Q R, and the whole assembly is
rotated by Q^T: the exported state is the sample's state exactly (same overlaps,
same fractional positions), only turned by a rotation of the order of h's
off-diagonal terms (rotation angle printed). The UTC strain-rate axes are taken
along the rotated frame's axes. YADE gets the unrotated h (it accepts any h).

Tiles. --replicate K exports the sample tiled K x K x K (cell K h), as
`dem bench --replicate K` tiles it (quicksand/replicate.hpp): tile (a, b, c)
holds every sphere moved by the cell vectors h (a, b, c), with its fluctuation
velocity and spin; the lab-frame velocities below follow from the tiled
positions. No peer reads contact history, so none is tiled.

Velocities. quicksand stores velocities as fluctuations u about the mean field
L x. LAMMPS/LIGGGHTS (`fix deform ... remap v`) integrate lab-frame velocities
and deform the box about its centre c, so they get v = u + L (x - c). YADE
(homoDeform = velocity) adds L x itself on the first step, so it gets u.
"""

import argparse
import json
import math
import os
import sys

import h5py
import numpy as np

E = 70e9
NU = 0.3
DENSITY = 2650.0 * 5e12
MU = 0.5
BETA = 0.05  # fraction of critical damping
RAYLEIGH_FRACTION = 0.2
SKIN_FRACTION = 0.1  # of the mean diameter


def load(path):
    with h5py.File(path, "r") as f:
        g = f["final"] if "final" in f else f
        h = np.array(g["cell/h"], dtype=float)
        x = np.array(g["particles/position"], dtype=float)
        r = np.array(g["particles/radius"], dtype=float)
        n = len(r)
        u = np.array(g["particles/velocity"], dtype=float) if "particles/velocity" in g else np.zeros((n, 3))
        w = (np.array(g["particles/angular_velocity"], dtype=float)
             if "particles/angular_velocity" in g else np.zeros((n, 3)))
    if h.shape != (3, 3) or x.shape != (n, 3):
        sys.exit(f"export_sample: {path}: bad shapes h {h.shape}, position {x.shape}, radius {r.shape}")
    if np.linalg.det(h) <= 0:
        sys.exit(f"export_sample: {path}: cell/h is not right-handed (det <= 0)")
    return h, x, r, u, w


def replicate(h, x, r, u, w, k):
    """The sample tiled k x k x k: tile (a, b, c) is the base moved by h (a, b, c),
    in quicksand's tile order (a slowest); fluctuation velocities and spins copied."""
    if k < 1:
        sys.exit(f"export_sample: --replicate must be >= 1, got {k}")
    offsets = np.array([(a, b, c) for a in range(k) for b in range(k) for c in range(k)], dtype=float)
    xt = (x[None, :, :] + (offsets @ h.T)[:, None, :]).reshape(-1, 3)
    return k * h, xt, np.tile(r, k**3), np.tile(u, (k**3, 1)), np.tile(w, (k**3, 1))


def tsuji_alpha(e):
    """LAMMPS `damping tsuji`: the damping prefactor alpha(e) it derives from e."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4
            - 18.022 * e**5 + 4.8218 * e**6)


def bisect(f, lo, hi, target):
    flo = f(lo) - target
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        fm = f(mid) - target
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
    return 0.5 * (lo + hi)


def mean_contact(h, x, r):
    """Mean overlap and effective mass of the touching pairs (minimum image)."""
    s = np.linalg.solve(h, x.T).T
    overlaps, masses = [], []
    m = DENSITY * 4.0 / 3.0 * math.pi * r**3
    for i in range(len(r) - 1):
        ds = s[i + 1:] - s[i]
        ds -= np.round(ds)
        dist = np.linalg.norm(ds @ h.T, axis=1)
        gap = r[i + 1:] + r[i] - dist
        touching = gap > 0
        overlaps.append(gap[touching])
        mj = m[i + 1:][touching]
        masses.append(m[i] * mj / (m[i] + mj))
    overlaps, masses = np.concatenate(overlaps), np.concatenate(masses)
    if overlaps.size == 0:
        return 3e-4 * 2 * r.mean(), m.mean() / 2  # (a gas: a typical overlap at 100 kPa)
    return float(overlaps.mean()), float(masses.mean())


def derived(r, overlap, m_eff):
    g_mod = E / (2 * (1 + NU))
    e_star = E / (2 * (1 - NU**2))             # 1/E* = 2 (1 - nu^2)/E
    g_star = g_mod / (2 * (2 - NU))            # 1/G* = 2 (2 - nu)/G
    t_r = math.pi * r.min() * math.sqrt(DENSITY / g_mod) / (0.1631 * NU + 0.8766)
    dt = RAYLEIGH_FRACTION * t_r
    skin = SKIN_FRACTION * 2 * r.mean()
    # quicksand: c_n = 2 beta sqrt(m* k_n), k_n = 2 E* a; c_t = 2 beta sqrt(m* 8 G* a).
    # LAMMPS tsuji: c_n = alpha(e) sqrt(m* (4/3) E* a)  ->  alpha = 2 beta sqrt(3/2);
    #   c_t = x_gammat c_n  ->  x_gammat = sqrt(8 G* / (2 E*)).
    alpha = 2 * BETA * math.sqrt(1.5)
    lammps_e = bisect(tsuji_alpha, 0.5, 1.0, alpha)
    x_gammat = math.sqrt(8 * g_star / (2 * e_star))
    # LIGGGHTS hertz: c_n = -2 sqrt(5/6) b sqrt(m* 2 E* a), c_t the same with 8 G* a,
    #   b = ln e / sqrt(ln^2 e + pi^2)  ->  sqrt(5/6) |b| = beta.
    b = BETA / math.sqrt(5.0 / 6.0)
    liggghts_e = math.exp(-b * math.pi / math.sqrt(1 - b * b))
    # Constant-coefficient Hertz (LAMMPS gran/hertz/history, LIGGGHTS
    # hertz/stiffness): F_n = a (Kn delta - m* gamma_n v_n), a = sqrt(R* delta),
    # tangential a Kt xi. Kn = (4/3) E*, Kt = 8 G* exactly; the dashpot m* gamma_n a
    # equals quicksand's 2 beta sqrt(m* 2 E* a) at the mean contact.
    a_mean = math.sqrt(0.5 * r.mean() * overlap)
    gamman = 2 * BETA * math.sqrt(2 * e_star / (m_eff * a_mean))
    gammat = 2 * BETA * math.sqrt(8 * g_star / (m_eff * a_mean))
    return dict(youngs_modulus=E, poisson_ratio=NU, density=DENSITY, friction=MU,
                damping_ratio=BETA, e_star=e_star, g_star=g_star, rayleigh_time=t_r,
                dt=dt, skin=skin, lammps_tsuji_restitution=lammps_e, lammps_tsuji_alpha=alpha,
                lammps_x_gammat=x_gammat, liggghts_restitution=liggghts_e,
                hertz_kn=4.0 / 3.0 * e_star, hertz_kt=8 * g_star, hertz_gamman=gamman, hertz_gammat=gammat,
                mean_overlap=overlap, mean_effective_mass=m_eff,
                yade_betan=BETA, yade_betas=BETA)


def upper_triangular(h):
    q, rr = np.linalg.qr(h)
    d = np.sign(np.diag(rr))
    q, rr = q * d, (rr.T * d).T
    rr[np.abs(rr) < 1e-15 * np.abs(np.diag(rr)).max()] = 0.0
    rr = np.triu(rr)
    return q, rr


def write_data(path, title, box, tilt, ids, diam, x, v, w, density):
    n = len(diam)
    with open(path, "w") as f:
        f.write(f"{title}\n\n{n} atoms\n1 atom types\n\n")
        for lo, hi, name in zip(box[0], box[1], "xyz"):
            f.write(f"{lo:.17g} {hi:.17g} {name}lo {name}hi\n")
        if tilt is not None:
            f.write(f"{tilt[0]:.17g} {tilt[1]:.17g} {tilt[2]:.17g} xy xz yz\n")
        f.write("\nAtoms\n\n")
        for i in range(n):
            f.write(f"{ids[i]} 1 {diam[i]:.17g} {density:.17g} {x[i,0]:.17g} {x[i,1]:.17g} {x[i,2]:.17g}\n")
        f.write("\nVelocities\n\n")
        for i in range(n):
            f.write(f"{ids[i]} {v[i,0]:.17g} {v[i,1]:.17g} {v[i,2]:.17g} "
                    f"{w[i,0]:.17g} {w[i,1]:.17g} {w[i,2]:.17g}\n")


def export(sample, outdir, rates, tiles=1):
    h, x, r, u, w = load(sample)
    overlap, m_eff = mean_contact(h, x, r)
    if tiles != 1:
        h, x, r, u, w = replicate(h, x, r, u, w, tiles)
    n = len(r)
    os.makedirs(outdir, exist_ok=True)
    p = derived(r, overlap, m_eff)
    # Strain rates: compression positive in quicksand; LAMMPS/LIGGGHTS/YADE are
    # tension positive, so L = -diag(rates).
    lam = [-float(c) for c in rates]

    # --- LAMMPS / LIGGGHTS: rotate into an upper-triangular cell.
    q, rr = upper_triangular(h)
    angle = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(q) - 1) / 2))))
    s = np.linalg.solve(h, x.T).T
    s -= np.floor(s)
    xr = (rr @ s.T).T          # = Q^T h s, wrapped
    ur = (q.T @ u.T).T
    wr = (q.T @ w.T).T
    lo = np.zeros(3)
    hi = np.diag(rr).copy()
    tilt = (rr[0, 1], rr[0, 2], rr[1, 2])
    triclinic = any(t != 0.0 for t in tilt)
    centre = lo + 0.5 * hi
    vr = ur + (xr - centre) * np.array(lam)
    ids = np.arange(1, n + 1)
    write_data(os.path.join(outdir, "data.lammps"), "LAMMPS data file (atom_style sphere) from " + sample,
               (lo, hi), tilt if triclinic else None, ids, 2 * r, xr, vr, wr, DENSITY)
    # LIGGGHTS 3.8 makes no ghost atoms in a triclinic box (its periodic images
    # are lost and the packing falls apart), so it gets the orthogonal box
    # diag(R) with the same fractional positions: the cell's small shear is
    # dropped, an affine strain of the order of cell_offdiag_relative (see
    # README: this changes the contact forces; its step-0 pressure shows it).
    xo = (np.diag(rr) * s)
    vo = ur + (xo - centre) * np.array(lam)
    write_data(os.path.join(outdir, "data.liggghts"),
               "LIGGGHTS data file (atom_style granular, orthogonal box) from " + sample,
               (lo, hi), None, ids, 2 * r, xo, vo, wr, DENSITY)

    with open(os.path.join(outdir, "params.lmp"), "w") as f:
        f.write(f"# derived by bench/export_sample.py from {sample}\n")
        vals = dict(E=E, nu=NU, mu=MU, dt=p["dt"], skin=p["skin"],
                    lammps_e=p["lammps_tsuji_restitution"], x_gammat=p["lammps_x_gammat"],
                    liggghts_e=p["liggghts_restitution"], kn=p["hertz_kn"], kt=p["hertz_kt"],
                    gamman=p["hertz_gamman"], gammat=p["hertz_gammat"], Lxx=lam[0], Lyy=lam[1], Lzz=lam[2],
                    triclinic=int(triclinic))
        for k, v in vals.items():
            f.write(f"variable {k} equal {v:.17g}\n")

    # --- YADE: the unrotated cell and fluctuation velocities.
    with open(os.path.join(outdir, "yade.txt"), "w") as f:
        f.write(f"# quicksand sample {sample}: {n} spheres\n")
        f.write("# h (rows of the 3x3 cell matrix; its columns are the cell vectors)\n")
        for i in range(3):
            f.write(f"{h[i,0]:.17g} {h[i,1]:.17g} {h[i,2]:.17g}\n")
        f.write("# x y z r vx vy vz wx wy wz (vx.. = fluctuation velocity about L x)\n")
        for i in range(n):
            f.write(" ".join(f"{c:.17g}" for c in (*x[i], r[i], *u[i], *w[i])) + "\n")

    off = np.abs(h - np.diag(np.diag(h))).max() / np.abs(np.diag(h)).min()
    p.update(sample=os.path.abspath(sample), particles=n, replicate=tiles, velocity_gradient_diag=lam,
             triclinic=triclinic, cell_offdiag_relative=off, rotation_degrees=angle,
             mean_diameter=2 * r.mean(), min_radius=r.min(), max_radius=r.max(),
             box_lo=lo.tolist(), box_hi=hi.tolist(), tilt=list(tilt))
    with open(os.path.join(outdir, "params.json"), "w") as f:
        json.dump(p, f, indent=1)
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sample")
    ap.add_argument("outdir")
    ap.add_argument("--rates", nargs=3, type=float, default=[1e-4, -5e-5, -5e-5],
                    help="principal strain rates, compression positive (1/s)")
    ap.add_argument("--replicate", type=int, default=1, metavar="K",
                    help="export the sample tiled K x K x K (as dem bench --replicate K)")
    a = ap.parse_args()
    p = export(a.sample, a.outdir, a.rates, a.replicate)
    print(f"export_sample: {p['particles']} spheres -> {a.outdir}  dt {p['dt']:.6g} s  "
          f"skin {p['skin']:.4g} m  cell off-diagonal {p['cell_offdiag_relative']:.2e} "
          f"({'triclinic' if p['triclinic'] else 'orthogonal'} box, rotated {p['rotation_degrees']:.2e} deg)")


if __name__ == "__main__":
    main()
