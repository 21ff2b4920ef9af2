#include "io/hdf5_io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string_view>
#include <type_traits>

#include "core/errors.hpp"
#include "io/child_read.hpp"
#include "io/hdf5_handle.hpp"

namespace arena {
namespace {

using hdf5::Handle;
using hdf5::has_link;

// "(216, 3)": a dataspace's shape for messages.
std::string shape_text(const std::vector<hsize_t>& dims) {
  std::string text = "(";
  for (std::size_t a = 0; a < dims.size(); ++a) text += (a ? ", " : "") + std::to_string(dims[a]);
  return text + (dims.size() == 1 ? ",)" : ")");
}

// The shape of a simple dataspace; rank 0 (scalar) and null dataspaces give an empty shape.
std::vector<hsize_t> dataset_shape(hid_t dataset) {
  Handle space{H5Dget_space(dataset), H5Sclose};
  const int rank = space.id < 0 ? -1 : H5Sget_simple_extent_ndims(space.id);
  if (rank <= 0) return {};
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  return dims;
}

// Checks that /PartType0/`name` holds n rows of `components` values (a column of one value may
// also be stored 1-D), before anything is read into an n x components buffer.
void check_shape(hid_t dataset, const std::string& file, const std::string& name, std::size_t n, int components) {
  const auto dims = dataset_shape(dataset);
  const bool ok = (dims.size() == 1 && components == 1 && dims[0] == n) ||
                  (dims.size() == 2 && dims[0] == n && dims[1] == static_cast<hsize_t>(components));
  if (!ok) {
    // Appended, not "(" + std::string: GCC 12 warns falsely (-Wrestrict, GCC bug 105329) on that form.
    std::string expected = "(";
    expected += std::to_string(n);
    expected += components == 1 ? std::string(",)") : ", " + std::to_string(components) + ")";
    throw InputError(file + ": dataset /PartType0/" + name + " has shape " + shape_text(dims) + ", expected " +
                     expected + " as /PartType0/Coordinates has " + std::to_string(n) + " rows");
  }
}

// A number type HDF5 converts to the engine's: an integer or a float of at most 16 bytes. A larger
// declared size (a corrupted file) would make HDF5 allocate and convert n x that size.
bool numeric_type(hid_t type, bool integers_only) {
  const H5T_class_t cls = type < 0 ? H5T_NO_CLASS : H5Tget_class(type);
  const std::size_t size = type < 0 ? 0 : H5Tget_size(type);
  return (cls == H5T_INTEGER || (!integers_only && cls == H5T_FLOAT)) && size >= 1 && size <= 16;
}

// Only numbers convert to the engine's types; HDF5 would fail (strings) or reinterpret (others).
// A chunk is read whole: one far larger than the dataset (a corrupted or hostile file) would
// allocate and decompress gigabytes for a few particles.
void check_numeric(hid_t dataset, const std::string& file, const std::string& name, bool integers_only) {
  Handle type{H5Dget_type(dataset), H5Tclose};
  if (!numeric_type(type.id, integers_only))
    throw InputError(file + ": dataset /PartType0/" + name + " must hold " + (integers_only ? "integers" : "numbers"));
  Handle dcpl{H5Dget_create_plist(dataset), H5Pclose};
  if (dcpl.id >= 0 && H5Pget_layout(dcpl.id) == H5D_CHUNKED) {
    hsize_t chunk[H5S_MAX_RANK];
    const int rank = H5Pget_chunk(dcpl.id, H5S_MAX_RANK, chunk);
    hsize_t elements = 1, extent = 1;
    const auto dims = dataset_shape(dataset);
    for (const auto d : dims) extent *= std::max<hsize_t>(d, 1);
    for (int a = 0; a < rank; ++a)
      elements = chunk[a] == 0 || elements > (hsize_t{1} << 40) / chunk[a] ? (hsize_t{1} << 40) : elements * chunk[a];
    if (rank < 0 || elements > std::max<hsize_t>(extent, hsize_t{1} << 20))
      throw InputError(file + ": dataset /PartType0/" + name + " has chunks larger than the dataset");
  }
}

std::vector<double> read_dataset(hid_t group, const std::string& file, const std::string& name, std::size_t n,
                                 int components) {
  Handle dataset{H5Dopen2(group, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (dataset.id < 0) throw InputError(file + ": cannot open dataset /PartType0/" + name);
  check_shape(dataset.id, file, name, n, components);
  check_numeric(dataset.id, file, name, false);
  std::vector<double> values(n * components);
  if (H5Dread(dataset.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw InputError(file + ": cannot read dataset /PartType0/" + name);
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k]))
      throw InputError(file + ": /PartType0/" + name + " of particle " + std::to_string(k / components) +
                       " is not finite");
  return values;
}

std::vector<std::uint64_t> read_ids(hid_t group, const std::string& file, std::size_t n) {
  Handle dataset{H5Dopen2(group, "ParticleIDs", H5P_DEFAULT), H5Dclose};
  if (dataset.id < 0) throw InputError(file + ": cannot open dataset /PartType0/ParticleIDs");
  check_shape(dataset.id, file, "ParticleIDs", n, 1);
  check_numeric(dataset.id, file, "ParticleIDs", true);
  std::vector<std::uint64_t> ids(n);
  if (H5Dread(dataset.id, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data()) < 0)
    throw InputError(file + ": cannot read dataset /PartType0/ParticleIDs");
  // Outputs, restarts and analysis match particles by ID: a repeated one would silently merge two.
  auto sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  if (const auto twin = std::adjacent_find(sorted.begin(), sorted.end()); twin != sorted.end())
    throw InputError(file + ": /PartType0/ParticleIDs holds ID " + std::to_string(*twin) + " more than once");
  return ids;
}

// A Header attribute of up to `max_count` values as unsigned 64-bit integers, if present.
std::optional<std::vector<std::uint64_t>> read_counts(hid_t header, const std::string& file, const char* name) {
  if (H5Aexists(header, name) <= 0) return std::nullopt;
  Handle attribute{H5Aopen(header, name, H5P_DEFAULT), H5Aclose};
  Handle space{H5Aget_space(attribute.id), H5Sclose};
  Handle type{H5Aget_type(attribute.id), H5Tclose};
  const auto count = space.id < 0 ? -1 : H5Sget_simple_extent_npoints(space.id);
  if (count < 1 || count > 64 || !numeric_type(type.id, true))
    throw InputError(file + ": /Header/" + name + " must hold 1 to 64 integers");
  std::vector<std::uint64_t> values(static_cast<std::size_t>(count));
  if (H5Aread(attribute.id, H5T_NATIVE_UINT64, values.data()) < 0)
    throw InputError(file + ": cannot read /Header/" + name);
  return values;
}

// SWIFT's Header/NumPart_Total (+ HighWord << 32) and NumPart_ThisFile must agree with the datasets:
// a disagreement means a truncated or multi-file IC, not one this reader should guess about.
void check_header_counts(hid_t header, const std::string& file, std::size_t n) {
  const auto total = read_counts(header, file, "NumPart_Total");
  const auto high = read_counts(header, file, "NumPart_Total_HighWord");
  const auto this_file = read_counts(header, file, "NumPart_ThisFile");
  if (const auto files = read_counts(header, file, "NumFilesPerSnapshot"); files && (*files)[0] != 1)
    throw InputError(file + ": /Header/NumFilesPerSnapshot is " + std::to_string((*files)[0]) +
                     "; only single-file ICs are read");
  if (total) {
    const std::uint64_t high_word = high ? (*high)[0] : 0;
    if (high_word >> 32 != 0 || (*total)[0] >> 32 != 0)
      throw InputError(file + ": /Header/NumPart_Total[0] does not fit SWIFT's two 32-bit words");
    const std::uint64_t declared = (high_word << 32) | (*total)[0];
    if (declared != n)
      throw InputError(file + ": /Header/NumPart_Total[0] is " + std::to_string(declared) +
                       " but /PartType0/Coordinates has " + std::to_string(n) + " rows");
  }
  if (this_file && (*this_file)[0] != n)
    throw InputError(file + ": /Header/NumPart_ThisFile[0] is " + std::to_string((*this_file)[0]) +
                     " but /PartType0/Coordinates has " + std::to_string(n) + " rows");
}

std::string first_present(hid_t group, std::initializer_list<const char*> names) {
  for (const char* name : names)
    if (has_link(group, name)) return name;
  return "";
}

// The IC as bytes, to cross from the reading child process: a 64-byte header (n, the box, whether
// periodic), then each array whole, every one 8-byte aligned in the mapped result.
struct EncodedHeader {
  std::uint64_t n;
  double box[3];
  std::uint64_t periodic;
  std::uint64_t unused[3];
};
static_assert(sizeof(EncodedHeader) == 64 && sizeof(Vec3) == 3 * sizeof(double));

void encode(const InitialConditions& ic, const ByteSink& write) {
  const std::uint64_t n = ic.x.size();
  const EncodedHeader header{n, {ic.box.size.x, ic.box.size.y, ic.box.size.z}, ic.box.periodic ? 1u : 0u, {}};
  write(&header, sizeof header);
  write(ic.x.data(), n * sizeof(Vec3));
  write(ic.v.data(), n * sizeof(Vec3));
  write(ic.m.data(), n * sizeof(double));
  write(ic.h.data(), n * sizeof(double));
  write(ic.u.data(), n * sizeof(double));
  write(ic.id.data(), n * sizeof(std::uint64_t));
}

InitialConditions decode(std::string_view bytes, const std::string& path) {
  EncodedHeader header{};
  if (bytes.size() < sizeof header) throw std::runtime_error(path + ": the IC reading process sent no IC");
  std::memcpy(&header, bytes.data(), sizeof header);
  const std::uint64_t per_particle = 2 * sizeof(Vec3) + 3 * sizeof(double) + sizeof(std::uint64_t);
  if ((bytes.size() - sizeof header) % per_particle != 0 || (bytes.size() - sizeof header) / per_particle != header.n)
    throw std::runtime_error(path + ": the IC reading process sent " + std::to_string(bytes.size()) + " bytes for " +
                             std::to_string(header.n) + " particles");
  InitialConditions ic;
  ic.box.size = {header.box[0], header.box[1], header.box[2]};
  ic.box.periodic = header.periodic != 0;
  const char* at = bytes.data() + sizeof header;
  const auto array = [&](auto& values) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    values.resize(header.n);
    std::memcpy(values.data(), at, header.n * sizeof(T));
    at += header.n * sizeof(T);
  };
  array(ic.x);
  array(ic.v);
  array(ic.m);
  array(ic.h);
  array(ic.u);
  array(ic.id);
  return ic;
}

}  // namespace

InitialConditions read_initial_conditions(const std::string& path, bool periodic, std::size_t max_particles) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": initial-condition file not found");
  if (std::filesystem::is_directory(path)) throw InputError(path + ": initial-condition file is a directory");
  // libhdf5 1.10.8 itself crashes on some corrupted files (engine/fuzz/README.md): the read runs in
  // a child process, which may die instead of arena, and sends the IC back.
  const auto read = [&](const ByteSink& write) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported as InputError instead
    Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw InputError(path + ": not an HDF5 file");
    encode(read_initial_conditions(file.id, path, periodic, max_particles), write);
  };
  return decode(read_in_child(path, read, hdf5_read_timeout(path)).view(), path);
}

InitialConditions read_initial_conditions(std::int64_t file_id, const std::string& path, bool periodic,
                                          std::size_t max_particles) {
  static_assert(sizeof(hid_t) == sizeof(std::int64_t));
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = file_id;
  if (!has_link(file, "Header")) throw InputError(path + ": missing group /Header");
  Handle header{H5Gopen2(file, "Header", H5P_DEFAULT), H5Gclose};
  if (header.id < 0) throw InputError(path + ": /Header is not a group");
  InitialConditions ic;
  ic.box.periodic = periodic;
  {
    if (H5Aexists(header.id, "BoxSize") <= 0) throw InputError(path + ": missing attribute /Header/BoxSize");
    Handle attribute{H5Aopen(header.id, "BoxSize", H5P_DEFAULT), H5Aclose};
    Handle space{H5Aget_space(attribute.id), H5Sclose};
    Handle type{H5Aget_type(attribute.id), H5Tclose};
    const auto count = space.id < 0 ? -1 : H5Sget_simple_extent_npoints(space.id);
    double values[3] = {0, 0, 0};
    if ((count != 1 && count != 3) || !numeric_type(type.id, false))
      throw InputError(path + ": /Header/BoxSize must hold 1 or 3 numbers");
    if (H5Aread(attribute.id, H5T_NATIVE_DOUBLE, values) < 0) throw InputError(path + ": cannot read /Header/BoxSize");
    if (count == 1) values[1] = values[2] = values[0];
    for (int a = 0; a < 3; ++a) {
      if (!(values[a] > 0) || !std::isfinite(values[a]))
        throw InputError(path + ": /Header/BoxSize must be positive and finite");
      ic.box.size[a] = values[a];
    }
  }
  if (!has_link(file, "PartType0")) throw InputError(path + ": missing group /PartType0");
  Handle group{H5Gopen2(file, "PartType0", H5P_DEFAULT), H5Gclose};
  if (group.id < 0) throw InputError(path + ": /PartType0 is not a group");
  if (!has_link(group.id, "Coordinates")) throw InputError(path + ": missing dataset /PartType0/Coordinates");
  std::size_t n = 0;
  {
    Handle dataset{H5Dopen2(group.id, "Coordinates", H5P_DEFAULT), H5Dclose};
    if (dataset.id < 0) throw InputError(path + ": cannot open dataset /PartType0/Coordinates");
    const auto dims = dataset_shape(dataset.id);
    if (dims.size() != 2 || dims[1] != 3)
      throw InputError(path + ": dataset /PartType0/Coordinates has shape " + shape_text(dims) + ", expected (N, 3)");
    n = dims[0];
  }
  if (n == 0) throw InputError(path + ": /PartType0/Coordinates holds no particles");
  if (n > max_particles)
    throw InputError(path + ": /PartType0/Coordinates has " + std::to_string(n) + " rows, more than the " +
                     std::to_string(max_particles) + " this reader accepts");
  check_header_counts(header.id, path, n);
  const auto required = [&](std::initializer_list<const char*> names) {
    const std::string name = first_present(group.id, names);
    if (name.empty()) throw InputError(path + ": missing dataset /PartType0/" + std::string(*names.begin()));
    return name;
  };
  const auto x = read_dataset(group.id, path, "Coordinates", n, 3);
  const auto v = read_dataset(group.id, path, required({"Velocities"}), n, 3);
  ic.m = read_dataset(group.id, path, required({"Masses"}), n, 1);
  const std::string h_name = required({"SmoothingLength", "SmoothingLengths"});
  ic.h = read_dataset(group.id, path, h_name, n, 1);
  const std::string u_name = required({"InternalEnergy", "InternalEnergies"});
  ic.u = read_dataset(group.id, path, u_name, n, 1);
  if (has_link(group.id, "ParticleIDs")) {
    ic.id = read_ids(group.id, path, n);
  } else {
    ic.id.resize(n);
    for (std::size_t i = 0; i < n; ++i) ic.id[i] = i + 1;
  }
  ic.x.resize(n);
  ic.v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    ic.x[i] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
    ic.v[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    const auto where = " of particle " + std::to_string(ic.id[i]);
    if (!(ic.m[i] > 0)) throw InputError(path + ": /PartType0/Masses" + where + " is not positive");
    if (!(ic.h[i] > 0)) throw InputError(path + ": /PartType0/" + h_name + where + " is not positive");
    if (!(ic.u[i] > 0)) throw InputError(path + ": /PartType0/" + u_name + where + " is not positive");
    if (!ic.box.inside(ic.x[i])) {
      if (!periodic) throw InputError(path + ": /PartType0/Coordinates" + where + " lies outside the open box");
      // fmod is exact for any finite coordinate; Box::wrap's x - L floor(x / L) is not for
      // |x| >> L (a fuzzed IC with x = 1e300 came back outside the box).
      for (int a = 0; a < 3; ++a) {
        double& c = ic.x[i][a];
        if (c >= 0.0 && c < ic.box.size[a]) continue;
        c = std::fmod(c, ic.box.size[a]);
        if (c < 0.0) c += ic.box.size[a];
        if (!(c < ic.box.size[a])) c = 0.0;  // -tiny + L rounds to L
      }
      if (!ic.box.inside(ic.x[i]))
        throw InputError(path + ": /PartType0/Coordinates" + where + " cannot be wrapped into the periodic box");
    }
  }
  return ic;
}

}  // namespace arena
