#pragma once
// The engine's use of the tree gravity solver: only scenes with Gravity.enabled construct it, so
// hydro-only runs execute no gravity code and store no gravity fields. Forces are computed for the
// active particles each step (docs/physics.md 4); the tree is refitted, and rebuilt when loose or when
// the particle order changed. The solver's relative opening criterion uses |a_grav| of each
// particle's previous evaluation (kept in the particle between steps; zero before the first one,
// which therefore uses the geometric criterion with Gravity.opening_angle).
#include <cmath>
#include <cstddef>
#include <vector>

#include "core/particle.hpp"
#include "gravity/tree_gravity.hpp"
#include "restart/restart_file.hpp"
#include "sim/run_config.hpp"

namespace arena {

class GravityStage {
 public:
  explicit GravityStage(const RunConfig& config)
      : solver_({config.gravity_G, config.gravity_softening, config.gravity_theta, config.gravity_relative_tolerance,
                 config.gravity_max_opening_angle}),
        eta_(config.gravity_eta),
        softening_(config.gravity_softening) {}

  // Accelerations and potentials of the particles for which is_active(p) holds.
  template <class Part, class IsActive>
  void compute(std::vector<Part>& parts, IsActive&& is_active) {
    const std::size_t n = parts.size();
    positions_.resize(n);
    masses_.resize(n);
    previous_.resize(n);
    bool order_changed = ids_.size() != n;
    ids_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      positions_[i] = parts[i].x;
      masses_[i] = parts[i].m;
      previous_[i] = norm(parts[i].a_grav);
      order_changed = order_changed || ids_[i] != parts[i].id;
      ids_[i] = parts[i].id;
    }
    if (order_changed)
      build();
    else {
      solver_.refit(positions_, masses_);
      if (solver_.looseness() > 1.3) build();
    }
    targets_.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (is_active(parts[i])) targets_.push_back(i);
    acc_.resize(n);
    pot_.resize(n);
    solver_.compute(targets_, acc_, pot_, previous_);
    for (const auto i : targets_) {
      parts[i].a_grav = acc_[i];
      parts[i].potential = pot_[i];
    }
    interactions_ += solver_.interactions();
  }

  // sqrt(2 eta eps / |a|) with the total acceleration (docs/physics.md 4).
  template <class Part>
  double timestep(const Part& p) const {
    return gravity::gravity_timestep(p.a_hydro + p.a_grav, eta_, softening_);
  }

  std::size_t interactions() const { return interactions_; }

  // A restarted run rebuilds the tree from the positions and masses of the last build and then
  // refits as the interrupted run did, so that both open the same nodes (bit-identical forces).
  void save(RestartWriter& out) const {
    out.put_vector(ids_);
    out.put_vector(build_positions_);
    out.put_vector(build_masses_);
    out.put(interactions_);
  }
  void restore(RestartReader& in) {
    ids_ = in.get_vector<std::uint64_t>();
    build_positions_ = in.get_vector<Vec3>();
    build_masses_ = in.get_vector<double>();
    interactions_ = in.get<std::size_t>();
    if (!build_positions_.empty()) solver_.build(build_positions_, build_masses_);
  }

 private:
  void build() {
    solver_.build(positions_, masses_);
    build_positions_ = positions_;
    build_masses_ = masses_;
  }

  gravity::TreeGravity solver_;
  double eta_, softening_;
  std::vector<Vec3> positions_, acc_;
  std::vector<double> masses_, pot_, previous_;  // previous_: |a_grav| of the last evaluation
  std::vector<std::uint64_t> ids_;
  std::vector<Vec3> build_positions_;
  std::vector<double> build_masses_;
  std::vector<std::size_t> targets_;
  std::size_t interactions_ = 0;
};

}  // namespace arena
