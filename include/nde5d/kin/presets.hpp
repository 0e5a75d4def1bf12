#pragma once
// Compiled-in robot models, so a job can say `robot: arcmate100ib` without a
// file. Sources of every number are noted in src/kin/presets.cpp and
// docs/robots.md.

#include <string>
#include <string_view>
#include <vector>

#include "nde5d/kin/robot.hpp"

namespace nde5d::kin {

/// Names accepted by robot_preset(), aliases included: "arcmate100ib" (alias
/// "m6ib", "fanuc_m6ib"), "irb2400" (alias "abb_irb2400"), "kr6r700sixx" (alias
/// "kuka_kr6r700sixx").
std::vector<std::string> robot_preset_names();

/// The preset of that name (case-sensitive). Throws OptionError("robot", ...)
/// listing the known names when it is unknown.
RobotModel robot_preset(std::string_view name);

/// A preset name, or else a path to a robot YAML file (robot_yaml.hpp).
/// Throws OptionError for a name that is neither a preset nor an existing
/// file, FileError/OptionError for a bad file.
RobotModel load_robot(const std::string& name_or_path);

}  // namespace nde5d::kin
