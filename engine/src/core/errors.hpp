#pragma once
// The two failure classes of a run: bad input (exit 1, nothing written) and a numerical failure
// mid-run (exit 2, a diagnostic state and a failed run summary are written).
#include <stdexcept>
#include <string>

namespace arena {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct NumericalError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

constexpr int exit_input_error = 1;
constexpr int exit_numerical_error = 2;

}  // namespace arena
