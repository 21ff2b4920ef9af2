#include "sim/run.hpp"

#include <tuple>

#include "core/errors.hpp"
#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"
#include "hydro/pressure_energy.hpp"
#include "kernels/kernels.hpp"

namespace arena {
namespace {

using Schemes = std::tuple<DensityEnergy, DensityEntropy, PressureEnergy, AnarchyPu, GizmoMfm, GizmoMfv>;
using Kernels = std::tuple<kernels::CubicSpline, kernels::QuinticSpline, kernels::WendlandC2>;

template <class K, class Schemes_, std::size_t... I>
bool dispatch_scheme(ParameterFile& file, const RunConfig& config, std::index_sequence<I...>) {
  return ((std::tuple_element_t<I, Schemes_>::name == config.scheme
               ? (run_typed<std::tuple_element_t<I, Schemes_>, K>(file, config), true)
               : false) ||
          ...);
}

template <std::size_t... I>
bool dispatch_kernel(ParameterFile& file, const RunConfig& config, std::index_sequence<I...>) {
  return ((std::tuple_element_t<I, Kernels>::name == config.kernel
               ? dispatch_scheme<std::tuple_element_t<I, Kernels>, Schemes>(
                     file, config, std::make_index_sequence<std::tuple_size_v<Schemes>>{})
               : false) ||
          ...);
}

template <std::size_t... I>
std::vector<SchemeEntry> scheme_list(std::index_sequence<I...>) {
  return {SchemeEntry{std::string(std::tuple_element_t<I, Schemes>::name),
                      std::string(std::tuple_element_t<I, Schemes>::description)}...};
}

template <std::size_t... I>
std::vector<std::string> kernel_list(std::index_sequence<I...>) {
  return {std::string(std::tuple_element_t<I, Kernels>::name)...};
}

}  // namespace

std::vector<SchemeEntry> known_schemes() { return scheme_list(std::make_index_sequence<std::tuple_size_v<Schemes>>{}); }
std::vector<std::string> known_kernels() { return kernel_list(std::make_index_sequence<std::tuple_size_v<Kernels>>{}); }

void run_simulation(ParameterFile& file, const RunConfig& config) {
  bool scheme_known = false, kernel_known = false;
  for (const auto& s : known_schemes()) scheme_known = scheme_known || s.name == config.scheme;
  for (const auto& k : known_kernels()) kernel_known = kernel_known || k == config.kernel;
  if (!scheme_known)
    throw InputError(file.path() + ": Scheme.name '" + config.scheme + "' is not a known scheme (arena list)");
  if (!kernel_known)
    throw InputError(file.path() + ": Scheme.kernel '" + config.kernel + "' is not a known kernel (arena list)");
  dispatch_kernel(file, config, std::make_index_sequence<std::tuple_size_v<Kernels>>{});
}

}  // namespace arena
