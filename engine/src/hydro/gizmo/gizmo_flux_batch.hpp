#pragma once
// The GIZMO flux of one particle with a chunk of partners (hydro/force_pair_batch.hpp), evaluated
// side by side in SIMD lanes: the same steps as flux_pair (gizmo_flux.hpp), written without
// branches so that the compiler vectorises the chunk. Every value is computed unconditionally and
// then selected, because a division or sqrt inside a conditional would not be vectorised.
//
// The lanes handle the common case. A pair with a vacuum state (either reconstructed density or
// pressure zero, or generated vacuum) or with two pressureless colliding states is flagged and
// re-evaluated by the scalar flux_pair, which holds the exact solutions of those cases. The
// results are summed into i and the partners' shares in partner order, as flux_pair does. The
// conservative flux exchange (a HEAD option) also gives inactive neighbours a share and stays scalar.
#include <cstdint>
#include <type_traits>

#include "hydro/force_pair_batch.hpp"
#include "hydro/gizmo/gizmo_flux.hpp"

namespace arena::gizmo {

// What each lane leaves for the in-order sums
// (held as doubles, so that every column of the lanes has one width)
constexpr double lane_flux = 0, lane_no_face = 1, lane_scalar = 2;

// The partners are read in place from `parts` (GizmoPart's first cache lines after PartCore).
template <class Policy>
void flux_batch(GizmoPart& pi, const GizmoPart* parts, const ForcePairBatch& b, const Params& params,
                FluxShareOf<Policy>* shares) {
  const int n = b.n;
  if (params.conservative_flux_exchange) {
    for (int k = 0; k < n; ++k) {
      FluxShareOf<Policy>* share = &shares[b.j[k]];
      flux_pair<Policy>(pi, parts[b.j[k]], b.pair(k), params, b.both[k] ? share : nullptr, b.both[k] ? nullptr : share);
    }
    return;
  }
  constexpr int C = ForcePairBatch::capacity;
  constexpr double gamma = hydro_gamma;

  // The partners' data as columns.
  alignas(64) double prim[n_primitives][C], grad[n_primitives][3][C], Bj[9][C];
  alignas(64) double vj[3][C], cj[C], mj[C], hj[C], Vj[C], well_j[C];
  for (int k = 0; k < n; ++k) {
    const GizmoPart& pj = parts[b.j[k]];
    prim[0][k] = pj.rho, prim[1][k] = pj.w.x, prim[2][k] = pj.w.y, prim[3][k] = pj.w.z, prim[4][k] = pj.P;
    for (int q = 0; q < n_primitives; ++q)
      for (int a = 0; a < 3; ++a) grad[q][a][k] = pj.gradient[q][a];
    for (int e = 0; e < 9; ++e) Bj[e][k] = pj.B.a[e];
    for (int a = 0; a < 3; ++a) vj[a][k] = pj.v[a];
    cj[k] = pj.c, mj[k] = pj.m, hj[k] = pj.h, Vj[k] = pj.volume;
    well_j[k] = well_behaved(pj) ? 1.0 : 0.0;
  }

  // i's data, held in locals so that the lanes only read.
  double prim_i[n_primitives], grad_i[n_primitives][3];
  for (int q = 0; q < n_primitives; ++q) {
    prim_i[q] = primitive(pi, q);
    for (int a = 0; a < 3; ++a) grad_i[q][a] = pi.gradient[q][a];
  }
  const Mat3 Bi = pi.B;
  const double c_i = pi.c, h_i = pi.h, V_i = pi.volume;
  const double m_over_rho_i = pi.rho > 0 ? pi.m / pi.rho : 0.0;
  const double rho_i_positive = pi.rho > 0 ? 1.0 : 0.0;
  // Loop-invariant choices as doubles: the vectoriser cannot select lanes on a scalar bool.
  const double well_i = well_behaved(pi) ? 1.0 : 0.0;
  const Vec3 v_i = pi.v, w_i = pi.w;
  const Vec3 u_i = Policy::mass_flux ? w_i : v_i;  // velocity of the energy conversion
  const double u_i2 = norm2(u_i);

  alignas(64) double o_vsig[C], o_dhi[C], o_dhj[C], o_Fm[C], o_Fp[3][C], o_dEi[C], o_dEj[C];
  alignas(64) double o_result[C];

  // The loop-invariant options are compile-time constants of the lanes: GCC 12 does not vectorise
  // a select that mixes a scalar bool with a lane mask.
  auto lanes = [&](auto face_limiter_c, auto toro_c) {
    constexpr bool face_limiter = decltype(face_limiter_c)::value, toro = decltype(toro_c)::value;
#pragma omp simd
    for (int k = 0; k < n; ++k) {
      const double dx = b.dx[k], dy = b.dy[k], dz = b.dz[k], r_inv = b.r_inv[k];
      const double rho_j = prim[0][k];

      // 1. Signal speed.
      const double c_pair = c_i + cj[k];
      const double c_sum = rho_j > 0 ? c_pair * rho_i_positive : 0.0;
      const double w_dot_dx = (w_i.x - prim[1][k]) * dx + (w_i.y - prim[2][k]) * dy + (w_i.z - prim[3][k]) * dz;
      const double v_dot_dx = (v_i.x - vj[0][k]) * dx + (v_i.y - vj[1][k]) * dy + (v_i.z - vj[2][k]) * dz;
      double d = w_dot_dx;
      if constexpr (Policy::mass_flux) d = min_of(d, v_dot_dx);
      o_vsig[k] = c_sum - 3.0 * min_of(0.0, d) * r_inv;

      // 2. h rates (particle velocities, as flux_pair).
      const double dhi = mj[k] / rho_j * v_dot_dx * b.dWi[k] * r_inv;
      o_dhi[k] = rho_j > 0 ? dhi : 0.0;
      o_dhj[k] = m_over_rho_i * v_dot_dx * b.dWj[k] * r_inv;

      // 3. Face area and normal.
      const double Vjk = Vj[k];
      const double V_min = min_of(V_i, Vjk);
      const double volume_ratio = std::abs(V_i - Vjk) / V_min;
      const double X_mean = (V_i * hj[k] + Vjk * h_i) / (h_i + hj[k]);
      const bool use_mean = (V_min > 0 ? volume_ratio : 0.0) > volume_ratio_limit;
      const double si = (use_mean ? X_mean : V_i) * b.Wi[k];
      const double sj = (use_mean ? X_mean : Vjk) * b.Wj[k];
      const double bix = Bi.a[0] * dx + Bi.a[1] * dy + Bi.a[2] * dz;
      const double biy = Bi.a[3] * dx + Bi.a[4] * dy + Bi.a[5] * dz;
      const double biz = Bi.a[6] * dx + Bi.a[7] * dy + Bi.a[8] * dz;
      const double bjx = Bj[0][k] * dx + Bj[1][k] * dy + Bj[2][k] * dz;
      const double bjy = Bj[3][k] * dx + Bj[4][k] * dy + Bj[5][k] * dz;
      const double bjz = Bj[6][k] * dx + Bj[7][k] * dy + Bj[8][k] * dz;
      const double sph = (V_i * V_i * b.dWi[k] + Vjk * Vjk * b.dWj[k]) * r_inv;
      const bool matrix = well_i + well_j[k] > 1.5;
      const double Ax = matrix ? -(si * bix + sj * bjx) : sph * dx;
      const double Ay = matrix ? -(si * biy + sj * bjy) : sph * dy;
      const double Az = matrix ? -(si * biz + sj * bjz) : sph * dz;
      const double A_norm = std::sqrt(Ax * Ax + Ay * Ay + Az * Az);
      const double A_inv = 1.0 / (A_norm > 0 ? A_norm : 1.0);
      const double nx = Ax * A_inv, ny = Ay * A_inv, nz = Az * A_inv;

      // 4. Face position and velocity.
      const double fi = h_i / (h_i + hj[k]);
      const double xix = -fi * dx, xiy = -fi * dy, xiz = -fi * dz;  // x_f - x_i
      const double xjx = xix + dx, xjy = xiy + dy, xjz = xiz + dz;  // x_f - x_j
      const double vfx = v_i.x - fi * (v_i.x - vj[0][k]);
      const double vfy = v_i.y - fi * (v_i.y - vj[1][k]);
      const double vfz = v_i.z - fi * (v_i.z - vj[2][k]);

      // 5. Reconstruction with the face limiter.
      const double ratio_i = std::sqrt(xix * xix + xiy * xiy + xiz * xiz) * r_inv;
      const double ratio_j = std::sqrt(xjx * xjx + xjy * xjy + xjz * xjz) * r_inv;
      double left[n_primitives], right[n_primitives];
#pragma GCC unroll 5
      for (int q = 0; q < n_primitives; ++q) {
        const double phi_i = prim_i[q], phi_j = prim[q][k];
        const double mid_i = phi_i + (grad_i[q][0] * xix + grad_i[q][1] * xiy + grad_i[q][2] * xiz);
        const double mid_j = phi_j + (grad[q][0][k] * xjx + grad[q][1][k] * xjy + grad[q][2][k] * xjz);
        const FaceBounds bounds = face_limiter_bounds(phi_i, phi_j);
        const double lim_i = limit_face_value(phi_i, phi_j, mid_i, ratio_i, bounds);
        const double lim_j = limit_face_value(phi_j, phi_i, mid_j, ratio_j, bounds);
        left[q] = face_limiter ? lim_i : mid_i;
        right[q] = face_limiter ? lim_j : mid_j;
      }
      // The rescue makes a state with a density or pressure <= 0 (or NaN) vacuum: such lanes go
      // to the scalar flux, so the others need no clamping.
      const double rhoL = left[0], PL = left[4], rhoR = right[0], PR = right[4];
      // Face-frame velocities.
      const double Lx = left[1] - vfx, Ly = left[2] - vfy, Lz = left[3] - vfz;
      const double Rx = right[1] - vfx, Ry = right[2] - vfy, Rz = right[3] - vfz;

      // 6. Wave estimates (riemann_hllc.hpp wave_estimates).
      const double uL = Lx * nx + Ly * ny + Lz * nz;
      const double uR = Rx * nx + Ry * ny + Rz * nz;
      const double a2L = gamma * PL / rhoL, a2R = gamma * PR / rhoR;
      // (Lanes with a zero density or pressure go to the scalar flux, so their values do not matter.)
      const double aL = std::sqrt(a2L), aR = std::sqrt(a2R);
      // Cases for the scalar flux, counted as doubles (single comparisons vectorise best).
      const double vacuum = (rhoL > 0 ? 0.0 : 1.0) + (rhoR > 0 ? 0.0 : 1.0) + (PL > 0 ? 0.0 : 1.0) +
                            (PR > 0 ? 0.0 : 1.0) + (2.0 * (aL + aR) / (gamma - 1.0) <= uR - uL ? 1.0 : 0.0);
      const double ppvrs = 0.5 * (PL + PR) - 0.125 * (uR - uL) * (rhoL + rhoR) * (aL + aR);
      const double pstar = ppvrs > 0.0 ? ppvrs : 0.0;
      constexpr double shock_coeff = 0.5 * (gamma + 1.0) / gamma;
      const double tL = 1.0 + shock_coeff * (pstar / PL - 1.0), tR = 1.0 + shock_coeff * (pstar / PR - 1.0);
      const double qL = std::sqrt(pstar > PL ? tL : 1.0), qR = std::sqrt(pstar > PR ? tR : 1.0);
      const double SLmuL = -aL * qL, SRmuR = aR * qR;
      const double SL = uL + SLmuL, SR = uR + SRmuR;
      const double den = rhoL * SLmuL - rhoR * SRmuR;
      const double Sstar = (PR - PL + rhoL * uL * SLmuL - rhoR * uR * SRmuR) / den;
      // Lanes where p*/P_K overflowed (a denormal face pressure) go to the scalar flux too, whose
      // shock_speed (riemann_hllc.hpp) gives a_K q_K without the overflow.
      const double scalar = vacuum + (den < 0.0 ? 0.0 : 1.0) + (SRmuR - SLmuL < HUGE_VAL ? 0.0 : 1.0);
      const double vf_n = vfx * nx + vfy * ny + vfz * nz;

      double Fm, Fx, Fy, Fz, FE;
      if constexpr (!Policy::mass_flux) {
        // MFM middle-state flux: (0, p* n, p* (S* + v_f.n)).
        Fm = 0.0;
        Fx = pstar * nx, Fy = pstar * ny, Fz = pstar * nz;
        FE = pstar * (Sstar + vf_n);
      } else {
        // MFV HLLC (riemann_hllc.hpp hllc_side_flux) from the side K the face lies on.
        const bool on_left = Sstar >= 0.0;
        const double rK = on_left ? rhoL : rhoR, PK = on_left ? PL : PR, uK = on_left ? uL : uR;
        const double kx = on_left ? Lx : Rx, ky = on_left ? Ly : Ry, kz = on_left ? Lz : Rz;
        const double SK = on_left ? SL : SR;
        const double add_star = on_left ? (SL < 0.0 ? 1.0 : 0.0) : (SR > 0.0 ? 1.0 : 0.0);
        const double rho_u = rK * uK;
        const double rho_e = PK / (gamma - 1.0) + 0.5 * rK * (kx * kx + ky * ky + kz * kz);
        const double SKmuK = SK - uK, SstarmuK = Sstar - uK;
        const double ratio = SKmuK / (SK - Sstar);
        const double rho_star = rK * ratio;
        const double drho = rho_star - rK;
        const double P_over_SmuK = SKmuK != 0.0 ? PK / SKmuK : 0.0;
        const double mom_coeff = (toro ? rho_star : rK) * SstarmuK;
        const double e_toro = SstarmuK * (rho_star * Sstar + PK / (SK - Sstar));
        const double e_2019 = SstarmuK * (rK * Sstar + P_over_SmuK);
        const double denergy = (ratio - 1.0) * rho_e + (toro ? e_toro : e_2019);
        // F_K, plus S_K (U*_K - U_K) only if the K wave has crossed the face (the star terms are
        // not finite when it has not: S_K may equal S*).
        const double fm0 = rho_u, fx0 = rho_u * kx + PK * nx, fy0 = rho_u * ky + PK * ny;
        const double fz0 = rho_u * kz + PK * nz, fE0 = uK * (rho_e + PK);
        const double fm1 = fm0 + SK * drho;
        const double fx1 = fx0 + SK * (drho * kx + mom_coeff * nx);
        const double fy1 = fy0 + SK * (drho * ky + mom_coeff * ny);
        const double fz1 = fz0 + SK * (drho * kz + mom_coeff * nz);
        const double fE1 = fE0 + SK * denergy;
        const bool star = add_star > 0.5;
        const double fm = star ? fm1 : fm0, fx = star ? fx1 : fx0, fy = star ? fy1 : fy0;
        const double fz = star ? fz1 : fz0, fE = star ? fE1 : fE0;
        // De-boost to the lab frame: energy first, then momentum.
        Fm = fm;
        FE = fE + (vfx * fx + vfy * fy + vfz * fz) + 0.5 * (vfx * vfx + vfy * vfy + vfz * vfz) * fm;
        Fx = fx + fm * vfx, Fy = fy + fm * vfy, Fz = fz + fm * vfz;
      }
      Fm *= A_norm, Fx *= A_norm, Fy *= A_norm, Fz *= A_norm, FE *= A_norm;
      o_Fm[k] = Fm, o_Fp[0][k] = Fx, o_Fp[1][k] = Fy, o_Fp[2][k] = Fz;

      // 7. Thermal-energy changes (thermal_energy_flux).
      o_dEi[k] = FE - (u_i.x * Fx + u_i.y * Fy + u_i.z * Fz) + 0.5 * u_i2 * Fm;
      const double ujx = Policy::mass_flux ? prim[1][k] : vj[0][k];
      const double ujy = Policy::mass_flux ? prim[2][k] : vj[1][k];
      const double ujz = Policy::mass_flux ? prim[3][k] : vj[2][k];
      o_dEj[k] = FE - (ujx * Fx + ujy * Fy + ujz * Fz) + 0.5 * (ujx * ujx + ujy * ujy + ujz * ujz) * Fm;
      o_result[k] = A_norm > 0 ? (scalar > 0.5 ? lane_scalar : lane_flux) : lane_no_face;
    }
  };
  using yes = std::true_type;
  using no = std::false_type;
  const bool toro = params.hllc_variant == HllcVariant::toro;
  if (params.face_limiter)
    toro ? lanes(yes{}, yes{}) : lanes(yes{}, no{});
  else
    toro ? lanes(no{}, yes{}) : lanes(no{}, no{});

  // The sums, in partner order. i's sums are held in locals: a store into pi could alias a
  // share, so sums kept in pi would go through memory at every partner.
  // (o_dhi and o_dhj are zero where flux_pair skips the h-rate terms.)
  struct Sums {
    double v_sig, dh_dt, dm_dt, dE_dt;
    Vec3 dp_dt, mass_flux_dx;
  };
  auto load = [](const GizmoPart& p) { return Sums{p.v_sig, p.dh_dt, p.dm_dt, p.dE_dt, p.dp_dt, p.mass_flux_dx}; };
  auto store = [](const Sums& s, GizmoPart& p) {
    p.v_sig = s.v_sig, p.dh_dt = s.dh_dt, p.dm_dt = s.dm_dt, p.dE_dt = s.dE_dt;
    p.dp_dt = s.dp_dt, p.mass_flux_dx = s.mass_flux_dx;
  };
  Sums sum = load(pi);
  for (int k = 0; k < n; ++k) {
    FluxShareOf<Policy>* share = b.both[k] ? &shares[b.j[k]] : nullptr;
    const double result = o_result[k];
    if (result == lane_scalar) {
      store(sum, pi);
      flux_pair<Policy>(pi, parts[b.j[k]], b.pair(k), params, share);
      sum = load(pi);
      continue;
    }
    sum.v_sig = std::max(sum.v_sig, o_vsig[k]);
    sum.dh_dt -= o_dhi[k];
    if (share) {
      share->v_sig = std::max(share->v_sig, o_vsig[k]);
      share->dh += o_dhj[k];
    }
    if (result == lane_no_face) continue;
    const Vec3 Fp{o_Fp[0][k], o_Fp[1][k], o_Fp[2][k]};
    sum.dm_dt -= o_Fm[k];
    sum.dp_dt -= Fp;
    sum.dE_dt -= o_dEi[k];
    const Vec3 mass_flux_dx = o_Fm[k] * Vec3{b.dx[k], b.dy[k], b.dz[k]};
    if constexpr (Policy::mass_flux) sum.mass_flux_dx += mass_flux_dx;
    if (share) {
      if constexpr (Policy::mass_flux) share->dm += o_Fm[k];
      share->dp += Fp;
      share->dE += o_dEj[k];
      if constexpr (Policy::mass_flux) share->mass_flux_dx += mass_flux_dx;
    }
  }
  store(sum, pi);
}

}  // namespace arena::gizmo
