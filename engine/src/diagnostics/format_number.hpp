#pragma once
// Times and energies in messages: enough digits to tell 1e-9 from 0.
#include <cstdio>
#include <string>

namespace arena {

inline std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

}  // namespace arena
