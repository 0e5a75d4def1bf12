#include "nde5d/order/tsplib.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "nde5d/core/error.hpp"
#include "nde5d/order/tour.hpp"

namespace nde5d::order {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = fs::path(::testing::TempDir()) /
            ("nde5d_tsplib_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  /// Writes `text` to `name` in this directory and returns its path.
  fs::path write(const std::string& name, const std::string& text) const {
    fs::path p = path_ / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << text;
    return p;
  }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Header + NODE_COORD_SECTION + EOF for `type` with the given node lines.
std::string instance_text(const std::string& type, const std::vector<std::string>& nodes) {
  std::string s = "NAME : test\nTYPE : TSP\nDIMENSION : " + std::to_string(nodes.size()) +
                  "\nEDGE_WEIGHT_TYPE : " + type + "\nNODE_COORD_SECTION\n";
  for (const std::string& n : nodes) s += n + "\n";
  return s + "EOF\n";
}

// --- The TSPLIB 95 formulas, written out again here from Reinelt's report so
// the reader is checked against an independent transcription.

double att_reference(double xi, double yi, double xj, double yj) {
  const double xd = xi - xj, yd = yi - yj;
  const double rij = std::sqrt((xd * xd + yd * yd) / 10.0);
  // NOLINTNEXTLINE(bugprone-incorrect-roundings): TSPLIB's own nint
  const int tij = static_cast<int>(rij + 0.5);
  return tij < rij ? tij + 1 : tij;
}

double geo_reference(double xi, double yi, double xj, double yj) {
  const double PI = 3.141592;
  auto radians = [&](double v) {
    const int deg = static_cast<int>(v);
    const double min = v - deg;
    return PI * (deg + 5.0 * min / 3.0) / 180.0;
  };
  const double lat_i = radians(xi), long_i = radians(yi);
  const double lat_j = radians(xj), long_j = radians(yj);
  const double RRR = 6378.388;
  const double q1 = std::cos(long_i - long_j);
  const double q2 = std::cos(lat_i - lat_j);
  const double q3 = std::cos(lat_i + lat_j);
  return static_cast<int>(RRR * std::acos(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3)) + 1.0);
}

// Reads `file` with `reader`, expecting a FileError whose message names the
// file, `line` (e.g. "line 5:") and `needle`.
template <typename Reader>
void expect_file_error(Reader reader, const fs::path& file, const std::string& line,
                       const std::string& needle) {
  try {
    reader(file);
    ADD_FAILURE() << "no FileError for " << file;
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file.string(), 0), 0u) << what;
    if (!line.empty()) {
      EXPECT_NE(what.find(line + ":"), std::string::npos) << what;
    }
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

void expect_instance_error(const fs::path& file, const std::string& line,
                           const std::string& needle) {
  expect_file_error([](const fs::path& p) { (void)read_tsplib(p); }, file, line, needle);
}

void expect_tour_error(const fs::path& file, const std::string& line, const std::string& needle) {
  expect_file_error([](const fs::path& p) { (void)read_tsplib_tour(p); }, file, line, needle);
}

// ---------------------------------------------------------------------------
// Reading well-formed instances.

TEST(TsplibRead, Euc2dRoundsToNearest) {
  TempDir dir;
  const TsplibInstance inst = read_tsplib(dir.write(
      "euc.tsp",
      instance_text("EUC_2D", {"1 0 0", "2 3 4", "3 1 1", "4 1.5 2", "5 3.00000e+00 4E0"})));
  EXPECT_EQ(inst.name, "test");
  EXPECT_EQ(inst.edge_weight_type, "EUC_2D");
  ASSERT_EQ(inst.cost.size(), 5);
  EXPECT_EQ(inst.cost(0, 1), 5.0);  // 3-4-5
  EXPECT_EQ(inst.cost(0, 2), 1.0);  // sqrt 2 = 1.414 -> 1
  EXPECT_EQ(inst.cost(0, 3), 3.0);  // 2.5 rounds up
  EXPECT_EQ(inst.cost(2, 3), 1.0);  // sqrt(0.25 + 1) = 1.118 -> 1
  EXPECT_EQ(inst.cost(1, 4), 0.0);  // scientific notation, same point
  EXPECT_EQ(inst.cost(1, 0), inst.cost(0, 1));
  EXPECT_EQ(inst.coordinates[3], Eigen::Vector3d(1.5, 2.0, 0.0));
  EXPECT_EQ(inst.cost.points()[1], Eigen::Vector3d(3.0, 4.0, 0.0));
  EXPECT_EQ(tour_length(inst.cost, {0, 1, 2}), 5.0 + 4.0 + 1.0);  // |(3,4)-(1,1)| = 3.6 -> 4
}

TEST(TsplibRead, Ceil2dRoundsUp) {
  TempDir dir;
  const TsplibInstance inst = read_tsplib(
      dir.write("ceil.tsp", instance_text("CEIL_2D", {"1 0 0", "2 3 4", "3 1 1", "4 0.1 0"})));
  EXPECT_EQ(inst.edge_weight_type, "CEIL_2D");
  EXPECT_EQ(inst.cost(0, 1), 5.0);  // exact stays
  EXPECT_EQ(inst.cost(0, 2), 2.0);  // 1.414 -> 2
  EXPECT_EQ(inst.cost(0, 3), 1.0);  // 0.1 -> 1
  EXPECT_EQ(inst.cost(3, 3), 0.0);
}

TEST(TsplibRead, AttPseudoEuclidean) {
  TempDir dir;
  const TsplibInstance inst = read_tsplib(
      dir.write("att.tsp", instance_text("ATT", {"1 0 0", "2 10 0", "3 3 4", "4 10 30"})));
  EXPECT_EQ(inst.edge_weight_type, "ATT");
  // sqrt(100/10) = 3.162: nint 3 < 3.162, so 4.
  EXPECT_EQ(inst.cost(0, 1), 4.0);
  // sqrt(25/10) = 1.581: nint 2 >= 1.581, so 2.
  EXPECT_EQ(inst.cost(0, 2), 2.0);
  // sqrt(1000/10) = 10 exactly: stays 10.
  EXPECT_EQ(inst.cost(0, 3), 10.0);
  EXPECT_EQ(inst.cost.points()[3], Eigen::Vector3d(10.0, 30.0, 0.0));
}

TEST(TsplibRead, AttMatchesTheFormulaOnRandomPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 10000.0);
  std::vector<std::string> lines;
  std::vector<Eigen::Vector2d> xy;
  for (int i = 0; i < 60; ++i) {
    xy.emplace_back(std::round(u(rng)), std::round(u(rng)));
    lines.push_back(std::to_string(i + 1) + " " + std::to_string(static_cast<int>(xy[i].x())) +
                    " " + std::to_string(static_cast<int>(xy[i].y())));
  }
  TempDir dir;
  const TsplibInstance inst = read_tsplib(dir.write("att60.tsp", instance_text("ATT", lines)));
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      ASSERT_EQ(inst.cost(i, j),
                i == j ? 0.0 : att_reference(xy[i].x(), xy[i].y(), xy[j].x(), xy[j].y()))
          << i << " " << j;
}

TEST(TsplibRead, GeoGreatCircleKilometres) {
  TempDir dir;
  const TsplibInstance inst = read_tsplib(dir.write(
      "geo.tsp",
      instance_text("GEO", {"1 0.00 0.00", "2 0.00 1.00", "3 0.00 0.30", "4 -33.52 151.13"})));
  EXPECT_EQ(inst.edge_weight_type, "GEO");
  // On the equator one degree of longitude: 6378.388 * 3.141592 / 180 = 111.32, + 1 -> 112.
  EXPECT_EQ(inst.cost(0, 1), 112.0);
  // 0.30 is 0 degrees 30 minutes = half a degree: 55.66 + 1 -> 56.
  EXPECT_EQ(inst.cost(0, 2), 56.0);
  EXPECT_EQ(inst.cost(0, 0), 0.0);
  EXPECT_EQ(inst.cost(0, 3), geo_reference(0, 0, -33.52, 151.13));
  EXPECT_EQ(inst.cost(3, 1), geo_reference(-33.52, 151.13, 0, 1.0));
  // Neighbour-search positions lie on the unit sphere.
  for (const Eigen::Vector3d& p : inst.cost.points()) EXPECT_NEAR(p.norm(), 1.0, 1e-12);
  // The file's coordinates are kept as written.
  EXPECT_EQ(inst.coordinates[3], Eigen::Vector3d(-33.52, 151.13, 0.0));
}

// burma14 (TSPLIB 95, GEO): its published optimum is 3323, reached by the
// tour below.
TEST(TsplibRead, GeoBurma14OptimalTourHasPublishedLength) {
  const std::vector<std::string> nodes = {
      "1 16.47 96.10",  "2 16.47 94.44",  "3 20.09 92.54",  "4 22.39 93.37", "5 25.23 97.24",
      "6 22.00 96.05",  "7 20.47 97.02",  "8 17.20 96.29",  "9 16.30 97.38", "10 14.05 98.12",
      "11 16.53 97.38", "12 21.52 95.59", "13 19.41 97.13", "14 20.09 94.55"};
  TempDir dir;
  const TsplibInstance inst = read_tsplib(dir.write("burma14.tsp", instance_text("GEO", nodes)));
  const std::vector<int> one_based = {1, 2, 14, 3, 4, 5, 6, 12, 7, 13, 8, 11, 9, 10};
  std::vector<int> tour;
  tour.reserve(one_based.size());
  for (int id : one_based) tour.push_back(id - 1);
  EXPECT_EQ(tour_length(inst.cost, tour), 3323.0);
  EXPECT_EQ(inst.cost(0, 1), 153.0);
}

TEST(TsplibRead, GeoMatchesTheFormulaOnRandomPoints) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> lat(-89.0, 89.0), lon(-179.0, 179.0);
  std::vector<std::string> lines;
  std::vector<Eigen::Vector2d> xy;
  for (int i = 0; i < 50; ++i) {
    // DDD.MM with minutes below 60, as TSPLIB writes them.
    auto ddmm = [&](double v) {
      const double deg = std::trunc(v);
      const double minutes = std::floor(std::abs(v - deg) * 60.0);
      return deg + std::copysign(minutes / 100.0, v);
    };
    xy.emplace_back(ddmm(lat(rng)), ddmm(lon(rng)));
    std::ostringstream line;
    line.precision(17);
    line << i + 1 << " " << xy[i].x() << " " << xy[i].y();
    lines.push_back(line.str());
  }
  TempDir dir;
  const TsplibInstance inst = read_tsplib(dir.write("geo50.tsp", instance_text("GEO", lines)));
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j)
      if (i != j) {
        ASSERT_EQ(inst.cost(i, j), geo_reference(xy[i].x(), xy[i].y(), xy[j].x(), xy[j].y()))
            << i << " " << j;
      }
}

TEST(TsplibRead, HeaderSpellingsOrderAndLineEndings) {
  TempDir dir;
  // KEY: VALUE, KEY:VALUE, KEY : VALUE; CRLF; nodes out of order; a COMMENT
  // holding a colon; blank lines; no EOF line and no NAME.
  const std::string text =
      "COMMENT: a comment: with a colon\r\n"
      "TYPE:TSP\r\n"
      "DIMENSION :3\r\n"
      "\r\n"
      "EDGE_WEIGHT_TYPE:   EUC_2D   \r\n"
      "NODE_COORD_SECTION :\r\n"
      "  3   6   8\r\n"
      "\t1\t0\t0\r\n"
      "2 3 4\r\n";
  const TsplibInstance inst = read_tsplib(dir.write("spellings.tsp", text));
  EXPECT_EQ(inst.name, "spellings");  // no NAME: the file's stem
  ASSERT_EQ(inst.cost.size(), 3);
  EXPECT_EQ(inst.coordinates[0], Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(inst.coordinates[2], Eigen::Vector3d(6, 8, 0));
  EXPECT_EQ(inst.cost(0, 2), 10.0);
  EXPECT_EQ(inst.cost(0, 1), 5.0);
}

TEST(TsplibTour, ReadsOneBasedIdsAsZeroBased) {
  TempDir dir;
  const fs::path p = dir.write("t.opt.tour",
                               "NAME : t.opt.tour\nCOMMENT : Length 10\nTYPE : TOUR\n"
                               "DIMENSION : 5\nTOUR_SECTION\n1\n3 2\n   5    4\n-1\nEOF\n");
  EXPECT_EQ(read_tsplib_tour(p), (std::vector<int>{0, 2, 1, 4, 3}));
}

TEST(TsplibTour, EndsAtEofOrEndOfFileWithoutMinusOne) {
  TempDir dir;
  EXPECT_EQ(read_tsplib_tour(dir.write("a.tour", "TYPE: TOUR\nTOUR_SECTION\n2\n1\n3\nEOF\n")),
            (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(read_tsplib_tour(dir.write("b.tour", "TOUR_SECTION\n2 1 3")),
            (std::vector<int>{1, 0, 2}));
}

// ---------------------------------------------------------------------------
// Bad instances: each one a FileError naming the file and the line.

TEST(TsplibErrors, EmptyFile) {
  TempDir dir;
  expect_instance_error(dir.write("empty.tsp", ""), "line 1", "empty file");
  expect_instance_error(dir.write("blank.tsp", "\n  \n\t\n"), "line 3", "empty file");
  expect_tour_error(dir.write("empty.tour", ""), "line 1", "empty file");
}

TEST(TsplibErrors, MissingFile) {
  TempDir dir;
  expect_instance_error(dir.path() / "absent.tsp", "", "cannot open");
  expect_tour_error(dir.path() / "absent.opt.tour", "", "cannot open");
  expect_instance_error(dir.path(), "", "is a directory");
}

TEST(TsplibErrors, MissingDimension) {
  TempDir dir;
  expect_instance_error(dir.write("nodim.tsp",
                                  "NAME : x\nTYPE : TSP\nEDGE_WEIGHT_TYPE : EUC_2D\n"
                                  "NODE_COORD_SECTION\n1 0 0\nEOF\n"),
                        "line 4", "missing DIMENSION");
}

TEST(TsplibErrors, BadDimensionValue) {
  TempDir dir;
  for (const std::string v : {"abc", "0", "-3", "2.5", "99999999999"})
    expect_instance_error(
        dir.write("dim.tsp", "NAME : x\nDIMENSION : " + v + "\nEDGE_WEIGHT_TYPE : EUC_2D\n"),
        "line 2", "DIMENSION must be a positive integer");
}

TEST(TsplibErrors, MissingEdgeWeightType) {
  TempDir dir;
  expect_instance_error(
      dir.write("noewt.tsp", "NAME : x\nDIMENSION : 1\nNODE_COORD_SECTION\n1 0 0\nEOF\n"), "line 3",
      "missing EDGE_WEIGHT_TYPE");
}

TEST(TsplibErrors, MissingNodeCoordSection) {
  TempDir dir;
  expect_instance_error(
      dir.write("nosec.tsp", "NAME : x\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\n"),
      "line 4", "no NODE_COORD_SECTION");
  expect_instance_error(
      dir.write("nosec2.tsp", "NAME : x\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EUC_2D\nEOF\n\n"),
      "line 4", "no NODE_COORD_SECTION");
}

TEST(TsplibErrors, UnsupportedType) {
  TempDir dir;
  for (const std::string type : {"ATSP", "HCP", "SOP", "CVRP", "TOUR"})
    expect_instance_error(dir.write("type.tsp", "NAME : x\nTYPE : " + type + "\nDIMENSION : 2\n"),
                          "line 2", "TYPE " + type + " is not supported");
}

TEST(TsplibErrors, UnsupportedEdgeWeightType) {
  TempDir dir;
  for (const std::string type : {"EXPLICIT", "EUC_3D", "MAN_2D", "MAX_2D", "GEOM", "XRAY1"})
    expect_instance_error(
        dir.write("ewt.tsp", "NAME : x\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : " + type +
                                 "\nNODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n"),
        "line 4", "EDGE_WEIGHT_TYPE " + type + " is not supported");
}

TEST(TsplibErrors, UnknownKeywordAndOtherSections) {
  TempDir dir;
  expect_instance_error(dir.write("kw.tsp", "NAME : x\nFOO : 3\n"), "line 2",
                        "unknown keyword 'FOO");
  expect_instance_error(dir.write("ew.tsp", "NAME : x\nDIMENSION : 2\nEDGE_WEIGHT_SECTION\n0 1\n"),
                        "line 3", "EDGE_WEIGHT_SECTION is not supported");
  expect_instance_error(dir.write("rep.tsp", "NAME : x\nDIMENSION : 2\nDIMENSION : 2\n"), "line 3",
                        "repeated DIMENSION");
}

TEST(TsplibErrors, FewerNodesThanDimension) {
  TempDir dir;
  std::string text = instance_text("EUC_2D", {"1 0 0", "2 1 1", "3 2 2"});
  text.replace(text.find("DIMENSION : 3"), 13, "DIMENSION : 4");
  // Lines: NAME, TYPE, DIMENSION, EWT, SECTION, 3 nodes, EOF at line 9.
  expect_instance_error(dir.write("short.tsp", text), "line 9",
                        "NODE_COORD_SECTION has 3 nodes, DIMENSION is 4");
  // Without EOF: the last line.
  text.erase(text.find("EOF"));
  expect_instance_error(dir.write("short2.tsp", text), "line 8",
                        "NODE_COORD_SECTION has 3 nodes, DIMENSION is 4");
}

TEST(TsplibErrors, MoreNodesThanDimension) {
  TempDir dir;
  std::string text = instance_text("EUC_2D", {"1 0 0", "2 1 1", "3 2 2"});
  text.replace(text.find("DIMENSION : 3"), 13, "DIMENSION : 2");
  expect_instance_error(dir.write("long.tsp", text), "line 8", "more nodes than DIMENSION (2)");
}

TEST(TsplibErrors, MalformedCoordinateLine) {
  TempDir dir;
  struct Case {
    const char* line;
    const char* needle;
  };
  for (const Case c :
       {Case{"2 1.0", "3 fields"}, Case{"2 1 2 3", "3 fields"},
        Case{"2 abc 3", "malformed coordinate 'abc'"}, Case{"2 1 3x", "malformed coordinate '3x'"},
        Case{"2 1,5 3", "malformed coordinate '1,5'"}, Case{"two 1 3", "expected 'id x y' or EOF"},
        Case{"2.0 1 3", "expected 'id x y' or EOF"}}) {
    const fs::path p = dir.write("bad.tsp", instance_text("EUC_2D", {"1 0 0", c.line, "3 2 2"}));
    expect_instance_error(p, "line 7", c.needle);
  }
}

TEST(TsplibErrors, NonFiniteCoordinate) {
  TempDir dir;
  for (const std::string v : {"nan", "inf", "-inf", "1e999", "NaN"})
    expect_instance_error(
        dir.write("nf.tsp", instance_text("EUC_2D", {"1 0 0", "2 1 1", "3 2 " + v})), "line 8",
        "non-finite coordinate '" + v + "'");
}

TEST(TsplibErrors, RepeatedNodeId) {
  TempDir dir;
  expect_instance_error(dir.write("rep.tsp", instance_text("EUC_2D", {"1 0 0", "2 1 1", "2 2 2"})),
                        "line 8", "repeated node id 2 (first on line 7)");
}

TEST(TsplibErrors, NodeIdOutOfRange) {
  TempDir dir;
  expect_instance_error(dir.write("r0.tsp", instance_text("EUC_2D", {"1 0 0", "0 1 1", "3 2 2"})),
                        "line 7", "node id 0 is outside 1..3");
  expect_instance_error(dir.write("r4.tsp", instance_text("EUC_2D", {"1 0 0", "4 1 1", "3 2 2"})),
                        "line 7", "node id 4 is outside 1..3");
}

// ---------------------------------------------------------------------------
// Bad tours.

TEST(TsplibErrors, TourRepeatedId) {
  TempDir dir;
  expect_tour_error(dir.write("rep.tour", "TYPE : TOUR\nTOUR_SECTION\n1\n2\n3 2\n-1\nEOF\n"),
                    "line 5", "repeated node id 2 (first on line 4)");
}

TEST(TsplibErrors, TourMalformed) {
  TempDir dir;
  expect_tour_error(dir.write("m.tour", "TOUR_SECTION\n1\n2x\n-1\n"), "line 3",
                    "malformed node id '2x'");
  expect_tour_error(dir.write("z.tour", "TOUR_SECTION\n1\n0\n-1\n"), "line 3", "node id 0");
  expect_tour_error(dir.write("big.tour", "DIMENSION : 2\nTOUR_SECTION\n1\n3\n-1\n"), "line 4",
                    "node id 3 is outside 1..2");
  expect_tour_error(dir.write("nosec.tour", "NAME : x\nTYPE : TOUR\n1\n2\n"), "line 3",
                    "unknown keyword '1'");
  expect_tour_error(dir.write("nosec2.tour", "NAME : x\nTYPE : TOUR\nEOF\n"), "line 3",
                    "no TOUR_SECTION");
  expect_tour_error(dir.write("type.tour", "TYPE : TSP\nTOUR_SECTION\n1\n-1\n"), "line 1",
                    "TYPE TSP is not a tour");
  expect_tour_error(dir.write("none.tour", "TOUR_SECTION\n-1\nEOF\n"), "line 3",
                    "TOUR_SECTION holds no node");
  expect_tour_error(dir.write("two.tour", "TOUR_SECTION\n1 2 -1\n2 1 -1\n"), "line 3",
                    "after the tour's -1");
}

TEST(TsplibErrors, TourNotAPermutation) {
  TempDir dir;
  expect_tour_error(dir.write("short.tour", "DIMENSION : 3\nTOUR_SECTION\n1\n2\n-1\nEOF\n"),
                    "line 6", "the tour visits 2 nodes, ids up to 2, DIMENSION is 3");
  expect_tour_error(dir.write("gap.tour", "TOUR_SECTION\n1\n3\n-1\n"), "line 4",
                    "not a permutation");
}

// ---------------------------------------------------------------------------
// The shared TSPLIB set: published optima under our Cost.

struct OptimumRow {
  int dimension = 0;
  std::string edge_weight_type;
  double optimal_length = 0.0;
};

std::map<std::string, OptimumRow> read_optimal_tsv(const fs::path& file) {
  std::map<std::string, OptimumRow> rows;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string name;
    OptimumRow row;
    if (fields >> name >> row.dimension >> row.edge_weight_type >> row.optimal_length)
      rows[name] = row;
  }
  return rows;
}

const fs::path kTsplibDir = fs::path(NDE5D_SHARED_DATA_DIR) / "tsplib";

TEST(TsplibData, EveryInstanceMatchesItsTableRow) {
  if (!fs::exists(kTsplibDir / "optimal.tsv")) GTEST_SKIP() << kTsplibDir << " absent";
  const auto rows = read_optimal_tsv(kTsplibDir / "optimal.tsv");
  ASSERT_FALSE(rows.empty());
  int read = 0;
  for (const auto& [name, row] : rows) {
    const fs::path file = kTsplibDir / (name + ".tsp");
    if (!fs::exists(file)) continue;
    const TsplibInstance inst = read_tsplib(file);
    EXPECT_EQ(inst.name, name);
    EXPECT_EQ(inst.cost.size(), row.dimension) << name;
    EXPECT_EQ(inst.edge_weight_type, row.edge_weight_type) << name;
    ++read;
  }
  EXPECT_GT(read, 0);
}

TEST(TsplibData, OptimalToursHaveThePublishedLength) {
  if (!fs::exists(kTsplibDir / "optimal.tsv")) GTEST_SKIP() << kTsplibDir << " absent";
  const auto rows = read_optimal_tsv(kTsplibDir / "optimal.tsv");
  int checked = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(kTsplibDir)) {
    const std::string file = e.path().filename().string();
    const std::string suffix = ".opt.tour";
    if (file.size() <= suffix.size() || !file.ends_with(suffix)) continue;
    const std::string name = file.substr(0, file.size() - suffix.size());
    SCOPED_TRACE(name);
    const auto row = rows.find(name);
    ASSERT_NE(row, rows.end()) << "no optimal.tsv row";
    const TsplibInstance inst = read_tsplib(kTsplibDir / (name + ".tsp"));
    const std::vector<int> tour = read_tsplib_tour(e.path());
    ASSERT_TRUE(is_permutation_of(tour, inst.cost.size()));
    EXPECT_EQ(tour_length(inst.cost, tour), row->second.optimal_length);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// ---------------------------------------------------------------------------
// The solver against published optima.

TEST(TsplibSolve, WithinTargetOfOptimum) {
  if (!fs::exists(kTsplibDir / "optimal.tsv")) GTEST_SKIP() << kTsplibDir << " absent";
  const auto rows = read_optimal_tsv(kTsplibDir / "optimal.tsv");
  int solved = 0;
  // pr439 is the one a greedy start never solved (1.86 % above, any seed).
  for (const std::string name :
       {"berlin52", "kroA100", "eil101", "ch150", "a280", "pr439", "pcb442"}) {
    SCOPED_TRACE(name);
    const fs::path file = kTsplibDir / (name + ".tsp");
    const auto row = rows.find(name);
    if (!fs::exists(file) || row == rows.end()) continue;
    const TsplibInstance inst = read_tsplib(file);
    SolveOptions opts;
    // A kick budget, not a clock: the same tour on every machine, however loaded.
    opts.local_search.time_limit_s = 0;
    opts.local_search.max_kicks = 150000;
    opts.local_search.seed = 12345;
    const TourResult result = solve_tour(inst.cost, Method::automatic, opts);
    ASSERT_TRUE(is_permutation_of(result.tour, inst.cost.size()));
    EXPECT_EQ(result.length, tour_length(inst.cost, result.tour));
    const double optimum = row->second.optimal_length;
    EXPECT_GE(result.length, optimum);  // nothing beats the optimum
    const double gap = (result.length - optimum) / optimum;
    EXPECT_LE(gap, 0.01) << "length " << result.length << " optimum " << optimum;
    ++solved;
  }
  if (solved == 0) GTEST_SKIP() << "none of the instances present";
}

}  // namespace
}  // namespace nde5d::order
