// Neighbour finding must give exactly the neighbour sets of a brute-force search
// (SWIFT tests/test27cells.c), in periodic and open boxes, gather and symmetric; so must the
// Verlet lists built from it, and keep doing so while their skin lasts; and the lazy drift's
// touched leaves must hold every partner of the active particles.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "hydro/sph_common.hpp"
#include "neighbours/neighbour_lists.hpp"
#include "neighbours/neighbour_search.hpp"
#include "neighbours/permute.hpp"
#include "neighbours/tree.hpp"

using namespace arena;

namespace {

struct Cloud {
  Box box;
  std::vector<Vec3> x;
  std::vector<double> H;
};

Cloud random_cloud(bool periodic, std::size_t n, unsigned seed) {
  Cloud c;
  c.box.periodic = periodic;
  c.box.size = {1.0, 0.8, 1.2};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < n; ++i) {
    // Clustered: half the particles in a dense blob, supports spread over a factor of 10.
    Vec3 p = i % 2 ? Vec3{u(rng), u(rng), u(rng)} : Vec3{0.3 + 0.1 * u(rng), 0.2 + 0.1 * u(rng), 0.9 + 0.1 * u(rng)};
    for (int a = 0; a < 3; ++a) p[a] *= (i % 2 ? c.box.size[a] : 1.0);
    c.box.wrap(p);
    if (!periodic && !c.box.inside(p)) p = {0.5, 0.4, 0.6};
    c.x.push_back(p);
    c.H.push_back(0.02 + 0.18 * u(rng) * u(rng));
  }
  const auto order = NeighbourTree::morton_order(c.x, c.box);
  Cloud sorted = c;
  for (std::size_t k = 0; k < n; ++k) {
    sorted.x[k] = c.x[order[k]];
    sorted.H[k] = c.H[order[k]];
  }
  return sorted;
}

std::set<std::uint32_t> from_tree(const Cloud& c, const NeighbourTree& tree, std::uint32_t i, WalkKind kind) {
  std::vector<LeafHit> hits;
  tree.walk(c.x[i], c.x[i], c.H[i], kind, hits);
  std::set<std::uint32_t> found;
  for (const auto& hit : hits)
    for (auto j = hit.begin; j < hit.end; ++j) {
      if (j == i) continue;
      const Vec3 dx = hit.needs_nearest_image ? c.box.nearest(c.x[i] - c.x[j]) : c.x[i] - (c.x[j] + hit.shift);
      const double reach = kind == WalkKind::gather ? c.H[i] : std::max(c.H[i], c.H[j]);
      if (norm2(dx) < reach * reach) found.insert(j);
    }
  return found;
}

std::set<std::uint32_t> brute_force(const Cloud& c, std::uint32_t i, WalkKind kind) {
  std::set<std::uint32_t> found;
  for (std::uint32_t j = 0; j < c.x.size(); ++j) {
    if (j == i) continue;
    const double reach = kind == WalkKind::gather ? c.H[i] : std::max(c.H[i], c.H[j]);
    if (norm2(c.box.nearest(c.x[i] - c.x[j])) < reach * reach) found.insert(j);
  }
  return found;
}

void check_against_brute_force(bool periodic, unsigned seed) {
  const Cloud c = random_cloud(periodic, 3000, seed);
  NeighbourTree tree;
  tree.build(c.x, c.H, c.box);
  std::size_t total = 0;
  for (std::uint32_t i = 0; i < c.x.size(); i += 7) {
    for (auto kind : {WalkKind::gather, WalkKind::symmetric}) {
      const auto expected = brute_force(c, i, kind);
      ASSERT_EQ(from_tree(c, tree, i, kind), expected) << "particle " << i << (periodic ? " periodic" : " open");
      total += expected.size();
    }
  }
  EXPECT_GT(total, 10000u);  // the test looked at real neighbourhoods
}

// The Verlet lists hold exactly the pairs within scale x max(H_i, H_j) at their build, once each.
void check_lists_against_brute_force(bool periodic, unsigned seed) {
  const double scale = 1.3;
  Cloud c = random_cloud(periodic, 3000, seed);
  NeighbourTree tree;
  tree.build(c.x, c.H, c.box);
  NeighbourLists lists;
  lists.build(tree, c.x, c.H, scale);
  Cloud scaled = c;
  for (auto& H : scaled.H) H *= scale;
  std::size_t total = 0;
  for (std::uint32_t i = 0; i < c.x.size(); i += 5) {
    const auto list = lists.of(i);
    const std::set<std::uint32_t> found(list.begin(), list.end());
    ASSERT_EQ(found.size(), list.size()) << "particle " << i << " listed a partner twice";
    ASSERT_EQ(found, brute_force(scaled, i, WalkKind::symmetric)) << "particle " << i;
    EXPECT_DOUBLE_EQ(lists.radius(i), scale * c.H[i]);
    total += list.size();
  }
  EXPECT_GT(total, 10000u);
}

}  // namespace

TEST(NeighbourTree, MatchesBruteForcePeriodic) { check_against_brute_force(true, 11); }
TEST(NeighbourTree, MatchesBruteForceOpen) { check_against_brute_force(false, 12); }

TEST(NeighbourTree, RefitKeepsSetsExactAfterMotion) {
  Cloud c = random_cloud(true, 2000, 13);
  NeighbourTree tree;
  tree.build(c.x, c.H, c.box);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> kick(0, 0.03);
  for (auto& p : c.x) {
    p += Vec3{kick(rng), kick(rng), kick(rng)};
    c.box.wrap(p);
  }
  for (auto& H : c.H) H *= 1.3;
  tree.refit(c.x, c.H);
  for (std::uint32_t i = 0; i < c.x.size(); i += 11)
    for (auto kind : {WalkKind::gather, WalkKind::symmetric})
      ASSERT_EQ(from_tree(c, tree, i, kind), brute_force(c, i, kind)) << "particle " << i;
}

TEST(NeighbourTree, MortonOrderIsAPermutation) {
  const Cloud c = random_cloud(false, 1000, 3);
  auto order = NeighbourTree::morton_order(c.x, c.box);
  std::sort(order.begin(), order.end());
  for (std::uint32_t k = 0; k < order.size(); ++k) ASSERT_EQ(order[k], k);
}

// Lists store partners as 16-bit offsets from i, with an escape for farther ones: on 70 000
// particles (periodic), partners across the Morton order's octant seams lie more than 32 767
// indices away, so both encodings are exercised; the decoded lists must still be exact, in order.
TEST(NeighbourLists, FarPartnersSurviveTheCompactEncoding) {
  const std::size_t n = 70000;
  Cloud c;
  c.box.periodic = true;
  c.box.size = {1.0, 1.0, 1.0};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < n; ++i) c.x.push_back({u(rng), u(rng), u(rng)});
  const auto order = NeighbourTree::morton_order(c.x, c.box);
  Cloud sorted = c;
  for (std::size_t k = 0; k < n; ++k) sorted.x[k] = c.x[order[k]];
  sorted.H.assign(n, 0.03);  // ~8 partners each
  NeighbourTree tree;
  tree.build(sorted.x, sorted.H, sorted.box);
  NeighbourLists lists;
  lists.build(tree, sorted.x, sorted.H, 1.0);
  std::size_t far = 0, checked = 0;
  for (std::uint32_t i = 0; i < n; i += 97) {
    const auto list = lists.of(i);
    const std::vector<std::uint32_t> decoded(list.begin(), list.end());
    ASSERT_EQ(decoded.size(), list.size());
    const std::set<std::uint32_t> found(decoded.begin(), decoded.end());
    ASSERT_EQ(found, brute_force(sorted, i, WalkKind::symmetric)) << "particle " << i;
    for (const auto j : decoded) far += (j > i ? j - i : i - j) > 32767;
    checked += decoded.size();
  }
  EXPECT_GT(far, 10u);  // the escape encoding was exercised
  EXPECT_GT(checked, 2000u);
}

// The in-place reorder gives exactly the sorted copy, for the Morton order of a real cloud (long
// cycles) and for the identity and a single swap (cycles of length 1 and 2).
TEST(PermuteInPlace, EqualsTheSortedCopy) {
  const Cloud c = random_cloud(true, 5000, 9);
  std::vector<Vec3> shuffled = c.x;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937_64(4));
  const auto order = NeighbourTree::morton_order(shuffled, c.box);
  std::vector<Vec3> copy(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) copy[k] = shuffled[order[k]];
  permute_in_place(shuffled, order);
  for (std::size_t k = 0; k < copy.size(); ++k) ASSERT_EQ(norm2(shuffled[k] - copy[k]), 0.0) << k;
  std::vector<int> v{10, 11, 12, 13};
  permute_in_place(v, {0, 1, 2, 3});
  EXPECT_EQ(v, (std::vector<int>{10, 11, 12, 13}));
  permute_in_place(v, {0, 2, 1, 3});
  EXPECT_EQ(v, (std::vector<int>{10, 12, 11, 13}));
  permute_in_place(v, {3, 0, 1, 2});
  EXPECT_EQ(v, (std::vector<int>{13, 10, 12, 11}));
}

TEST(NeighbourLists, MatchBruteForcePeriodic) { check_lists_against_brute_force(true, 21); }
TEST(NeighbourLists, MatchBruteForceOpen) { check_lists_against_brute_force(false, 22); }

// After every particle moved by at most D, a list that covers(i, H_i, D) still holds every
// partner within max(H_i, H_j): the skin rule the engine relies on.
TEST(NeighbourLists, CoverEveryPartnerWhileTheSkinLasts) {
  Cloud c = random_cloud(true, 3000, 23);
  NeighbourTree tree;
  tree.build(c.x, c.H, c.box);
  NeighbourLists lists;
  lists.build(tree, c.x, c.H, 1.3);
  const double D = 0.004;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : c.x) {
    Vec3 step{u(rng), u(rng), u(rng)};
    p += (D / std::max(norm(step), 1e-12)) * step;  // a displacement of exactly D
    c.box.wrap(p);
  }
  std::size_t covered = 0;
  for (std::uint32_t i = 0; i < c.x.size(); i += 3) {
    if (!lists.covers(i, c.H[i], D)) continue;
    ++covered;
    const auto list = lists.of(i);
    const std::set<std::uint32_t> found(list.begin(), list.end());
    for (const auto j : brute_force(c, i, WalkKind::symmetric))
      ASSERT_TRUE(found.count(j)) << "particle " << i << " lost partner " << j;
  }
  EXPECT_GT(covered, 500u);  // most supports exceed 2D / 0.3
}

// The lazy drift (docs/physics.md 3.7) drifts only NeighbourSearch::touched_leaves: every leaf
// holding a partner of an active particle, from the last fit's positions and supports, must be
// among them: within 1.15 H_i of i (the density loop's first gather) or within H_j of i (the
// symmetric force loop's partners, which GIZMO's flux loop evaluates), after every particle moved
// up to its leaf's speed x the time since its fit and every support grew by h_growth. The clustered
// cloud's supports spread over a factor of 10, so many partners reach an active particle only by
// their own H.
TEST(LazyDrift, TouchedLeavesHoldEveryPartnerOfTheActiveParticles) {
  using K = kernels::WendlandC2;
  for (const bool periodic : {true, false}) {
    SCOPED_TRACE(periodic ? "periodic" : "open");
    const Cloud c = random_cloud(periodic, 3000, 31);
    std::vector<sph::SphPart> parts(c.x.size());
    for (std::size_t i = 0; i < parts.size(); ++i) parts[i].x = c.x[i], parts[i].h = c.H[i] / K::gamma;
    NeighbourSearch<sph::SphPart, K> search(c.box, 1.3);
    RunSummary summary;
    search.rebuild(parts, summary);  // (already in Morton order)
    const auto& tree = search.tree();
    const auto& nodes = tree.nodes();
    const IntegerTime now = 8;
    search.start_step(now);                                  // every leaf last fitted at tick 0
    const double tick = 1e-4, speed = 0.5, h_growth = 1.12;  // moved up to 4e-4, 5 % of the smallest H
    std::vector<double> leaf_speed(nodes.size(), speed);
    std::vector<std::int32_t> active_leaves;
    for (std::size_t k = 0; k < tree.leaves().size(); k += 47) active_leaves.push_back(tree.leaves()[k]);
    const auto touched = search.touched_leaves(
        active_leaves, leaf_speed, [&](IntegerTime ticks) { return tick * static_cast<double>(ticks); }, h_growth);
    const std::set<std::int32_t> drifted(touched.begin(), touched.end());
    // The true state: each particle moved by the full bound in a seeded direction, H grown.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vec3> x(parts.size());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      Vec3 step{u(rng), u(rng), u(rng)};
      x[i] = parts[i].x + (speed * tick * now / std::max(norm(step), 1e-12)) * step;
    }
    std::size_t pairs = 0, by_own_support = 0;
    for (const auto leaf : active_leaves)
      for (auto i = nodes[leaf].begin; i < nodes[leaf].end; ++i) {
        const double Hi = h_growth * c.H[i];
        for (std::uint32_t j = 0; j < parts.size(); ++j) {
          const double r = norm(periodic ? c.box.nearest(x[i] - x[j]) : x[i] - x[j]);
          const double Hj = h_growth * c.H[j];
          if (!(r < std::max(NeighbourSearch<sph::SphPart, K>::search_margin * Hi, Hj))) continue;
          ++pairs;
          by_own_support += r >= NeighbourSearch<sph::SphPart, K>::search_margin * Hi;
          ASSERT_TRUE(drifted.count(search.leaf_of(j))) << "partner " << j << " of active " << i << " left stale";
        }
      }
    EXPECT_GT(by_own_support, pairs / 20) << pairs << " pairs";
    EXPECT_LT(touched.size(), tree.leaves().size()) << "the bound must leave some leaves stale";
    std::cout << "[ info ] " << (periodic ? "periodic" : "open") << ": " << pairs << " pairs, " << by_own_support
              << " reached by the partner's own H; " << touched.size() << " of " << tree.leaves().size()
              << " leaves touched\n";
  }
}
