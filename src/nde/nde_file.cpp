// scan.nde: Evident's open NDE file format 4.4 (HDF5 with JSON metadata;
// github.com/Evident-Industrial/NDE_Open_File_Format, MIT): /Properties and
// /Public/Setup as fixed-length UTF-8 JSON strings, and per segment a
// CScanPeak and a CScanStatus dataset on its (U, V) grid, and with A-scans an
// AScanAmplitude dataset (U x V x samples). The file is built
// in memory (HDF5's core driver) and returned as bytes, so the pipeline
// stages it like every other output.

#include <hdf5.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <nlohmann/json.hpp>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/formats.hpp"

namespace nde5d::nde {

namespace {

constexpr const char* kFormatVersion = "4.4.0";

// Closes an HDF5 handle when it goes out of scope.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {
    if (id < 0) throw InternalError("scan.nde: an HDF5 call failed");
  }
  ~Handle() { close(id); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id; }  // NOLINT: used where HDF5 takes an hid_t
};

void check(herr_t status) {
  if (status < 0) throw InternalError("scan.nde: an HDF5 call failed");
}

// A scalar dataset of one fixed-length, null-terminated UTF-8 string, as
// Evident's own writers store the JSON.
void write_json(hid_t file, const char* path, const std::string& json) {
  const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type, json.size() + 1));
  check(H5Tset_cset(type, H5T_CSET_UTF8));
  check(H5Tset_strpad(type, H5T_STR_NULLTERM));
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  check(H5Pset_create_intermediate_group(lcpl, 1));
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check(H5Pset_obj_track_times(dcpl, 0));
  const Handle set(H5Dcreate2(file, path, type, space, lcpl, dcpl, H5P_DEFAULT), H5Dclose);
  check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, json.c_str()));
}

void write_array(hid_t file, const std::string& path, hid_t type, const hsize_t* dims, int rank,
                 const void* values) {
  const Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  const Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  check(H5Pset_create_intermediate_group(lcpl, 1));
  const Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  check(H5Pset_obj_track_times(dcpl, 0));
  const Handle set(H5Dcreate2(file, path.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT), H5Dclose);
  check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values));
}

template <class T>
void write_grid(hid_t file, const std::string& path, hid_t type, const CScan& c,
                const std::vector<T>& values) {
  const hsize_t dims[2] = {static_cast<hsize_t>(c.rows), static_cast<hsize_t>(c.cols)};
  write_array(file, path, type, dims, 2, values.data());
}

nlohmann::ordered_json grid_dimensions(const CScan& c) {
  return {{{"axis", "UCoordinate"}, {"offset", c.u0}, {"quantity", c.rows}, {"resolution", c.du}},
          {{"axis", "VCoordinate"}, {"offset", c.v0}, {"quantity", c.cols}, {"resolution", c.dv}}};
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

}  // namespace

std::string nde_file(const std::vector<CScan>& cscans, const ValueRange& range, bool is_percent,
                     const NdeFileAScans& ascans) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions, not stderr
  const Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  check(H5Pset_fapl_core(fapl, 1 << 20, 0));  // in memory, never on disk
  const Handle file(H5Fcreate("scan.nde", H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);

  const nlohmann::ordered_json properties = {{"$schema", "./Properties-Schema-4.4.0.json"},
                                             {"file",
                                              {{"createdByAppName", "nde5d"},
                                               {"creationDate", utc_now()},
                                               {"formatVersion", kFormatVersion}}},
                                             {"methods", {"UT"}}};
  // The schema's CScanPeak is in percent: a value already in % of full-screen
  // height is stored as it is; any other is mapped from the normalization
  // range onto 0..100 %.
  const double lo = is_percent ? 0.0 : range.low;
  const double hi = is_percent ? 100.0 : (range.high > range.low ? range.high : range.low + 1);
  nlohmann::ordered_json groups = nlohmann::ordered_json::array();
  for (size_t g = 0; g < cscans.size(); ++g) {
    const CScan& c = cscans[g];
    const std::string base = "/Public/Groups/" + std::to_string(g) + "/Datasets/";
    std::vector<float> peak(c.cells.size());
    std::vector<std::uint8_t> status(c.cells.size());
    for (size_t k = 0; k < c.cells.size(); ++k) {
      const bool has = std::isfinite(c.cells[k]);
      peak[k] = has ? c.cells[k] : static_cast<float>(lo);
      status[k] = has ? 1 : 0;
    }
    write_grid(file, base + "0-CScanPeak", H5T_NATIVE_FLOAT, c, peak);
    write_grid(file, base + "1-CScanStatus", H5T_NATIVE_UINT8, c, status);
    nlohmann::ordered_json datasets = nlohmann::ordered_json::array();
    if (ascans.scans) {
      const AScans& a = *ascans.scans;
      if (c.nearest_reading.size() != c.cells.size())
        throw InternalError("scan.nde: A-scans need C-scans that track each cell's reading");
      std::vector<float> cube(c.cells.size() * a.samples, 0.0f);
      for (size_t k = 0; k < c.cells.size(); ++k) {
        const std::int64_t r = c.nearest_reading[k];
        if (r < 0 || static_cast<size_t>(r) >= a.count) continue;
        std::copy(a.row(static_cast<size_t>(r)), a.row(static_cast<size_t>(r)) + a.samples,
                  cube.begin() + static_cast<long>(k * a.samples));
      }
      const hsize_t dims[3] = {static_cast<hsize_t>(c.rows), static_cast<hsize_t>(c.cols),
                               static_cast<hsize_t>(a.samples)};
      write_array(file, base + "2-AScanAmplitude", H5T_NATIVE_FLOAT, dims, 3, cube.data());
      nlohmann::ordered_json dims_json = grid_dimensions(c);
      dims_json.push_back({{"axis", "Ultrasound"},
                           {"offset", ascans.delay_s},
                           {"quantity", a.samples},
                           {"resolution", 1.0 / ascans.sample_rate_hz}});
      datasets.push_back({{"id", 2},
                          {"name", "A-scans"},
                          {"dataClass", "AScanAmplitude"},
                          {"storageMode", "Paintbrush"},
                          {"path", base + "2-AScanAmplitude"},
                          {"dataValue",
                           {{"min", -a.full_scale},
                            {"max", a.full_scale},
                            {"unitMin", -100.0},
                            {"unitMax", 100.0},
                            {"unit", "Percent"}}},
                          {"dimensions", dims_json}});
    }
    groups.push_back(
        {{"id", g},
         {"name", "segment " + std::to_string(c.segment)},
         {"datasets",
          {{{"id", 0},
            {"name", "C-scan"},
            {"dataClass", "CScanPeak"},
            {"storageMode", "Paintbrush"},
            {"path", base + "0-CScanPeak"},
            {"dataValue",
             {{"min", lo}, {"max", hi}, {"unitMin", 0.0}, {"unitMax", 100.0}, {"unit", "Percent"}}},
            {"dimensions", grid_dimensions(c)}},
           {{"id", 1},
            {"name", "C-scan status"},
            {"dataClass", "CScanStatus"},
            {"path", base + "1-CScanStatus"},
            {"dataValue", {{"unit", "Bitfield"}, {"hasData", 1}}},
            {"dimensions", grid_dimensions(c)}}}}});
    for (auto& d : datasets) groups.back()["datasets"].push_back(d);
  }
  const nlohmann::ordered_json setup = {{"$schema", "./Setup-Schema-4.4.0.json"},
                                        {"version", kFormatVersion},
                                        {"scenario", "General Mapping"},
                                        {"groups", groups}};
  write_json(file, "/Properties", properties.dump());
  write_json(file, "/Public/Setup", setup.dump());
  check(H5Fflush(file, H5F_SCOPE_GLOBAL));
  const ssize_t size = H5Fget_file_image(file, nullptr, 0);
  if (size <= 0) throw InternalError("scan.nde: no file image");
  std::string bytes(static_cast<size_t>(size), '\0');
  if (H5Fget_file_image(file, bytes.data(), bytes.size()) != size)
    throw InternalError("scan.nde: the file image changed size");
  return bytes;
}

}  // namespace nde5d::nde
