#pragma once
// The `post:` options as a schema (nde5d/core/schema.hpp).

#include "nde5d/core/schema.hpp"
#include "nde5d/post/program.hpp"

namespace nde5d::post {

/// PostOptions as the job file writes them (the user and tool frame poses
/// come from the robot's cell, not from keys). Checked by validate().
const schema::Schema<PostOptions>& post_options_schema();

}  // namespace nde5d::post
