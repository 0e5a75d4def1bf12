#include "nde5d/io/toolpath_io.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "nde5d/core/error.hpp"

namespace nde5d::io {
namespace {

Toolpath random_path(int n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Toolpath p;
  for (int i = 0; i < n; ++i) {
    Waypoint w;
    w.T_world_tool.linear() =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().matrix();
    w.T_world_tool.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng)) / 3.0;
    w.kind = static_cast<WaypointKind>(i % 5);
    w.segment = i % 3;
    w.row = i / 7;
    w.col = i % 7;
    w.u = u(rng);
    w.v = u(rng);
    w.face = i * 13 - 1;
    w.normal = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    p.waypoints.push_back(w);
  }
  return p;
}

// Every field read back bit for bit; the rotation through its quaternion.
void expect_same_path(const Toolpath& in, const Toolpath& out) {
  ASSERT_EQ(out.waypoints.size(), in.waypoints.size());
  for (size_t i = 0; i < in.waypoints.size(); ++i) {
    const Waypoint& a = in.waypoints[i];
    const Waypoint& b = out.waypoints[i];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(std::tie(a.segment, a.row, a.col, a.face), std::tie(b.segment, b.row, b.col, b.face));
    EXPECT_EQ(a.position(), b.position());
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(std::tie(a.u, a.v), std::tie(b.u, b.v));
    EXPECT_LT((a.T_world_tool.linear() - b.T_world_tool.linear()).norm(), 1e-14);
  }
}

TEST(ToolpathCsv, RoundTripsExactly) {
  const Toolpath in = random_path(50);
  // The shortest text that reads back: bit exact.
  expect_same_path(in, toolpath_from_csv(toolpath_to_csv(in), "mem.csv"));
}

TEST(ToolpathCsv, ErrorsNameTheSourceAndLine) {
  const std::string good = toolpath_to_csv(random_path(3));
  const auto message = [](const std::string& text) -> std::string {
    try {
      toolpath_from_csv(text, "path.csv");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("x,y,z\n").find("path.csv: line 1"), std::string::npos);
  EXPECT_NE(message("").find("path.csv: empty"), std::string::npos);
  std::string bad = good;
  bad.replace(bad.find(",surface,"), 9, ",flying,");
  EXPECT_NE(message(bad).find("path.csv:2"), std::string::npos) << message(bad);
  bad = good;
  bad.insert(bad.find('\n', bad.find('\n') + 1), ",7");
  EXPECT_NE(message(bad).find("path.csv:2: expected 18 fields"), std::string::npos) << message(bad);
  bad = good.substr(0, good.find('\n') + 1) + "0,surface,0,0,0,nan,0,0,1,0,0,0,0,0,1,0,0,3\n";
  EXPECT_NE(message(bad).find("'x' is not finite"), std::string::npos) << message(bad);
  bad = good.substr(0, good.find('\n') + 1) + "0,surface,0,0,0,0,0,0,2,0,0,0,0,0,1,0,0,3\n";
  EXPECT_NE(message(bad).find("quaternion"), std::string::npos) << message(bad);
}

TEST(ToolpathNpy, RoundTripsBitExactly) {
  const Toolpath in = random_path(50);
  const std::string bytes = toolpath_to_npy(in);
  EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
  const Toolpath out = toolpath_from_npy(bytes, "mem.npy");
  expect_same_path(in, out);
  // The same orientation as the CSV's text gives: one quaternion, two spellings.
  const Toolpath csv = toolpath_from_csv(toolpath_to_csv(in), "mem.csv");
  for (size_t i = 0; i < in.waypoints.size(); ++i)
    EXPECT_EQ(csv.waypoints[i].T_world_tool.linear(), out.waypoints[i].T_world_tool.linear());
  EXPECT_TRUE(toolpath_from_npy(toolpath_to_npy({}), "empty.npy").waypoints.empty());
}

TEST(ToolpathNpy, ErrorsNameTheSourceAndWaypoint) {
  const std::string good = toolpath_to_npy(random_path(3));
  const size_t header = good.size() - 3 * 113;
  const auto message = [](const std::string& bytes) -> std::string {
    try {
      toolpath_from_npy(bytes, "path.npy");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("x,y,z\n").find("path.npy: not a .npy"), std::string::npos);
  EXPECT_NE(message(good.substr(0, good.size() - 1)).find("path.npy: the header says 3"),
            std::string::npos)
      << message(good.substr(0, good.size() - 1));
  std::string bad = good;
  bad.replace(bad.find("'face', '<i4'"), 13, "'face', '<i8'");
  EXPECT_NE(message(bad).find("path.npy: is not a toolpath"), std::string::npos) << message(bad);
  const auto with_double = [&](size_t waypoint, size_t field, double v) {
    std::string b = good;
    std::memcpy(b.data() + header + waypoint * 113 + field * 8, &v, 8);
    return b;
  };
  EXPECT_NE(message(with_double(1, 0, std::nan("")))
                .find("path.npy: waypoint 1: field 'x' is not finite"),
            std::string::npos);
  EXPECT_NE(message(with_double(2, 1, 2000.0)).find("waypoint 2: field 'y' is 2000"),
            std::string::npos);
  EXPECT_NE(message(with_double(0, 3, 2.0)).find("waypoint 0: quaternion"), std::string::npos);
  bad = good;
  bad[header + 113 + 96] = 9;  // waypoint 1's kind
  EXPECT_NE(message(bad).find("waypoint 1: kind 9 is not 0 to 4"), std::string::npos)
      << message(bad);
  EXPECT_THROW(read_toolpath("path.txt"), FileError);
}

TEST(ToolpathJson, HoldsEveryWaypointWithUnits) {
  const Toolpath in = random_path(4);
  const auto doc = nlohmann::json::parse(toolpath_to_json(in));
  EXPECT_EQ(doc["format"], "nde5d.toolpath");
  EXPECT_EQ(doc["units"]["length"], "m");
  ASSERT_EQ(doc["waypoints"].size(), 4u);
  EXPECT_EQ(doc["waypoints"][1]["kind"], "approach");
  EXPECT_DOUBLE_EQ(doc["waypoints"][2]["position"][0].get<double>(),
                   in.waypoints[2].position().x());
}

}  // namespace
}  // namespace nde5d::io
