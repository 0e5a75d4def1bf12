// libFuzzer target fuzz_capture_yaml (docs/fuzzing.md): io::read_capture on a
// capture.yaml in the scratch folder, beside empty depth_00.png..depth_09.png
// (it only checks that a frame's file exists) and an intrinsics.yaml. InputError is the expected
// refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/depth_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool frames = [] {
    for (int k = 0; k < 10; ++k)
      nde5d::fuzz::write_file("depth_0" + std::to_string(k) + ".png", "");
    nde5d::fuzz::write_file("intrinsics.yaml",
                            "{width: 8, height: 6, fx: 5, fy: 5, cx: 4, cy: 3}\n");
    return true;
  }();
  (void)frames;
  try {
    nde5d::fuzz::write_file("capture.yaml", nde5d::fuzz::as_text(data, size));
    (void)nde5d::io::read_capture(nde5d::fuzz::scratch_dir());
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
