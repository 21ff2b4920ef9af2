// LastGood (diagnostics/last_good.hpp): the failure's <base>_last_good.hdf5 rows are those of the
// particles as remembered at the step's start, the first copy of a particle winning; every other
// row is the particle as it is now.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "diagnostics/last_good.hpp"
#include "hydro/density_sph.hpp"
#include "io/snapshot_fields.hpp"
#include "kernels/kernels.hpp"

namespace arena {
namespace {

using S = DensityEnergy;
using Part = S::Part;

Part particle(double seed) {
  Part p;
  p.x = {seed, 2 * seed, 3 * seed};
  p.v = {-seed, 0.5 * seed, seed * seed};
  p.m = 1 + seed;
  p.h = 0.1 * seed;
  p.rho = 2 + seed;
  p.thermal = 3 * seed;
  p.div_v = -seed;
  p.balsara = 0.25 * seed;
  p.potential = -7 * seed;
  p.a_grav = {seed, -seed, 0.5};
  p.time_bin = static_cast<TimeBin>(1 + static_cast<int>(seed) % 5);
  p.id = static_cast<std::uint64_t>(100 + seed);
  return p;
}

// Every field's values as the snapshot writer would read them.
std::vector<std::vector<double>> rows(const SnapshotData& data) {
  std::vector<std::vector<double>> out;
  for (const auto& field : data.fields) {
    std::vector<double> scratch;
    const double* values = field.data(data.ids.size(), scratch);
    out.emplace_back(values, values + data.ids.size() * field.components);
  }
  return out;
}

SnapshotData snapshot(const std::vector<Part>& parts, bool gravity) {
  return snapshot_data<S, kernels::WendlandC2>(parts, 0.5, Box{}, RunConfig{}, {}, gravity);
}

class LastGoodRows : public ::testing::TestWithParam<bool> {};

TEST_P(LastGoodRows, AreTheRememberedParticlesFirstCopyWinning) {
  const bool gravity = GetParam();
  std::vector<Part> parts;
  for (int i = 0; i < 6; ++i) parts.push_back(particle(i + 1));
  const std::vector<Part> start = parts;

  LastGood<Part> last_good(snapshot_fields<S>(gravity));
  last_good.remember(parts, {1, 3});
  parts[1].rho = 99, parts[1].thermal = 98;  // the step changes the active particles...
  parts[3].h = 0.7, parts[3].v = {1, 1, 1};
  last_good.add(4, parts[4]);  // ...and the limiter wakes one, remembered before it changes
  parts[4].time_bin = 9;
  last_good.add(1, parts[1]);  // a later copy of a remembered particle does not win
  parts[5].rho = 42;           // an inactive particle as it is now

  std::vector<Part> expected = parts;
  expected[1] = start[1], expected[3] = start[3], expected[4] = start[4];
  auto data = snapshot(parts, gravity);
  last_good.restore_into(data);
  EXPECT_EQ(rows(data), rows(snapshot(expected, gravity)));
  EXPECT_EQ(data.ids, snapshot(expected, gravity).ids);
  EXPECT_EQ(parts[1].rho, 99) << "the particles themselves are left as they are";
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutGravity, LastGoodRows, ::testing::Bool());

// A field fixed within a step (fields_fixed_in_step: the positions) keeps no row: its value in
// the file is the particle's as it is now, which a step leaves as its drift made it; every other
// field is still the remembered one.
TEST(LastGood, FixedFieldsAreTheParticlesOwn) {
  ASSERT_EQ(fields_fixed_in_step(), std::vector<std::string>{"Coordinates"});
  std::vector<Part> parts;
  for (int i = 0; i < 4; ++i) parts.push_back(particle(i + 1));
  const std::vector<Part> start = parts;
  LastGood<Part> last_good(snapshot_fields<S>(false), fields_fixed_in_step());
  last_good.remember(parts, {0, 2});
  parts[0].rho = 99, parts[2].v = {1, 1, 1};
  parts[2].x = {0.5, 0.5, 0.5};  // not what a step does: shows where the file's positions come from
  std::vector<Part> expected = start;
  expected[2].x = parts[2].x;
  auto data = snapshot(parts, false);
  last_good.restore_into(data);
  EXPECT_EQ(rows(data), rows(snapshot(expected, false)));
}

TEST(LastGood, RefusesASnapshotOfOtherFields) {
  std::vector<Part> parts{particle(1)};
  LastGood<Part> last_good(snapshot_fields<S>(false));
  last_good.remember(parts, {0});
  auto data = snapshot(parts, true);
  EXPECT_THROW(last_good.restore_into(data), std::logic_error);
}

}  // namespace
}  // namespace arena
