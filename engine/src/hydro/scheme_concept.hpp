#pragma once
// The interface a hydro scheme implements; the engine owns every loop. A scheme missing a piece
// fails to compile here, with the concept's name.
// Optional, detected by the engine: PairShare with receive_pair, ForceSource with force_source,
// and force_batch (each pair of active particles evaluated once, a chunk of partners at a time;
// sim/force_loop.hpp). A gathering scheme whose pairs give an inactive partner a share declares
// InactiveShare: its force_pair takes the partner's share as a fifth argument (written only when
// the partner is inactive) and receive_inactive adds a share to its particle and resets it.
// A scheme with has_gradient_loop provides GradientSums with gradient_begin, gradient_pair and
// gradient_finish: the loop sums into that local object, not into the particle (see gizmo_common.hpp).
// gradient_pair reads a neighbour through its GradientSource (from gradient_source), which the
// engine packs for every particle as the loop starts.
#include <concepts>
#include <string_view>
#include <type_traits>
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
  // The density sums: from the self term in a local object, with the partner, then finished into
  // the particle (density_begin; the SPH schemes), or in the particle (density_reset, density_self).
  requires requires(typename S::DensitySums & sums) {
    { S::density_begin(p, x, x) } -> std::same_as<typename S::DensitySums>;
    S::density_pair(sums, q, q, dpair);
    S::density_finish(p, sums, ctx);
  } || requires {
    S::density_reset(p);
    S::density_self(p, x, x);
    S::density_pair(p, q, dpair);
    S::density_finish(p, ctx);
  };
  S::prepare_force(p, params, x);
  S::force_reset(p);
  requires requires { S::force_pair(p, q, fpair, params); } || requires(typename S::InactiveShare & share) {
    S::force_pair(p, q, fpair, params, share);
    S::receive_inactive(p, share);
  };
  S::end_force(p);
  { S::timestep(q, params, x, x) } -> std::convertible_to<double>;
  S::kick(p, x);
  S::reset_predicted(p);
  S::drift(p, x);
  { S::internal_energy(q) } -> std::convertible_to<double>;
  { S::pressure(q) } -> std::convertible_to<double>;
  { S::output_fields() } -> std::same_as<std::vector<OutputField<typename S::Part>>>;
};

// The scheme's GradientSource and ForceSource (what a neighbour's data is packed into for the
// gradient loop and the symmetric force loop), or an empty type for a scheme without that loop.
struct NoSource {};
template <class S>
auto gradient_source_type() {
  if constexpr (requires { typename S::GradientSource; })
    return std::type_identity<typename S::GradientSource>{};
  else
    return std::type_identity<NoSource>{};
}
template <class S>
auto force_source_type() {
  if constexpr (requires { typename S::ForceSource; })
    return std::type_identity<typename S::ForceSource>{};
  else
    return std::type_identity<NoSource>{};
}
template <class S>
using GradientSourceOf = typename decltype(gradient_source_type<S>())::type;
template <class S>
using ForceSourceOf = typename decltype(force_source_type<S>())::type;

}  // namespace arena
