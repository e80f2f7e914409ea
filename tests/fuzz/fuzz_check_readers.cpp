// `pzt export --check FILE` (ReadExportFile): whatever the file, an InputError or
// InvalidArgument naming it (exit 2), never another exception or a crash; a file that reads
// back gives finite gains, d and sample time.

#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/export/controller_export.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".export");
  PZT_FUZZ_EXPECT_USER_ERRORS({
    const pzt::ReadBack r = pzt::ReadExportFile(path);
    if (!std::isfinite(r.gains_V.kp) || !std::isfinite(r.gains_V.ki) ||
        !std::isfinite(r.gains_V.kd) || !std::isfinite(r.d_m_per_V) ||
        !std::isfinite(r.sample_time_s))
      std::abort();
  });
  return 0;
}
