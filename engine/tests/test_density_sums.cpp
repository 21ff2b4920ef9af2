// The SPH density loop's results against direct sums over every particle pair: rho, div v, |curl v|
// and each scheme's grad-h term (DU/DA's f_i from d rho/dh, PU's P-bar and F_i from d P-bar/dh).
// The loop keeps the neighbour sums of curl v, d rho/dh and d P-bar/dh in locals
// (S::DensitySums), not in the particle; this checks what it leaves in the particle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim_helpers.hpp"

using namespace arena;
using Kernel = kernels::WendlandC2;

namespace {

template <class S>
class DensitySums : public ::testing::Test {};
using Schemes = ::testing::Types<DensityEnergy, DensityEntropy, PressureEnergy, AnarchyPu>;
TYPED_TEST_SUITE(DensitySums, Schemes);

// A jittered periodic lattice with a random velocity field (compression and shear: div v and
// curl v both nonzero) and a random u (so P-bar differs from (gamma-1) rho u).
InitialConditions stirred_lattice() {
  auto ic = test::lattice(8, 1.0, 1.0, 0.2, 5);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> gauss(0.0, 0.3);
  std::uniform_real_distribution<double> uniform(0.5, 2.0);
  for (auto& v : ic.v) v = {gauss(rng), gauss(rng), gauss(rng)};
  for (auto& u : ic.u) u = uniform(rng);
  return ic;
}

// The u that P-bar sums (PU's schemes; the density-based ones sum no u).
template <class Part>
double u_of(const Part& p) {
  if constexpr (requires { p.u; })
    return p.u;
  else
    return 0.0;
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-300); }

TYPED_TEST(DensitySums, LoopResultsEqualDirectSumsOverAllPairs) {
  using S = TypeParam;
  auto file = ParameterFile::from_string("Scheme:\n  kernel: wendland-c2\n");
  const auto params = S::read_params(file);
  Simulation<S, Kernel> sim(test::config_for("density-sums", 0.01), params, stirred_lattice(), {});
  sim.initialise();  // the density loop at t = 0, then the first force loop and kick1 (x, v, u, h unchanged)
  const auto& parts = sim.particles();
  const Box box = stirred_lattice().box;
  double worst = 0;
  for (const auto& pi : parts) {
    const double h_inv = 1.0 / pi.h;
    const double w0 = kernels::self_value<Kernel>(h_inv);
    double n = w0, dn_dh = -3.0 * w0 * h_inv, rho = pi.m * w0, drho_dh = -3.0 * pi.m * w0 * h_inv;
    double P = pi.m * u_of(pi) * w0, dP_dh = -3.0 * pi.m * u_of(pi) * w0 * h_inv, div_v = 0;
    Vec3 curl{};
    for (const auto& pj : parts) {
      if (&pj == &pi) continue;
      const Vec3 dx = box.nearest(pi.x - pj.x);
      const double r = norm(dx);
      if (r >= Kernel::gamma * pi.h) continue;
      const auto W = kernels::evaluate<Kernel>(r, h_inv);
      n += W.w, dn_dh += W.dw_dh;
      rho += pj.m * W.w, drho_dh += pj.m * W.dw_dh;
      P += pj.m * u_of(pj) * W.w, dP_dh += pj.m * u_of(pj) * W.dw_dh;
      const double factor = pj.m * W.dw_dr / r;
      div_v -= factor * dot(pi.v - pj.v, dx);
      curl += factor * cross(pi.v - pj.v, dx);
    }
    const double checks[][2] = {{pi.rho, rho}, {pi.div_v, div_v / rho}, {pi.curl_v, norm(curl) / rho}};
    for (const auto& [loop, direct] : checks) {
      EXPECT_LT(relative(loop, direct), 1e-11) << "particle " << pi.id;
      worst = std::max(worst, relative(loop, direct));
    }
    if constexpr (std::is_same_v<typename S::Part, DensitySphPart>) {
      const double bracket = pi.h / (3.0 * rho) * drho_dh;
      ASSERT_GT(bracket, -0.9999);
      EXPECT_LT(relative(pi.f_gradh, 1.0 / (1.0 + bracket)), 1e-11) << "particle " << pi.id;
    } else {
      const double bracket = pi.h / (3.0 * n) * dn_dh;
      ASSERT_GT(bracket, -0.9999);
      const double F = pi.h / (3.0 * n) * dP_dh / (1.0 + bracket);  // (gamma-1) cancels
      EXPECT_LT(relative(pi.gradh_F, F), 1e-10) << "particle " << pi.id;
      // P-bar: AnarchyPu's kick2 moves it with u_full - u, which is 0 at t = 0.
      EXPECT_LT(relative(pi.P, (hydro_gamma - 1.0) * P), 1e-11) << "particle " << pi.id;
      worst = std::max(worst, relative(pi.gradh_F, F));
    }
  }
  this->RecordProperty("worst_relative_difference", std::to_string(worst));
}

}  // namespace
