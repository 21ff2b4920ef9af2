"""ANARCHY-PU's viscosity switch on the Noh infall at t = 0 (issue 21; stress/README.md).

Does the full Cullen & Dehnen (2010) switch, whose limiter xi (their eqs. 17-18) ANARCHY-PU
replaces by the Balsara switch, keep alpha low in the homologous pre-shock infall? On the IC's
particles (v = -x/|x|) it computes, with SPH estimates and the IC's smoothing lengths:
  - R_i = (1/rho_i) sum_j sign(div v_j) m_j W_ij and xi_i = |2(1-R_i)^4 div v_i|^2 /
    (|2(1-R_i)^4 div v_i|^2 + S_i:S_i), S the traceless symmetric velocity gradient;
  - D(div v)/Dt = div a - tr(grad v . grad v) with a = 0 (ballistic infall; CD10 eq. 10);
  - alpha_loc of ANARCHY-PU/SWIFT (2 S/(S + v_sig^2/4), v_sig = max(2c, c_i+c_j-3 mu_ij),
    docs/physics.md 2.4) and of the full CD10 switch (2 xi S/(xi S + v_sig^2),
    v_sig = max_j [c_bar - min(0, v_ij . x_hat_ij)]), S = H^2 max(0, -D(div v)/Dt).

Usage: python3 bench/noh_switch_limiter.py IC.hdf5   (IC: `ics noh --n 20 --kernel wendland-c2`)
"""
import argparse

import h5py
import numpy as np
from scipy.spatial import cKDTree

GAMMA_K = 1.936492  # Wendland C2 support H = gamma_K h (docs/physics.md 1.3)


def w_c2(r, H):
    q = np.clip(r / H, 0.0, 1.0)
    return 21.0 / (2.0 * np.pi) / H**3 * (1 - q) ** 4 * (1 + 4 * q)


def dw_c2(r, H):
    q = np.clip(r / H, 0.0, 1.0)
    return 21.0 / (2.0 * np.pi) / H**4 * (-20.0 * q * (1 - q) ** 3)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ic")
    ap.add_argument("--r-max", type=float, default=0.8, help="use particles within this radius")
    args = ap.parse_args()
    with h5py.File(args.ic, "r") as f:
        g = f["PartType0"]
        x, v, m = g["Coordinates"][:], g["Velocities"][:], g["Masses"][:]
        h, u = g["SmoothingLength"][:], g["InternalEnergy"][:]
    H = GAMMA_K * h
    c = np.sqrt(5.0 / 3.0 * 2.0 / 3.0 * u)
    n = len(x)
    nb = cKDTree(x).query_ball_point(x, H)
    rho, grad_v = np.zeros(n), np.zeros((n, 3, 3))
    for i in range(n):
        j = np.array(nb[i])
        d = x[i] - x[j]
        r = np.linalg.norm(d, axis=1)
        rho[i] = (m[j] * w_c2(r, H[i])).sum()
        ok = r > 0
        gw = dw_c2(r[ok], H[i])[:, None] * d[ok] / r[ok, None]  # grad_i W_ij
        grad_v[i] = (m[j][ok, None, None] * (v[j][ok] - v[i])[:, :, None] * gw[:, None, :]).sum(0)
    grad_v /= rho[:, None, None]
    div = np.trace(grad_v, axis1=1, axis2=2)
    shear = 0.5 * (grad_v + grad_v.transpose(0, 2, 1)) - div[:, None, None] / 3 * np.eye(3)
    ss = (shear**2).sum((1, 2))
    R = np.array([(np.sign(div[nb[i]]) * m[nb[i]] * w_c2(np.linalg.norm(x[i] - x[nb[i]], axis=1), H[i])).sum()
                  for i in range(n)]) / rho
    big = (2 * (1 - R) ** 4 * div) ** 2
    xi = big / (big + ss)
    ddiv = -np.einsum("iab,iba->i", grad_v, grad_v)
    vs_anarchy, vs_cd10 = np.zeros(n), np.zeros(n)
    for i in range(n):
        j = np.array([k for k in nb[i] if k != i])
        d = x[i] - x[j]
        r = np.linalg.norm(d, axis=1)
        mu = np.minimum(((v[i] - v[j]) * d).sum(1) / r, 0.0)
        vs_anarchy[i] = max(2 * c[i], (c[i] + c[j] - 3 * mu).max())
        vs_cd10[i] = (0.5 * (c[i] + c[j]) - mu).max()
    S = H**2 * np.maximum(0.0, -ddiv)
    a_anarchy = 2 * S / (S + 0.25 * vs_anarchy**2)
    a_cd10 = 2 * xi * S / (xi * S + vs_cd10**2)
    rad = np.linalg.norm(x - x.mean(0), axis=1)
    sel = rad < args.r_max

    def q(a):
        return f"median {np.median(a[sel]):.4g} [10-90 %: {np.percentile(a[sel], 10):.4g}, {np.percentile(a[sel], 90):.4g}]"

    print(f"{sel.sum()} of {n} particles within r < {args.r_max}")
    print(f"div v            {q(div)}  (exact -2/r: median {np.median(-2 / rad[sel]):.4g})")
    print(f"D(div v)/Dt      {q(ddiv)}  (exact -2/r^2: median {np.median(-2 / rad[sel] ** 2):.4g})")
    print(f"R                {q(R)}")
    print(f"xi (CD10)        {q(xi)}")
    print(f"alpha_loc ANARCHY-PU/SWIFT  {q(a_anarchy)}")
    print(f"alpha_loc full CD10         {q(a_cd10)}")


if __name__ == "__main__":
    main()
