#pragma once
// `nde5d view DIR` (and `nde5d run`, at its end): the output folder's files
// drawn into DIR/scene.html (docs/viewer.md).

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "nde5d/viz/scene.hpp"

namespace nde5d::pipeline {

struct ViewSummary {
  std::map<std::string, size_t> layers;  ///< layer -> count (as written by the run)
  std::vector<std::string> warnings;     ///< inputs named by the report but missing
};

/// Reads DIR's report.json and the files beside it (mesh.ply or the mesh
/// the report names, obstacles, toolpath.npy (or an older folder's
/// toolpath.csv), joints.csv, certificate.json,
/// nde_points.ply, nde_mesh.ply, the C-scans) into a scene. Throws
/// FileError for a folder without report.json or a file that does not read.
viz::Scene load_scene(const std::filesystem::path& dir, ViewSummary& summary);

/// load_scene, written to DIR/scene.html (all or nothing).
ViewSummary run_view(const std::filesystem::path& dir, const viz::Budget& budget = {});

}  // namespace nde5d::pipeline
