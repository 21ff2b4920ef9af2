#include "io/snapshot_writer.hpp"

#include <hdf5.h>

#include <filesystem>

#include "core/errors.hpp"
#include "io/hdf5_handle.hpp"

namespace arena {
namespace {

using hdf5::Handle;

template <class T>
void write_attribute(hid_t loc, const char* name, hid_t type, const T* values, hsize_t count) {
  Handle space{count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose};
  Handle attribute{H5Acreate2(loc, name, type, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(attribute.id, type, values);
}
void write_double(hid_t loc, const char* name, double value) {
  write_attribute(loc, name, H5T_NATIVE_DOUBLE, &value, 1);
}
void write_int(hid_t loc, const char* name, int value) { write_attribute(loc, name, H5T_NATIVE_INT, &value, 1); }
void write_string(hid_t loc, const char* name, const std::string& value) {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.empty() ? 1 : value.size());
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  Handle attribute{H5Acreate2(loc, name, type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(attribute.id, type.id, value.empty() ? "" : value.c_str());
}

void write_unit_attributes(hid_t dataset, const UnitExponents& units, const std::string& description) {
  write_double(dataset, "U_M exponent", units.mass);
  write_double(dataset, "U_L exponent", units.length);
  write_double(dataset, "U_t exponent", units.time);
  write_double(dataset, "U_I exponent", 0.0);
  write_double(dataset, "U_T exponent", 0.0);
  write_double(dataset, "h-scale exponent", 0.0);
  write_double(dataset, "a-scale exponent", 0.0);
  write_double(dataset, "Conversion factor to CGS (not including cosmological corrections)", 1.0);
  write_double(dataset, "Conversion factor to physical CGS (including cosmological corrections)", 1.0);
  write_string(dataset, "Expression for physical CGS units", "[ - ]");
  write_string(dataset, "Description", description);
  write_string(dataset, "Lossy compression filter", "None");
  write_int(dataset, "Value stored as physical", 1);
  write_int(dataset, "Property can be converted to comoving", 0);
}

}  // namespace

void write_snapshot(const std::string& path, const SnapshotData& data) {
  const std::string temporary = path + ".tmp";
  const std::size_t n = data.ids.size();
  {
    Handle file{H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (file.id < 0) throw InputError(path + ": cannot create the snapshot file");
    // No modification times in the object headers: the same state gives the same bytes (issue 8).
    Handle gcpl{H5Pcreate(H5P_GROUP_CREATE), H5Pclose}, dcpl{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
    H5Pset_obj_track_times(gcpl.id, false);
    H5Pset_obj_track_times(dcpl.id, false);
    {
      Handle header{H5Gcreate2(file.id, "Header", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      const double box[3] = {data.box.size.x, data.box.size.y, data.box.size.z};
      write_attribute(header.id, "BoxSize", H5T_NATIVE_DOUBLE, box, 3);
      unsigned counts[7] = {static_cast<unsigned>(n), 0, 0, 0, 0, 0, 0};
      const unsigned zeros[7] = {0, 0, 0, 0, 0, 0, 0};
      const long long counts_ll[7] = {static_cast<long long>(n), 0, 0, 0, 0, 0, 0};
      write_attribute(header.id, "NumPart_Total", H5T_NATIVE_UINT, counts, 7);
      write_attribute(header.id, "NumPart_Total_HighWord", H5T_NATIVE_UINT, zeros, 7);
      write_attribute(header.id, "NumPart_ThisFile", H5T_NATIVE_LLONG, counts_ll, 7);
      const double mass_table[7] = {0, 0, 0, 0, 0, 0, 0};
      write_attribute(header.id, "MassTable", H5T_NATIVE_DOUBLE, mass_table, 7);
      write_int(header.id, "NumPartTypes", 7);
      write_double(header.id, "Time", data.time);
      write_double(header.id, "Scale-factor", 1.0);
      write_double(header.id, "Redshift", 0.0);
      write_int(header.id, "Dimension", 3);
      write_int(header.id, "Flag_Entropy_ICs", 0);
      write_int(header.id, "NumFilesPerSnapshot", 1);
      write_int(header.id, "ThisFile", 0);
      write_string(header.id, "OutputType", "Snapshot");
      write_string(header.id, "Code", "SPH Arena");
      write_string(header.id, "RunName", data.scheme + " " + data.kernel);
      write_string(header.id, "System", "arena");
      write_string(header.id, "SelectOutput", "Default");
      write_string(header.id, "Snapshot date", "");
      write_int(header.id, "Periodic", data.box.periodic ? 1 : 0);
    }
    for (const char* name : {"Units", "InternalCodeUnits"}) {
      Handle units{H5Gcreate2(file.id, name, H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      write_double(units.id, "Unit mass in cgs (U_M)", 1.0);
      write_double(units.id, "Unit length in cgs (U_L)", 1.0);
      write_double(units.id, "Unit time in cgs (U_t)", 1.0);
      write_double(units.id, "Unit current in cgs (U_I)", 1.0);
      write_double(units.id, "Unit temperature in cgs (U_T)", 1.0);
    }
    {
      Handle cosmology{H5Gcreate2(file.id, "Cosmology", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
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
      Handle policy{H5Gcreate2(file.id, "Policy", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      write_int(policy.id, "hydro", 1);
      write_int(policy.id, "self gravity",
                data.parameters.contains("Gravity.enabled") && data.parameters.at("Gravity.enabled") == "true");
      write_int(policy.id, "cosmological integration", 0);
    }
    {
      Handle scheme{H5Gcreate2(file.id, "HydroScheme", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      write_string(scheme.id, "Scheme", data.scheme_description);
      write_string(scheme.id, "Scheme name", data.scheme);
      write_string(scheme.id, "Kernel function", data.kernel);
      write_double(scheme.id, "Kernel target N_ngb", data.neighbours);
      write_double(scheme.id, "Kernel gamma", data.kernel_gamma);
      write_double(scheme.id, "Resolution parameter", data.eta);
      write_double(scheme.id, "CFL parameter", data.cfl);
      write_double(scheme.id, "Adiabatic index", 5.0 / 3.0);
      write_int(scheme.id, "Dimension", 3);
    }
    {
      Handle parameters{H5Gcreate2(file.id, "Parameters", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      for (const auto& [key, value] : data.parameters) {
        std::string swift_key = key;
        if (const auto dot = swift_key.find('.'); dot != std::string::npos) swift_key[dot] = ':';
        write_string(parameters.id, swift_key.c_str(), value);
      }
    }
    {
      Handle code{H5Gcreate2(file.id, "Code", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
      write_string(code.id, "Code", "SPH Arena");
      write_string(code.id, "Git Revision", data.git_commit);
      write_string(code.id, "Git Branch", "main");
      write_string(code.id, "HDF5 library version", H5_VERS_INFO);
    }
    Handle group{H5Gcreate2(file.id, "PartType0", H5P_DEFAULT, gcpl.id, H5P_DEFAULT), H5Gclose};
    {
      const hsize_t dims[1] = {n};
      Handle space{H5Screate_simple(1, dims, nullptr), H5Sclose};
      Handle dataset{
          H5Dcreate2(group.id, "ParticleIDs", H5T_NATIVE_UINT64, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT),
          H5Dclose};
      H5Dwrite(dataset.id, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.ids.data());
      write_unit_attributes(dataset.id, units::none, "Unique IDs of the particles");
    }
    for (const auto& field : data.fields) {
      const hsize_t dims[2] = {n, static_cast<hsize_t>(field.components)};
      Handle space{H5Screate_simple(field.components == 1 ? 1 : 2, dims, nullptr), H5Sclose};
      Handle dataset{
          H5Dcreate2(group.id, field.name.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, dcpl.id, H5P_DEFAULT),
          H5Dclose};
      if (dataset.id < 0 ||
          H5Dwrite(dataset.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, field.values.data()) < 0)
        throw InputError(path + ": cannot write dataset /PartType0/" + field.name);
      write_unit_attributes(dataset.id, field.units, field.description);
    }
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace arena
