#pragma once
// LastGood<Part>: the state the current step started from, for <base>_last_good.hdf5. Only the
// active particles (and those the limiter wakes) change after the drift, so their rows of the
// snapshot, taken after the drift, are that state at O(active) cost per step.
//
// Memory: it keeps the snapshot's values (about 14 doubles per particle for the SPH schemes), not
// copies of the particles (37 doubles for `du`): at the peak of a run where every particle is
// active that is the difference between 116 and 304 bytes per particle. Fields that a step does
// not change after that drift (the positions: only a drift moves a particle, and a step drifts
// its active particles before they are remembered) keep no row: the particle's value is the
// step's start (GIZMO's rows: 23 doubles, not 26).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/output_field.hpp"
#include "io/snapshot_writer.hpp"

namespace arena {

template <class Part>
class LastGood {
 public:
  // `fields`: the snapshot's fields in its order (snapshot_fields in io/snapshot_fields.hpp);
  // `fixed`: the names of those a step does not change once its active particles are drifted
  // (fields_fixed_in_step in io/snapshot_fields.hpp), which are not remembered.
  explicit LastGood(std::vector<OutputField<Part>> fields, const std::vector<std::string>& fixed = {})
      : fields_(std::move(fields)) {
    for (const auto& field : fields_) {
      kept_.push_back(std::find(fixed.begin(), fixed.end(), field.name) == fixed.end());
      if (kept_.back()) width_ += static_cast<std::size_t>(field.components);
    }
  }

  void remember(const std::vector<Part>& parts, const std::vector<std::uint32_t>& active) {
    const auto n = static_cast<std::int64_t>(active.size());
    // The room the rows had before a release, so that add() does not move them after one (old and
    // new storage at once, on top of the peak).
    indices_.reserve(room_ / std::max<std::size_t>(width_, 1));
    values_.reserve(room_);
    indices_.assign(active.begin(), active.end());
    values_.resize(active.size() * width_);
#pragma omp parallel for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) record(static_cast<std::size_t>(k), parts[active[k]]);
  }
  // A particle woken during the step: its state before the wake belongs to the step's start.
  void add(std::uint32_t i, const Part& p) {
    if (values_.size() + width_ > values_.capacity())  // a quarter more, not twice (the peak)
      values_.reserve(values_.capacity() + values_.capacity() / 4 + width_);
    indices_.push_back(i);
    values_.resize(values_.size() + width_);
    record(indices_.size() - 1, p);
  }

  // Frees the rows, between steps (the state is then good as it is), until the next remember().
  void release() {  // (swaps: `values_ = {}` assigns an empty list and keeps the capacity)
    room_ = std::max(room_, values_.capacity());
    std::vector<std::uint32_t>().swap(indices_);
    std::vector<double>().swap(values_);
  }

  // Makes `data`, a snapshot of the particles as they are now (made from the same fields, by
  // index), hold the remembered rows instead: the first remembered copy of a particle wins.
  // `data` must not outlive this object.
  void restore_into(SnapshotData& data) const {
    if (data.fields.size() != fields_.size())
      throw std::logic_error("LastGood: the snapshot's fields are not the remembered ones");
    std::size_t column = 0;
    for (std::size_t f = 0; f < fields_.size(); ++f) {
      auto& field = data.fields[f];
      if (field.name != fields_[f].name || !field.fill)
        throw std::logic_error("LastGood: snapshot field " + field.name + " is not the remembered one");
      if (!kept_[f]) continue;  // the particles' values now are the step's start
      const auto c = static_cast<std::size_t>(field.components);
      field.fill = [this, now = std::move(field.fill), column, c](double* out) {
        now(out);
        for (std::size_t k = indices_.size(); k-- > 0;)
          std::copy_n(values_.data() + k * width_ + column, c, out + std::size_t{indices_[k]} * c);
      };
      column += c;
    }
  }

 private:
  void record(std::size_t k, const Part& p) {
    double* out = values_.data() + k * width_;
    for (std::size_t f = 0; f < fields_.size(); ++f)
      if (kept_[f]) {
        fields_[f].get(p, out);
        out += fields_[f].components;
      }
  }

  std::vector<OutputField<Part>> fields_;
  std::vector<bool> kept_;              // per field: remembered (not fixed within a step)
  std::size_t width_ = 0;               // doubles per remembered particle
  std::vector<std::uint32_t> indices_;  // the remembered particles
  std::vector<double> values_;          // their rows, indices_.size() x width_
  std::size_t room_ = 0;                // values_'s largest capacity before a release
};

}  // namespace arena
