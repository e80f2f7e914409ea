// The generated-truth acceptance suite of pzt identify (truth_suite.hpp), case by case:
//   pzt_identify_suite [--cases N] [--first I] [--only I,J,...] [--seed S] [--multistart K]
//                      [--screening-starts K] [--markdown]
// prints one line per case and the summary; exit 0 when the suite passes, 1 when it does not,
// 2 on bad arguments. --multistart / --screening-starts replace the default command's values
// (to compare search strategies on the same cases).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/core/parse.hpp"
#include "pzt/identify/truth_suite.hpp"

namespace {

void Usage() {
  std::cerr << "usage: pzt_identify_suite [--cases N] [--first I] [--only I,J,...] [--seed S] "
               "[--multistart K] [--screening-starts K] [--markdown]\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pzt::identify;
  int cases = 48, first = 0;
  std::vector<int> only;  // case indices instead of first .. first + cases - 1
  uint64_t seed = 1;
  bool markdown = false;
  IdentifyOptions options;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw pzt::InvalidArgument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--cases")
        cases = static_cast<int>(pzt::ToInteger(next(), "--cases", 1, 100000));
      else if (a == "--seed")
        seed = static_cast<uint64_t>(pzt::ToInteger(next(), "--seed", 0));
      else if (a == "--multistart")
        options.multistart = static_cast<int>(pzt::ToInteger(next(), "--multistart", 0, 1000));
      else if (a == "--screening-starts")
        options.screening_starts =
            static_cast<int>(pzt::ToInteger(next(), "--screening-starts", 0, 1000));
      else if (a == "--first")
        first = static_cast<int>(pzt::ToInteger(next(), "--first", 0, 100000));
      else if (a == "--only") {
        std::string list = next();
        for (size_t pos = 0; pos <= list.size();) {
          const size_t comma = std::min(list.find(',', pos), list.size());
          only.push_back(
              static_cast<int>(pzt::ToInteger(list.substr(pos, comma - pos), "--only", 0, 100000)));
          pos = comma + 1;
        }
      } else if (a == "--markdown")
        markdown = true;
      else
        throw pzt::InvalidArgument("unknown argument '" + a + "'");
    }
    options.Validate();
  } catch (const std::exception& e) {
    std::cerr << "pzt_identify_suite: error: " << e.what() << "\n";
    Usage();
    return 2;
  }
  std::vector<CaseVerdict> verdicts;
  if (markdown)
    std::cout << "| case | verdict | worst error | worst in half-widths | RMSE/noise | RMSE/"
                 "estimated noise | initial state | warnings | s |\n"
                 "|---|---|---|---|---|---|---|---|---|\n";
  if (only.empty())
    for (int i = first; i < first + cases; ++i) only.push_back(i);
  for (int i : only) {
    CaseVerdict v;
    try {
      v = JudgeCase(MakeSuiteCase(i, seed), options);
    } catch (const std::exception& e) {
      std::cout << MakeSuiteCase(i, seed).Label() << ": ERROR " << e.what() << "\n";
      v.label = MakeSuiteCase(i, seed).Label();
      verdicts.push_back(v);
      continue;
    }
    int worst = 0;
    for (int k = 1; k < kIdentifiable; ++k)
      if (std::abs(v.error[k]) > std::abs(v.error[worst])) worst = k;
    const std::string verdict = v.confidently_wrong ? "CONFIDENTLY WRONG (" + v.failed + ")"
                                : !v.right          ? "wrong (" + v.failed + ")"
                                : !v.rmse_ok        ? "right, RMSE high"
                                                    : "right";
    char line[512];
    std::snprintf(
        line, sizeof line,
        markdown ? "| %s | %s | %s %+.3f %% (floor %+.3f %%) | %.1f | %.3f | %.3f%s | %s | "
                   "%d | %.2f |\n"
                 : "%-44s %-22s worst %-5s %+8.3f %% (floor %+.3f %%, %.1f half-widths)"
                   "  RMSE/noise %.3f (estimated %.3f%s)  %s  warnings %d  %.2f s\n",
        v.label.c_str(), verdict.c_str(), IdentifiableNames()[worst].c_str(), 100 * v.error[worst],
        100 * v.floor_error[worst], v.half_widths[worst], v.rmse_over_noise,
        v.rmse_over_estimated_noise, v.intervals ? "" : ", no intervals",
        v.chosen_initial_state.c_str(), v.warnings, v.seconds);
    std::cout << line << std::flush;
    verdicts.push_back(v);
  }
  const SuiteSummary s = Summarize(verdicts);
  std::cout << (markdown ? "\n" : "") << "suite seed " << seed << ": " << s.right << "/" << s.cases
            << " right (" << 100.0 * s.right / std::max(s.cases, 1) << " %, need 95 %), "
            << s.confidently_wrong << " confidently wrong (need 0), " << s.rmse_failures
            << " right fits with RMSE > 1.05 x noise (need 0); fits " << s.seconds
            << " s: " << (s.Passed() ? "PASSED" : "FAILED") << "\n";
  return s.Passed() ? 0 : 1;
}
