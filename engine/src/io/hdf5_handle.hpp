#pragma once
// RAII for HDF5 handles, shared by the IC reader and the snapshot writer.
#include <hdf5.h>

namespace arena::hdf5 {

// Closes an HDF5 handle on scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t id_, herr_t (*close_)(hid_t)) : id(id_), close(close_) {}
  Handle(Handle&& other) noexcept : id(other.id), close(other.close) { other.id = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  ~Handle() {
    if (id >= 0) close(id);
  }
};

inline bool has_link(hid_t loc, const char* name) { return H5Lexists(loc, name, H5P_DEFAULT) > 0; }

}  // namespace arena::hdf5
