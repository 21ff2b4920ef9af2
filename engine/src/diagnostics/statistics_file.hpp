#pragma once
// statistics.txt: conserved totals over time (docs/formats.md), the glass kinetic-energy curve
// (paper Fig. 1) and the energy-drift health check read these.
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/vec3.hpp"

namespace arena {

struct Totals {
  std::uint64_t step = 0;
  double time = 0, dt = 0;
  std::uint64_t active = 0;
  double kinetic = 0, thermal = 0, potential = 0, mass = 0;
  Vec3 momentum;
  double momentum_scale = 0;  // sum m |v|: the scale of the momentum-drift check
  double total() const { return kinetic + thermal + potential; }
};

// Written as statistics.txt.tmp while running and renamed at close, so no half file is left
// under the final name.
class StatisticsFile {
 public:
  StatisticsFile() = default;
  StatisticsFile(const StatisticsFile&) = delete;
  StatisticsFile& operator=(const StatisticsFile&) = delete;
  ~StatisticsFile() { close(); }

  void open(const std::string& path) {
    close();
    path_ = path;
    file_ = std::fopen((path + ".tmp").c_str(), "w");
    if (file_) std::fprintf(file_, "# step time dt active E_kin E_therm E_pot E_tot mass p_x p_y p_z\n");
  }
  // Continues a restarted run's file: the rows after the restart point are cut (they are written
  // again). Returns false when there is no file to continue.
  bool resume(const std::string& path, long offset) {
    close();
    path_ = path;
    const std::string temporary = path + ".tmp";
    std::error_code ec;
    if (!std::filesystem::exists(temporary) && std::filesystem::exists(path)) std::filesystem::rename(path, temporary);
    if (!std::filesystem::exists(temporary)) return false;
    std::filesystem::resize_file(temporary, static_cast<std::uintmax_t>(offset), ec);
    if (ec) return false;
    file_ = std::fopen(temporary.c_str(), "a");
    return file_ != nullptr;
  }
  long offset() const { return file_ ? std::ftell(file_) : 0; }
  void write(const Totals& t) {
    if (!file_) return;
    std::fprintf(file_, "%llu %.12e %.6e %llu %.12e %.12e %.12e %.12e %.12e %.12e %.12e %.12e\n",
                 static_cast<unsigned long long>(t.step), t.time, t.dt, static_cast<unsigned long long>(t.active),
                 t.kinetic, t.thermal, t.potential, t.total(), t.mass, t.momentum.x, t.momentum.y, t.momentum.z);
    std::fflush(file_);  // rows are rare; a reader can follow a running job
  }
  void close() {
    if (!file_) return;
    std::fclose(file_);
    file_ = nullptr;
    std::filesystem::rename(path_ + ".tmp", path_);
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace arena
