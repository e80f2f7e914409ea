// A bench suite file (datasets/suites/*.json, LoadSuite): a bad file is an InputError or
// InvalidArgument naming the file (exit 2 in pzt), never another exception or a crash; a file
// that loads has problems a sweep can run (a name, finite best-known costs or none).

#include <cmath>
#include <cstdlib>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/sweep/suite.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".suite.json");
  PZT_FUZZ_EXPECT_USER_ERRORS({
    const pzt::sweep::Suite suite = pzt::sweep::LoadSuite(path);
    if (suite.budget < 1 || suite.seeds < 1) std::abort();
    for (const auto& p : suite.problems) {
      if (p.name.empty()) std::abort();
      if (std::isinf(p.best_known)) std::abort();
    }
  });
  return 0;
}
