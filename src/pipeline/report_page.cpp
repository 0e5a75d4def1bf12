#include "nde5d/pipeline/report_page.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "nde5d/core/enum_names.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/staged_output.hpp"
#include "nde5d/io/toolpath_io.hpp"
#include "nde5d/nde/formats.hpp"
#include "nde5d/nde/image.hpp"
#include "nde5d/viz/scene.hpp"
#include "report.hpp"

extern char** environ;

namespace nde5d::pipeline {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::json;

// One part of the page: a table of figures, then pictures.
struct Section {
  std::string title;
  std::vector<std::pair<std::string, std::string>> rows;
  struct Picture {
    std::string caption, file;
  };
  std::vector<Picture> pictures;
};

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string mm(double m) { return fixed(1000 * m, 2) + " mm"; }

std::string count(const Json& j) { return j.is_number() ? j.dump() : "?"; }

// The executable on PATH (or NDE5D_CHROMIUM), or empty.
std::string find_chromium() {
  if (const char* c = std::getenv("NDE5D_CHROMIUM")) return c;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string d; std::getline(dirs, d, ':');)
    for (const char* name : {"chromium", "chromium-browser"})
      if (!d.empty() && fs::exists(fs::path(d) / name)) return (fs::path(d) / name).string();
  return "";
}

// A screenshot of the scene page (no shell: arguments passed as they are).
bool render(const std::string& chromium, const fs::path& page, const std::string& query,
            const fs::path& png) {
  const std::vector<std::string> args = {"timeout",
                                         "120",
                                         chromium,
                                         "--headless=new",
                                         "--no-sandbox",
                                         "--enable-unsafe-swiftshader",
                                         "--use-angle=swiftshader",
                                         "--window-size=1200,800",
                                         "--virtual-time-budget=5000",
                                         "--screenshot=" + png.string(),
                                         "file://" + fs::absolute(page).string() + query};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t quiet;
  posix_spawn_file_actions_init(&quiet);
  posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "timeout", &quiet, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&quiet);
  int status = 0;
  if (spawned != 0 || waitpid(pid, &status, 0) < 0) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(png) && fs::file_size(png) > 0;
}

// The NDE values' histogram as SVG: 40 bins over the value range, each
// bar in the colour of its middle.
std::string histogram_svg(const std::vector<float>& values, const Json& nde, const Json& options) {
  const double low = nde["value_range"].value("low", 0.0);
  const double high = nde["value_range"].value("high", 1.0);
  const double span = high > low ? high - low : 1.0;
  constexpr int kBins = 40;
  std::vector<size_t> bins(kBins, 0);
  size_t below = 0, above = 0;
  for (float v : values) {
    if (!std::isfinite(v)) continue;
    const double x = (v - low) / span;
    if (x < 0)
      ++below;
    else if (x >= 1)
      ++above;
    else
      ++bins[static_cast<size_t>(x * kBins)];
  }
  nde::Normalization n;
  if (options.contains("fuse") && options["fuse"].contains("normalization"))
    if (const auto c = enum_from_name<nde::Colormap>(
            options["fuse"]["normalization"].value("colormap", std::string("viridis"))))
      n.colormap = *c;
  const size_t top = std::max<size_t>(1, *std::max_element(bins.begin(), bins.end()));
  const int W = 640, H = 260, L = 60, B = 40, plot_w = W - L - 20, plot_h = H - B - 20;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(W) +
                    "\" height=\"" + std::to_string(H) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n"
                    "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int b = 0; b < kBins; ++b) {
    const nde::Rgb c = nde::colour(n, {0.0, 1.0}, (b + 0.5) / kBins);
    const double h =
        plot_h * static_cast<double>(bins[static_cast<size_t>(b)]) / static_cast<double>(top);
    char rect[200];
    std::snprintf(
        rect, sizeof rect,
        "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"rgb(%d,%d,%d)\"/>\n",
        L + plot_w * b / double(kBins), 20 + plot_h - h, plot_w / double(kBins) - 1, h, c[0], c[1],
        c[2]);
    svg += rect;
  }
  const std::string value = nde.value("value", std::string("value"));
  svg += "<line x1=\"" + std::to_string(L) + "\" y1=\"" + std::to_string(20 + plot_h) + "\" x2=\"" +
         std::to_string(L + plot_w) + "\" y2=\"" + std::to_string(20 + plot_h) +
         "\" stroke=\"black\"/>\n";
  svg += "<text x=\"" + std::to_string(L) + "\" y=\"" + std::to_string(H - 18) + "\">" +
         fixed(low, 4) + "</text>\n";
  svg += "<text x=\"" + std::to_string(L + plot_w) + "\" y=\"" + std::to_string(H - 18) +
         "\" text-anchor=\"end\">" + fixed(high, 4) + "</text>\n";
  svg += "<text x=\"" + std::to_string(L + plot_w / 2) + "\" y=\"" + std::to_string(H - 4) +
         "\" text-anchor=\"middle\">" + value + " (" + std::to_string(below) + " below, " +
         std::to_string(above) + " above the range)</text>\n";
  svg += "<text x=\"" + std::to_string(L - 6) + "\" y=\"26\" text-anchor=\"end\">" +
         std::to_string(top) + "</text>\n";
  svg += "<text x=\"" + std::to_string(L - 6) + "\" y=\"" + std::to_string(20 + plot_h) +
         "\" text-anchor=\"end\">0</text>\n</svg>\n";
  return svg;
}

std::vector<Section> sections(const Json& r) {
  std::vector<Section> out;
  if (r.contains("reconstruct")) {
    const Json& c = r["reconstruct"];
    Section s{"Reconstruction", {}, {}};
    s.rows.push_back({"views used / refused", count(c.value("views_used", Json())) + " / " +
                                                  count(c.value("views_refused", Json()))});
    if (c.contains("mesh"))
      s.rows.push_back({"mesh triangles", count(c["mesh"].value("triangles", Json()))});
    if (c.contains("accuracy")) {  // against the reference: the mesh to it, and it to the mesh
      const Json& a = c["accuracy"];
      auto distances = [&](const char* key, const char* label) {
        if (a.contains(key) && a[key].contains("mean_m"))
          s.rows.push_back({label, "mean " + mm(a[key]["mean_m"].get<double>()) + ", p95 " +
                                       mm(a[key].value("p95_m", 0.0)) + ", max " +
                                       mm(a[key].value("max_m", 0.0))});
      };
      distances("accuracy", "accuracy (mesh to reference)");
      distances("completeness", "completeness (reference to mesh)");
      if (a.contains("area_fraction_beyond_10mm"))
        s.rows.push_back({"mesh area farther than 10 mm from the reference",
                          fixed(100 * a["area_fraction_beyond_10mm"].get<double>(), 2) + " %"});
    }
    out.push_back(s);
  }
  if (r.contains("waypoints")) {
    Section s{"Toolpath", {}, {}};
    s.rows.push_back({"waypoints", count(r["waypoints"])});
    if (r.contains("rays"))
      s.rows.push_back({"rays: hits / misses",
                        count(r["hits"]) + " / " + count(r["misses"]) + " of " + count(r["rays"])});
    if (r.contains("path_length_m")) {
      const Json& l = r["path_length_m"];
      s.rows.push_back({"path length: on the surface", fixed(l.value("surface", 0.0), 3) + " m"});
      s.rows.push_back({"path length: transit", fixed(l.value("transit", 0.0), 3) + " m"});
      s.rows.push_back({"path length: total", fixed(l.value("total", 0.0), 3) + " m"});
    }
    if (r.contains("order"))
      s.rows.push_back({"order", r["order"].value("chosen", std::string("?"))});
    out.push_back(s);
  }
  if (r.contains("certificate")) {
    const Json& c = r["certificate"];
    Section s{"Certificate", {}, {}};
    s.rows.push_back({"verdict", c.value("ok", false) ? "no violations" : "VIOLATIONS"});
    if (c.contains("min_clearance") && c["min_clearance"].contains("distance")) {
      const Json& m = c["min_clearance"];
      s.rows.push_back({"minimum clearance", mm(m["distance"].get<double>()) + " to " +
                                                 m.value("against", std::string("?")) +
                                                 " at waypoint " +
                                                 count(m.value("waypoint", Json()))});
    }
    if (c.contains("violations_by_kind"))
      for (const auto& [k, v] : c["violations_by_kind"].items())
        if (v.is_number() && v.get<long>() > 0) s.rows.push_back({"violations: " + k, v.dump()});
    if (c.contains("probe") && c["probe"].is_string())
      s.rows.push_back({"probe", c["probe"].get<std::string>()});
    out.push_back(s);
  }
  if (r.contains("robot")) {
    const Json& k = r["robot"];
    Section s{"Robot", {}, {}};
    s.rows.push_back({"model", k.value("model", std::string("?"))});
    s.rows.push_back({"reachable waypoints", count(k.value("reachable", Json())) + " of " +
                                                 count(k.value("waypoints", Json()))});
    if (k.contains("time"))
      s.rows.push_back(
          {"estimated scan time", fixed(k["time"].value("total_s", 0.0), 1) + " s (" +
                                      fixed(k["time"].value("scan_s", 0.0), 1) + " s scanning, " +
                                      fixed(k["time"].value("move_s", 0.0), 1) + " s moving)"});
    out.push_back(s);
  }
  if (r.contains("post")) {
    Section s{"Robot program", {}, {}};
    s.rows.push_back({"format", r["post"].value("format", std::string("?"))});
    std::string files;
    for (const Json& f : r["post"].value("files", Json::array()))
      files += (files.empty() ? "" : ", ") + f.get<std::string>();
    s.rows.push_back({"files", files});
    out.push_back(s);
  }
  if (r.contains("simulate")) {
    const Json& m = r["simulate"];
    Section s{"Simulated scan", {}, {}};
    s.rows.push_back({"duration", fixed(m.value("duration_s", 0.0), 1) + " s"});
    s.rows.push_back({"poses / readings", count(m.value("poses", Json())) + " / " +
                                              count(m.value("readings", Json()))});
    s.rows.push_back({"defects (truth.json)", count(m.value("defects", Json()))});
    out.push_back(s);
  }
  if (r.contains("nde")) {
    const Json& n = r["nde"];
    Section s{"NDE image", {}, {}};
    s.rows.push_back({"readings in", count(n.value("readings_in", Json()))});
    s.rows.push_back({"imaged", count(n.value("imaged", Json()))});
    if (n.contains("set_aside"))
      for (const auto& [k, v] : n["set_aside"].items())
        if (v.is_number() && v.get<long>() > 0) s.rows.push_back({"set aside: " + k, v.dump()});
    if (n.contains("clock"))
      s.rows.push_back(
          {"clock offset", fixed(1000 * n["clock"].value("offset_s", 0.0), 2) + " ± " +
                               fixed(1000 * n["clock"].value("uncertainty_s", 0.0), 2) + " ms (" +
                               n["clock"].value("method", std::string("?")) + ")"});
    if (n.contains("value_range"))
      s.rows.push_back({"value range (" + n.value("value", std::string("value")) + ")",
                        fixed(n["value_range"].value("low", 0.0), 4) + " to " +
                            fixed(n["value_range"].value("high", 0.0), 4)});
    if (n.contains("mesh_vertices_with_data"))
      s.rows.push_back({"mesh vertices with data", count(n["mesh_vertices_with_data"]) + " of " +
                                                       count(n.value("mesh_vertices", Json()))});
    for (const Json& c : n.value("cscans", Json::array()))
      s.pictures.push_back({"C-scan of segment " + count(c.value("segment", Json())),
                            c.value("png", std::string())});
    out.push_back(s);
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s)
    out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}

std::string mime(const std::string& file) {
  return file.ends_with(".svg") ? "image/svg+xml" : "image/png";
}

}  // namespace

ReportPageSummary write_report_page(const fs::path& dir, ReportFormat format) {
  ReportPageSummary summary;
  if (format == ReportFormat::none) return summary;
  const fs::path report_file = dir / "report.json";
  if (!fs::exists(report_file))
    throw FileError(dir.string(), "has no report.json: not an nde5d output folder");
  Json r;
  try {
    r = Json::parse(io::read_text_file(report_file));
  } catch (const Json::exception& e) {
    throw FileError(report_file.string(), std::string("is not JSON: ") + e.what());
  }
  std::vector<Section> page = sections(r);
  io::StagedOutput out(dir, io::OutputMode::add);
  // The pictures made here: files beside report.md, inlined in report.html.
  std::map<std::string, std::string> made;

  // Views of the scene, rendered by the viewer itself.
  Section views{"Views", {}, {}};
  if (fs::exists(dir / "scene.html")) {
    const std::string chromium = find_chromium();
    if (chromium.empty()) {
      summary.warnings.push_back("no rendered views: chromium not found (set NDE5D_CHROMIUM)");
    } else {
      // The whole scene from the side, and the NDE image (or the path) from above.
      const bool has_nde = r.contains("nde") && fs::exists(dir / "nde_points.ply");
      const std::vector<std::array<std::string, 3>> shots = {
          {"report_iso.png", "?panels=0&view=iso&fit=part", "the part and the path"},
          {"report_top.png",
           has_nde ? "?panels=0&view=top&fit=nde_points&hide=toolpath,clearance,nde_mesh"
                   : "?panels=0&view=top&fit=toolpath",
           has_nde ? "the NDE image from above" : "the path from above"}};
      for (const auto& [name, query, caption] : shots) {
        const fs::path png = out.scratch_path(name);
        if (render(chromium, dir / "scene.html", query, png)) {
          views.pictures.push_back({caption, name});
          made[name] = io::read_text_file(png);
        } else {
          summary.warnings.push_back(name + " did not render");
        }
      }
    }
  } else {
    summary.warnings.push_back("no rendered views: the folder has no scene.html");
  }
  if (!views.pictures.empty()) page.insert(page.begin(), views);
  if (r.contains("nde") && fs::exists(dir / "nde_points.ply")) {
    const nde::NdePointsFile points = nde::read_nde_points_ply(
        io::read_text_file(dir / "nde_points.ply"), (dir / "nde_points.ply").string());
    const std::string svg =
        histogram_svg(points.values, r["nde"], r.value("options", Json::object()));
    made["nde_histogram.svg"] = svg;
    for (Section& s : page)
      if (s.title == "NDE image")
        s.pictures.push_back({"histogram of the NDE values", "nde_histogram.svg"});
  }

  const std::string title = "nde5d " + r.value("command", std::string("run")) + ": " +
                            (dir.filename().empty() ? dir.parent_path() : dir).filename().string();
  std::string text;
  if (format == ReportFormat::md) {
    text = "# " + title + "\n\nnde5d " + r["software"].value("version", std::string("?")) +
           "; the figures are report.json's, the 3D view is scene.html.\n";
    for (const Section& s : page) {
      text += "\n## " + s.title + "\n\n";
      if (!s.rows.empty()) {
        text += "| | |\n|---|---|\n";
        for (const auto& [k, v] : s.rows) text += "| " + k + " | " + v + " |\n";
      }
      for (const Section::Picture& p : s.pictures)
        text += "\n![" + p.caption + "](" + p.file + ")\n";
    }
    out.stage("report.md", text);
    summary.files.push_back("report.md");
    for (const auto& [name, bytes] : made) {
      out.stage(name, bytes);
      summary.files.push_back(name);
    }
  } else {
    text = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
           html_escape(title) +
           "</title><style>body{font:14px/1.45 system-ui,sans-serif;max-width:960px;margin:2em "
           "auto;color:#222}table{border-collapse:collapse}td{border-bottom:1px solid "
           "#ddd;padding:3px 12px 3px 0}img{max-width:100%;display:block;margin:1em 0}</style>"
           "</head><body>\n<h1>" +
           html_escape(title) + "</h1>\n";
    for (const Section& s : page) {
      text += "<h2>" + html_escape(s.title) + "</h2>\n<table>\n";
      for (const auto& [k, v] : s.rows)
        text += "<tr><td>" + html_escape(k) + "</td><td>" + html_escape(v) + "</td></tr>\n";
      text += "</table>\n";
      for (const Section::Picture& p : s.pictures) {
        const auto it = made.find(p.file);
        const std::string bytes = it != made.end() ? it->second : io::read_text_file(dir / p.file);
        text += "<figure><img alt=\"" + html_escape(p.caption) + "\" src=\"data:" + mime(p.file) +
                ";base64," + viz::base64(bytes) + "\"><figcaption>" + html_escape(p.caption) +
                "</figcaption></figure>\n";
      }
    }
    text += "</body></html>\n";
    out.stage("report.html", text);
    summary.files.push_back("report.html");
  }
  commit_added(out);
  return summary;
}

}  // namespace nde5d::pipeline
