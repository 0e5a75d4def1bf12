// libFuzzer target fuzz_yaml_tree (docs/fuzzing.md): parse_yaml (the job file's YAML tree,
// core/value.hpp) on the bytes. InputError is the expected refusal; anything else escapes for the
// fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/core/value.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::parse_yaml(nde5d::fuzz::as_text(data, size), "job.yaml");
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
