#include "nde5d/core/progress.hpp"

#include <algorithm>
#include <cstdio>
#include <ostream>

namespace nde5d {

namespace {

constexpr size_t kBarWidth = 20;

}  // namespace

TerminalProgress::TerminalProgress(std::ostream& out, std::chrono::milliseconds interval)
    : out_(out), interval_(interval) {}

TerminalProgress::~TerminalProgress() {
  if (line_open_) out_ << "\n" << std::flush;
}

void TerminalProgress::update(std::string_view step, size_t done, size_t total) {
  const auto now = std::chrono::steady_clock::now();
  if (step != step_) {
    if (line_open_) out_ << "\n";
    step_ = step;
    step_start_ = now;
    line_open_ = false;
  } else if (done < total && now - last_draw_ < interval_) {
    return;  // redraw at most every interval, but always the last state
  }
  last_draw_ = now;
  draw(done, total);
  if (done >= total) {
    out_ << "\n";
    line_open_ = false;
    step_.clear();
  }
  out_ << std::flush;
}

void TerminalProgress::draw(size_t done, size_t total) {
  total = std::max<size_t>(total, 1);
  done = std::min(done, total);
  const size_t filled = done * kBarWidth / total;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start_).count();
  char tail[96];
  std::snprintf(tail, sizeof tail, " %zu/%zu [%s%s] %6.1f s", done, total,
                std::string(filled, '#').c_str(), std::string(kBarWidth - filled, ' ').c_str(),
                seconds);
  out_ << "\rnde5d: " << step_ << std::string(step_.size() < 14 ? 14 - step_.size() : 1, ' ')
       << tail;
  line_open_ = true;
}

void JsonLinesProgress::update(std::string_view step, size_t done, size_t total) {
  const auto now = std::chrono::steady_clock::now();
  if (step != step_) {
    step_ = step;
    step_start_ = now;
  }
  std::string name;  // a JSON string: quotes, backslashes and controls escaped
  for (const char c : step) {
    if (c == '"' || c == '\\') {
      name += '\\';
      name += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char u[8];
      std::snprintf(u, sizeof u, "\\u%04x", c);
      name += u;
    } else {
      name += c;
    }
  }
  char elapsed[32];
  std::snprintf(elapsed, sizeof elapsed, "%.3f",
                std::chrono::duration<double>(now - step_start_).count());
  out_ << "{\"step\": \"" << name << "\", \"done\": " << done << ", \"total\": " << total
       << ", \"elapsed_s\": " << elapsed << "}\n";
  out_.flush();
}

}  // namespace nde5d
