// libFuzzer target fuzz_program_abb_rapid (docs/fuzzing.md): post::read_program for
// Format::abb_rapid, program nde_sample; the input is its files, each after a line `==> NAME <==`
// (text before the first is nde_sample.mod). InputError is the expected refusal; anything else
// escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/post/program.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto files = nde5d::fuzz::split_files(nde5d::fuzz::as_text(data, size), "nde_sample.mod");
    (void)nde5d::post::read_program(files, nde5d::post::Format::abb_rapid, "nde_sample");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
