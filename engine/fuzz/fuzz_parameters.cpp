// libFuzzer target: the parameter reader. Input: YAML text, then optionally '\0'-separated
// `--set Section.key=value` overrides. Everything the engine reads before a run is exercised:
// ParameterFile, read_run_config, the chosen scheme's keys and the unknown-key check. The only
// acceptable failure is InputError (exit 1 in arena); any other exception, crash or sanitizer
// report is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/parameters.hpp"
#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim/run_config.hpp"

namespace {

template <class... Schemes>
void read_scheme_params(arena::ParameterFile& file, const std::string& name) {
  ((Schemes::name == name ? (void)Schemes::read_params(file) : void()), ...);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const auto end = input.find('\0', begin);
    parts.push_back(input.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  const std::vector<std::string> overrides(parts.begin() + 1, parts.end());
  try {
    auto file = arena::ParameterFile::from_string(parts[0], "fuzz.yml");
    file.apply_overrides(overrides);
    const auto config = arena::read_run_config(file);
    read_scheme_params<arena::DensityEnergy, arena::DensityEntropy, arena::PressureEnergy, arena::AnarchyPu,
                       arena::GizmoMfm, arena::GizmoMfv>(file, config.scheme);
    file.check_unknown();
  } catch (const arena::InputError&) {
  }
  return 0;
}
