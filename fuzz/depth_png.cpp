// libFuzzer target fuzz_depth_png (docs/fuzzing.md): io::read_depth_png on a .png file. InputError
// is the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/depth_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::io::read_depth_png(
        nde5d::fuzz::write_file("depth.png", nde5d::fuzz::as_text(data, size)), 0.001);
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
