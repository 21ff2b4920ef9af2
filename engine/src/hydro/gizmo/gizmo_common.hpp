#pragma once
// GIZMO (SPH-ALE; Hopkins 2015) machinery shared by MFM and MFV (docs/physics.md 2.5): the particle
// state, the run-time parameters, the density loop (volume, E matrix, condition number and w_corr)
// and the gradient loop (matrix gradients with the SPH fallback, neighbour extrema for the cell
// limiter). SWIFT@2019 src/hydro/GizmoMFM|GizmoMFV/hydro.h, hydro_gradients_gizmo.h.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "core/errors.hpp"
#include "core/parameters.hpp"
#include "core/particle.hpp"
#include "hydro/force_pair_batch.hpp"
#include "hydro/gizmo/riemann_hllc.hpp"
#include "hydro/gizmo/slope_limiters.hpp"
#include "hydro/pair_geometry.hpp"

namespace arena::gizmo {

// const.h of SWIFT: const_gizmo_max_condition_number, const_gizmo_min_wcorr,
// const_gizmo_w_correction_factor.
constexpr double max_condition_number = 100.0;
constexpr double min_w_corr = 0.5;
constexpr double w_corr_factor = 0.9;

// Symmetric use only needs a general 3x3 matrix (row-major).
struct Mat3 {
  std::array<double, 9> a{};
  double& operator()(int i, int j) { return a[3 * i + j]; }
  double operator()(int i, int j) const { return a[3 * i + j]; }
};

inline Vec3 operator*(const Mat3& m, const Vec3& v) {
  return {m(0, 0) * v.x + m(0, 1) * v.y + m(0, 2) * v.z, m(1, 0) * v.x + m(1, 1) * v.y + m(1, 2) * v.z,
          m(2, 0) * v.x + m(2, 1) * v.y + m(2, 2) * v.z};
}

inline double frobenius2(const Mat3& m) {
  double s = 0;
  for (double x : m.a) s += x * x;
  return s;
}

// Inverse by cofactors; false (and `inv` zero) when singular or not finite.
inline bool invert(const Mat3& m, Mat3& inv) {
  const double c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
  const double c01 = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
  const double c02 = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
  const double det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
  inv = {};
  if (!(det != 0) || !std::isfinite(det)) return false;
  const double d = 1.0 / det;
  inv(0, 0) = c00 * d;
  inv(0, 1) = (m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2)) * d;
  inv(0, 2) = (m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1)) * d;
  inv(1, 0) = c01 * d;
  inv(1, 1) = (m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0)) * d;
  inv(1, 2) = (m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2)) * d;
  inv(2, 0) = c02 * d;
  inv(2, 1) = (m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1)) * d;
  inv(2, 2) = (m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0)) * d;
  for (double x : inv.a)
    if (!std::isfinite(x)) {
      inv = {};
      return false;
    }
  return true;
}

// cond = (1/3) sqrt(|E|_F^2 |E^-1|_F^2) (docs/physics.md 2.5); a singular E is +inf. Sets B = E^-1
// (zero when singular, so that a stale singular B contributes no face area).
inline double invert_with_condition(const Mat3& E, Mat3& B) {
  if (!invert(E, B)) return std::numeric_limits<double>::infinity();
  return std::sqrt(frobenius2(E) * frobenius2(B)) / 3.0;
}

// Gizmo.energy_conversion: how a kick turns the flux of total energy into thermal energy
// (docs/physics.md 2.5, "Energy conversion of the kick").
enum class EnergyConversion : std::uint8_t {
  // The flux loop's F_E - u.F_p + |u|^2 F_m / 2 with u the velocity the last kick left (SWIFT@2019):
  // |dp|^2 / 2m too much thermal energy per step, first order in dt over a run.
  swift2019 = 0,
  // The same with u predicted to the force evaluation, u = p/m + (dp/dt / m + a_grav) dt/2 (Hopkins'
  // GIZMO, VelPred): the midpoint of the two half-kicks that apply the rates, second order.
  predicted = 1,
  // The total energy E + |p|^2/2m integrated with the flux of total energy and the thermal energy
  // derived from it (Hopkins 2015 sec. 2, U = (rho, rho v, rho e); SWIFT's GIZMO_TOTAL_ENERGY), done
  // per kick on E: E += F_E dt - (the kinetic-energy change of the kick's fluxes).
  total = 2,
};

// Primitive index: 0 rho, 1-3 w_x, w_y, w_z, 4 P.
constexpr int n_primitives = 5;

struct GizmoPart : PartCore {
  // What the flux loop's lanes read of a partner (gizmo_flux_batch.hpp), together from the start of
  // a cache line: with PartCore's v, m, h and rho that is six lines, read in place. (A packed copy
  // of them per particle, five lines, was 320 bytes per particle at the peak of memory.)
  // Primitives W = (rho, w, P); rho is PartCore::rho. c = sqrt(gamma P / rho).
  alignas(64) Vec3 w;
  double P = 0;
  double c = 0;
  // Geometry from the density loop. B holds the sums of E_i while the loop adds them up and E_i^-1
  // once density_finish has inverted it: E itself is not kept (72 bytes per particle less).
  double volume = 0;
  double w_corr = 1;
  Mat3 B;
  // Gradients of the primitives, limited by the cell limiter as the gradient loop ends (the
  // neighbour extrema it needs are not kept: 88 bytes per particle less).
  std::array<Vec3, n_primitives> gradient{};
  // Conserved Q = (m, p, E); m is PartCore::m, E the total thermal energy m u.
  Vec3 momentum;
  double energy = 0;
  double kernel_sum = 0;  // V^-1 accumulator
  double condition = 0;
  // Flux rates from the latest force loop (2019 scheme; zero in the conservative exchange, which
  // keeps its time-integrated fluxes below instead). v_max is PartCore::v_sig.
  double dm_dt = 0;
  Vec3 dp_dt;
  double dE_dt = 0;
  Vec3 mass_flux_dx;  // sum_j F_m,ij x_ij (MFV gravity work term)
  // Gizmo.energy_conversion (docs/physics.md 2.5, "Energy conversion of the kick"): `total` keeps
  // the total-energy rate -sum_j F_E,ij for the kick; `predicted` converts with u_predicted, the
  // velocity predicted to the force evaluation (set in prepare_force).
  double dEtot_dt = 0;
  Vec3 u_predicted;
  // HEAD conservative exchange: time-integrated fluxes, applied at kick2. flux_dt is the step
  // being closed (set in prepare_force) and -1 once kick2 has applied them ("inactive").
  // Active particles write their own; an inactive particle's part comes through the force loop's
  // per-block shares, added in block order (sim/force_loop.hpp), so the sums do not depend on
  // the thread count.
  double exchange_m = 0;
  std::array<double, 3> exchange_p{};
  double exchange_E = 0;
  double flux_dt = -1;
  bool exchange_mode = false;  // Gizmo.conservative_flux_exchange, copied in prepare_force
  bool energy_floor = false;   // Gizmo.thermal_energy_floor, copied in prepare_force
  EnergyConversion energy_conversion = EnergyConversion::swift2019;  // Gizmo.energy_conversion, copied in prepare_force

  // Gizmo.gravity_drift: swift2019 (MFV only), copied in prepare_force
  bool gravity_drift_2019 = false;
};

inline double primitive(const GizmoPart& p, int k) {
  switch (k) {
    case 0:
      return p.rho;
    case 1:
      return p.w.x;
    case 2:
      return p.w.y;
    case 3:
      return p.w.z;
    default:
      return p.P;
  }
}

inline bool well_behaved(const GizmoPart& p) { return p.w_corr > min_w_corr; }

struct Params {
  bool cell_limiter = true;
  bool face_limiter = true;
  bool limiter_include_self = false;        // include phi_i in the cell extrema (alpha >= 0)
  bool conservative_flux_exchange = false;  // HEAD option; the 2019 rates are the default
  HllcVariant hllc_variant = HllcVariant::toro;
  // Gizmo.thermal_energy_floor: a kick (and the drift's prediction) lets the thermal energy E fall
  // by at most half, as Hopkins' GIZMO limits its internal energy and as the SPH schemes here do
  // (docs/physics.md 3.3). Without it, E = m u of cold supersonic gas (kinetic/thermal ~ 1e5 on
  // Noh) goes negative on one step's conversion error F_E - u.F_p + |u|^2 F_m / 2, the clamp sets
  // it to 0, and the rescue turns the particle into vacuum, deleting its mass (stress/README.md).
  bool thermal_energy_floor = true;
  // Gizmo.gravity_drift (docs/physics.md 2.5, "Drift"): "once" adds a_grav dt to the predicted
  // fluid velocity w once per drift interval; "swift2019" (MFV only) adds the whole difference
  // v - v_full accumulated since the last kick at every drift, as SWIFT@2019's MFV did, which
  // counts the early intervals again when a particle drifts several times within its step.
  bool gravity_drift_2019 = false;
  EnergyConversion energy_conversion = EnergyConversion::total;
};

inline Params read_params(ParameterFile& file) {
  Params p;
  p.cell_limiter = file.get_bool("Gizmo.cell_limiter", true);
  p.face_limiter = file.get_bool("Gizmo.face_limiter", true);
  p.limiter_include_self = file.get_bool("Gizmo.slope_limiter_include_self", false);
  p.conservative_flux_exchange = file.get_bool("Gizmo.conservative_flux_exchange", false);
  p.thermal_energy_floor = file.get_bool("Gizmo.thermal_energy_floor", true);
  const std::string drift = file.get_string("Gizmo.gravity_drift", "once");
  if (drift != "once" && drift != "swift2019")
    throw InputError(file.path() + ": Gizmo.gravity_drift must be once or swift2019, not '" + drift + "'");
  p.gravity_drift_2019 = drift == "swift2019";
  const std::string conversion = file.get_string("Gizmo.energy_conversion", "total");
  if (conversion == "total")
    p.energy_conversion = EnergyConversion::total;
  else if (conversion == "predicted")
    p.energy_conversion = EnergyConversion::predicted;
  else if (conversion == "swift2019")
    p.energy_conversion = EnergyConversion::swift2019;
  else
    throw InputError(file.path() + ": Gizmo.energy_conversion must be total, predicted or swift2019, not '" +
                     conversion + "'");
  const std::string variant = file.get_string("Gizmo.hllc_variant", "toro");
  if (variant == "toro")
    p.hllc_variant = HllcVariant::toro;
  else if (variant == "swift2019")
    p.hllc_variant = HllcVariant::swift2019;
  else
    throw InputError(file.path() + ": Gizmo.hllc_variant must be toro or swift2019, not '" + variant + "'");
  return p;
}

// Rescue of hydro_unphysical.h (GIZMO_UNPHYSICAL_RESCUE): negative "mass" or "energy" is set to
// 0, and a zero one makes the whole state vacuum.
inline void rescue(double& mass, Vec3& velocity, double& energy) {
  if (mass < 0) mass = 0;
  if (energy < 0) energy = 0;
  if (mass == 0 || energy == 0) {
    mass = 0;
    velocity = {};
    energy = 0;
  }
}

inline void update_sound_speed(GizmoPart& p) { p.c = sound_speed(p.rho, p.P, hydro_gamma); }

// ---- density loop (gather) -------------------------------------------------------------------
inline void density_reset(GizmoPart& p) {
  p.kernel_sum = 0;
  p.B = {};  // E_i's sums until density_finish
}
inline void density_self(GizmoPart& p, double w0) { p.kernel_sum += w0; }

// E_i = sum_j (x_j - x_i)(x_j - x_i)^T W_i, self excluded; dx = x_i - x_j gives the same product.
// The sums are held in locals over a particle's neighbours (DensityLoop::accumulate_density): kept
// in pi they went through memory at every neighbour (a store into pi could alias the neighbour
// list), ten stores per pair that bounded the loop (perf, Gresho 32^3 MFM: bench/issue19_results.md
// session 15). E is symmetric term by term (x_a x_b = x_b x_a), so its upper triangle is summed and
// mirrored: the same bits as the nine sums.
struct DensitySums {
  double kernel_sum, xx, xy, xz, yy, yz, zz;
};
inline DensitySums density_sums_begin(const GizmoPart& p) {
  return {p.kernel_sum, p.B(0, 0), p.B(0, 1), p.B(0, 2), p.B(1, 1), p.B(1, 2), p.B(2, 2)};
}
inline void density_pair(DensitySums& s, const DensityPair& pair) {
  const double W = pair.Wi.w;
  const Vec3& d = pair.dx;
  s.kernel_sum += W;
  s.xx += d.x * d.x * W, s.xy += d.x * d.y * W, s.xz += d.x * d.z * W;
  s.yy += d.y * d.y * W, s.yz += d.y * d.z * W, s.zz += d.z * d.z * W;
}
inline void density_sums_end(GizmoPart& p, const DensitySums& s) {
  p.kernel_sum = s.kernel_sum;
  p.B(0, 0) = s.xx, p.B(0, 1) = p.B(1, 0) = s.xy, p.B(0, 2) = p.B(2, 0) = s.xz;
  p.B(1, 1) = s.yy, p.B(1, 2) = p.B(2, 1) = s.yz, p.B(2, 2) = s.zz;
}
// One pair into the particle itself (the scheme interface's form, for single pairs).
inline void density_pair(GizmoPart& pi, const DensityPair& pair) {
  DensitySums s = density_sums_begin(pi);
  density_pair(s, pair);
  density_sums_end(pi, s);
}

// Primitives from Q and V (divide by V, not rho), with the rescue.
inline void primitives_from_conserved(GizmoPart& p) {
  double rho = p.volume > 0 ? p.m / p.volume : 0.0;
  Vec3 w = p.m > 0 ? p.momentum * (1.0 / p.m) : Vec3{};
  double P = p.volume > 0 ? (hydro_gamma - 1.0) * p.energy / p.volume : 0.0;
  rescue(rho, w, P);
  p.rho = rho;
  p.w = w;
  p.P = P;
  update_sound_speed(p);
}

inline void density_finish(GizmoPart& p) {
  p.volume = p.kernel_sum > 0 ? 1.0 / p.kernel_sum : 0.0;
  const Mat3 E = p.B;
  p.condition = invert_with_condition(E, p.B);
  primitives_from_conserved(p);
}

// The w_corr step of fvpm_compute_volume_and_matrix: true when w_corr was reduced and the h solve
// must be repeated with n multiplied by the new w_corr.
inline bool reduce_w_corr(GizmoPart& p) {
  if (p.condition > max_condition_number && p.w_corr > min_w_corr) {
    p.w_corr *= w_corr_factor;
    return true;
  }
  return false;
}

// ---- gradient loop (gather) ------------------------------------------------------------------
// The sums live in a local object, not in the particle: a store into pi could alias pj's fields,
// so sums kept in pi would go through memory at every neighbour. They are held per component in
// rows of gradient_lanes (the primitives in lanes 0-4, the rest padding), so that a neighbour's
// terms are a few SIMD operations instead of 26 scalar chains (one of them spilled to the stack:
// perf, Gresho 32^3 MFM, bench/issue19_results.md session 15). Lane q does what the scalar sum of
// primitive q did, in the same order (the same bits).
constexpr int gradient_lanes = 8;
using GradientLanes = double __attribute__((vector_size(gradient_lanes * sizeof(double))));
struct GradientSums {
  GradientLanes gx{}, gy{}, gz{}, phi_min, phi_max;
  GradientLanes phi_i{};  // i's primitives
  double r_max = 0;
};

inline GradientSums gradient_begin(GizmoPart& p) {
  p.v_sig = 0;  // v_max is reset in prepare-gradient
  GradientSums s;
  constexpr double inf = std::numeric_limits<double>::infinity();
  s.phi_min = GradientLanes{} + inf, s.phi_max = GradientLanes{} - inf;
  for (int q = 0; q < n_primitives; ++q) s.phi_i[q] = primitive(p, q);
  return s;
}

// What the gradient loop reads of a neighbour: its primitives, packed into one cache line
// (instead of two scattered over the particle), padded to the sums' lanes.
struct alignas(64) GradientSource {
  double phi[gradient_lanes];
};
static_assert(sizeof(GradientSource) == sizeof(GradientLanes));
inline GradientSource gradient_source(const GizmoPart& p) { return {{p.rho, p.w.x, p.w.y, p.w.z, p.P, 0, 0, 0}}; }

// Well-behaved: sum (phi_j - phi_i)(x_j - x_i) W_i (B applied at the end); otherwise the SPH
// fallback sum (phi_j - phi_i) grad_i W_i (V applied at the end). Each lane's operations are
// those of the scalar sums (a fused multiply-add where GCC contracts one), so the same bits.
inline void gradient_pair(GradientSums& s, const GizmoPart& pi, const GradientSource& pj, const DensityPair& pair) {
  const bool matrix = well_behaved(pi);
  const Vec3 weight = matrix ? (-pair.Wi.w) * pair.dx : (pair.r > 0 ? pair.Wi.dw_dr / pair.r : 0.0) * pair.dx;
  GradientLanes phi_j;
  std::memcpy(&phi_j, pj.phi, sizeof phi_j);
  const GradientLanes d = phi_j - s.phi_i;
  s.gx += d * weight.x;
  s.gy += d * weight.y;
  s.gz += d * weight.z;
  s.phi_min = phi_j < s.phi_min ? phi_j : s.phi_min;  // std::min(phi_min, phi_j), lane by lane
  s.phi_max = s.phi_max < phi_j ? phi_j : s.phi_max;  // std::max(phi_max, phi_j)
  s.r_max = std::max(s.r_max, pair.r);
}

// B g with the multiply-adds GCC 12 formed in scalar code when the sums were Vec3s (the lanes would
// let it group them otherwise): (B_a1 g_y + B_a0 g_x) + B_a2 g_z, the first product rounded.
// Then the cell limiter (Gizmo.cell_limiter) with the neighbour extrema of the sums: it needs
// only i's own data, and nothing changes i's primitives before its force loop.
inline void gradient_finish(GizmoPart& p, const GradientSums& s, const Params& params) {
  const bool matrix = well_behaved(p);
  const auto& B = p.B;
  auto row = [&](int a, int k) { return madd(B(a, 2), s.gz[k], madd(B(a, 0), s.gx[k], B(a, 1) * s.gy[k])); };
  for (int k = 0; k < n_primitives; ++k) {
    const Vec3 gradient{s.gx[k], s.gy[k], s.gz[k]};
    p.gradient[k] = matrix ? Vec3{row(0, k), row(1, k), row(2, k)} : p.volume * gradient;
    if (!params.cell_limiter) continue;
    const double phi = primitive(p, k);
    double lo = s.phi_min[k], hi = s.phi_max[k];
    if (params.limiter_include_self) lo = std::min(lo, phi), hi = std::max(hi, phi);
    limit_cell_gradient(p.gradient[k], phi, lo, hi, s.r_max);
  }
}

}  // namespace arena::gizmo
