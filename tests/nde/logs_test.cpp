// The scan logs' readers: what they accept, and a message naming the file
// and line for everything they refuse.

#include <gtest/gtest.h>

#include <cmath>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/ascan.hpp"
#include "nde5d/nde/logs.hpp"
#include "nde5d/nde/simulate.hpp"

namespace {

using namespace nde5d;

// The message of the FileError `f` throws, or "" if it throws none.
template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(NdeLogs, PoseLogReadsColumnsInAnyOrderAndDropsExactRepeats) {
  const std::string text =
      "# robot stream\n"
      "qw,qx,qy,qz,t,x,y,z,extra\n"
      "1,0,0,0,0.0,0.1,0.2,0.3,9\n"
      "1,0,0,0,0.0,0.1,0.2,0.3,9\n"  // streamed twice
      "0.7071067811865476,0,0,0.7071067811865476,0.004,0.1,0.2,0.31,9\n";
  const nde::PoseLog log = nde::parse_pose_log(text, "poses.csv");
  ASSERT_EQ(log.t_s.size(), 2u);
  EXPECT_EQ(log.repeated_rows, 1u);
  EXPECT_NEAR(log.T_world_tool[1].translation().z(), 0.31, 1e-15);
  EXPECT_NEAR(Eigen::AngleAxisd(log.T_world_tool[1].linear()).angle(), M_PI / 2, 1e-12);
  EXPECT_EQ(nde::pose_log_kind(text, "poses.csv"), nde::PoseLogKind::poses);
}

TEST(NdeLogs, PoseLogRefusalsNameTheFileAndLine) {
  const std::string head = "t,x,y,z,qw,qx,qy,qz\n";
  auto parse = [](const std::string& text) {
    return refusal([&] { (void)nde::parse_pose_log(text, "poses.csv"); });
  };
  std::string m = parse("t,x,y,z,qw,qx,qy\n0,0,0,0,1,0,0\n");
  EXPECT_TRUE(has(m, "poses.csv: line 1") && has(m, "'qz'")) << m;
  m = parse(head + "0,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n0.5,0,0,0,1,0,0,0\n");
  EXPECT_TRUE(has(m, "line 4") && has(m, "line 3") && has(m, "not sorted")) << m;
  m = parse(head + "0,0,0,0,1,0,0,0\n0,0,0,0.1,1,0,0,0\n");
  EXPECT_TRUE(has(m, "line 3") && has(m, "repeated time")) << m;
  m = parse(head + "0,0,0,0,1,0,0\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "7 fields")) << m;
  m = parse(head + "0,0,0,zero,1,0,0,0\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "'zero'") && has(m, "'z'")) << m;
  m = parse(head + "0,0,0,0,2,0,0,0\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "norm")) << m;
  m = parse(head + "0,nan,0,0,1,0,0,0\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "'x' is not finite")) << m;
  m = parse(head);
  EXPECT_TRUE(has(m, "no rows")) << m;
  m = parse("");
  EXPECT_TRUE(has(m, "no header")) << m;
  m = refusal([] { (void)nde::pose_log_kind("t,a,b\n", "poses.csv"); });
  EXPECT_TRUE(has(m, "t,x,y,z,qw,qx,qy,qz or t,j1")) << m;
}

TEST(NdeLogs, JointLogIsDegrees) {
  const nde::JointLog log = nde::parse_joint_log(
      "t,j1,j2,j3,j4,j5,j6\n0,90,0,0,0,-45,0\n0.008,90,1,0,0,-45,0\n", "j.csv");
  ASSERT_EQ(log.t_s.size(), 2u);
  EXPECT_NEAR(log.joints_rad[0][0], M_PI / 2, 1e-15);
  EXPECT_NEAR(log.joints_rad[0][4], -M_PI / 4, 1e-15);
  const std::string m =
      refusal([] { (void)nde::parse_joint_log("t,j1,j2,j3,j4,j5\n0,1,2,3,4,5\n", "j.csv"); });
  EXPECT_TRUE(has(m, "j.csv: line 1") && has(m, "'j6'")) << m;
}

TEST(NdeLogs, ReadingsKeepNanAndUnsortedTimesForFusionToSetAside) {
  const nde::Readings r = nde::parse_readings(
      "t,ec_amp,ec_phase,trigger\n0.001,0.5,10,1\n0.000,nan,11,1\n0.002,0.7,12,0\n", "r.csv");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r.channels, (std::vector<std::string>{"ec_amp", "ec_phase"}));
  EXPECT_TRUE(std::isnan(r.value(1, 0)));
  EXPECT_EQ(r.trigger, (std::vector<signed char>{1, 1, 0}));
  EXPECT_EQ(r.line, (std::vector<size_t>{2, 3, 4}));
  const nde::Readings w = nde::parse_readings("waypoint,amp\n0,1\n5,2\n", "w.csv");
  EXPECT_TRUE(w.is_by_waypoint);
  EXPECT_EQ(w.waypoint, (std::vector<long long>{0, 5}));
}

TEST(NdeLogs, ReadingsRefusalsNameTheFileAndLine) {
  auto parse = [](const std::string& text) {
    return refusal([&] { (void)nde::parse_readings(text, "r.csv"); });
  };
  std::string m = parse("time,amp\n0,1\n");
  EXPECT_TRUE(has(m, "r.csv: line 1") && has(m, "'t' column")) << m;
  m = parse("t,waypoint,amp\n0,0,1\n");
  EXPECT_TRUE(has(m, "not both")) << m;
  m = parse("t,trigger\n0,1\n");
  EXPECT_TRUE(has(m, "no channel")) << m;
  m = parse("t,amp,amp\n0,1,1\n");
  EXPECT_TRUE(has(m, "appears twice")) << m;
  m = parse("t,amp\n0,1\n0.1\n");
  EXPECT_TRUE(has(m, "line 3") && has(m, "1 fields")) << m;
  m = parse("t,amp,trigger\n0,1,2\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "trigger")) << m;
  m = parse("waypoint,amp\n1.5,1\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "toolpath index")) << m;
  m = parse("t,amp\ninf,1\n");
  EXPECT_TRUE(has(m, "line 2") && has(m, "not finite")) << m;
  m = parse("t,amp\n");
  EXPECT_TRUE(has(m, "no rows")) << m;
}

TEST(NdeLogs, TheSimulatorsFilesReadBackExactly) {
  nde::PoseLog log;
  for (int k = 0; k < 5; ++k) {
    log.t_s.push_back(0.004 * k + 1e-7);
    Pose T = Pose::Identity();
    T.linear() =
        Eigen::AngleAxisd(0.3 * k + 0.1, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.1 * k, -0.123456789, 1.0 / 3);
    log.T_world_tool.push_back(T);
  }
  const nde::PoseLog back = nde::parse_pose_log(nde::pose_log_csv(log), "p.csv");
  ASSERT_EQ(back.t_s, log.t_s);
  for (size_t k = 0; k < log.t_s.size(); ++k)
    EXPECT_TRUE(back.T_world_tool[k].isApprox(log.T_world_tool[k], 1e-15));
  nde::Readings r;
  r.channels = {"a", "b"};
  r.t_s = {0.1, 0.2};
  r.values = {1.0 / 3, -2, std::nan(""), 4e-300};
  r.trigger = {0, 1};
  r.line = {2, 3};
  const nde::Readings rb = nde::parse_readings(nde::readings_csv(r), "r.csv");
  EXPECT_EQ(rb.t_s, r.t_s);
  EXPECT_EQ(rb.value(0, 0), r.value(0, 0));
  EXPECT_TRUE(std::isnan(rb.value(1, 0)));
  EXPECT_EQ(rb.value(1, 1), 4e-300);
  EXPECT_EQ(rb.trigger, r.trigger);
}

}  // namespace

namespace {

TEST(NdeAScans, NpyReadsBackAndRefusesWhatItCannotRead) {
  const std::vector<float> v = {1, -2, 3, 32767, -32768, 0};
  const std::string npy = nde::npy_bytes(v, 2, 3, true);
  const nde::AScans a = nde::parse_npy(npy, "a.npy");
  EXPECT_EQ(a.count, 2u);
  EXPECT_EQ(a.samples, 3u);
  EXPECT_EQ(a.data, v);
  EXPECT_EQ(a.full_scale, 32767);
  const std::string f = nde::npy_bytes(v, 3, 2);
  EXPECT_EQ(nde::parse_npy(f, "f.npy").full_scale, 1.0);
  // A size that does not match its header names both.
  std::string m = refusal([&] { (void)nde::parse_npy(npy.substr(0, npy.size() - 2), "a.npy"); });
  EXPECT_TRUE(has(m, "a.npy") && has(m, "bytes")) << m;
  m = refusal([&] { (void)nde::parse_npy(npy + "xx", "a.npy"); });
  EXPECT_TRUE(has(m, "bytes")) << m;
  m = refusal([] { (void)nde::parse_npy("not a numpy file", "a.npy"); });
  EXPECT_TRUE(has(m, "magic")) << m;
  std::string f8 = npy;
  f8.replace(f8.find("<i2"), 3, "<f8");
  m = refusal([&] { (void)nde::parse_npy(f8, "a.npy"); });
  EXPECT_TRUE(has(m, "float32")) << m;
  std::string fortran = npy;
  fortran.replace(fortran.find("False"), 5, "True ");
  m = refusal([&] { (void)nde::parse_npy(fortran, "a.npy"); });
  EXPECT_TRUE(has(m, "Fortran")) << m;
  EXPECT_EQ(nde::parse_ascan_times("t,other\n0.5,1\n0.75,2\n", "t.csv"),
            (std::vector<double>{0.5, 0.75}));
}

TEST(NdeAScans, GatesMeasureAmplitudeTimeOfFlightAndDepth) {
  // Two echoes as single-sample spikes at 1 us and 1.5 us, 100 MHz from 0.
  nde::AScans a;
  a.count = 1;
  a.samples = 300;
  a.full_scale = 100;
  a.data.assign(300, 0.0f);
  a.data[100] = 80;
  a.data[150] = -40;
  nde::AScanSetup s;
  s.velocity_mps = 3000;
  s.gates = {
      {"front", 0.5e-6, 1e-6, 50, nde::GateMode::absolute, nde::TimeOfFlight::peak, ""},
      {"echo", 0.2e-6, 1e-6, 20, nde::GateMode::negative, nde::TimeOfFlight::crossing, "front"}};
  const nde::Readings r = nde::gate_features(a, {0.0}, s);
  ASSERT_EQ(r.channels, (std::vector<std::string>{"front_amp", "front_db", "front_tof",
                                                  "front_energy", "echo_amp", "echo_db", "echo_tof",
                                                  "echo_energy", "echo_depth"}));
  EXPECT_DOUBLE_EQ(r.value(0, 0), 80);
  EXPECT_NEAR(r.value(0, 1), 0.0, 1e-12);  // 80 % is the 0 dB reference
  EXPECT_NEAR(r.value(0, 2), 1e-6, 1e-15);
  EXPECT_DOUBLE_EQ(r.value(0, 4), 40);
  // The crossing of 20 % between samples 149 (0) and 150 (40): halfway.
  EXPECT_NEAR(r.value(0, 6), 1.495e-6, 1e-15);
  EXPECT_NEAR(r.value(0, 8), 3000 * 0.495e-6 / 2, 1e-12);
  // A positive-mode gate does not see the negative echo: no time of flight.
  s.gates[1].mode = nde::GateMode::positive;
  EXPECT_TRUE(std::isnan(nde::gate_features(a, {0.0}, s).value(0, 6)));
  s.gates[1].follow = "later";
  EXPECT_THROW((void)nde::gate_features(a, {0.0}, s), OptionError);
}

}  // namespace
