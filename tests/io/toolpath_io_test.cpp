#include "nde5d/io/toolpath_io.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

TEST(ToolpathCsv, RoundTripsExactly) {
  const Toolpath in = random_path(50);
  const Toolpath out = toolpath_from_csv(toolpath_to_csv(in), "mem.csv");
  ASSERT_EQ(out.waypoints.size(), in.waypoints.size());
  for (size_t i = 0; i < in.waypoints.size(); ++i) {
    const Waypoint& a = in.waypoints[i];
    const Waypoint& b = out.waypoints[i];
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(std::tie(a.segment, a.row, a.col, a.face), std::tie(b.segment, b.row, b.col, b.face));
    EXPECT_EQ(a.position(), b.position());  // shortest round-trip text: bit exact
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(a.u, b.u);
    EXPECT_LT((a.T_world_tool.linear() - b.T_world_tool.linear()).norm(), 1e-14);
  }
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
