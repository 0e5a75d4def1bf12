// libFuzzer target fuzz_job_yaml (docs/fuzzing.md): pipeline::load_job on a job.yaml. InputError is
// the expected refusal; anything else escapes for the fuzzer to report.

#include <cstddef>
#include <cstdint>

#include "fuzz_common.hpp"
#include "nde5d/core/error.hpp"
#include "nde5d/pipeline/run_stage.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)nde5d::pipeline::load_job(
        nde5d::fuzz::write_file("job.yaml", nde5d::fuzz::as_text(data, size)), {});
  } catch (const nde5d::InputError& e) {
    nde5d::fuzz::refused(e);
  }
  return 0;
}
