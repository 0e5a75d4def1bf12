#pragma once
// report.md (or report.html): the page a person reads beside report.json,
// with pictures (docs/report.md).

#include <filesystem>
#include <string>
#include <vector>

namespace nde5d::pipeline {

enum class ReportFormat { md, html, none };

struct ReportPageSummary {
  std::vector<std::string> files;     ///< written into the folder
  std::vector<std::string> warnings;  ///< pictures left out, and why
};

/// Writes DIR/report.md (or report.html, one file with its pictures
/// inlined) from DIR/report.json and the files beside it: the run's
/// figures (reconstruction, path, certificate, robot, program, scan, NDE
/// image), views of DIR/scene.html rendered by headless Chromium
/// (NDE5D_CHROMIUM, or chromium on PATH; left out with a warning when
/// absent), a histogram of the NDE values and the C-scans. All or nothing.
/// Throws FileError for a folder without report.json.
ReportPageSummary write_report_page(const std::filesystem::path& dir, ReportFormat format);

}  // namespace nde5d::pipeline
