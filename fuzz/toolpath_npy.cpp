// libFuzzer target fuzz_toolpath_npy (docs/fuzzing.md): io::toolpath_from_npy on the bytes.
// InputError is the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include <string>
#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"

#include "nde5d/io/toolpath_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::io::toolpath_from_npy(nde5d::fuzz::as_text(data, size), "input.npy");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
