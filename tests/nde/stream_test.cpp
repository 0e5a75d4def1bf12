// Logs read a block at a time and fused a chunk at a time give exactly what
// reading them whole gives: the same rows, the same refusals on the same
// lines, and the same image, however small the blocks and the pose window.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "nde5d/core/error.hpp"
#include "nde5d/nde/fuse.hpp"
#include "nde5d/nde/simulate.hpp"
#include "scan_case.hpp"

namespace {

using namespace nde5d;
using nde5d::testing::make_scan_case;
using nde5d::testing::ScanCase;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

nde::PoseLog read_in_blocks(nde::PoseLogReader& reader) {
  nde::PoseLog all, chunk;
  while (reader.next(chunk)) {
    all.t_s.insert(all.t_s.end(), chunk.t_s.begin(), chunk.t_s.end());
    all.T_world_tool.insert(all.T_world_tool.end(), chunk.T_world_tool.begin(),
                            chunk.T_world_tool.end());
    all.repeated_rows += chunk.repeated_rows;
  }
  return all;
}

TEST(NdeStream, LogsReadInBlocksAreTheWholeLogs) {
  for (unsigned seed : {1u, 3u}) {
    const ScanCase c = make_scan_case(seed);
    const nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, c.sim);
    std::string poses = nde::pose_log_csv(scan.poses);
    // A repeated row and a comment in the middle, across any block.
    const size_t mid = poses.find('\n', poses.size() / 2) + 1;
    const size_t next = poses.find('\n', mid) + 1;
    poses.insert(next, poses.substr(mid, next - mid) + "# operator paused\n");
    const std::string readings = nde::readings_csv(scan.readings);
    const nde::PoseLog whole = nde::parse_pose_log(poses, "poses.csv");
    const nde::Readings whole_r = nde::parse_readings(readings, "readings.csv");
    EXPECT_EQ(whole.repeated_rows, 1u);
    const std::filesystem::path file = std::filesystem::temp_directory_path() / "nde5d_poses.csv";
    std::ofstream(file, std::ios::binary) << poses;
    for (size_t block : {size_t{61}, size_t{4096}, size_t{1} << 20}) {
      nde::PoseLogReader text_reader(poses, "poses.csv", block);
      nde::PoseLogReader file_reader(file, block);
      for (nde::PoseLogReader* reader : {&text_reader, &file_reader}) {
        const nde::PoseLog got = read_in_blocks(*reader);
        ASSERT_EQ(got.t_s, whole.t_s) << block;
        EXPECT_EQ(got.repeated_rows, 1u);
        for (size_t k = 0; k < got.t_s.size(); k += 97)
          EXPECT_TRUE(got.T_world_tool[k].isApprox(whole.T_world_tool[k], 0.0));
      }
      nde::ReadingsReader rr(readings, "readings.csv", block);
      nde::Readings chunk;
      std::vector<double> t, values;
      std::vector<size_t> lines;
      while (rr.next(chunk)) {
        t.insert(t.end(), chunk.t_s.begin(), chunk.t_s.end());
        values.insert(values.end(), chunk.values.begin(), chunk.values.end());
        lines.insert(lines.end(), chunk.line.begin(), chunk.line.end());
      }
      EXPECT_EQ(t, whole_r.t_s);
      EXPECT_EQ(lines, whole_r.line);
      ASSERT_EQ(values.size(), whole_r.values.size());
      for (size_t k = 0; k < values.size(); ++k)
        EXPECT_TRUE(values[k] == whole_r.values[k] ||
                    (std::isnan(values[k]) && std::isnan(whole_r.values[k])));
    }
    std::filesystem::remove(file);
    // A row out of order deep in the file, and a bad number after it: the
    // first in the file is named, at its line, whatever the blocks.
    std::string bad = poses;
    size_t at = 0;
    for (int k = 0; k < 3000; ++k) at = bad.find('\n', at) + 1;
    bad.insert(at, "0.0001,0,0,0,1,0,0,0\n");  // line 3001
    bad.insert(bad.find('\n', bad.size() - 200) + 1, "1e9,zero,0,0,1,0,0,0\n");
    const std::string expected = refusal([&] { (void)nde::parse_pose_log(bad, "poses.csv"); });
    EXPECT_NE(expected.find("line 3001"), std::string::npos) << expected;
    for (size_t block : {size_t{61}, size_t{5000}}) {
      nde::PoseLogReader reader(bad, "poses.csv", block);
      EXPECT_EQ(refusal([&] { (void)read_in_blocks(reader); }), expected) << block;
    }
  }
}

// fuse() and fuse_stream over readers of small blocks with a small pose
// window: the same points, in the same order, and the same counts.
void expect_streams_as_whole(const ScanCase& c, const nde::PoseLog& poses,
                             const nde::Readings& readings, size_t block, size_t window) {
  nde::FuseOptions o;
  o.clock_offset_s = c.sim.clock_offset_s;
  const nde::NdeImage whole = nde::fuse(c.mesh, *c.scene, poses, readings, &c.path, o);
  const std::string pose_text = nde::pose_log_csv(poses);
  const std::string reading_text = nde::readings_csv(readings);
  nde::PoseLogReader pr(pose_text, "poses.csv", block);
  nde::ReadingsReader rr(reading_text, "readings.csv", block);
  nde::PoseLog pc;
  nde::Readings rc[2];  // fusion reads the next chunk while it places one
  size_t which = 0;
  std::vector<nde::NdePoint> points;
  size_t chunks = 0;
  const nde::NdeImage counts = nde::fuse_stream(
      c.mesh, *c.scene, [&]() { return pr.next(pc) ? &pc : nullptr; },
      [&]() { return rr.next(rc[which ^= 1]) ? &rc[which] : nullptr; }, &c.path, o,
      nde::clock_offset(poses, readings, &c.path, o),
      [&](nde::NdeImage&& chunk) {
        ++chunks;
        points.insert(points.end(), chunk.points.begin(), chunk.points.end());
      },
      window);
  EXPECT_GT(chunks, 3u);
  EXPECT_EQ(counts.readings_in, whole.readings_in);
  EXPECT_EQ(counts.set_aside, whole.set_aside);
  EXPECT_EQ(counts.pose_rows, whole.pose_rows);
  ASSERT_EQ(points.size(), whole.points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    ASSERT_EQ(points[k].reading, whole.points[k].reading);
    // The CSV round trip keeps 17 digits: the same poses, the same hits.
    EXPECT_NEAR((points[k].position - whole.points[k].position).norm(), 0.0, 1e-12);
    EXPECT_EQ(points[k].row, whole.points[k].row);
  }
}

TEST(NdeStream, FusedInChunksIsFusedWhole) {
  const ScanCase c = make_scan_case(2);
  nde::SimulateOptions sim = c.sim;
  sim.dropout = 0.01;
  nde::SimulatedScan scan = nde::simulate(c.mesh, *c.scene, c.path, sim);
  // A hole in the pose log, NaNs, repeated stamps, readings before the log.
  nde::PoseLog poses;
  const double t_gap = 0.5 * scan.poses.t_s.back();
  for (size_t k = 0; k < scan.poses.t_s.size(); ++k)
    if (scan.poses.t_s[k] < t_gap || scan.poses.t_s[k] > t_gap + 0.5) {
      poses.t_s.push_back(scan.poses.t_s[k]);
      poses.T_world_tool.push_back(scan.poses.T_world_tool[k]);
    }
  nde::Readings& r = scan.readings;
  for (size_t k = 100; k < r.size(); k += 997) r.values[k * r.channels.size()] = NAN;
  for (size_t k = 501; k + 1 < r.size(); k += 1999) r.t_s[k + 1] = r.t_s[k];
  r.t_s[0] = -5.0;
  expect_streams_as_whole(c, poses, r, 4096, 50);
  expect_streams_as_whole(c, poses, r, 1 << 16, 1 << 20);

  // Sparse readings against a dense pose log: the window fills before the
  // next reading and is moved on.
  nde::SimulateOptions sparse = c.sim;
  sparse.pose_rate_hz = 1000;
  sparse.reading_rate_hz = 20;
  const nde::SimulatedScan s2 = nde::simulate(c.mesh, *c.scene, c.path, sparse);
  expect_streams_as_whole(c, s2.poses, s2.readings, 2048, 8);
}

}  // namespace
