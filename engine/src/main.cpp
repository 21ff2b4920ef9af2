// arena: one binary that runs every scheme and kernel of the study (README.md).
#include <omp.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <thread>

#include "core/errors.hpp"
#include "core/parameter_registry.hpp"
#include "core/swift_parameters.hpp"
#include "core/version.hpp"
#include "restart/restart_file.hpp"
#include "restart/termination.hpp"
#include "sim/run.hpp"

namespace {

// More threads than this is a typing error, not a machine: libgomp cannot create 10^5 threads and
// the run died with SIGSEGV. Oversubscription for tests stays possible.
int max_threads() { return std::max(1024, 4 * static_cast<int>(std::thread::hardware_concurrency())); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"SPH Arena: SPH and SPH-ALE schemes on the same loops"};
  app.set_version_flag("--version",
                       std::string("arena ") + arena::engine_version() + " (commit " + arena::git_commit() + ")");
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "Run a simulation from a parameter file");
  std::string parameter_file;
  int threads = 0;
  std::vector<std::string> overrides;
  bool quiet = false;
  std::string restart_dir;
  run->add_option("params", parameter_file, "YAML parameter file (default with --restart: the interrupted run's)");
  bool overwrite = false;
  run->add_option("--restart", restart_dir, "Continue the run whose restart files are in DIR")
      ->check(CLI::ExistingDirectory);
  run->add_option("--threads", threads, "OpenMP threads (default: all cores)")
      ->check(CLI::Validator(
          [](std::string& text) {
            int value = 0;
            std::size_t used = 0;
            try {
              value = std::stoi(text, &used);
            } catch (const std::exception&) {
              used = 0;
            }
            if (used != text.size() || value < 1 || value > max_threads())
              return "must be a whole number from 1 to " + std::to_string(max_threads()) + ", got '" + text + "'";
            return std::string();
          },
          "1.." + std::to_string(max_threads())));
  run->add_flag("--overwrite", overwrite,
                "Replace the outputs of an earlier run in output_dir (default: refuse to mix two runs' files)");
  run->add_option("--set", overrides, "Override a parameter: Section.key=value (repeatable)");
  std::vector<std::string> swift_overrides;
  bool self_gravity = false, hydro = false;
  run->add_option("-P,--param", swift_overrides, "SWIFT's form of --set: Section:key:value (repeatable)");
  run->add_flag("-G,--self-gravity", self_gravity, "As SWIFT's flag: Gravity.enabled=true");
  run->add_flag("--hydro", hydro, "As SWIFT's flag (hydrodynamics always runs here)");
  run->add_flag("--quiet", quiet, "Only errors");

  auto* list = app.add_subcommand("list", "List the schemes and kernels this binary runs");
  auto* params = app.add_subcommand("params", "List every parameter key the engine reads (docs/parameters.md)");
  bool markdown = false;
  params->add_flag("--markdown", markdown, "As the Markdown table of docs/parameters.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A usage error is bad input like any other: one line, exit 1 (CLI11's own codes are 100+).
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::cerr << "arena: " << message << " (arena --help, arena run --help)\n";
    return arena::exit_input_error;
  }

  if (*list) {
    std::cout << "schemes:\n";
    for (const auto& s : arena::known_schemes()) std::cout << "  " << s.name << "  " << s.description << "\n";
    std::cout << "kernels:\n";
    for (const auto& k : arena::known_kernels()) std::cout << "  " << k << "\n";
    return 0;
  }

  if (*params) {  // the key table the parameter reader validates against (core/parameter_registry.hpp)
    if (markdown) {
      std::cout << arena::parameters_markdown();
    } else {
      for (const auto& p : arena::parameter_registry())
        std::cout << p.key() << "\t" << arena::type_name(p.type) << "\t"
                  << (p.required() ? "(required)" : std::string(p.default_text)) << "\n";
    }
    return 0;
  }

  spdlog::set_default_logger(spdlog::stderr_color_mt("arena"));  // logs and errors on stderr
  spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
  if (quiet) spdlog::set_level(spdlog::level::err);
  if (threads > 0) omp_set_num_threads(threads);
  if (*run && parameter_file.empty() && restart_dir.empty()) {
    std::cerr << "run: a parameter file (or --restart DIR) is required\n";
    return arena::exit_input_error;
  }
  arena::install_termination_handler();
  try {
    if (!restart_dir.empty() && parameter_file.empty()) {
      const auto header = arena::read_restart(restart_dir).get_header();
      parameter_file = header.parameter_file;
      overrides.insert(overrides.begin(), header.overrides.begin(), header.overrides.end());
    }
    for (const auto& assignment : swift_overrides)
      overrides.push_back(arena::swift::set_from_swift_override(assignment));
    if (self_gravity) overrides.push_back("Gravity.enabled=true");
    auto file = arena::ParameterFile::load(parameter_file, overrides);
    auto config = arena::read_run_config(file);
    config.overrides = overrides;
    config.overwrite = overwrite;
    if (!restart_dir.empty()) config.resume_from = config.restart_dir = restart_dir;
    spdlog::info("arena {} (commit {}): {} with {} on {} threads", arena::engine_version(), arena::git_commit(),
                 config.scheme, config.kernel, omp_get_max_threads());
    arena::run_simulation(file, config);
    spdlog::info("done");
  } catch (const arena::InputError& e) {
    spdlog::error("{}", e.what());
    return arena::exit_input_error;
  } catch (const arena::NumericalError& e) {
    spdlog::error("{}", e.what());
    return arena::exit_numerical_error;
  } catch (const arena::Interrupted& e) {  // an error level: --quiet keeps how to continue
    spdlog::error("{}", e.what());
    return arena::exit_interrupted;
  } catch (const std::exception& e) {  // file system and library errors: one line, not an abort
    spdlog::error("{}", e.what());
    return arena::exit_input_error;
  }
  return 0;
}
