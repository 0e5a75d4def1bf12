// scan.nde read back with HDF5 and checked against the required fields of
// Evident's published schemas (Properties-Schema-4.4.0.json and
// Setup-Schema-4.4.0.json, github.com/Evident-Industrial/NDE_Open_File_Format).

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/image.hpp"

namespace {

using namespace nde5d;
namespace fs = std::filesystem;

std::string read_string(hid_t file, const char* path) {
  const hid_t set = H5Dopen2(file, path, H5P_DEFAULT);
  EXPECT_GE(set, 0) << path;
  const hid_t type = H5Dget_type(set);
  EXPECT_EQ(H5Tget_class(type), H5T_STRING);
  EXPECT_FALSE(H5Tis_variable_str(type)) << "Evident's readers want fixed-length strings";
  std::string s(H5Tget_size(type), '\0');
  EXPECT_GE(H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.data()), 0);
  H5Tclose(type);
  H5Dclose(set);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

void expect_axis(const nlohmann::json& d, const char* axis, int quantity, double offset,
                 double resolution) {
  EXPECT_EQ(d["axis"], axis);
  EXPECT_EQ(d["quantity"].get<int>(), quantity);
  EXPECT_DOUBLE_EQ(d["offset"].get<double>(), offset);
  EXPECT_DOUBLE_EQ(d["resolution"].get<double>(), resolution);
  EXPECT_GT(d["resolution"].get<double>(), 0.0);
}

TEST(NdeFile, ReadsBackWithHdf5AndHasTheSchemasRequiredFields) {
  nde::CScan c;
  c.segment = 3;
  c.rows = 3;
  c.cols = 4;
  c.u0 = -0.01;
  c.v0 = 0.02;
  c.du = 0.003;
  c.dv = 0.001;
  for (int k = 0; k < 12; ++k) c.cells.push_back(static_cast<float>(k));
  c.cells[5] = std::nanf("");
  const std::string bytes = nde::nde_file({c}, {0.0, 11.0}, false);
  const fs::path path = fs::path(::testing::TempDir()) / "nde5d_scan.nde";
  std::ofstream(path, std::ios::binary) << bytes;

  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  // /Properties: $schema, file.creationDate, file.formatVersion, methods.
  const auto props = nlohmann::json::parse(read_string(file, "/Properties"));
  EXPECT_FALSE(props["$schema"].get<std::string>().empty());
  EXPECT_EQ(props["file"]["formatVersion"], "4.4.0");
  EXPECT_EQ(props["file"]["creationDate"].get<std::string>().size(), 20u);  // 2026-12-17T08:00:00Z
  EXPECT_EQ(props["methods"], nlohmann::json::array({"UT"}));
  for (const auto& [key, value] : props["file"].items())  // additionalProperties: false
    EXPECT_TRUE(key == "createdByAppName" || key == "creationDate" || key == "formatVersion")
        << key;
  // /Public/Setup: $schema, version, scenario, groups[].id; each dataset's
  // dataValue and dimensions, [UCoordinate, VCoordinate] in that order.
  const auto setup = nlohmann::json::parse(read_string(file, "/Public/Setup"));
  EXPECT_FALSE(setup["$schema"].get<std::string>().empty());
  EXPECT_EQ(setup["version"], "4.4.0");
  EXPECT_EQ(setup["scenario"], "General Mapping");
  for (const auto& [key, value] : setup.items())
    EXPECT_TRUE(key == "$schema" || key == "version" || key == "scenario" || key == "groups")
        << key;
  ASSERT_EQ(setup["groups"].size(), 1u);
  const auto& group = setup["groups"][0];
  EXPECT_EQ(group["id"], 0);
  ASSERT_EQ(group["datasets"].size(), 2u);
  const auto& peak = group["datasets"][0];
  EXPECT_EQ(peak["dataClass"], "CScanPeak");
  for (const char* k : {"min", "max", "unitMin", "unitMax"})
    EXPECT_TRUE(peak["dataValue"][k].is_number()) << k;
  EXPECT_EQ(peak["dataValue"]["unit"], "Percent");
  ASSERT_EQ(peak["dimensions"].size(), 2u);
  expect_axis(peak["dimensions"][0], "UCoordinate", 3, -0.01, 0.003);
  expect_axis(peak["dimensions"][1], "VCoordinate", 4, 0.02, 0.001);
  const auto& status = group["datasets"][1];
  EXPECT_EQ(status["dataClass"], "CScanStatus");
  EXPECT_EQ(status["dataValue"]["unit"], "Bitfield");
  EXPECT_GE(status["dataValue"]["hasData"].get<int>(), 1);

  // The arrays at the paths the setup names, U x V.
  const hid_t set = H5Dopen2(file, peak["path"].get<std::string>().c_str(), H5P_DEFAULT);
  ASSERT_GE(set, 0);
  const hid_t space = H5Dget_space(set);
  hsize_t dims[2] = {0, 0};
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 2);
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 3u);
  EXPECT_EQ(dims[1], 4u);
  std::vector<float> values(12);
  ASSERT_GE(H5Dread(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  const hid_t sset = H5Dopen2(file, status["path"].get<std::string>().c_str(), H5P_DEFAULT);
  ASSERT_GE(sset, 0);
  std::vector<std::uint8_t> has(12);
  ASSERT_GE(H5Dread(sset, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, has.data()), 0);
  for (size_t k = 0; k < 12; ++k) {
    EXPECT_EQ(has[k], k == 5 ? 0 : 1) << k;
    if (k != 5) {
      EXPECT_EQ(values[k], c.cells[k]) << k;
    }
  }
  H5Dclose(sset);
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(file);
}

// With A-scans: each C-scan cell holds the A-scan of the reading nearest its
// centre, on a U x V x samples grid whose Ultrasound axis is the digitiser's.
TEST(NdeFile, HoldsTheAScanNearestEachCell) {
  Toolpath path;  // two rows of three waypoints, 2 mm x 1 mm
  for (int row = 0; row < 2; ++row)
    for (int col = 0; col < 3; ++col) {
      Waypoint w;
      w.kind = WaypointKind::surface;
      w.segment = 0;
      w.row = row;
      w.u = 0.002 * row;
      w.v = 0.001 * col;
      path.waypoints.push_back(w);
    }
  nde::NdeImage img;
  img.channels = {"amp"};
  nde::AScans scans;
  scans.samples = 5;
  scans.full_scale = 32767;
  for (int k = 0; k < 12; ++k) {  // two readings per waypoint, one near it and one off
    nde::NdePoint p;
    p.reading = static_cast<size_t>(k);
    p.segment = 0;
    p.row = (k / 2) / 3;
    p.u = 0.002 * p.row + (k % 2 ? 0.0004 : 0.0001);
    p.v = 0.001 * ((k / 2) % 3);
    p.value = k;
    img.points.push_back(p);
    img.channel_values.push_back(k);
    for (size_t t = 0; t < scans.samples; ++t) scans.data.push_back(100.0f * k + t);
  }
  scans.count = 12;
  nde::CScanGrids grids(path, std::numeric_limits<double>::infinity(), true);
  grids.add(img);
  const std::vector<nde::CScan> c = grids.cscans();
  ASSERT_EQ(c.size(), 1u);
  ASSERT_EQ(c[0].rows, 2);
  ASSERT_EQ(c[0].cols, 3);
  const std::string bytes = nde::nde_file(c, {0.0, 11.0}, false, {&scans, 100e6, 4e-6});
  const fs::path file_path = fs::path(::testing::TempDir()) / "nde5d_ascans.nde";
  std::ofstream(file_path, std::ios::binary) << bytes;
  const hid_t file = H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const auto setup = nlohmann::json::parse(read_string(file, "/Public/Setup"));
  const auto& datasets = setup["groups"][0]["datasets"];
  ASSERT_EQ(datasets.size(), 3u);
  const auto& a = datasets[2];
  EXPECT_EQ(a["dataClass"], "AScanAmplitude");
  EXPECT_EQ(a["dataValue"]["unit"], "Percent");
  EXPECT_DOUBLE_EQ(a["dataValue"]["max"].get<double>(), 32767.0);
  ASSERT_EQ(a["dimensions"].size(), 3u);
  expect_axis(a["dimensions"][2], "Ultrasound", 5, 4e-6, 1e-8);
  const hid_t set = H5Dopen2(file, a["path"].get<std::string>().c_str(), H5P_DEFAULT);
  ASSERT_GE(set, 0);
  const hid_t space = H5Dget_space(set);
  ASSERT_EQ(H5Sget_simple_extent_ndims(space), 3);
  hsize_t dims[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  EXPECT_EQ(dims[0], 2u);
  EXPECT_EQ(dims[1], 3u);
  EXPECT_EQ(dims[2], 5u);
  std::vector<float> cube(30);
  ASSERT_GE(H5Dread(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, cube.data()), 0);
  for (int cell = 0; cell < 6; ++cell)  // each waypoint's near reading: 2 x cell
    for (int t = 0; t < 5; ++t)
      EXPECT_EQ(cube[static_cast<size_t>(cell * 5 + t)], 100.0f * (2 * cell) + t) << cell;
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(file);
}

}  // namespace
