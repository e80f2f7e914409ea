// The bench records reader (runs.csv, what `pzt bench` resumes from). Besides not crashing:
// rows it keeps must write back to the same text and read back to the same rows, so that a
// resumed sweep never changes a recorded figure.

#include <cstdlib>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/records.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".runs.csv");
  std::vector<pzt::sweep::DamagedRow> damaged;
  std::vector<pzt::sweep::RunRecord> runs;
  try {
    runs = pzt::sweep::Canonical(pzt::sweep::ReadRunsCsv(path, &damaged));
  } catch (const pzt::InputError&) {
    return 0;
  } catch (const pzt::InvalidArgument&) {  // a run recorded twice
    return 0;
  }
  const std::string text = pzt::sweep::RunsCsv(runs);
  pzt::WriteFileAtomically(path, text);
  std::vector<pzt::sweep::DamagedRow> again;
  const auto back = pzt::sweep::ReadRunsCsv(path, &again);
  if (!again.empty() || back.size() != runs.size()) std::abort();
  if (pzt::sweep::RunsCsv(back) != text) std::abort();
  return 0;
}
