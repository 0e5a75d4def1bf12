// The scene page at scale: a 1M-triangle part with 10^6 NDE points written
// by viz::scene_html and opened in headless Chromium (SwiftShader WebGL),
// timed to its first frame, beside Chromium opening an empty page in the
// same run (the browser's own start-up). Target: first frame <= 10 s.
// Usage: bench_viewer [triangles] [points] (default 1000000 1000000).

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "nde5d/viz/scene.hpp"

namespace fs = std::filesystem;
using namespace nde5d;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A wavy 1 m sheet of about `triangles` triangles.
viz::MeshLayer sheet(size_t triangles) {
  const int n = std::max(2, static_cast<int>(std::sqrt(triangles / 2.0)));
  viz::MeshLayer m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = static_cast<float>(i) / n, y = static_cast<float>(j) / n;
      m.vertices.emplace_back(x, y, 0.02f * std::sin(12 * x) * std::cos(9 * y));
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i;
      m.triangles.emplace_back(a, a + 1, a + n + 2);
      m.triangles.emplace_back(a, a + n + 2, a + n + 1);
    }
  return m;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Wall time of one headless Chromium dump of `url`, and the page's state.
std::pair<double, nlohmann::json> open(const std::string& url, const fs::path& dom) {
  const std::string cmd =
      "chromium --headless=new --no-sandbox --enable-unsafe-swiftshader --use-angle=swiftshader "
      "--window-size=1200,800 --virtual-time-budget=5000 --dump-dom '" +
      url + "' >" + dom.string() + " 2>/dev/null";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  const double wall = seconds_since(t0);
  nlohmann::json state;
  const std::string html = read(dom), open_tag = "<pre id=\"nde5d-state\">";
  const size_t a = html.find(open_tag);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && a != std::string::npos)
    state = nlohmann::json::parse(
        html.substr(a + open_tag.size(), html.find("</pre>", a) - a - open_tag.size()), nullptr,
        false);
  return {wall, state};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const size_t triangles = argc > 1 ? std::stoul(argv[1]) : 1'000'000;
  const size_t points = argc > 2 ? std::stoul(argv[2]) : 1'000'000;
  std::printf("hardware threads %u; a %zu-triangle part with %zu NDE points\n",
              std::thread::hardware_concurrency(), triangles, points);
  viz::Scene s;
  s.title = "bench";
  s.part = sheet(triangles);
  viz::NdePointsLayer p;
  p.value = "amp";
  for (size_t k = 0; k < points; ++k) {
    const float x = static_cast<float>((k * 2654435761u) % 1000003) / 1000003.0f;
    const float y = static_cast<float>(k) / static_cast<float>(points);
    const float v = std::sin(20 * x) * std::cos(15 * y);
    p.positions.emplace_back(x, y, 0.02f * std::sin(12 * x) * std::cos(9 * y) + 1e-4f);
    p.colors.push_back({static_cast<std::uint8_t>(128 + 127 * v), 80, 160});
    p.values.push_back(v);
    p.times_s.push_back(1e-3 * static_cast<double>(k));
    p.uncertainty_m.push_back(1e-4f);
  }
  s.nde_points = std::move(p);
  const fs::path dir = fs::temp_directory_path() / "nde5d_bench_viewer";
  fs::create_directories(dir);
  auto t0 = std::chrono::steady_clock::now();
  const std::string page = viz::scene_html(s);
  std::ofstream(dir / "scene.html", std::ios::binary) << page;
  const double write_s = seconds_since(t0);
  std::printf("scene.html: %.1f MB written in %.2f s\n", page.size() / 1e6, write_s);
  fs::path blank = dir / "blank.html";
  std::ofstream(blank) << "<!DOCTYPE html><html><body>empty</body></html>\n";

  std::vector<double> bare, wall, ready;
  bool ok = true;
  for (int run = 0; run < 3; ++run) {
    bare.push_back(open("file://" + blank.string(), dir / "dom.html").first);
    const auto [w, state] = open("file://" + (dir / "scene.html").string(), dir / "dom.html");
    wall.push_back(w);
    if (state.is_object() && state.contains("ready_ms")) {
      ready.push_back(state["ready_ms"].get<double>() / 1000.0);
      ok = ok && state["errors"].empty() &&
           state["layers"]["part"]["count"] == s.part->triangles.size() &&
           state["layers"]["nde_points"]["count"] == points;
    } else {
      ok = false;
    }
  }
  if (ready.empty()) {
    std::printf("the page never got ready\n");
    return 1;
  }
  std::printf(
      "headless Chromium, median of 3: first frame %.2f s after navigation (target <= 10 s); "
      "whole --dump-dom run %.2f s (serialising the page's data back included), beside %.2f s "
      "for an empty page (the browser's start-up): %.2fx\n"
      "  layers and counts as written, no errors: %s\n",
      median(ready), median(wall), median(bare), median(wall) / median(bare), ok ? "yes" : "NO");
  if (!std::getenv("NDE5D_BENCH_KEEP")) fs::remove_all(dir);
  return ok ? 0 : 1;
}
