// libFuzzer target fuzz_mesh_stl (docs/fuzzing.md): io::read_mesh on a .stl file. InputError is the
// expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/io/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    nde5d::io::MeshReport report;
    (void)nde5d::io::read_mesh(
        nde5d::fuzz::write_file("input.stl", nde5d::fuzz::as_text(data, size)), {}, &report);
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
