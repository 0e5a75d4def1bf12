// libFuzzer target fuzz_intrinsics (docs/fuzzing.md): io::read_intrinsics on a .yaml file.
// InputError is the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/depth_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::io::read_intrinsics(
        nde5d::fuzz::write_file("intrinsics.yaml", nde5d::fuzz::as_text(data, size)));
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
