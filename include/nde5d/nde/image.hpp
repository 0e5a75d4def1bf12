#pragma once
// The NDE image (docs/nde.md, "Outputs"): the normalization map that turns
// values into colours, the values carried onto the part's mesh through the
// probe's footprint, and the C-scan unrolled onto each segment's (u, v).

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "nde5d/core/mesh.hpp"
#include "nde5d/nde/fuse.hpp"

namespace nde5d::nde {

enum class Colormap { viridis, inferno, gray, jet, tof };
enum class Limits { percentile, minmax, fixed };

using Rgb = std::array<std::uint8_t, 3>;

/// The normalization map: which values the colormap's ends stand for.
struct Normalization {
  Limits limits = Limits::percentile;
  double low_percentile = 1.0, high_percentile = 99.0;  ///< limits: percentile (0..100)
  double low = 0.0, high = 1.0;                         ///< limits: fixed
  Colormap colormap = Colormap::viridis;
  Rgb no_data = {128, 128, 128};
  /// Throws OptionError naming the field.
  void validate() const;
};

struct ValueRange {
  double low = 0.0, high = 1.0;
};

/// The range the map uses over `values` (non-finite ones ignored; a single
/// value or none gives low = high, drawn in the colormap's middle).
ValueRange value_range(const Normalization& n, std::span<const double> values);

/// Reservoir sampling with a fixed draw (the same sample on every run):
/// the slot in a sample of `cap` that the item after `seen` others takes
/// (`seen` itself while the sample fills), or `cap` to leave it out.
size_t reservoir_slot(size_t seen, size_t cap);

/// The colour of `value`; clamped to the range's ends, no_data for NaN.
Rgb colour(const Normalization& n, const ValueRange& range, double value);

/// Per vertex of `mesh`: the mean value of the readings whose point lies
/// within `footprint_m` of it, NaN where none does.
std::vector<double> values_on_mesh(const Mesh& mesh, const NdeImage& image, double footprint_m);

class HashGrid;

/// values_on_mesh a chunk of the image at a time: add each, then values().
/// Memory: the mesh's vertices, not the image.
class MeshValues {
 public:
  /// Throws OptionError (`footprint`) for a footprint that is not positive.
  MeshValues(const Mesh& mesh, double footprint_m);
  void add(const NdeImage& chunk);
  [[nodiscard]] std::vector<double> values() const;

 private:
  const Mesh& mesh_;
  double footprint_m_;
  std::shared_ptr<HashGrid> grid_;  // the vertices
  std::vector<double> sum_;
  std::vector<std::uint32_t> count_;
};

/// One segment's C-scan: cells of the scan step on its (u, v) plane (u
/// between rows, v along a row, as the toolpath's waypoints have them), each
/// the mean of the readings in it, NaN where there are none. Cell (i, j)
/// is centred on (u0 + i du, v0 + j dv) and stored at i * cols + j.
struct CScan {
  int segment = 0;
  double u0 = 0.0, v0 = 0.0, du = 0.001, dv = 0.001;
  int rows = 0, cols = 0;  ///< rows along u, cols along v
  std::vector<float> cells;
  /// Per cell, the reading nearest its centre (-1 for none); filled only by
  /// CScanGrids built to track it (for the A-scans of scan.nde).
  std::vector<std::int64_t> nearest_reading;
};

/// The C-scans of every segment the image has points on, with the scan
/// step of each segment's toolpath (the median spacing of its waypoints in
/// u between rows and in v along a row). Empty without segments.
std::vector<CScan> cscans(const NdeImage& image, const Toolpath& toolpath,
                          double finest_cell_m = std::numeric_limits<double>::infinity());

/// The finest C-scan cell an array's samples call for: the smallest
/// distance between two of its elements (infinity without an array).
double finest_cell(const FuseOptions& options);

/// cscans a chunk of the image at a time: each segment's grid covers its
/// surface waypoints with a margin of 20 mm (a reading beyond it goes to
/// the edge cell), and is cropped to the cells the readings reached.
/// Memory: the grids, not the image.
class CScanGrids {
 public:
  /// Cells no larger than `finest_cell_m` (an array's element pitch).
  /// Throws InputError for a grid of more than 2^26 cells.
  /// With `track_nearest`, each cell also keeps the reading nearest its
  /// centre (CScan::nearest_reading).
  explicit CScanGrids(const Toolpath& toolpath,
                      double finest_cell_m = std::numeric_limits<double>::infinity(),
                      bool track_nearest = false);
  void add(const NdeImage& chunk);
  [[nodiscard]] std::vector<CScan> cscans() const;

 private:
  struct Grid {
    double u0 = 0, v0 = 0, du = 0.001, dv = 0.001;
    int rows = 0, cols = 0;
    std::vector<double> sum;
    std::vector<std::uint32_t> count;
    std::vector<std::int64_t> nearest;
    std::vector<float> nearest_d2;
    int i_lo = std::numeric_limits<int>::max(), i_hi = -1;
    int j_lo = std::numeric_limits<int>::max(), j_hi = -1;
  };
  std::map<int, Grid> grids_;
  std::map<int, double> v_ref_;
  bool track_nearest_ = false;
};

}  // namespace nde5d::nde

template <>
struct nde5d::EnumNames<nde5d::nde::Colormap> {
  static constexpr std::array<std::pair<nde5d::nde::Colormap, std::string_view>, 5> names{
      {{nde5d::nde::Colormap::viridis, "viridis"},
       {nde5d::nde::Colormap::inferno, "inferno"},
       {nde5d::nde::Colormap::gray, "gray"},
       {nde5d::nde::Colormap::jet, "jet"},
       {nde5d::nde::Colormap::tof, "tof"}}};
};
template <>
struct nde5d::EnumNames<nde5d::nde::Limits> {
  static constexpr std::array<std::pair<nde5d::nde::Limits, std::string_view>, 3> names{
      {{nde5d::nde::Limits::percentile, "percentile"},
       {nde5d::nde::Limits::minmax, "minmax"},
       {nde5d::nde::Limits::fixed, "fixed"}}};
};
