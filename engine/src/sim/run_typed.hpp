#pragma once
#include <filesystem>

#include "core/errors.hpp"
#include "core/version.hpp"
#include "io/hdf5_io.hpp"
#include "restart/restart_file.hpp"
#include "sim/output_directory.hpp"
#include "sim/run.hpp"
#include "sim/simulation.hpp"

namespace arena {

template <class S, class K>
void run_typed(ParameterFile& file, const RunConfig& config) {
  const auto params = S::read_params(file);
  file.check_unknown();
  if (!config.resume_from.empty()) {
    auto restart = read_restart(config.resume_from);
    const auto header = restart.get_header();
    if (header.scheme != S::name || header.kernel != K::name)
      throw InputError(restart.origin() + ": written by a " + header.scheme + "/" + header.kernel + " run, not " +
                       std::string(S::name) + "/" + std::string(K::name));
    if (header.git_commit != git_commit())
      spdlog::warn("{}: written by arena commit {}, this is {}: the continued run may differ from an uninterrupted one",
                   restart.origin(), header.git_commit, git_commit());
    prepare_output_directory(config);
    InitialConditions ic;
    ic.box = restart.get<Box>();
    Simulation<S, K> simulation(config, params, ic, file.resolved());
    simulation.restore(restart);
    spdlog::info("continuing from {} at t = {} (step {})", restart.origin(), header.time, header.steps);
    simulation.run();
    return;
  }
  auto ic = read_initial_conditions(config.ic_file, config.periodic);
  for (std::size_t i = 0; i < ic.x.size(); ++i) {
    const double H = K::gamma * ic.h[i] * config.smoothing_length_scaling;
    if (ic.box.periodic && H >= 0.5 * std::min({ic.box.size.x, ic.box.size.y, ic.box.size.z}))
      throw InputError(config.ic_file + ": SmoothingLength of particle " + std::to_string(ic.id[i]) +
                       " gives a support larger than half the periodic box");
  }
  prepare_output_directory(config);  // after every input check: bad input writes nothing
  Simulation<S, K> simulation(config, params, ic, file.resolved());
  ic = InitialConditions{};  // its arrays (80 bytes a particle) are in the particles now
  simulation.run();
}

#define ARENA_INSTANTIATE_SCHEME(SCHEME)                                                     \
  template void run_typed<SCHEME, kernels::CubicSpline>(ParameterFile&, const RunConfig&);   \
  template void run_typed<SCHEME, kernels::QuinticSpline>(ParameterFile&, const RunConfig&); \
  template void run_typed<SCHEME, kernels::WendlandC2>(ParameterFile&, const RunConfig&);

}  // namespace arena
