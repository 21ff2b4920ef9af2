// The snapshot writer keeps SWIFT's attribute conventions (io/snapshot_writer.hpp, docs/formats.md):
// numbers as 1-d arrays, strings as scalars, SWIFT's types, conversion factors from the unit system,
// and the snapshot reads back as an initial condition.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "io/hdf5_io.hpp"
#include "temporary_directory.hpp"

using namespace arena;

namespace {

std::string temporary_file(const std::string& name) {
  static const std::filesystem::path dir = test::temporary_directory("writer");
  return (dir / name).string();
}

SnapshotData sample(std::size_t n) {
  SnapshotData d;
  d.time = 0.25;
  d.box.size = {1.0, 2.0, 3.0};
  d.box.periodic = true;
  d.scheme = "pu";
  d.scheme_description = "Pressure-Energy SPH";
  d.kernel = "wendland-c2";
  d.eta = 1.2348;
  d.neighbours = 58;
  d.cfl = 0.1;
  d.parameters["Scheme.name"] = "pu";
  for (std::size_t i = 0; i < n; ++i) d.ids.push_back(i + 1);
  const auto add = [&](const std::string& name, UnitExponents u, int c, auto value) {
    SnapshotData::Field f{name, name + " of the particles", u, c, {}, {}};
    for (std::size_t i = 0; i < n * c; ++i) f.values.push_back(value(i));
    d.fields.push_back(f);
  };
  add("Coordinates", units::length, 3, [&](std::size_t k) { return 0.1 + 0.8 * (k % 3 + 1) * (k / 3) / (3.0 * n); });
  add("Velocities", units::velocity, 3, [](std::size_t k) { return 0.01 * k; });
  add("Masses", units::mass, 1, [](std::size_t k) { return 1.0 + k; });
  add("SmoothingLengths", units::length, 1, [](std::size_t) { return 0.2; });
  add("InternalEnergies", units::specific_energy, 1, [](std::size_t k) { return 2.0 + k; });
  add("Densities", units::density, 1, [](std::size_t) { return 1.5; });
  add("Entropies", units::entropy, 1, [](std::size_t) { return 0.5; });
  add("TimeBins", units::none, 1, [](std::size_t k) { return static_cast<double>(k % 40); });
  return d;
}

double read_double(hid_t loc, const char* name) {
  const hid_t attribute = H5Aopen(loc, name, H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << name;
  double value = NAN;
  H5Aread(attribute, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(attribute);
  return value;
}

std::string read_string(hid_t loc, const char* name) {
  const hid_t attribute = H5Aopen(loc, name, H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << name;
  const hid_t type = H5Aget_type(attribute);
  std::string value(H5Tget_size(type), '\0');
  H5Aread(attribute, type, value.data());
  H5Tclose(type);
  H5Aclose(attribute);
  return value.substr(0, value.find('\0'));
}

// Every attribute of `loc`: numbers are 1-d arrays (length `expected` when > 0), strings scalars.
herr_t check_attribute(hid_t loc, const char* name, const H5A_info_t*, void*) {
  const hid_t attribute = H5Aopen(loc, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attribute), space = H5Aget_space(attribute);
  if (H5Tget_class(type) == H5T_STRING) {
    EXPECT_TRUE(H5Sget_simple_extent_type(space) == H5S_SCALAR || std::string(name) == "PartTypeNames") << name;
  } else {
    EXPECT_EQ(H5Sget_simple_extent_type(space), H5S_SIMPLE) << name << " is not an array";
    EXPECT_EQ(H5Sget_simple_extent_ndims(space), 1) << name;
  }
  H5Sclose(space);
  H5Tclose(type);
  H5Aclose(attribute);
  return 0;
}

herr_t check_object(hid_t, const char* name, const H5O_info_t* info, void* file) {
  const hid_t object = H5Oopen(*static_cast<hid_t*>(file), name, H5P_DEFAULT);
  EXPECT_GE(object, 0) << name;
  if (info->num_attrs > 0) H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_NATIVE, nullptr, check_attribute, nullptr);
  H5Oclose(object);
  return 0;
}

}  // namespace

TEST(SnapshotWriter, EveryNumberIsAnArrayAndEveryStringAScalar) {
  const auto path = temporary_file("arrays.hdf5");
  write_snapshot(path, sample(16));
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_NATIVE, check_object, &file, H5O_INFO_NUM_ATTRS);
  const hid_t header = H5Gopen2(file, "Header", H5P_DEFAULT);
  EXPECT_DOUBLE_EQ(read_double(header, "Time"), 0.25);
  EXPECT_EQ(read_string(header, "OutputType"), "FullVolume");
  H5Gclose(header);
  H5Fclose(file);
}

TEST(SnapshotWriter, ConversionFactorsAndExpressionsFollowTheUnitSystem) {
  auto data = sample(8);
  data.units.mass_in_cgs = 1.98841e43;
  data.units.length_in_cgs = 3.08567758e24;
  data.units.time_in_cgs = 3.08567758e19;
  data.compression = 4;
  const auto path = temporary_file("units.hdf5");
  write_snapshot(path, data);
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t units = H5Gopen2(file, "Units", H5P_DEFAULT);
  EXPECT_DOUBLE_EQ(read_double(units, "Unit mass in cgs (U_M)"), 1.98841e43);
  EXPECT_DOUBLE_EQ(read_double(units, "Unit time in cgs (U_t)"), 3.08567758e19);
  H5Gclose(units);
  struct Expected {
    const char *name, *expression;
    double factor;
  };
  const double m = 1.98841e43, l = 3.08567758e24, t = 3.08567758e19;
  for (const Expected& e :
       {Expected{"Densities", "U_M U_L^-3  [ g cm^-3 ]", m / (l * l * l)},
        Expected{"Velocities", "U_L U_t^-1  [ cm s^-1 ]", l / t},
        Expected{"InternalEnergies", "U_L^2 U_t^-2  [ cm^2 s^-2 ]", l * l / (t * t)},
        Expected{"Entropies", "U_M^-0.6667 U_L^4 U_t^-2  [ g^-0.6667 cm^4 s^-2 ]",
                 std::pow(m, static_cast<double>(static_cast<float>(-2.0 / 3.0))) * std::pow(l, 4) / (t * t)},
        Expected{"ParticleIDs", "[ - ] ", 1.0}, Expected{"TimeBins", "[ - ] ", 1.0}}) {
    const hid_t dataset = H5Dopen2(file, (std::string("PartType0/") + e.name).c_str(), H5P_DEFAULT);
    ASSERT_GE(dataset, 0) << e.name;
    EXPECT_EQ(read_string(dataset, "Expression for physical CGS units"), e.expression) << e.name;
    EXPECT_NEAR(read_double(dataset, "Conversion factor to CGS (not including cosmological corrections)"), e.factor,
                1e-6 * e.factor)
        << e.name;
    EXPECT_NEAR(read_double(dataset, "Conversion factor to physical CGS (including cosmological corrections)"),
                e.factor, 1e-6 * e.factor)
        << e.name;
    const hid_t dcpl = H5Dget_create_plist(dataset);
    EXPECT_GE(H5Pget_nfilters(dcpl), 2) << e.name << ": shuffle and deflate";
    H5Pclose(dcpl);
    H5Dclose(dataset);
  }
  const hid_t bins = H5Dopen2(file, "PartType0/TimeBins", H5P_DEFAULT);
  const hid_t type = H5Dget_type(bins);
  EXPECT_EQ(H5Tget_size(type), 1u);  // SWIFT's timebin_t
  EXPECT_EQ(H5Tget_class(type), H5T_INTEGER);
  H5Tclose(type);
  H5Dclose(bins);
  H5Fclose(file);
}

TEST(SnapshotWriter, ASnapshotIsAnInitialCondition) {
  const auto data = sample(8);
  const auto path = temporary_file("roundtrip.hdf5");
  write_snapshot(path, data);
  const auto ic = read_initial_conditions(path, true);
  ASSERT_EQ(ic.id, data.ids);
  EXPECT_EQ(ic.box.size.y, 2.0);
  for (std::size_t i = 0; i < data.ids.size(); ++i) {
    EXPECT_EQ(ic.x[i].x, data.fields[0].values[3 * i]);
    EXPECT_EQ(ic.v[i].z, data.fields[1].values[3 * i + 2]);
    EXPECT_EQ(ic.m[i], data.fields[2].values[i]);
    EXPECT_EQ(ic.h[i], data.fields[3].values[i]);
    EXPECT_EQ(ic.u[i], data.fields[4].values[i]);
  }
}

TEST(SnapshotWriter, FailedWriteLeavesNothingBehind) {
  auto data = sample(4);
  data.fields.push_back(data.fields.back());  // a second TimeBins: HDF5 refuses the duplicate name
  const auto path = temporary_file("failed.hdf5");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  EXPECT_THROW(write_snapshot(path, data), std::exception);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}
