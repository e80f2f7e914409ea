// The bench records reader (runs.csv and histories.csv, what `pzt bench` resumes from). The
// input is runs.csv, and histories.csv after a line "--- histories.csv" if it has one (the
// seeds hold both forms: the tidy pair and the packed runs.csv of earlier versions). Besides
// not crashing: rows it keeps must write back to the same text and read back to the same
// rows, so that a resumed sweep never changes a recorded figure.

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "fuzz_input.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"
#include "pzt/sweep/records.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = pzt::fuzz::WriteInput(data, size, ".runs.csv");
  const std::string histories = pzt::sweep::HistoriesPath(path);
  {
    const std::string input(reinterpret_cast<const char*>(data), size);
    const std::string separator = "--- histories.csv\n";
    const size_t at = input.find(separator);
    std::filesystem::remove(histories);
    if (at != std::string::npos) {
      std::ofstream(path, std::ios::binary | std::ios::trunc) << input.substr(0, at);
      std::ofstream(histories, std::ios::binary) << input.substr(at + separator.size());
    }
  }
  std::vector<pzt::sweep::DamagedRow> damaged;
  std::vector<pzt::sweep::RunRecord> runs;
  std::vector<std::string> names;
  try {
    runs = pzt::sweep::Canonical(pzt::sweep::ReadRunsCsv(path, &damaged, &names));
  } catch (const pzt::InputError&) {
    return 0;
  } catch (const pzt::InvalidArgument&) {  // a run recorded twice
    return 0;
  }
  pzt::sweep::WriteRunsFiles(path, runs, {}, names);
  const std::string text = pzt::sweep::RunsCsv(runs, {}, names);
  const std::string history_text = pzt::sweep::HistoriesCsv(runs);
  std::vector<pzt::sweep::DamagedRow> again;
  std::vector<std::string> names_again;
  const auto back = pzt::sweep::ReadRunsCsv(path, &again, &names_again);
  if (!again.empty() || back.size() != runs.size()) std::abort();
  if (pzt::sweep::RunsCsv(back, {}, names_again) != text) std::abort();
  if (pzt::sweep::HistoriesCsv(back) != history_text) std::abort();
  return 0;
}
