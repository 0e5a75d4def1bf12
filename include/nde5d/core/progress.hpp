#pragma once
// How far a long stage is (docs/architecture.md: core owns progress). A stage
// takes an optional `Progress*` and reports each step as `done` of `total`
// units; the CLI draws it on a terminal, tests record it, nullptr ignores it.

#include <chrono>
#include <iosfwd>
#include <string>
#include <string_view>

namespace nde5d {

class Progress {
 public:
  virtual ~Progress() = default;
  /// `step` is `done` of `total` units through (0 <= done <= total, total > 0).
  /// Called from the stage's own thread, never from inside a parallel loop.
  virtual void update(std::string_view step, size_t done, size_t total) = 0;
};

/// Reports to `progress` if there is one.
inline void report_progress(Progress* progress, std::string_view step, size_t done, size_t total) {
  if (progress) progress->update(step, done, total);
}

/// One line per step on a terminal, redrawn in place ("\r") at most every
/// `interval` and always when a step finishes:
///   `nde5d: register     3/15 [#####               ]   4.2 s`
class TerminalProgress final : public Progress {
 public:
  explicit TerminalProgress(std::ostream& out,
                            std::chrono::milliseconds interval = std::chrono::milliseconds(100));
  ~TerminalProgress() override;
  void update(std::string_view step, size_t done, size_t total) override;

 private:
  void draw(size_t done, size_t total);

  std::ostream& out_;
  std::chrono::milliseconds interval_;
  std::string step_;
  bool line_open_ = false;
  std::chrono::steady_clock::time_point step_start_{}, last_draw_{};
};

/// One JSON object per event, one per line, for other programs
/// (`nde5d --log-json FILE`):
///   {"step": "register", "done": 3, "total": 15, "elapsed_s": 4.2}
/// `elapsed_s` counts from the step's first event.
class JsonLinesProgress final : public Progress {
 public:
  explicit JsonLinesProgress(std::ostream& out) : out_(out) {}
  void update(std::string_view step, size_t done, size_t total) override;

 private:
  std::ostream& out_;
  std::string step_;
  std::chrono::steady_clock::time_point step_start_{};
};

/// Every event to both (either may be null).
class TeeProgress final : public Progress {
 public:
  TeeProgress(Progress* a, Progress* b) : a_(a), b_(b) {}
  void update(std::string_view step, size_t done, size_t total) override {
    report_progress(a_, step, done, total);
    report_progress(b_, step, done, total);
  }

 private:
  Progress* a_;
  Progress* b_;
};

}  // namespace nde5d
