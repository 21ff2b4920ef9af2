#pragma once
// The health checks of every step (docs/physics.md pitfalls). What a failure leaves behind of the
// step before it: diagnostics/last_good.hpp.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "diagnostics/format_number.hpp"
#include "diagnostics/run_summary.hpp"
#include "hydro/scheme_concept.hpp"
#include "sim/run_config.hpp"

namespace arena {

// Every active particle against every check; the first failing check is reported (as a
// NumericalError at time t) with the ids of (up to 8 of) the particles that fail it. Also bounds
// the particles in GIZMO's vacuum rescue and at h_max, and notes the most in the rescue at once.
template <Scheme S>
void check_health(const std::vector<typename S::Part>& parts, const std::vector<std::uint32_t>& active,
                  const RunConfig& config, double t, RunSummary& summary) {
  static constexpr const char* checks[] = {"position or velocity not finite",
                                           "acceleration not finite",
                                           "mass not positive",
                                           "density not positive and finite",
                                           "internal energy negative or not finite",
                                           "smoothing length not positive and finite"};
  constexpr int num_checks = std::size(checks);
  auto is_vacuum = [](const typename S::Part& p) {
    if constexpr (requires { S::is_vacuum(p); })
      return S::is_vacuum(p);
    else
      return false;
  };
  // Each particle's first failing check (num_checks: none), in parallel; then the first check
  // that any particle fails, with its particles in active order.
  const auto n = static_cast<std::int64_t>(active.size());
  std::vector<std::int8_t> failed(active.size());
  std::size_t at_h_max = 0, vacuum = 0;
  int first_failed = num_checks;
#pragma omp parallel for schedule(static) reduction(+ : at_h_max, vacuum) reduction(min : first_failed)
  for (std::int64_t k = 0; k < n; ++k) {
    const auto& p = parts[active[k]];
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
    if (p.h >= config.h_solver.h_max) ++at_h_max;
  }
  std::vector<std::uint64_t> ids;
  std::size_t count = 0;
  if (first_failed < num_checks)
    for (std::int64_t k = 0; k < n; ++k)
      if (failed[k] == first_failed) {
        ++count;
        if (ids.size() < 8) ids.push_back(parts[active[k]].id);
      }
  if (first_failed < num_checks) {
    std::string list;
    for (const auto id : ids) list += (list.empty() ? "" : ", ") + std::to_string(id);
    throw NumericalError(std::string("health check: ") + checks[first_failed] + " for " + std::to_string(count) +
                         (count == 1 ? " particle (id " : " particles (ids ") + list +
                         (count > ids.size() ? ", ..." : "") + ") at t = " + format_number(t));
  }
  summary.vacuum_particles = std::max<std::uint64_t>(summary.vacuum_particles, vacuum);
  if (vacuum > std::max<double>(8.0, config.max_vacuum_fraction * parts.size()))
    throw NumericalError("health check: " + std::to_string(vacuum) +
                         " particles rescued to vacuum at t = " + format_number(t));
  if (at_h_max > std::max<double>(8.0, config.max_h_at_bounds_fraction * parts.size()))
    throw NumericalError("health check: " + std::to_string(at_h_max) +
                         " particles at h_max at t = " + format_number(t));
}

}  // namespace arena
