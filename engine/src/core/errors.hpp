#pragma once
// The failure classes of a run: bad input (exit 1, nothing written), a numerical failure mid-run
// (exit 2, diagnostic states and a failed run summary are written) and a requested stop (exit 3).
#include <stdexcept>
#include <string>

namespace arena {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// SIGTERM: the run wrote a restart file and stopped before its end (exit 3).
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr int exit_input_error = 1;
constexpr int exit_numerical_error = 2;
constexpr int exit_interrupted = 3;

}  // namespace arena
