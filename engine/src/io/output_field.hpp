#pragma once
// A snapshot field a scheme declares: its SWIFT name, units and how to read it off a particle.
#include <functional>
#include <string>
#include <vector>

#include "core/unit_system.hpp"

namespace arena {

namespace units {
constexpr UnitExponents none{};
constexpr UnitExponents length{0, 1, 0};
constexpr UnitExponents mass{1, 0, 0};
constexpr UnitExponents velocity{0, 1, -1};
constexpr UnitExponents acceleration{0, 1, -2};
constexpr UnitExponents density{1, -3, 0};
constexpr UnitExponents pressure{1, -1, -2};
constexpr UnitExponents specific_energy{0, 2, -2};
constexpr UnitExponents entropy{-2.0 / 3.0, 4, -2};  // P / rho^gamma, gamma = 5/3
constexpr UnitExponents inverse_time{0, 0, -1};
}  // namespace units

template <class Part>
struct OutputField {
  std::string name;
  std::string description;
  UnitExponents units;
  int components;  // 1 or 3
  std::function<void(const Part&, double*)> get;
};

}  // namespace arena
