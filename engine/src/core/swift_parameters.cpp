#include "core/swift_parameters.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include "core/errors.hpp"
#include "core/parameters.hpp"

namespace arena {
namespace swift {
namespace {

// SWIFT's const_newton_G_cgs (src/physical_constants_cgs.h): SWIFT's G when a file gives no
// PhysicalConstants:G.
constexpr double newton_G_cgs = 6.67430e-8;

// SWIFT sections for physics this engine does not have, or that SWIFT itself only uses with a
// command-line switch this engine has no counterpart of (--cosmology, --cooling, --stars, ...).
bool ignored_section(std::string_view name) {
  static const std::set<std::string_view> exact = {"MetaData",
                                                   "Cosmology",
                                                   "Stars",
                                                   "ForceChecks",
                                                   "FOF",
                                                   "Scheduler",
                                                   "CSDS",
                                                   "Logger",
                                                   "DomainDecomposition",
                                                   "StructureFinding",
                                                   "LineOfSight",
                                                   "EoS",
                                                   "BoundaryParticles",
                                                   "Neutrino",
                                                   "XrayEmissivity",
                                                   "PowerSpectrum"};
  if (exact.contains(name)) return true;
  for (std::string_view prefix : {"Lightcone", "EAGLE", "COLIBRE", "GEAR", "QLA", "AGORA", "SPINJET", "PS2020"})
    if (name.starts_with(prefix)) return true;
  for (std::string_view suffix : {"Potential", "Forcing", "Cooling", "Chemistry", "StarFormation", "Feedback",
                                  "EntropyFloor", "PressureFloor", "AGN", "Sink", "RT"})
    if (name.ends_with(suffix)) return true;
  return false;
}

// SWIFT keys of shared sections that set nothing here: MPI, Lustre and VELOCIraptor plumbing, the
// particle-mesh and dark-matter parts of gravity, cosmological corrections, file naming.
const std::set<std::string>& ignored_keys() {
  static const std::set<std::string> keys = {"Snapshots:scale_factor_first",
                                             "Snapshots:invoke_stf",
                                             "Snapshots:invoke_fof",
                                             "Snapshots:invoke_ps",
                                             "Snapshots:distributed",
                                             "Snapshots:lustre_OST_checks",
                                             "Snapshots:lustre_OST_free",
                                             "Snapshots:lustre_OST_test",
                                             "Snapshots:use_delta_from_edge",
                                             "Snapshots:delta_from_edge",
                                             "Snapshots:UnitMass_in_cgs",
                                             "Snapshots:UnitLength_in_cgs",
                                             "Snapshots:UnitVelocity_in_cgs",
                                             "Snapshots:UnitCurrent_in_cgs",
                                             "Snapshots:UnitTemp_in_cgs",
                                             "Snapshots:select_output_on",
                                             "Snapshots:select_output",
                                             "Snapshots:run_on_dump",
                                             "Snapshots:dump_command",
                                             "Snapshots:int_time_label_on",
                                             "Snapshots:recording_triggers_part",
                                             "Snapshots:recording_triggers_spart",
                                             "Snapshots:recording_triggers_bpart",
                                             "Snapshots:recording_triggers_sink",
                                             "Statistics:scale_factor_first",
                                             "Statistics:time_first",
                                             "Statistics:energy_file_name",
                                             "Statistics:timestep_file_name",
                                             "Statistics:rt_subcycles_file_name",
                                             "Statistics:output_list_on",
                                             "Statistics:output_list",
                                             "Restarts:save",
                                             "Restarts:onexit",
                                             "Restarts:basename",
                                             "Restarts:stop_steps",
                                             "Restarts:max_run_time",
                                             "Restarts:resubmit_on_exit",
                                             "Restarts:resubmit_command",
                                             "Restarts:lustre_OST_checks",
                                             "Restarts:lustre_OST_free",
                                             "Restarts:lustre_OST_test",
                                             "SPH:H_mass_fraction",
                                             "SPH:H_ionization_temperature",
                                             "SPH:particle_splitting_mass_threshold",
                                             "SPH:particle_splitting_log_extra_splits",
                                             "SPH:generate_random_ids",
                                             "InitialConditions:cleanup_h_factors",
                                             "InitialConditions:cleanup_velocity_factors",
                                             "InitialConditions:stars_smoothing_length",
                                             "InitialConditions:black_holes_smoothing_length",
                                             "InitialConditions:remap_ids",
                                             "InitialConditions:metadata_group_name",
                                             "TimeIntegration:max_dt_RMS_factor",
                                             "TimeIntegration:dt_RMS_use_gas_only",
                                             "TimeIntegration:max_nr_rt_subcycles",
                                             "Gravity:mesh_side_length",
                                             "Gravity:distributed_mesh",
                                             "Gravity:mesh_uses_local_patches",
                                             "Gravity:use_tree_below_softening",
                                             "Gravity:allow_truncation_in_MAC",
                                             "Gravity:comoving_DM_softening",
                                             "Gravity:max_physical_DM_softening",
                                             "Gravity:comoving_baryon_softening",
                                             "Gravity:comoving_nu_softening",
                                             "Gravity:max_physical_nu_softening",
                                             "Gravity:softening_ratio_background",
                                             "Gravity:max_adaptive_softening",
                                             "Gravity:min_adaptive_softening",
                                             "Gravity:rebuild_frequency",
                                             "Gravity:rebuild_active_fraction",
                                             "Gravity:a_smooth",
                                             "Gravity:r_cut_max",
                                             "Gravity:r_cut_min"};
  return keys;
}

// SWIFT keys whose effect this engine lacks: accepted at SWIFT's default (which does nothing),
// refused otherwise rather than silently running different physics.
struct DefaultOnly {
  const char* key;
  double value;
  const char* why;
};
constexpr DefaultOnly default_only[] = {
    {"SPH:minimal_temperature", 0, "there is no temperature floor here"},
    {"SPH:initial_temperature", 0, "the ICs' internal energies are used as they are"},
    {"SPH:use_mass_weighted_num_ngb", 0, "h is set by the number density (docs/physics.md 1.4)"},
    {"SPH:h_min_ratio", 0, "use SPH.h_min"},
    {"SPH:particle_splitting", 0, "particles are never split here"},
    {"InitialConditions:generate_gas_in_ics", 0, "the ICs must hold the gas"},
    {"InitialConditions:cleanup_smoothing_lengths", 0, "use InitialConditions.smoothing_length_scaling"},
    {"InitialConditions:replicate", 1, "the ICs are not replicated here"},
};

// SWIFT spelling -> this engine's, same meaning and value.
struct Rename {
  const char* from;
  const char* to;
  double scale;  // applied to numbers (Restarts:delta_hours is in hours, delta_wall_seconds in s)
};
constexpr Rename renames[] = {
    {"Restarts:enable", "Restarts:enabled", 0},
    {"Restarts:delta_hours", "Restarts:delta_wall_seconds", 3600},
    {"Restarts:subdir", "Restarts:directory", 0},
    {"Snapshots:subdir", "Snapshots:output_dir", 0},
    {"PhysicalConstants:G", "Gravity:G", 0},
    // Non-cosmological SWIFT uses the maximal physical softening as the softening
    // (gravity_props_init); both are Plummer-equivalent, on a Wendland-C2 kernel (docs/physics.md 4).
    {"Gravity:max_physical_baryon_softening", "Gravity:softening", 0},
};

std::pair<std::string, std::string> split(const std::string& key) {
  const auto colon = key.find(':');
  return {key.substr(0, colon), key.substr(colon + 1)};
}

class Translator {
 public:
  Translator(YAML::Node& root, const std::string& origin, const std::string& directory)
      : root_(root), origin_(origin), directory_(directory) {}

  std::vector<std::string> run() {
    drop_ignored();
    for (const auto& d : default_only) check_default(d);
    check_shift();
    for (const auto& r : renames) rename(r);
    snapshots();
    gravity();
    return ignored_;
  }

 private:
  bool has(const std::string& key) const {
    const auto [section, name] = split(key);
    const YAML::Node s = root_[section];
    return s && s.IsMap() && s[name] && !s[name].IsNull();
  }
  YAML::Node get(const std::string& key) const {
    const auto [section, name] = split(key);
    return root_[section][name];
  }
  void set(const std::string& key, const YAML::Node& value) {
    const auto [section, name] = split(key);
    if (!root_[section] || !root_[section].IsMap()) root_[section] = YAML::Node(YAML::NodeType::Map);
    root_[section][name] = value;
  }
  void remove(const std::string& key) {
    const auto [section, name] = split(key);
    if (root_[section] && root_[section].IsMap()) root_[section].remove(name);
  }
  double number(const std::string& key) const {
    try {
      return get(key).as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(origin_ + ": " + key + " must be a number");
    }
  }
  bool flag(const std::string& key) const {
    const std::string text = get(key).IsScalar() ? get(key).Scalar() : "";
    if (text == "1" || text == "true" || text == "True" || text == "yes") return true;
    if (text == "0" || text == "false" || text == "False" || text == "no") return false;
    throw InputError(origin_ + ": " + key + " must be 0 or 1");
  }
  [[noreturn]] void refuse(const std::string& key, const std::string& why) const {
    throw InputError(origin_ + ": SWIFT's " + key + " is not supported here: " + why);
  }

  void drop_ignored() {
    std::vector<std::string> sections;
    for (const auto& section : root_) sections.push_back(section.first.as<std::string>());
    for (const auto& name : sections) {
      if (ignored_section(name)) {
        root_.remove(name);
        ignored_.push_back(name);
        continue;
      }
      const YAML::Node section = root_[name];
      if (!section.IsMap()) continue;
      std::vector<std::string> keys;
      for (const auto& entry : section) keys.push_back(name + ":" + entry.first.as<std::string>());
      for (const auto& key : keys)
        if (ignored_keys().contains(key)) {
          remove(key);
          ignored_.push_back(key);
        }
    }
  }

  void check_default(const DefaultOnly& d) {
    if (!has(d.key)) return;
    if (number(d.key) != d.value) refuse(std::string(d.key) + ": " + get(d.key).Scalar(), d.why);
    remove(d.key);
  }

  void check_shift() {
    const std::string key = "InitialConditions:shift";
    if (!has(key)) return;
    const YAML::Node shift = get(key);
    bool zero = shift.IsSequence();
    for (const auto& component : shift) {
      try {
        zero = zero && component.as<double>() == 0;
      } catch (const YAML::Exception&) {
        zero = false;
      }
    }
    if (!zero) refuse(key, "the ICs are not shifted here; shift them when making them");
    remove(key);
  }

  void rename(const Rename& r) {
    if (!has(r.from)) return;
    if (has(r.to)) throw InputError(origin_ + ": both SWIFT's " + r.from + " and " + r.to + " are given");
    YAML::Node value = YAML::Clone(get(r.from));
    if (r.scale != 0) value = YAML::Node(number(r.from) * r.scale);
    remove(r.from);
    set(r.to, value);
  }

  // SWIFT: outputs at time_first + k delta_time, or at the times of an output-list file. Here:
  // delta_time counts from time_begin, and Snapshots.output_list is a list of times.
  void snapshots() {
    if (has("Snapshots:output_list_on")) {
      const bool on = flag("Snapshots:output_list_on");
      remove("Snapshots:output_list_on");
      if (on) {
        if (!has("Snapshots:output_list") || !get("Snapshots:output_list").IsScalar())
          throw InputError(origin_ + ": Snapshots:output_list_on needs Snapshots:output_list, a file of times");
        const auto times = read_output_list(get("Snapshots:output_list").Scalar());
        YAML::Node list(YAML::NodeType::Sequence);
        for (double t : times) list.push_back(t);
        set("Snapshots:output_list", list);
        remove("Snapshots:time_first");  // SWIFT uses the list instead of the regular outputs
        remove("Snapshots:delta_time");
        return;
      }
      if (has("Snapshots:output_list") && get("Snapshots:output_list").IsScalar()) remove("Snapshots:output_list");
    }
    if (!has("Snapshots:time_first")) return;
    const double first = number("Snapshots:time_first");
    remove("Snapshots:time_first");
    const double begin = has("TimeIntegration:time_begin") ? number("TimeIntegration:time_begin") : 0.0;
    if (first == begin || !has("Snapshots:delta_time")) {
      if (first != begin) append_output(first);
      return;  // delta_time then counts from time_begin, as SWIFT's from time_first
    }
    const double delta = number("Snapshots:delta_time");
    const double end = has("TimeIntegration:time_end") ? number("TimeIntegration:time_end") : first;
    if (!(delta > 0)) throw InputError(origin_ + ": Snapshots:delta_time must be positive");
    remove("Snapshots:delta_time");
    for (long k = 0; first + k * delta < end; ++k)
      if (first + k * delta >= begin) append_output(first + k * delta);
  }

  void append_output(double t) {
    YAML::Node list = has("Snapshots:output_list") ? get("Snapshots:output_list") : YAML::Node();
    if (!list.IsSequence()) {
      YAML::Node seq(YAML::NodeType::Sequence);
      if (list.IsScalar()) seq.push_back(list);
      list = seq;
    }
    list.push_back(t);
    set("Snapshots:output_list", list);
  }

  // SWIFT's output-list file (output_list_read_file): a header "# Time" (optionally ", Select
  // Output[, Label]"), then one time per line, optionally followed by ", <selection>[, label]".
  std::vector<double> read_output_list(const std::string& name) const {
    const std::filesystem::path path = std::filesystem::path(name).is_absolute()
                                           ? std::filesystem::path(name)
                                           : std::filesystem::path(directory_) / name;
    std::ifstream in(path);
    if (!in) throw InputError(origin_ + ": Snapshots:output_list: cannot open " + path.string());
    std::string line;
    std::getline(in, line);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    std::string lower = line;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (!lower.starts_with("# time"))
      throw InputError(path.string() +
                       ": the output list must start with '# Time' (redshifts and scale factors "
                       "need cosmology), not '" +
                       line + "'");
    std::vector<double> times;
    for (int number = 2; std::getline(in, line); ++number) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      std::istringstream fields(line);
      double t;
      if (!(fields >> t) || !std::isfinite(t))
        throw InputError(path.string() + ": line " + std::to_string(number) + " is not a time: '" + line + "'");
      times.push_back(t);
    }
    return times;
  }

  // SWIFT's multipole acceptance: "geometric" opens at theta_cr; "adaptive" and "gadget" accept
  // when the estimated force error is below epsilon_fmm of the smallest previous acceleration,
  // which is this engine's relative criterion (docs/physics.md 4), the first step geometric at
  // theta_cr. Without PhysicalConstants:G SWIFT takes Newton's G in the internal units.
  void gravity() {
    const bool swift_gravity = has("Gravity:MAC") || has("Gravity:theta_cr") || has("Gravity:epsilon_fmm");
    if (has("Gravity:theta_cr")) {
      if (has("Gravity:opening_angle"))
        throw InputError(origin_ + ": both SWIFT's Gravity:theta_cr and Gravity:opening_angle are given");
      set("Gravity:opening_angle", YAML::Node(number("Gravity:theta_cr")));
      remove("Gravity:theta_cr");
    }
    std::string mac = has("Gravity:MAC") ? get("Gravity:MAC").Scalar() : "";
    remove("Gravity:MAC");
    if (!mac.empty() && mac != "geometric" && mac != "adaptive" && mac != "gadget")
      throw InputError(origin_ + ": Gravity:MAC must be adaptive, gadget or geometric, got '" + mac + "'");
    if (mac == "geometric") {
      set("Gravity:relative_opening_tolerance", YAML::Node(0.0));
      remove("Gravity:epsilon_fmm");
    } else if (has("Gravity:epsilon_fmm")) {
      if (has("Gravity:relative_opening_tolerance"))
        throw InputError(origin_ +
                         ": both SWIFT's Gravity:epsilon_fmm and Gravity:relative_opening_tolerance are given");
      set("Gravity:relative_opening_tolerance", YAML::Node(number("Gravity:epsilon_fmm")));
      remove("Gravity:epsilon_fmm");
    }
    if (swift_gravity && !has("Gravity:G")) {
      const auto unit = [&](const char* key) {
        return has(std::string("InternalUnitSystem:") + key) ? number(std::string("InternalUnitSystem:") + key) : 1.0;
      };
      const double length = unit("UnitLength_in_cgs"), time = length / unit("UnitVelocity_in_cgs");
      set("Gravity:G", YAML::Node(newton_G_cgs * unit("UnitMass_in_cgs") * time * time / (length * length * length)));
    }
  }

  YAML::Node& root_;
  const std::string& origin_;
  const std::string& directory_;
  std::vector<std::string> ignored_;
};

}  // namespace

std::vector<std::string> translate(YAML::Node& root, const std::string& origin, const std::string& directory) {
  if (!root.IsMap()) return {};
  auto ignored = Translator(root, origin, directory).run();
  if (!ignored.empty()) {
    std::string names;
    for (const auto& name : ignored) names += (names.empty() ? "" : ", ") + name;
    spdlog::warn("{}: ignoring SWIFT parameters with no meaning here: {}", origin, names);
  }
  return ignored;
}

std::string set_from_swift_override(const std::string& assignment) {
  const auto first = assignment.find(':');
  const auto second = first == std::string::npos ? first : assignment.find(':', first + 1);
  if (first == 0 || second == std::string::npos || second == first + 1)
    throw InputError("-P '" + assignment + "' is not of the form Section:key:value");
  return assignment.substr(0, second) + "=" + assignment.substr(second + 1);
}

}  // namespace swift

UnitSystem read_unit_system(ParameterFile& file) {
  const auto read = [&](const char* key) {
    const std::string name = std::string("InternalUnitSystem.") + key;
    const double value = file.get_double(name, 1.0);
    if (!(value > 0) || !std::isfinite(value)) throw InputError(file.path() + ": " + name + " must be positive");
    return value;
  };
  UnitSystem units;
  units.mass_in_cgs = read("UnitMass_in_cgs");
  units.length_in_cgs = read("UnitLength_in_cgs");
  units.time_in_cgs = units.length_in_cgs / read("UnitVelocity_in_cgs");
  units.current_in_cgs = read("UnitCurrent_in_cgs");
  units.temperature_in_cgs = read("UnitTemp_in_cgs");
  return units;
}

}  // namespace arena
