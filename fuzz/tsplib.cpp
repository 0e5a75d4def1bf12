// libFuzzer target fuzz_tsplib (docs/fuzzing.md): order::read_tsplib on a .tsp file. InputError is
// the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/order/tsplib.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::order::read_tsplib(
        nde5d::fuzz::write_file("input.tsp", nde5d::fuzz::as_text(data, size)));
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
