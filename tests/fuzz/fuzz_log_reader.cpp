// The log reader: ReadTable and ReadStageLog (CSV or whitespace text, headers, units, time or
// rate), as `pzt identify`, `pzt pipeline` and `simulate --signal sampled:` read logs.

#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/stage_log.hpp"
#include "pzt/io/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".csv");
  PZT_FUZZ_EXPECT_USER_ERRORS({
    const pzt::Table t = pzt::ReadTable(path);
    // Every value read is finite, and every row has every column.
    for (const auto& column : t.columns) {
      if (column.size() != t.rows()) std::abort();
      for (double v : column)
        if (!std::isfinite(v)) std::abort();
    }
  });
  PZT_FUZZ_EXPECT_USER_ERRORS(pzt::identify::ReadStageLog(path, {}));
  pzt::identify::LogReadOptions by_rate;
  by_rate.rate_Hz = 1000.0;
  by_rate.input_column = "1";
  by_rate.output_column = "2";
  by_rate.output_unit = "um";
  PZT_FUZZ_EXPECT_USER_ERRORS(pzt::identify::ReadStageLog(path, by_rate));
  return 0;
}
