#pragma once
// Phantom-style derivative check (its test_derivs): on a lattice of uniform density whose pressure
// varies as P = (gamma-1) rho u0 (1 + eps sin 2 pi x), the acceleration of the first force
// evaluation must equal -grad P / rho = -(gamma-1) u0 eps 2 pi cos(2 pi x) x_hat to the kernel's
// smoothing accuracy (docs/physics.md 2.1-2.7). A sign, a factor or a missing grad-h term fails it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "sim_helpers.hpp"

namespace arena::test {

// One (scheme, kernel) pair of a typed test.
template <class S, class K>
struct Case {
  using Scheme = S;
  using Kernel = K;
};

struct DerivativeError {
  double amplitude_ratio;  // fitted cos(2 pi x) amplitude of a_x over the exact one
  double residual;         // rms of a_x minus the exact field, over the exact amplitude
  double transverse;       // rms of a_y and a_z, over the exact amplitude
};

// Acceleration of particle p from the latest force loop: a_hydro for SPH, dp/dt / m for GIZMO.
template <class Part>
Vec3 hydro_acceleration(const Part& p) {
  if constexpr (requires { p.dp_dt; })
    return p.dp_dt * (1.0 / p.m);
  else
    return p.a_hydro;
}

template <class S, class K>
DerivativeError pressure_gradient_error(int n = 24) {
  constexpr double u0 = 1.0, eps = 0.1, gamma = 5.0 / 3.0, two_pi = 2 * std::numbers::pi;
  auto ic = lattice(n, 1.0, u0);
  for (std::size_t i = 0; i < ic.x.size(); ++i) ic.u[i] = u0 * (1 + eps * std::sin(two_pi * ic.x[i].x));
  auto params = S::read_params(*std::make_unique<ParameterFile>(ParameterFile::from_string("")));
  Simulation<S, K> sim(config_for("derivatives", 1.0), params, ic, {});
  sim.initialise();
  const double amplitude = (gamma - 1) * u0 * eps * two_pi;  // a_x = -amplitude cos(2 pi x)
  double fit_num = 0, fit_den = 0, residual = 0, transverse = 0;
  for (const auto& p : sim.particles()) {
    const Vec3 a = hydro_acceleration(p);
    const double c = std::cos(two_pi * p.x.x);
    fit_num += -a.x * c;
    fit_den += c * c;
    residual += (a.x + amplitude * c) * (a.x + amplitude * c);
    transverse += a.y * a.y + a.z * a.z;
  }
  const double count = static_cast<double>(sim.particles().size());
  return {fit_num / fit_den / amplitude, std::sqrt(residual / count) / amplitude,
          std::sqrt(transverse / count) / amplitude};
}

// The smoothing error of a sine is about (k sigma)^2 / 2 with sigma = h/2: 1.3 % at n = 24. The
// bounds leave room for the scheme's own discretisation error and fail on any factor >= 1.1.
template <class S, class K>
void expect_pressure_gradient(int n = 24) {
  const auto e = pressure_gradient_error<S, K>(n);
  std::printf("%s/%s: amplitude ratio %.5f, residual %.2e, transverse %.2e\n", std::string(S::name).c_str(),
              std::string(K::name).c_str(), e.amplitude_ratio, e.residual, e.transverse);
  EXPECT_NEAR(e.amplitude_ratio, 1.0, 0.05);
  EXPECT_LT(e.residual, 0.05);
  EXPECT_LT(e.transverse, 1e-8);
}

}  // namespace arena::test
