// libFuzzer target fuzz_pose_log (docs/fuzzing.md): nde::parse_pose_log on the bytes. InputError is
// the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/nde/logs.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::nde::parse_pose_log(nde5d::fuzz::as_text(data, size), "poses.csv");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
