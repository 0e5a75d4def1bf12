// libFuzzer target fuzz_npy (docs/fuzzing.md): nde::parse_npy (the A-scans)
// and nde::parse_ascan_times (their time stamps, .npy or CSV) on the bytes.
// InputError is the expected refusal; anything else escapes for the fuzzer
// to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/nde/ascan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto bytes = nde5d::fuzz::as_text(data, size);
  try {
    (void)nde5d::nde::parse_npy(bytes, "ascans.npy");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  try {
    (void)nde5d::nde::parse_ascan_times(bytes, "times.npy");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
