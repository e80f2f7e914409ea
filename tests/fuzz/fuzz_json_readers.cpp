// The JSON readers: plant (StageFromJson), gains (GainsFromJson), identify's --spec file
// (ApplySpecJson) and a bench directory's sweep.json, all behind ReadJsonFile.

#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/parameter_spec.hpp"
#include "pzt/io/json_io.hpp"
#include "pzt/sweep/records.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".json");
  nlohmann::json j;
  try {
    j = pzt::ReadJsonFile(path);
  } catch (const pzt::InputError&) {
    return 0;
  }
  PZT_FUZZ_EXPECT_USER_ERRORS(pzt::StageFromJson(j, path));
  PZT_FUZZ_EXPECT_USER_ERRORS({
    const pzt::PidGains g = pzt::GainsFromJson(j, path);
    if (!std::isfinite(g.kp) || !std::isfinite(g.ki) || !std::isfinite(g.kd)) std::abort();
  });
  PZT_FUZZ_EXPECT_USER_ERRORS({
    pzt::identify::ParameterSpec spec;
    pzt::identify::ApplySpecJson(j, path, &spec);
  });
  const std::string text(reinterpret_cast<const char*>(data), size);
  PZT_FUZZ_EXPECT_USER_ERRORS(pzt::sweep::SweepSettings::FromJsonText(text, path));
  return 0;
}
