#pragma once
// The interface a hydro scheme implements; the engine owns every loop (ARCHITECTURE.md, "How a
// scheme plugs in"). A scheme missing a piece fails to compile here, with the concept's name.
// Optional, detected by the engine: PairShare with receive_pair and force_batch (each pair of
// active particles evaluated once, a chunk of partners at a time; sim/simulation_symmetric_force.hpp).
// A scheme with has_gradient_loop provides GradientSums with gradient_begin, gradient_pair and
// gradient_finish: the loop sums into that local object, not into the particle (see gizmo_common.hpp).
#include <concepts>
#include <string_view>
#include <vector>

#include "core/parameters.hpp"
#include "core/particle.hpp"
#include "hydro/pair_geometry.hpp"
#include "io/output_field.hpp"

namespace arena {

template <class S>
concept Scheme = requires(typename S::Part& p, const typename S::Part& q, const typename S::Params& params,
                          const DensityPair& dpair, const ForcePair& fpair, const DensityContext& ctx,
                          ParameterFile& file, double x) {
  requires std::derived_from<typename S::Part, PartCore>;
  { S::name } -> std::convertible_to<std::string_view>;
  { S::description } -> std::convertible_to<std::string_view>;
  { S::has_gradient_loop } -> std::convertible_to<bool>;
  { S::read_params(file) } -> std::same_as<typename S::Params>;
  S::init_from_ic(p, x);
  S::after_first_density(p);
  S::density_reset(p);
  S::density_self(p, x, x);
  S::density_pair(p, q, dpair);
  S::density_finish(p, ctx);
  S::prepare_force(p, params, x);
  S::force_reset(p);
  S::force_pair(p, q, fpair, params);
  S::end_force(p);
  { S::timestep(q, params, x, x) } -> std::convertible_to<double>;
  S::kick(p, x);
  S::reset_predicted(p);
  S::drift(p, x);
  { S::internal_energy(q) } -> std::convertible_to<double>;
  { S::pressure(q) } -> std::convertible_to<double>;
  { S::output_fields() } -> std::same_as<std::vector<OutputField<typename S::Part>>>;
};

}  // namespace arena
