// The DU/DA force loop's chunk of pairs in SIMD lanes (hydro/density_sph.hpp force_chunk) against
// force_pair one partner at a time, as the loop called it before: bit for bit, for both thermal
// variables, every chunk length and partners beyond either support (zero kernel gradients). The
// reference is called through a function that is not inlined.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "hydro/density_sph.hpp"

namespace arena {
namespace {

template <class S>
[[gnu::noinline]] void reference_force(DensitySphPart& pi, const typename S::ForceSource* sources,
                                       const ForcePairBatch& b, const typename S::Params& params) {
  for (int k = 0; k < b.n; ++k) S::force_pair(pi, sources[b.j[k]], b.pair(k), params);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

template <class S>
void check_force_chunks() {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> signed_unit(-1, 1), positive(0.1, 2);
  std::vector<typename S::ForceSource> sources(512);
  for (auto& s : sources)
    s = {Vec3{signed_unit(rng), signed_unit(rng), signed_unit(rng)},
         positive(rng),
         positive(rng),
         positive(rng),
         positive(rng),
         positive(rng)};
  typename S::Params params{};
  for (int trial = 0; trial < 3000; ++trial) {
    DensitySphPart base;
    base.v = {signed_unit(rng), signed_unit(rng), signed_unit(rng)};
    base.rho = positive(rng), base.P = positive(rng), base.c = positive(rng);
    base.balsara = positive(rng), base.f_gradh = positive(rng), base.h = 1;
    S::force_reset(base);
    ForcePairBatch b;
    const int n = 1 + trial % ForcePairBatch::capacity;
    for (int k = 0; k < n; ++k) {
      b.add(static_cast<std::uint32_t>(rng() % sources.size()), false,
            Vec3{signed_unit(rng), signed_unit(rng), signed_unit(rng)}, positive(rng), positive(rng));
      b.r[k] = positive(rng), b.r_inv[k] = 1.0 / b.r[k], b.Wi[k] = b.Wj[k] = 0;
      b.dWi[k] = k % 5 == 1 ? 0.0 : -positive(rng);  // partners beyond H_i or H_j
      b.dWj[k] = k % 7 == 2 ? 0.0 : -positive(rng);
    }
    DensitySphPart one_by_one = base, chunked = base;
    reference_force<S>(one_by_one, sources.data(), b, params);
    S::force_chunk(chunked, sources.data(), b, params);
    ASSERT_TRUE(same_bits(one_by_one.a_hydro, chunked.a_hydro)) << "trial " << trial;
    ASSERT_TRUE(same_bits(one_by_one.dthermal_dt, chunked.dthermal_dt)) << "trial " << trial;
    ASSERT_TRUE(same_bits(one_by_one.dh_dt, chunked.dh_dt)) << "trial " << trial;
    ASSERT_TRUE(same_bits(one_by_one.v_sig, chunked.v_sig)) << "trial " << trial;
  }
}

TEST(ForceChunk, EnergySameBitsAsOnePairAtATime) { check_force_chunks<DensityEnergy>(); }
TEST(ForceChunk, EntropySameBitsAsOnePairAtATime) { check_force_chunks<DensityEntropy>(); }

}  // namespace
}  // namespace arena
