#pragma once
// Isolated-boundary (non-periodic) octree self-gravity (docs/physics.md §4).
//
// Barnes-Hut with monopole + traceless quadrupole moments about each node's centre of mass.
//
// Tree: Morton (21 bits per axis) sort of the positions into an index permutation; the caller's
// arrays are never reordered. Nodes are stored in depth-first order with a "next" (skip) index, so
// the walk is stackless. Every node keeps the tight bounding box of its particles.
//
// Walk: targets are processed in groups; the tree is walked once per group that holds an active
// target. A group is a run of consecutive sibling subtrees (so a contiguous range of the sorted
// particles) holding together at most group_size particles, merged greedily in tree order below
// each node too large to be one; its box is the union of theirs. (Taking whole nodes of <=
// group_size particles instead gave groups of 16 particles on average for group_size 64 on the
// Evrard sphere: four times the walks and half-empty lane blocks.) With r = dist(com, group box) and
// b_max the distance from the node's centre of mass to the farthest corner of its bounding box, a
// node is approximated by its multipole only if
//   (1) the opening criterion holds:
//       - relative (Gadget-2/4 style, used when every particle of the group has a previous
//         acceleration |a_old| > 0 passed to compute()): G M b_max^3 / r^5 <= alpha a_min, i.e.
//         the size of the node's leading truncated (octupole) term is below alpha times the
//         smallest |a_old| of the group's particles, and also b_max < theta_max r (safety net);
//       - geometric otherwise (first evaluation): b_max < theta r (Salmon & Warren 1994);
//   (2) dist(node box, group box) >= H_g, so no pair it stands for can lie inside the softening
//       support (those pairs are summed directly with the softened kernel), and
//   (3) it holds at least min_multipole_count particles (tiny nodes are cheaper summed directly).
// The group's a_min is taken over all of its particles, active or not, and r over its whole box:
// the criterion is conservative for every target of the group. Whether a node is opened depends
// only on the tree, the group and the previous accelerations, never on which other targets are
// active, so a particle's acceleration is the same whatever the active set. Each target's sum is
// done by one thread in walk order: results do not depend on the number of threads.
//
// Accuracy/cost, RMS relative force error against direct summation (a_old from a first
// geometric pass, as the engine does; exact a_old gives the same to 3 digits), merged groups of
// <= 64 (739 groups for the 32^3 Evrard sphere, eps = 0.001):
//   geometric: Evrard 32^3 at theta 0.4: 1.9e-4.
//   relative (theta_max 0.7): Evrard 32^3: alpha 0.003: 4.6e-4 (default, 1234 interactions per
//     particle), 0.005: 6.4e-4 (1010), 0.007: 8.0e-4; at 0.005 the uniform cube (N = 4000) gives
//     5.2e-4 and the Plummer sphere (N = 4000) 4.1e-4. (With one group per node of <= 64 particles,
//     2012 groups, alpha 0.003 gave 6.1e-4, 5.6e-4 and 4.7e-4.) The default stays 0.003: the Evrard
//     du run to t = 0.8 drifts 1.06e-4 in total energy at 0.003, 1.31e-4 at 0.004 and 1.4e-4 at 0.005
//     (1.1e-4 before the merged groups).
//
// Potentials exclude the self-interaction (no -G m_i / eps term), so
// 0.5 * sum_i m_i pot_i is the potential energy.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec3.hpp"
#include "gravity/softening.hpp"

namespace arena::gravity {

/// Default tolerance alpha of the relative opening criterion (GravityParams::alpha).
/// RMS relative force error ~6e-4 on the 32^3 Evrard sphere, the N = 4000 cube and Plummer sphere.
inline constexpr double kDefaultRelativeOpeningTolerance = 0.003;
/// Default geometric safety net of the relative criterion (GravityParams::theta_max).
inline constexpr double kDefaultMaxOpeningAngle = 0.7;

struct GravityParams {
  double G = 1.0;
  double plummer_softening = 0.001;                 // Plummer-equivalent eps; support H_g = 3 eps
  double theta = 0.4;                               // geometric opening angle (used without previous accelerations)
  double alpha = kDefaultRelativeOpeningTolerance;  // relative criterion tolerance; 0 = off
  double theta_max = kDefaultMaxOpeningAngle;       // geometric bound of the relative criterion
  int leaf_size = 8;                                // max particles per leaf
  int group_size = 64;                              // max particles per target group (one walk per group)
  int min_multipole_count = 3;                      // nodes with fewer particles are always summed directly
};

/// Interaction counters of the last compute() call.
struct GravityCounters {
  std::size_t particle_particle = 0;   // target-particle pairs summed directly
  std::size_t particle_multipole = 0;  // target-node multipole evaluations
  std::size_t targets = 0;
  std::size_t groups_walked = 0;
};

class TreeGravity {
 public:
  explicit TreeGravity(GravityParams params = {});

  /// Builds the tree from scratch: O(N log N). Call when the particles have moved far.
  void build(std::span<const Vec3> pos, std::span<const double> mass);

  /// Keeps the tree topology and the permutation of the last build() and recomputes every node's
  /// bounding box and moments from the new positions and masses: O(N). The forces stay exactly as
  /// accurate as after a build (the opening tests use the refreshed boxes); only the cost grows as
  /// the nodes get looser. pos.size() must equal the size given to build().
  void refit(std::span<const Vec3> pos, std::span<const double> mass);

  /// Sum of node radii (b_max) now over their sum at the last build(); 1 right after a build.
  /// A refitted tree whose ratio has grown past ~1.3 is worth rebuilding.
  double looseness() const { return build_radius_sum_ > 0 ? radius_sum_ / build_radius_sum_ : 1.0; }

  /// Accelerations and (specific) potentials of the listed targets (indices into the arrays given
  /// to build/refit). Writes acc[i] and pot[i] for those i only; acc and pot must have size N.
  /// previous_acceleration (empty, or size N, indexed like acc): |a| of each particle from its
  /// previous gravity evaluation, 0 if none. It selects the relative opening criterion for every
  /// target group whose particles all have a value > 0 (and alpha > 0); other groups, and all
  /// groups if it is empty, use the geometric criterion with theta.
  /// Not safe to call concurrently on the same object (it updates the counters).
  void compute(std::span<const std::size_t> targets, std::span<Vec3> acc, std::span<double> pot,
               std::span<const double> previous_acceleration = {}) const;

  /// compute() for every particle.
  void compute_all(std::span<Vec3> acc, std::span<double> pot,
                   std::span<const double> previous_acceleration = {}) const;

  /// Total interactions (particle-particle + particle-multipole) of the last compute().
  std::size_t interactions() const { return counters_.particle_particle + counters_.particle_multipole; }
  const GravityCounters& counters() const { return counters_; }

  const GravityParams& params() const { return params_; }
  std::size_t size() const { return n_; }
  std::size_t node_count() const { return nodes_.size(); }
  std::size_t group_count() const { return groups_.size(); }

 public:
  struct Scratch;  // per-thread interaction lists (tree_gravity.cpp)

 private:
  struct Node {
    double cx, cy, cz, m;                 // centre of mass, mass
    double qxx, qxy, qxz, qyy, qyz, qzz;  // traceless quadrupole sum m (3 d d - d^2 I)
    double lo[3], hi[3];                  // tight bounding box
    double bmax2;                         // squared distance com -> farthest box corner
    double mb3;                           // m * b_max^3 (relative opening criterion)
    std::uint32_t begin, end;             // particle range in sorted order
    std::uint32_t next;                   // index of the node after this subtree
    std::uint32_t leaf;                   // 1 if leaf
  };

  std::uint32_t build_node(std::uint32_t begin, std::uint32_t end, int level, bool in_group);
  void load_sorted(std::span<const Vec3> pos, std::span<const double> mass);
  void compute_moments();
  struct Group {
    std::uint32_t first, end_node;  // its subtrees: nodes [first, end_node) in depth-first order
    std::uint32_t begin, end;       // particle range in sorted order
    double lo[3], hi[3];            // bounding box of its particles
  };

  void close_group(std::uint32_t first, std::uint32_t begin, std::uint32_t end);
  void walk_group(const Group& g, double a_min, const std::uint32_t* tgt, std::size_t nt, std::span<Vec3> acc,
                  std::span<double> pot, GravityCounters& cnt, Scratch& scratch) const;

  GravityParams params_;
  SofteningKernel kernel_;
  std::size_t n_ = 0;
  std::vector<std::uint64_t> keys_;        // sorted Morton keys
  std::vector<std::uint32_t> perm_;        // sorted position -> caller index
  std::vector<std::uint32_t> rank_;        // caller index -> sorted position
  std::vector<double> sx_, sy_, sz_, sm_;  // sorted positions and masses
  std::vector<Node> nodes_;
  std::vector<double> mpole_;  // per node: centre of mass, mass, quadrupole (read by the evaluation)
  std::vector<Group> groups_;
  std::vector<std::uint32_t> group_of_;  // sorted position -> group id
  std::size_t max_group_count_ = 0;
  double radius_sum_ = 0, build_radius_sum_ = 0;
  mutable GravityCounters counters_;
  mutable std::vector<std::uint32_t> group_fill_, group_start_, target_list_, active_groups_;
  mutable std::vector<double> group_amin_;  // per active group: min previous |a| (0 = none)
};

/// Reference O(N * targets) direct summation with the same softened kernel (self-term excluded).
/// Writes acc[i], pot[i] for the listed targets only. OpenMP over targets; each target's sum runs
/// over the sources in index order. Returns the number of pair interactions.
std::size_t direct_summation(std::span<const Vec3> pos, std::span<const double> mass,
                             std::span<const std::size_t> targets, const GravityParams& params, std::span<Vec3> acc,
                             std::span<double> pot);

/// Potential energy 0.5 * sum_i m_i pot_i (pot from compute()/direct_summation(), all particles).
double potential_energy(std::span<const double> mass, std::span<const double> pot);

/// Gravity time step (PHYSICS §4, SWIFT gravity_compute_timestep_self):
/// dt = sqrt(2 eta_g eps / |a_grav + a_hydro|); +infinity if the acceleration is zero.
double gravity_timestep(const Vec3& a_total, double eta_g = 0.025, double plummer_eps = 0.001);

}  // namespace arena::gravity
