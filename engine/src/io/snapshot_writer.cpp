#include "io/snapshot_writer.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <stdexcept>

#include "core/errors.hpp"
#include "core/version.hpp"
#include "io/hdf5_handle.hpp"

namespace arena {
namespace {

using hdf5::Handle;

struct WriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// SWIFT writes every number as a 1-d array (io_write_attribute), a single value as length 1, so
// that readers index it as value[0].
template <class T>
void write_array(hid_t loc, const char* name, hid_t type, const T* values, hsize_t count) {
  Handle space{H5Screate_simple(1, &count, nullptr), H5Sclose};
  Handle attribute{H5Acreate2(loc, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attribute.id < 0 || H5Awrite(attribute.id, type, values) < 0)
    throw WriteError(std::string("cannot write attribute ") + name);
}
void write_double(hid_t loc, const char* name, double value) { write_array(loc, name, H5T_NATIVE_DOUBLE, &value, 1); }
void write_float(hid_t loc, const char* name, double value) {
  const float f = static_cast<float>(value);
  write_array(loc, name, H5T_NATIVE_FLOAT, &f, 1);
}
void write_int(hid_t loc, const char* name, int value) { write_array(loc, name, H5T_NATIVE_INT, &value, 1); }
void write_long_long(hid_t loc, const char* name, long long value) {
  write_array(loc, name, H5T_NATIVE_LLONG, &value, 1);
}
void write_bool(hid_t loc, const char* name, bool value) {
  const hbool_t b = value;
  write_array(loc, name, H5T_NATIVE_HBOOL, &b, 1);
}
// Strings are scalars of fixed length (io_writeStringAttribute).
void write_string(hid_t loc, const char* name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle attribute{H5Acreate2(loc, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attribute.id < 0 || H5Awrite(attribute.id, type.id, value.c_str()) < 0)
    throw WriteError(std::string("cannot write attribute ") + name);
}

// SWIFT's particle types (part_type_names in src/part_type.c); only gas exists here.
constexpr int n_types = 7;
constexpr const char* type_names[n_types] = {"Gas", "DM", "DMBackground", "Sink", "Stars", "BH", "Neutrino"};

void write_type_names(hid_t loc) {
  constexpr std::size_t length = 128;  // SWIFT's name_length
  std::vector<char> names(n_types * length, '\0');
  for (int t = 0; t < n_types; ++t) std::string(type_names[t]).copy(&names[t * length], length - 1);
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, length);
  const hsize_t count = n_types;
  Handle space{H5Screate_simple(1, &count, nullptr), H5Sclose};
  Handle attribute{H5Acreate2(loc, "PartTypeNames", type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  if (attribute.id < 0 || H5Awrite(attribute.id, type.id, names.data()) < 0)
    throw WriteError("cannot write attribute PartTypeNames");
}

// "Expression for physical CGS units" as SWIFT's units_general_cgs_conversion_string spells it,
// e.g. "U_L U_t^-1  [ cm s^-1 ]" for a velocity; "[ - ] " for a pure number. Exponents are the
// floats SWIFT keeps them as.
std::string cgs_expression(const UnitExponents& units) {
  const float exponents[5] = {static_cast<float>(units.mass), static_cast<float>(units.length),
                              static_cast<float>(units.time), 0.f, 0.f};
  constexpr const char* internal[5] = {"U_M", "U_L", "U_t", "U_I", "U_T"};
  constexpr const char* cgs[5] = {"g", "cm", "s", "A", "K"};
  if (std::all_of(std::begin(exponents), std::end(exponents), [](float e) { return e == 0.f; })) return "[ - ] ";
  const auto term = [](const char* symbol, float e) {
    char text[32];
    if (e == 1.f)
      std::snprintf(text, sizeof text, "%s ", symbol);
    else if (std::remainder(e, 1.) == 0)
      std::snprintf(text, sizeof text, "%s^%d ", symbol, static_cast<int>(e));
    else
      std::snprintf(text, sizeof text, "%s^%7.4f ", symbol, e);
    return std::string(text);
  };
  std::string out;
  for (int i = 0; i < 5; ++i)
    if (exponents[i] != 0.f) out += term(internal[i], exponents[i]);
  out += " [ ";
  for (int i = 0; i < 5; ++i)
    if (exponents[i] != 0.f) out += term(cgs[i], exponents[i]);
  return out + "]";
}

// The attributes SWIFT's write_array_single puts on every particle dataset. The values here are
// physical (no cosmology: a = 1), so every a-scale exponent is 0 and nothing converts to comoving.
void write_unit_attributes(hid_t dataset, const UnitExponents& units, const UnitSystem& system,
                           const std::string& description) {
  write_float(dataset, "U_M exponent", units.mass);
  write_float(dataset, "U_L exponent", units.length);
  write_float(dataset, "U_t exponent", units.time);
  write_float(dataset, "U_I exponent", 0.0);
  write_float(dataset, "U_T exponent", 0.0);
  write_float(dataset, "h-scale exponent", 0.0);
  write_float(dataset, "a-scale exponent", 0.0);
  write_string(dataset, "Expression for physical CGS units", cgs_expression(units));
  write_string(dataset, "Lossy compression filter", "None");
  write_bool(dataset, "Value stored as physical", true);
  write_bool(dataset, "Property can be converted to comoving", false);
  // From the exponents as stored (floats, as SWIFT's), so that the factor is the one a reader
  // assembles from the U_* exponent attributes.
  const auto stored = [](double e) { return static_cast<double>(static_cast<float>(e)); };
  const double factor = system.cgs_factor({stored(units.mass), stored(units.length), stored(units.time)});
  write_double(dataset, "Conversion factor to CGS (not including cosmological corrections)", factor);
  write_double(dataset, "Conversion factor to physical CGS (including cosmological corrections)", factor);
  write_string(dataset, "Description", description);
}

// SWIFT's on-disk type of a dataset where it is not a floating-point number: time bins are
// timebin_t (a char), ids unsigned long long.
hid_t stored_type(const std::string& name) { return name == "TimeBins" ? H5T_NATIVE_CHAR : H5T_NATIVE_DOUBLE; }

// Gzip as SWIFT's Snapshots:compression (byte shuffle, then deflate at that level), in chunks of
// 4096 rows; level 0 stores the data contiguous.
Handle dataset_properties(int compression, hsize_t n, int components) {
  Handle dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  H5Pset_obj_track_times(dcpl.id, false);  // the same state gives the same bytes (issue 8)
  if (compression > 0 && n > 0) {
    const hsize_t chunk[2] = {std::min<hsize_t>(n, 4096), static_cast<hsize_t>(components)};
    H5Pset_chunk(dcpl.id, components == 1 ? 1 : 2, chunk);
    H5Pset_shuffle(dcpl.id);
    H5Pset_deflate(dcpl.id, static_cast<unsigned>(compression));
  }
  return dcpl;
}

void write_header(hid_t file, hid_t gcpl, const SnapshotData& data) {
  const std::size_t n = data.ids.size();
  Handle header{H5Gcreate2(file, "Header", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
  const double box[3] = {data.box.size.x, data.box.size.y, data.box.size.z};
  write_array(header.id, "BoxSize", H5T_NATIVE_DOUBLE, box, 3);
  write_double(header.id, "Time", data.time);
  write_int(header.id, "Dimension", 3);
  write_double(header.id, "Redshift", 0.0);
  write_double(header.id, "Scale-factor", 1.0);
  write_string(header.id, "Code", "SPH Arena");
  write_string(header.id, "RunName", data.scheme + " " + data.kernel);
  write_string(header.id, "System", "arena");
  const double shift[3] = {0, 0, 0};
  write_array(header.id, "Shift", H5T_NATIVE_DOUBLE, shift, 3);
  write_int(header.id, "NumPartTypes", n_types);
  write_type_names(header.id);
  write_double(header.id, "TimeBase_dloga", 0.0);
  // No wall-clock date: the same state gives the same bytes (issue 8).
  write_string(header.id, "SnapshotDate", "");
  long long this_file[n_types] = {static_cast<long long>(n)};
  unsigned total[n_types] = {static_cast<unsigned>(n)};
  unsigned high_word[n_types] = {static_cast<unsigned>(static_cast<std::uint64_t>(n) >> 32)};
  write_array(header.id, "NumPart_ThisFile", H5T_NATIVE_LLONG, this_file, n_types);
  write_array(header.id, "NumPart_Total", H5T_NATIVE_UINT, total, n_types);
  write_array(header.id, "NumPart_Total_HighWord", H5T_NATIVE_UINT, high_word, n_types);
  write_array(header.id, "TotalNumberOfParticles", H5T_NATIVE_LLONG, this_file, n_types);
  const double mass_table[n_types] = {};
  write_array(header.id, "MassTable", H5T_NATIVE_DOUBLE, mass_table, n_types);
  double initial_mass_table[n_types] = {};  // SWIFT: the mean particle mass of each type
  for (const auto& field : data.fields)
    if (field.name == "Masses" && n > 0) {
      std::vector<double> scratch;
      const double* masses = field.data(n, scratch);
      initial_mass_table[0] = std::accumulate(masses, masses + n, 0.0) / n;
    }
  write_array(header.id, "InitialMassTable", H5T_NATIVE_DOUBLE, initial_mass_table, n_types);
  const unsigned entropy_flags[n_types] = {};
  write_array(header.id, "Flag_Entropy_ICs", H5T_NATIVE_UINT, entropy_flags, n_types);
  write_int(header.id, "NumFilesPerSnapshot", 1);
  write_int(header.id, "ThisFile", 0);
  write_string(header.id, "SelectOutput", "Default");
  write_int(header.id, "Virtual", 0);
  const int can_have_types[n_types] = {1};
  write_array(header.id, "CanHaveTypes", H5T_NATIVE_INT, can_have_types, n_types);
  write_string(header.id, "OutputType", "FullVolume");
  write_int(header.id, "Periodic", data.box.periodic ? 1 : 0);  // the engine's own: SWIFT keeps it in Parameters
}

void write_metadata(hid_t file, hid_t gcpl, const SnapshotData& data) {
  for (const char* name : {"Units", "InternalCodeUnits"}) {
    Handle units{H5Gcreate2(file, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    write_double(units.id, "Unit mass in cgs (U_M)", data.units.mass_in_cgs);
    write_double(units.id, "Unit length in cgs (U_L)", data.units.length_in_cgs);
    write_double(units.id, "Unit time in cgs (U_t)", data.units.time_in_cgs);
    write_double(units.id, "Unit current in cgs (U_I)", data.units.current_in_cgs);
    write_double(units.id, "Unit temperature in cgs (U_T)", data.units.temperature_in_cgs);
  }
  {
    Handle cosmology{H5Gcreate2(file, "Cosmology", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    write_int(cosmology.id, "Cosmological run", 0);
    for (const char* key : {"Omega_m", "Omega_b", "Omega_lambda", "Omega_r", "Omega_k", "Omega_nu_0", "w_0", "w_a",
                            "H0 [internal units]", "Redshift"})
      write_double(cosmology.id, key, 0.0);
    write_double(cosmology.id, "h", 1.0);
    write_double(cosmology.id, "w", -1.0);
    write_double(cosmology.id, "Scale-factor", 1.0);
    write_double(cosmology.id, "T_CMB_0 [K]", 0.0);
  }
  {
    Handle policy{H5Gcreate2(file, "Policy", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    write_int(policy.id, "hydro", 1);
    write_int(policy.id, "self gravity",
              data.parameters.contains("Gravity.enabled") && data.parameters.at("Gravity.enabled") == "true");
    write_int(policy.id, "cosmological integration", 0);
  }
  {
    Handle scheme{H5Gcreate2(file, "HydroScheme", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    write_string(scheme.id, "Scheme", data.scheme_description);
    write_string(scheme.id, "Scheme name", data.scheme);
    write_string(scheme.id, "Kernel function", data.kernel);
    write_double(scheme.id, "Kernel target N_ngb", data.neighbours);
    write_double(scheme.id, "Kernel gamma", data.kernel_gamma);
    write_double(scheme.id, "Kernel eta", data.eta);
    write_double(scheme.id, "Resolution parameter", data.eta);
    write_double(scheme.id, "CFL parameter", data.cfl);
    write_double(scheme.id, "Adiabatic index", 5.0 / 3.0);
    write_int(scheme.id, "Dimension", 3);
  }
  {
    Handle parameters{H5Gcreate2(file, "Parameters", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    for (const auto& [key, value] : data.parameters) {
      std::string swift_key = key;
      if (const auto dot = swift_key.find('.'); dot != std::string::npos) swift_key[dot] = ':';
      write_string(parameters.id, swift_key.c_str(), value);
    }
  }
  {
    Handle code{H5Gcreate2(file, "Code", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
    write_string(code.id, "Code", "SPH Arena");
    write_string(code.id, "Code Version", engine_version());
    write_string(code.id, "Git Revision", data.git_commit);
    write_string(code.id, "Git Branch", "main");
    write_string(code.id, "Git Date", "");
#if defined(__clang__)
    write_string(code.id, "Compiler Name", "LLVM/Clang");
#else
    write_string(code.id, "Compiler Name", "GCC");
#endif
    write_string(code.id, "Compiler Version", __VERSION__);
    write_string(code.id, "MPI library", "Non-MPI version of SPH Arena");
    write_string(code.id, "HDF5 library version", H5_VERS_INFO);
  }
}

void write_particles(hid_t file, hid_t gcpl, const SnapshotData& data) {
  const std::size_t n = data.ids.size();
  Handle group{H5Gcreate2(file, "PartType0", H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose};
  H5Lcreate_soft("/PartType0", file, "GasParticles", H5P_DEFAULT, H5P_DEFAULT);  // SWIFT's alias
  write_long_long(group.id, "NumberOfParticles", static_cast<long long>(n));
  write_long_long(group.id, "TotalNumberOfParticles", static_cast<long long>(n));
  write_int(group.id, "NumberOfFields", static_cast<int>(data.fields.size()) + 1);
  const auto write = [&](const std::string& name, hid_t type, hid_t memory_type, const void* values, int components,
                         const UnitExponents& units, const std::string& description) {
    const hsize_t dims[2] = {n, static_cast<hsize_t>(components)};
    Handle space{H5Screate_simple(components == 1 ? 1 : 2, dims, nullptr), H5Sclose};
    Handle dcpl = dataset_properties(data.compression, n, components);
    Handle dataset{H5Dcreate2(group.id, name.c_str(), type, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT), H5Dclose};
    if (dataset.id < 0 || H5Dwrite(dataset.id, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0)
      throw WriteError("cannot write dataset /PartType0/" + name);
    write_unit_attributes(dataset.id, units, data.units, description);
  };
  write("ParticleIDs", H5T_NATIVE_ULLONG, H5T_NATIVE_UINT64, data.ids.data(), 1, units::none,
        "Unique IDs of the particles");
  std::vector<double> scratch;
  for (const auto& field : data.fields)
    write(field.name, stored_type(field.name), H5T_NATIVE_DOUBLE, field.data(n, scratch), field.components, field.units,
          field.description);
}

}  // namespace

void write_snapshot(const std::string& path, const SnapshotData& data) {
  const std::string temporary = path + ".tmp";
  try {
    Handle file{H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw InputError(path + ": cannot create the snapshot file");
    // No modification times in the object headers: the same state gives the same bytes (issue 8).
    Handle gcpl{H5Pcreate(H5P_GROUP_CREATE), H5Pclose};
    H5Pset_obj_track_times(gcpl.id, false);
    write_header(file.id, gcpl.id, data);
    write_metadata(file.id, gcpl.id, data);
    write_particles(file.id, gcpl.id, data);
  } catch (const WriteError& e) {
    std::filesystem::remove(temporary);
    throw InputError(path + ": " + e.what());
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace arena
