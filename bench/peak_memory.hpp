#pragma once
// Peak resident memory of this process, for the benchmarks' memory targets.

#include <fstream>
#include <string>

namespace nde5d::bench {

/// VmHWM from /proc/self/status in GiB (-1 where there is none).
inline double peak_rss_gib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / (1024.0 * 1024.0);
  return -1.0;
}

/// Resets the peak to the current resident size (Linux clear_refs 5).
inline void reset_peak_rss() { std::ofstream("/proc/self/clear_refs") << "5"; }

}  // namespace nde5d::bench
