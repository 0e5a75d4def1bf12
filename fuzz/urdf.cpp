// libFuzzer target fuzz_urdf (docs/fuzzing.md): kin::read_urdf_chain on a .urdf file. InputError is
// the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/kin/urdf_chain.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::kin::read_urdf_chain(
        nde5d::fuzz::write_file("robot.urdf", nde5d::fuzz::as_text(data, size)).string());
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
