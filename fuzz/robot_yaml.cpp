// libFuzzer target fuzz_robot_yaml (docs/fuzzing.md): kin::read_robot_yaml on a .yaml file.
// InputError is the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/kin/robot_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::kin::read_robot_yaml(
        nde5d::fuzz::write_file("robot.yaml", nde5d::fuzz::as_text(data, size)).string());
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
