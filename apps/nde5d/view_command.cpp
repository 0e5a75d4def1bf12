// `nde5d view DIR`: an output folder drawn into DIR/scene.html, one file that
// opens offline in a browser (docs/viewer.md).

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "nde5d/pipeline/report_page.hpp"
#include "nde5d/pipeline/view_stage.hpp"

namespace nde5d::cli {

void write_view(const std::string& dir, const viz::Budget& budget) {
  const pipeline::ViewSummary s = pipeline::run_view(dir, budget);
  for (const std::string& w : s.warnings) spdlog::warn("{}", w);
  std::string layers;
  for (const auto& [name, count] : s.layers)
    layers += (layers.empty() ? "" : ", ") + name + " " + std::to_string(count);
  spdlog::info("wrote {}/scene.html ({})", dir, layers.empty() ? "no layers" : layers);
}

void write_report(const std::string& dir, const std::string& format) {
  const pipeline::ReportFormat f = format == "html"   ? pipeline::ReportFormat::html
                                   : format == "none" ? pipeline::ReportFormat::none
                                                      : pipeline::ReportFormat::md;
  const pipeline::ReportPageSummary s = pipeline::write_report_page(dir, f);
  for (const std::string& w : s.warnings) spdlog::warn("{}", w);
  if (!s.files.empty()) spdlog::info("wrote {}/{}", dir, s.files.front());
}

void add_view_command(CLI::App& app, Action& action) {
  auto dir = std::make_shared<std::string>();
  auto budget = std::make_shared<viz::Budget>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Draw an output folder into DIR/scene.html: part, path, certificate, NDE image");
  cmd->add_option("dir", *dir, "An nde5d output folder (with its report.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--max-triangles", budget->triangles,
                  "Triangles drawn at most over every mesh; more are thinned by vertex clustering")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-points", budget->points,
                  "NDE points drawn at most; more are thinned by a stride")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([dir, budget, &action] { action = [dir, budget] { write_view(*dir, *budget); }; });
}

}  // namespace nde5d::cli
