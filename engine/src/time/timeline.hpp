#pragma once
// The integer timeline of docs/physics.md 3.1 (SWIFT src/timeline.h): [t_begin, t_end] maps onto
// 2^57 ticks; bin b >= 1 steps 2^(b+1) ticks; bin 0 is the zero step of the initial evaluation.
// Who is active is decided on integers only, never by comparing floating-point times.
#include <bit>
#include <cmath>
#include <cstdint>

#include "core/particle.hpp"

namespace arena {

constexpr int max_time_bin = 56;
constexpr IntegerTime max_ticks = IntegerTime{1} << (max_time_bin + 1);

constexpr IntegerTime bin_step(TimeBin bin) { return bin <= 0 ? 0 : IntegerTime{1} << (bin + 1); }

// Largest bin whose step fits in `ticks` (0 if even bin 1 does not fit).
constexpr TimeBin bin_for_ticks(IntegerTime ticks) {
  if (ticks < 4) return 0;
  const int log2 = std::bit_width(static_cast<std::uint64_t>(ticks)) - 1;
  return static_cast<TimeBin>(log2 - 1 > max_time_bin ? max_time_bin : log2 - 1);
}

struct Timeline {
  double t_begin = 0, t_end = 1;
  double time_base() const { return (t_end - t_begin) / static_cast<double>(max_ticks); }
  double time(IntegerTime ti) const { return t_begin + static_cast<double>(ti) * time_base(); }
  // The tick at or just after a physical time (outputs are taken at the first tick >= t).
  IntegerTime ticks_at(double t) const {
    const double x = (t - t_begin) / time_base();
    if (x <= 0) return 0;
    if (x >= static_cast<double>(max_ticks)) return max_ticks;
    return static_cast<IntegerTime>(std::ceil(x));
  }
  double duration(IntegerTime ticks) const { return static_cast<double>(ticks) * time_base(); }
};

inline IntegerTime end_of_step(const PartCore& p) { return p.ti_begin + bin_step(p.time_bin); }

}  // namespace arena
