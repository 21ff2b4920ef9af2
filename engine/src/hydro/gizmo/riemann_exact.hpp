#pragma once
// Exact Riemann solver for the 1D Euler equations of an ideal gas (Toro, "Riemann Solvers and
// Numerical Methods for Fluid Dynamics", ch. 4; docs/physics.md §5.5), with vacuum (Toro ch. 4.6).
// Used by the tests (reference Godunov flux) and by the analysis (Sod exact solution).
//
//   ExactRiemannSolver rs({rhoL, uL, PL}, {rhoR, uR, PR}, gamma);
//   rs.p_star(), rs.u_star(), rs.rho_star_left(), rs.rho_star_right();
//   Sample1D s = rs.sample((x - x0) / t);
#include <algorithm>
#include <cmath>

#include "hydro/gizmo/riemann_common.hpp"
#include "hydro/gizmo/riemann_vacuum.hpp"

namespace arena::gizmo {

/// A 1D primitive state (density, normal velocity, pressure).
struct State1D {
  double rho = 0;
  double u = 0;
  double P = 0;
};

class ExactRiemannSolver {
 public:
  /// Solves for the star state: Newton iteration on f_L(p) + f_R(p) + (u_R - u_L) = 0 to a relative
  /// tolerance `tol` (Toro's criterion 2|p_k - p_{k-1}|/(p_k + p_{k-1})), from Toro's adaptive
  /// initial guess. Vacuum (a side with rho <= 0, or 2(a_L + a_R)/(gamma - 1) <= u_R - u_L) is
  /// solved exactly without iteration; then p* = 0.
  ExactRiemannSolver(const State1D& L, const State1D& R, double gamma, double tol = 1e-12, int max_iter = 100)
      : L_(L), R_(R), g_(gamma) {
    aL_ = sound_speed(L.rho, L.P, gamma);
    aR_ = sound_speed(R.rho, R.P, gamma);
    vacuum_ = is_vacuum(L.rho, R.rho, L.u, R.u, aL_, aR_, gamma);
    if (vacuum_) {
      if (L.rho > 0.0 && R.rho > 0.0) {  // generated vacuum: report the fronts' mean speed
        u_star_ = 0.5 * (L.u + 2.0 * aL_ / (g_ - 1.0) + R.u - 2.0 * aR_ / (g_ - 1.0));
      } else if (L.rho > 0.0) {
        u_star_ = L.u + 2.0 * aL_ / (g_ - 1.0);
      } else if (R.rho > 0.0) {
        u_star_ = R.u - 2.0 * aR_ / (g_ - 1.0);
      }
      return;
    }
    solve(tol, max_iter);
  }

  /// True if the solution contains vacuum (then p* = 0, the rho* are 0 and u* is the speed of the
  /// vacuum front -- the mean of the two fronts for generated vacuum).
  bool vacuum() const { return vacuum_; }
  double p_star() const { return p_star_; }
  double u_star() const { return u_star_; }
  double rho_star_left() const { return rho_starL_; }
  double rho_star_right() const { return rho_starR_; }
  double sound_speed_left() const { return aL_; }
  double sound_speed_right() const { return aR_; }
  int iterations() const { return iterations_; }

  /// f_L(p*) + f_R(p*) + (u_R - u_L): the star-pressure equation's residual (0 for vacuum).
  double residual() const {
    if (vacuum_) return 0.0;
    double fL, dfL, fR, dfR;
    pressure_function(L_, aL_, p_star_, fL, dfL);
    pressure_function(R_, aR_, p_star_, fR, dfR);
    return fL + fR + (R_.u - L_.u);
  }

  /// Speed of the left (right) shock, meaningful when p* > P_L (p* > P_R).
  double shock_speed_left() const { return L_.u - mass_flux(L_, p_star_) / L_.rho; }
  double shock_speed_right() const { return R_.u + mass_flux(R_, p_star_) / R_.rho; }

  /// The solution at x/t = xi (Toro ch. 4.5 sampling; 4.6 with vacuum).
  Sample1D sample(double xi) const {
    if (vacuum_) {
      return sample_vacuum(L_.rho, L_.u, L_.P, aL_, R_.rho, R_.u, R_.P, aR_, xi, g_);
    }
    const double g = g_;
    if (xi <= u_star_) {     // left of the contact
      if (p_star_ > L_.P) {  // left shock
        if (xi <= shock_speed_left()) return {L_.rho, L_.u, L_.P, -1};
        return {rho_starL_, u_star_, p_star_, -1};
      }
      // left rarefaction
      if (xi <= L_.u - aL_) return {L_.rho, L_.u, L_.P, -1};
      const double a_starL = aL_ * std::pow(p_star_ / L_.P, 0.5 * (g - 1.0) / g);
      if (xi >= u_star_ - a_starL) return {rho_starL_, u_star_, p_star_, -1};
      return detail::left_fan(L_.rho, L_.u, L_.P, aL_, xi, g);
    }
    // right of the contact
    if (p_star_ > R_.P) {  // right shock
      if (xi >= shock_speed_right()) return {R_.rho, R_.u, R_.P, +1};
      return {rho_starR_, u_star_, p_star_, +1};
    }
    // right rarefaction
    if (xi >= R_.u + aR_) return {R_.rho, R_.u, R_.P, +1};
    const double a_starR = aR_ * std::pow(p_star_ / R_.P, 0.5 * (g - 1.0) / g);
    if (xi <= u_star_ + a_starR) return {rho_starR_, u_star_, p_star_, +1};
    return detail::right_fan(R_.rho, R_.u, R_.P, aR_, xi, g);
  }

 private:
  /// Shock mass flux Q_K = sqrt((p + B_K)/A_K) (Toro 4.20), written without dividing by P_K.
  double mass_flux(const State1D& K, double p) const {
    return std::sqrt(0.5 * K.rho * ((g_ + 1.0) * p + (g_ - 1.0) * K.P));
  }

  /// f_K(p) and its derivative (Toro 4.6, 4.7, 4.37).
  void pressure_function(const State1D& K, double aK, double p, double& f, double& df) const {
    const double g = g_;
    if (p > K.P) {  // shock
      const double A = 2.0 / ((g + 1.0) * K.rho);
      const double B = (g - 1.0) / (g + 1.0) * K.P;
      const double s = std::sqrt(A / (p + B));
      f = (p - K.P) * s;
      df = s * (1.0 - 0.5 * (p - K.P) / (p + B));
    } else {  // rarefaction (P_K > 0 here since p > 0)
      const double pr = p / K.P;
      f = 2.0 * aK / (g - 1.0) * (std::pow(pr, 0.5 * (g - 1.0) / g) - 1.0);
      df = std::pow(pr, -0.5 * (g + 1.0) / g) / (K.rho * aK);
    }
  }

  /// Toro's adaptive initial guess (subroutine GUESSP, ch. 4.3.2 / 9.5.1).
  double initial_guess() const {
    const double g = g_;
    const double pmin = std::min(L_.P, R_.P);
    const double pmax = std::max(L_.P, R_.P);
    const double ppv = std::max(0.0, 0.5 * (L_.P + R_.P) - 0.125 * (R_.u - L_.u) * (L_.rho + R_.rho) * (aL_ + aR_));
    if (pmax <= 2.0 * pmin && pmin <= ppv && ppv <= pmax) return ppv;  // PVRS
    if (ppv < pmin && pmin > 0.0) {                                    // two-rarefaction approximation
      const double z = 0.5 * (g - 1.0) / g;
      const double num = aL_ + aR_ - 0.5 * (g - 1.0) * (R_.u - L_.u);
      const double den = aL_ / std::pow(L_.P, z) + aR_ / std::pow(R_.P, z);
      return std::pow(num / den, 1.0 / z);
    }
    // two-shock approximation, from the PVRS value
    const double p0 = std::max(ppv, 1e-6 * p_scale_);
    const double gL = std::sqrt((2.0 / ((g + 1.0) * L_.rho)) / (p0 + (g - 1.0) / (g + 1.0) * L_.P));
    const double gR = std::sqrt((2.0 / ((g + 1.0) * R_.rho)) / (p0 + (g - 1.0) / (g + 1.0) * R_.P));
    return (gL * L_.P + gR * R_.P - (R_.u - L_.u)) / (gL + gR);
  }

  void solve(double tol, int max_iter) {
    const double g = g_;
    const double du = R_.u - L_.u;
    // Pressure scale, including the collision pressure rho du^2 (for pressureless states).
    p_scale_ = std::max(L_.P, R_.P) + 0.25 * (L_.rho + R_.rho) * du * du;
    double p = initial_guess();
    if (!(p > 0.0)) p = 1e-6 * p_scale_;
    // f = f_L + f_R + du is increasing and concave in p, so a Newton step from any p > 0 lands at
    // or below the root, and from below the root the iterates increase monotonically to it. A
    // step that lands at p <= 0 is replaced by p/1000 (the root lies below p): this also finds
    // near-vacuum roots many decades below the initial guess.
    for (iterations_ = 1; iterations_ <= max_iter; ++iterations_) {
      double fL, dfL, fR, dfR;
      pressure_function(L_, aL_, p, fL, dfL);
      pressure_function(R_, aR_, p, fR, dfR);
      const double residual = fL + fR + du;
      // Near vacuum p* can be far below the pressures; stop when f is zero to round-off.
      if (std::abs(residual) <= 1e-15 * (std::abs(fL) + std::abs(fR) + std::abs(du))) break;
      double p_new = p - residual / (dfL + dfR);
      if (!(p_new > 0.0)) p_new = 1e-3 * p;
      const double change = 2.0 * std::abs(p_new - p) / (p_new + p);
      p = p_new;
      if (change <= tol) break;
    }
    p_star_ = p;
    double fL, dfL, fR, dfR;
    pressure_function(L_, aL_, p, fL, dfL);
    pressure_function(R_, aR_, p, fR, dfR);
    u_star_ = 0.5 * (L_.u + R_.u) + 0.5 * (fR - fL);
    const double gr = (g - 1.0) / (g + 1.0);
    rho_starL_ = p > L_.P ? L_.rho * (p + gr * L_.P) / (gr * p + L_.P) : L_.rho * std::pow(p / L_.P, 1.0 / g);
    rho_starR_ = p > R_.P ? R_.rho * (p + gr * R_.P) / (gr * p + R_.P) : R_.rho * std::pow(p / R_.P, 1.0 / g);
  }

  State1D L_, R_;
  double g_;
  double aL_ = 0, aR_ = 0;
  bool vacuum_ = false;
  double p_star_ = 0, u_star_ = 0, rho_starL_ = 0, rho_starR_ = 0;
  double p_scale_ = 0;
  int iterations_ = 0;
};

/// The exact Godunov flux: the exact solution of the Riemann problem along n, sampled at the face
/// (x/t = 0 in the face frame), its Euler flux, de-boosted with v_f. Same conventions as the GIZMO
/// solvers (face-frame states, lab-frame flux per unit area from L to R); the tangential velocity
/// is that of the side of the contact the face lies on.
inline Flux exact_godunov_flux(const RiemannState& L, const RiemannState& R, const Vec3& n, const Vec3& v_f,
                               double gamma) {
  const double uL = dot(L.v, n);
  const double uR = dot(R.v, n);
  const ExactRiemannSolver rs({L.rho, uL, L.P}, {R.rho, uR, R.P}, gamma);
  const Sample1D s = rs.sample(0.0);
  if (s.side == 0) return {};
  const RiemannState& K = s.side < 0 ? L : R;
  const double uK = s.side < 0 ? uL : uR;
  const RiemannState W{s.rho, K.v + (s.u - uK) * n, s.P};
  return deboost(euler_flux(W, n, gamma), v_f);
}

}  // namespace arena::gizmo
