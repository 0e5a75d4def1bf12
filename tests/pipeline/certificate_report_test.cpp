// certificate.json says what the certificate value says, in its documented
// key order, with +inf lengths as null.

#include "nde5d/pipeline/certificate_report.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace nde5d::pipeline {
namespace {

motion::Certificate certificate() {
  motion::Certificate c;
  c.waypoints_checked = 12;
  c.segments_checked = 11;
  c.poses_sampled = 40;
  c.distance_queries = 80;
  c.on_surface = 9;
  c.in_air = 3;
  c.sampling_bound_m = 0.0025;
  c.min_clearance = {0.004, 7, true, {0.1, 0.2, 0.3}, "vice"};
  motion::Violation off;
  off.waypoint = 4;
  off.segment = 1;
  off.row = 2;
  off.kind = motion::ViolationKind::off_surface;
  off.distance_m = raycast::kInfinity;  // no part on the axis
  off.where = {0.5, 0.0, 0.1};
  off.against = "part";
  c.violations = {off};
  return c;
}

TEST(CertificateReport, SaysWhatTheValueSays) {
  motion::SafetyOptions o;
  o.probe = {0.005, 0.1, 0.0};
  o.workspace.shape = motion::Workspace::Shape::sphere;
  o.workspace.centre_m = {0.0, 0.0, 0.2};
  o.workspace.radius_m = 0.8;
  const std::string text = certificate_report_text(certificate(), o);
  ASSERT_EQ(text.back(), '\n');
  // certificate.json keeps its documented order, not the alphabet's.
  EXPECT_EQ(text.rfind("{\n  \"format\": \"nde5d.certificate\",\n  \"version\": 1,", 0), 0u)
      << text;
  EXPECT_LT(text.find("\"min_clearance\""), text.find("\"violations_by_kind\""));

  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["waypoints"], 12);
  EXPECT_EQ(j["segments_checked"], 11);
  EXPECT_EQ(j["poses_sampled"], 40);
  EXPECT_EQ(j["on_surface"], 9);
  EXPECT_EQ(j["in_air"], 3);
  EXPECT_DOUBLE_EQ(j["sampling_bound"].get<double>(), 0.0025);
  EXPECT_DOUBLE_EQ(j["min_clearance"]["distance"].get<double>(), 0.004);
  EXPECT_EQ(j["min_clearance"]["waypoint"], 7);
  EXPECT_EQ(j["min_clearance"]["move"], true);
  EXPECT_EQ(j["min_clearance"]["against"], "vice");
  EXPECT_DOUBLE_EQ(j["min_clearance"]["point"][2].get<double>(), 0.3);
  EXPECT_EQ(j["violations_by_kind"].size(), static_cast<size_t>(motion::kViolationKinds));
  EXPECT_EQ(j["violations_by_kind"]["off_surface"], 1);
  EXPECT_EQ(j["violations_by_kind"]["body_collision"], 0);
  ASSERT_EQ(j["violations"].size(), 1u);
  const auto& v = j["violations"][0];
  EXPECT_EQ(v["waypoint"], 4);
  EXPECT_EQ(v["segment"], 1);
  EXPECT_EQ(v["row"], 2);
  EXPECT_EQ(v["kind"], "off_surface");
  EXPECT_EQ(v["move"], false);
  EXPECT_TRUE(v["distance"].is_null());
  EXPECT_EQ(v["against"], "part");
  EXPECT_DOUBLE_EQ(j["options"]["probe"]["radius"].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(j["options"]["workspace"]["sphere"]["radius"].get<double>(), 0.8);
}

TEST(CertificateReport, CleanPathWithNothingNearIsOkWithNullClearance) {
  motion::SafetyOptions o;
  o.probe = {0.005, 0.1, 0.0};
  const auto j = nlohmann::json::parse(certificate_report_text(motion::Certificate{}, o));
  EXPECT_EQ(j["ok"], true);
  EXPECT_TRUE(j["min_clearance"]["distance"].is_null());
  EXPECT_TRUE(j["violations"].empty());
  EXPECT_TRUE(j["options"]["workspace"].is_null());
}

}  // namespace
}  // namespace nde5d::pipeline
