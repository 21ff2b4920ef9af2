// libFuzzer target: the HDF5 IC reader on well-formed HDF5 files whose content the fuzzer
// chooses: which groups, datasets and Header attributes exist, their ranks, dimensions, HDF5
// types and values (NaN, infinities, zeros, negatives, huge), and the particle count. The file is
// built in memory (core driver) from a FuzzedDataProvider; every choice's 0 is the valid one, so
// the empty input is a valid 4-particle IC and mutations walk away from it. This reaches the
// reader's checks far more often than mutated bytes, which mostly fail in HDF5's own decoding.
// The reader must return an IC that keeps its promises (ic_invariants.hpp) or throw InputError.
#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "ic_invariants.hpp"

namespace {

constexpr std::size_t max_elements = 4096;

struct Builder {
  FuzzedDataProvider& in;
  std::size_t n;

  // 0: the natural extent `natural`; otherwise a near miss or an arbitrary small one.
  hsize_t extent(hsize_t natural) {
    switch (in.ConsumeIntegralInRange<int>(0, 7)) {
      case 0:
        return natural;
      case 1:
        return natural + 1;
      case 2:
        return natural > 0 ? natural - 1 : 0;
      case 3:
        return 0;
      case 4:
        return 1;
      case 5:
        return 2 * natural;
      default:
        return in.ConsumeIntegralInRange<hsize_t>(0, 70);
    }
  }

  // 0: the valid value `natural`; otherwise one of the values that break readers.
  double value(double natural) {
    switch (in.ConsumeIntegralInRange<int>(0, 12)) {
      case 0:
        return natural;
      case 1:
        return std::numeric_limits<double>::quiet_NaN();
      case 2:
        return std::numeric_limits<double>::infinity();
      case 3:
        return -std::numeric_limits<double>::infinity();
      case 4:
        return 0.0;
      case 5:
        return -natural;
      case 6:
        return std::numeric_limits<double>::max();
      case 7:
        return std::numeric_limits<double>::denorm_min();
      case 8:
        return natural * 1e10;
      case 9:
        return natural + 1.0;
      default:
        return in.ConsumeFloatingPoint<double>();
    }
  }

  hid_t type() {
    static const std::array<hid_t*, 7> types = {&H5T_NATIVE_DOUBLE_g, &H5T_NATIVE_FLOAT_g, &H5T_NATIVE_INT_g,
                                                &H5T_NATIVE_UINT64_g, &H5T_NATIVE_SCHAR_g, &H5T_NATIVE_LLONG_g,
                                                &H5T_NATIVE_UINT_g};
    H5open();
    const int choice = in.ConsumeIntegralInRange<int>(0, 8);
    if (choice < 7) return H5Tcopy(*types[choice]);
    const hid_t text = H5Tcopy(H5T_C_S1);  // a string type: not numbers at all
    H5Tset_size(text, choice == 7 ? 8 : 1);
    return text;
  }

  // The natural value of element k of a field with `columns` columns.
  double natural(const std::string& name, std::size_t k, hsize_t columns) const {
    const std::size_t i = k / std::max<hsize_t>(columns, 1);
    if (name == "Coordinates") return (static_cast<double>(i) + 0.5) / static_cast<double>(n + 1);
    if (name == "Velocities") return 0.1 * static_cast<double>(k % 7);
    if (name == "ParticleIDs") return static_cast<double>(i + 1);
    if (name == "Masses") return 1.0 / static_cast<double>(n);
    if (name == "SmoothingLength" || name == "SmoothingLengths") return 0.1;
    return 1.0;  // internal energy
  }

  // /PartType0/`name`: absent, a group in its place, or a dataset of fuzzed shape, type, values
  // and layout (contiguous, or chunked with deflate).
  void dataset(hid_t group, const std::string& name, int columns, bool required) {
    const int kind = in.ConsumeIntegralInRange<int>(0, 9);
    if (kind == 1 || (kind == 2 && !required)) return;  // absent
    if (kind == 3) {
      H5Gclose(H5Gcreate2(group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
      return;
    }
    int rank = columns == 1 ? 1 : 2;
    if (kind == 4) rank = in.ConsumeIntegralInRange<int>(0, 4);
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank >= 1) dims[0] = extent(n);
    if (rank >= 2) dims[1] = extent(static_cast<hsize_t>(columns));
    for (int a = 2; a < rank; ++a) dims[a] = extent(1);
    std::size_t count = 1;
    for (const auto d : dims) {
      if (d > 0 && count > max_elements / d) return;  // too big to fill: leave it out
      count *= d;
    }
    const hid_t space =
        rank == 0 ? H5Screate(in.ConsumeBool() ? H5S_NULL : H5S_SCALAR) : H5Screate_simple(rank, dims.data(), nullptr);
    const hid_t file_type = type();
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (kind == 5 && rank >= 1 && count > 0) {
      std::vector<hsize_t> chunk(dims);
      for (auto& c : chunk) c = std::max<hsize_t>(1, c / 2);
      H5Pset_chunk(dcpl, rank, chunk.data());
      H5Pset_deflate(dcpl, 1);
    }
    const hid_t dataset = H5Dcreate2(group, name.c_str(), file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (dataset >= 0 && H5Tget_class(file_type) != H5T_STRING && H5Sget_simple_extent_type(space) != H5S_NULL) {
      const std::size_t elements = rank == 0 ? 1 : count;
      const hsize_t cols = rank >= 2 ? dims[1] : 1;
      std::vector<double> values(elements);
      for (std::size_t k = 0; k < elements; ++k) values[k] = value(natural(name, k, cols));
      // Out-of-range conversions (NaN to an integer type) are HDF5's business: it clips them.
      if (elements > 0) H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
    }
    if (dataset >= 0) H5Dclose(dataset);
    H5Pclose(dcpl);
    H5Tclose(file_type);
    H5Sclose(space);
  }

  // /Header/`name`: absent, or `natural` values (1-D, or scalar if one) of a fuzzed type and count.
  void attribute(hid_t header, const char* name, std::vector<double> natural) {
    const int kind = in.ConsumeIntegralInRange<int>(0, 5);
    if (kind == 1) return;
    std::size_t count = natural.size();
    if (kind == 2) count = in.ConsumeIntegralInRange<std::size_t>(0, 8);
    natural.resize(count, natural.empty() ? 1.0 : natural.back());
    std::vector<double> values(count);
    for (std::size_t k = 0; k < count; ++k) values[k] = value(natural[k]);
    const hsize_t dims[1] = {count};
    const hid_t space = count == 1 && kind != 3 ? H5Screate(H5S_SCALAR)
                        : count == 0            ? H5Screate(H5S_NULL)
                                                : H5Screate_simple(1, dims, nullptr);
    const hid_t file_type = kind == 4 ? type() : H5Tcopy(kind == 5 ? H5T_NATIVE_UINT : H5T_NATIVE_DOUBLE);
    const hid_t a = H5Acreate2(header, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0 && count > 0 && H5Tget_class(file_type) != H5T_STRING) H5Awrite(a, H5T_NATIVE_DOUBLE, values.data());
    if (a >= 0) H5Aclose(a);
    H5Tclose(file_type);
    H5Sclose(space);
  }
};

}  // namespace

// HDF5 callocs its metadata cache (over 1 MB) for every file opened; with its free lists
// unlimited the block is reused instead of coming fresh from mmap each time, which made an
// execution ten times slower under ASan. The memory is HDF5's own and stays reachable.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Builder b{in, 4};
  const int count_choice = in.ConsumeIntegralInRange<int>(0, 3);
  b.n = count_choice == 0 ? 4 : count_choice == 1 ? 1 : in.ConsumeIntegralInRange<std::size_t>(0, 300);
  const bool periodic = !in.ConsumeBool();
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 16, 0);  // in memory only
  const hid_t file = H5Fcreate("fuzz-structure.hdf5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) std::abort();
  const int header_kind = in.ConsumeIntegralInRange<int>(0, 7);
  if (header_kind == 1) {
    H5Gclose(H5Gcreate2(file, "HeaderX", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  } else if (header_kind == 2) {
    b.dataset(file, "Header", 1, true);
  } else {
    const hid_t header = H5Gcreate2(file, "Header", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const double n = static_cast<double>(b.n);
    b.attribute(header, "BoxSize", {1.0, 1.0, 1.0});
    b.attribute(header, "NumPart_Total", {n, 0, 0, 0, 0, 0});
    b.attribute(header, "NumPart_Total_HighWord", {0, 0, 0, 0, 0, 0});
    b.attribute(header, "NumPart_ThisFile", {n, 0, 0, 0, 0, 0});
    b.attribute(header, "NumFilesPerSnapshot", {1});
    H5Gclose(header);
  }
  const int group_kind = in.ConsumeIntegralInRange<int>(0, 7);
  if (group_kind == 1) {
    b.dataset(file, "PartType0", 3, true);
  } else if (group_kind != 2) {
    const hid_t group = H5Gcreate2(file, "PartType0", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    b.dataset(group, "Coordinates", 3, true);
    b.dataset(group, "Velocities", 3, true);
    b.dataset(group, "Masses", 1, true);
    b.dataset(group, in.ConsumeBool() ? "SmoothingLengths" : "SmoothingLength", 1, true);
    b.dataset(group, in.ConsumeBool() ? "InternalEnergies" : "InternalEnergy", 1, true);
    b.dataset(group, "ParticleIDs", 1, false);
    H5Gclose(group);
  }
  H5Fflush(file, H5F_SCOPE_GLOBAL);
  try {
    arena::fuzz::check_invariants(arena::read_initial_conditions(file, "fuzz-structure.hdf5", periodic, 1 << 16));
  } catch (const arena::InputError&) {
  }
  arena::fuzz::require_all_closed(file);
  H5Fclose(file);
  return 0;
}
