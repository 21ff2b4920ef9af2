#pragma once
// Simulation's health checks and failure diagnostics (issue 8): every step, the checks on the
// active particles, the conservation bounds, and the last good state. Included at the end of
// sim/simulation.hpp.
#include "sim/simulation.hpp"

namespace arena {

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::remember_active() {
  const auto start = omp_get_wtime();
  const auto n = static_cast<std::int64_t>(active_.size());
  last_good_.resize(active_.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < n; ++k) last_good_[k] = {active_[k], parts_[active_[k]]};
  phase("health") += omp_get_wtime() - start;
}

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::write_failure_snapshots() {
  const std::string base = config_.output_dir + "/" + config_.snapshot_basename;
  write_snapshot_file(base + "_failed.hdf5", time());
  for (auto it = last_good_.rbegin(); it != last_good_.rend(); ++it) parts_[it->first] = it->second;
  write_snapshot_file(base + "_last_good.hdf5", time());
}

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::check_health(const std::vector<std::uint32_t>& active) {
  static constexpr const char* checks[] = {"position or velocity not finite",
                                           "acceleration not finite",
                                           "mass not positive",
                                           "density not positive and finite",
                                           "internal energy negative or not finite",
                                           "smoothing length not positive and finite"};
  constexpr int num_checks = std::size(checks);
  // Each particle's first failing check (num_checks: none), in parallel; then the first check
  // that any particle fails, with its particles in active order.
  const auto n = static_cast<std::int64_t>(active.size());
  std::vector<std::int8_t> failed(active.size());
  std::size_t at_h_max = 0, vacuum = 0;
  int first_failed = num_checks;
#pragma omp parallel for schedule(static) reduction(+ : at_h_max, vacuum) reduction(min : first_failed)
  for (std::int64_t k = 0; k < n; ++k) {
    const Part& p = parts_[active[k]];
    const double u = S::internal_energy(p);
    int f = num_checks;
    if (!std::isfinite(p.x.x + p.x.y + p.x.z + p.v_full.x + p.v_full.y + p.v_full.z))
      f = 0;
    else if (is_vacuum(p))
      ++vacuum;
    else if (!std::isfinite(p.a_hydro.x + p.a_hydro.y + p.a_hydro.z + p.a_grav.x + p.a_grav.y + p.a_grav.z))
      f = 1;
    else if (!(p.m > 0))
      f = 2;
    else if (!(p.rho > 0) || !std::isfinite(p.rho))
      f = 3;
    else if (!(u >= 0) || !std::isfinite(u))
      f = 4;
    else if (!(p.h > 0) || !std::isfinite(p.h))
      f = 5;
    failed[k] = static_cast<std::int8_t>(f);
    first_failed = std::min(first_failed, f);
    if (p.h >= config_.h_solver.h_max) ++at_h_max;
  }
  std::vector<std::uint64_t> ids;
  std::size_t count = 0;
  if (first_failed < num_checks)
    for (std::int64_t k = 0; k < n; ++k)
      if (failed[k] == first_failed) {
        ++count;
        if (ids.size() < 8) ids.push_back(parts_[active[k]].id);
      }
  if (first_failed < num_checks) {
    std::string list;
    for (const auto id : ids) list += (list.empty() ? "" : ", ") + std::to_string(id);
    throw NumericalError(std::string("health check: ") + checks[first_failed] + " for " + std::to_string(count) +
                         (count == 1 ? " particle (id " : " particles (ids ") + list +
                         (count > ids.size() ? ", ..." : "") + ") at t = " + number(time()));
  }
  summary_.vacuum_particles = std::max<std::uint64_t>(summary_.vacuum_particles, vacuum);
  if (vacuum > std::max<double>(8.0, config_.max_vacuum_fraction * parts_.size()))
    throw NumericalError("health check: " + std::to_string(vacuum) + " particles rescued to vacuum at t = " +
                         number(time()));
  if (at_h_max > std::max<double>(8.0, config_.max_h_at_bounds_fraction * parts_.size()))
    throw NumericalError("health check: " + std::to_string(at_h_max) + " particles at h_max at t = " + number(time()));
}

template <Scheme S, kernels::Kernel K>
void Simulation<S, K>::check_conservation(const Totals& totals, double t) const {
  auto drifted = [&](const char* what, double bound, double before, double now, double scale) {
    if (bound > 0 && std::abs(now - before) > bound * scale)
      throw NumericalError(std::string("health check: total ") + what + " drifted from " + number(before) + " to " +
                           number(now) + " (bound " + number(bound) + " relative) at t = " + number(t));
  };
  drifted("energy", config_.max_energy_drift, initial_totals_.total(), totals.total(),
          std::abs(initial_totals_.total()));
  drifted("mass", config_.max_mass_drift, initial_totals_.mass, totals.mass, initial_totals_.mass);
  const double scale = std::max({initial_totals_.momentum_scale, totals.momentum_scale, 1e-300});
  for (int a = 0; a < 3; ++a)
    drifted("momentum", config_.max_momentum_drift, initial_totals_.momentum[a], totals.momentum[a], scale);
}

}  // namespace arena
