// The daemon's GNSS-fix intake: fix samples as they come from the bus (any stamp, NaN,
// infinities, absurd magnitudes) through FusionCore::gnss_fix into the estimator, with
// samples in between, on an aligning and on a GNSS-aided core
// (tests/fuzz/intake_script.h). An exception, a crash or undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/intake_script.h"

extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)twinspin::fuzz::cores();  // seconds of simulation, outside the per-input timeout
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  twinspin::fuzz::run_script(std::string_view(reinterpret_cast<const char*>(data), size), true, false);
  return 0;
}
