// One thread or two, the same bits, for every scheme: the engine's sums must not depend on how
// the work is split (sim/force_loop.hpp: fixed work blocks, shares taken in block order). The hot
// spot spreads the particles over several time bins, so that the loops also meet inactive
// partners: ANARCHY-PU's conservative diffusion exchange gives those a share (InactiveShare),
// GIZMO's symmetric loop leaves active ones theirs (PairShare), and inactive ones too in its
// conservative flux exchange (Gizmo.conservative_flux_exchange). Small and parallel, it is also
// the sanitized build's whole-run check of every scheme (label "sanitize", engine/CMakeLists.txt).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <set>
#include <string>

#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim_helpers.hpp"

using namespace arena;
using Wendland = kernels::WendlandC2;

namespace {

// A whole run at `threads` threads with the scheme's default parameters and `overrides`: the
// particles at the end, sorted by id.
template <class S>
std::vector<typename S::Part> run(const InitialConditions& ic, RunConfig config, int threads,
                                  const std::string& overrides = "") {
  omp_set_num_threads(threads);
  auto file = ParameterFile::from_string(overrides);
  Simulation<S, Wendland> sim(config, S::read_params(file), ic, {});
  sim.initialise();
  while (!sim.finished()) sim.step();
  auto parts = sim.particles();
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return parts;
}

// Every particle of the two runs the same, bit for bit; more than one time bin in use.
template <class S>
void expect_same_bits(const std::vector<typename S::Part>& one, const std::vector<typename S::Part>& two) {
  ASSERT_EQ(one.size(), two.size());
  std::set<int> bins;
  for (std::size_t i = 0; i < one.size(); ++i) {
    const auto &a = one[i], &b = two[i];
    bins.insert(a.time_bin);
    ASSERT_EQ(a.id, b.id);
    ASSERT_EQ(a.time_bin, b.time_bin) << "particle " << a.id;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(a.x[k], b.x[k]) << "particle " << a.id;
      ASSERT_EQ(a.v_full[k], b.v_full[k]) << "particle " << a.id;
      ASSERT_EQ(a.a_hydro[k], b.a_hydro[k]) << "particle " << a.id;
    }
    ASSERT_EQ(a.m, b.m) << "particle " << a.id;
    ASSERT_EQ(a.h, b.h) << "particle " << a.id;
    ASSERT_EQ(a.rho, b.rho) << "particle " << a.id;
    ASSERT_EQ(S::internal_energy(a), S::internal_energy(b)) << "particle " << a.id;
    if constexpr (requires { a.momentum; }) {  // GIZMO's conserved quantities
      for (int k = 0; k < 3; ++k) ASSERT_EQ(a.momentum[k], b.momentum[k]) << "particle " << a.id;
      ASSERT_EQ(a.energy, b.energy) << "particle " << a.id;
    }
  }
  EXPECT_GT(bins.size(), 1u) << "individual time steps";
}

}  // namespace

template <class S>
class ThreadCount : public ::testing::Test {};
using AllSchemes = ::testing::Types<DensityEnergy, DensityEntropy, PressureEnergy, AnarchyPu, GizmoMfm, GizmoMfv>;
TYPED_TEST_SUITE(ThreadCount, AllSchemes);

TYPED_TEST(ThreadCount, TwoThreadsGiveTheBitsOfOne) {
  using S = TypeParam;
  // A hot spot 60 times the gas's u for the SPH schemes (it found ANARCHY-PU's thread-order
  // sum), 3 times for GIZMO, whose steps at 60 would make this a minute's run under the
  // sanitizers; both give several bins.
  constexpr bool gizmo = requires(typename S::Part p) { p.momentum; };
  const auto ic = test::stirred_box(8, gizmo ? 3.0 : 60.0);
  const auto one = run<S>(ic, test::config_for("one_thread", 0.01), 1);
  const auto two = run<S>(ic, test::config_for("two_threads", 0.01), 2);
  expect_same_bits<S>(one, two);
}

// GIZMO's conservative flux exchange gives an inactive partner its time-integrated share of each
// pair; from several blocks at once, those shares must still add up in one order.
template <class S>
class ThreadCountExchange : public ::testing::Test {};
using GizmoSchemes = ::testing::Types<GizmoMfm, GizmoMfv>;
TYPED_TEST_SUITE(ThreadCountExchange, GizmoSchemes);

TYPED_TEST(ThreadCountExchange, TwoThreadsGiveTheBitsOfOne) {
  using S = TypeParam;
  const std::string exchange = "Gizmo: {conservative_flux_exchange: true}\n";
  const auto ic = test::stirred_box(8, 3.0);
  const auto one = run<S>(ic, test::config_for("exchange_one_thread", 0.01), 1, exchange);
  const auto two = run<S>(ic, test::config_for("exchange_two_threads", 0.01), 2, exchange);
  expect_same_bits<S>(one, two);
}
