#pragma once
// The job file's `robot:` section, decoded: shared by nde5d run, solve,
// post, simulate and fuse.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nde5d/kin/frames.hpp"
#include "nde5d/kin/path_solve.hpp"
#include "nde5d/kin/robot.hpp"
#include "nde5d/kin/timing.hpp"

namespace nde5d::pipeline {

/// The `robot:` section: the arm, where it stands, what it holds.
struct RobotJob {
  std::string model;  ///< as written: a preset name or a robot YAML file
  kin::RobotModel robot;
  kin::CellFrames cell;  ///< base in the part's frame, probe TCP on the flange
  kin::PathSolveOptions solve;
  kin::TimingOptions timing;
  /// robot.allowed_collisions: link pairs never checked against each other.
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  /// robot.arm_sample_spacing: no point of a link moves more than this
  /// between two checked samples of a move (m, > 0).
  double arm_sample_spacing_m = 0.005;
  /// robot.collision_urdf: a URDF whose links' collision meshes the
  /// certificate checks (its chain must be the model's); unset: capsules
  /// from the kinematics.
  std::optional<std::filesystem::path> collision_urdf;
};

}  // namespace nde5d::pipeline
