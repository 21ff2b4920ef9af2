// libFuzzer target: the HDF5 IC reader on arbitrary file bytes (seeds: small valid ICs in
// corpus/fuzz_ic_bytes). The bytes are opened as an in-memory HDF5 file image (core driver, nothing
// on disk). The reader must return a valid IC or throw InputError; anything else is a finding.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/errors.hpp"
#include "ic_invariants.hpp"

// HDF5 callocs its metadata cache (over 1 MB) for every file opened; with its free lists
// unlimited the block is reused instead of coming fresh from mmap each time, which made an
// execution ten times slower under ASan. The memory is HDF5's own and stays reachable.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::vector<std::uint8_t> image(data, data + size);  // the core driver may keep a pointer to it
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 16, 0);
  H5Pset_file_image(fapl, image.data(), image.size());
  const hid_t file = H5Fopen("fuzz-ic.hdf5", H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (file < 0) return 0;  // not an HDF5 file: arena says so (test_bad_input covers the message)
  for (const bool periodic : {true, false}) {
    try {
      arena::fuzz::check_invariants(arena::read_initial_conditions(file, "fuzz-ic.hdf5", periodic, 1 << 16));
    } catch (const arena::InputError&) {
    }
    arena::fuzz::require_all_closed(file);
  }
  H5Fclose(file);
  return 0;
}
