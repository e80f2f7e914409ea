// The impairment suite of pzt identify (impairments.hpp), fit by fit:
//   pzt_identify_impairments [--draws N] [--seed S] [--only NAME,NAME,...] [--markdown] [--list]
// prints one line per fit, then per impairment how many fits were right / honest / confidently
// wrong / false alarms / near misses (a markdown table with --markdown), and the totals. Exit 0
// when no fit is confidently wrong and at most 2 % are false alarms, 1 otherwise, 2 on bad
// arguments.

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <glog/logging.h>

#include "pzt/core/errors.hpp"
#include "pzt/core/parse.hpp"
#include "pzt/identify/impairments.hpp"

namespace {

void Usage() {
  std::cerr << "usage: pzt_identify_impairments [--draws N] [--seed S] [--only NAME,...] "
               "[--markdown] [--list]\n";
}

std::vector<std::string> SplitCommas(const std::string& list) {
  std::vector<std::string> out;
  for (size_t pos = 0; pos <= list.size();) {
    const size_t comma = std::min(list.find(',', pos), list.size());
    out.push_back(list.substr(pos, comma - pos));
    pos = comma + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pzt::identify;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres' rank-deficiency notes: the verdicts say it
  int draws = 6;
  uint64_t seed = 1;
  bool markdown = false;
  std::vector<std::string> only = ImpairmentNames();
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw pzt::InvalidArgument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--draws")
        draws = static_cast<int>(pzt::ToInteger(next(), "--draws", 1, 1000));
      else if (a == "--seed")
        seed = static_cast<uint64_t>(pzt::ToInteger(next(), "--seed", 0));
      else if (a == "--only") {
        only = SplitCommas(next());
        for (const std::string& name : only) DescribeImpairment(name);  // throws if unknown
      } else if (a == "--markdown")
        markdown = true;
      else if (a == "--list") {
        for (const std::string& name : ImpairmentNames())
          std::cout << name << ": " << DescribeImpairment(name) << "\n";
        return 0;
      } else
        throw pzt::InvalidArgument("unknown argument '" + a + "'");
    }
  } catch (const std::exception& e) {
    std::cerr << "pzt_identify_impairments: error: " << e.what() << "\n";
    Usage();
    return 2;
  }
  struct Tally {
    int counts[5] = {0, 0, 0, 0, 0};
    double seconds = 0;
  };
  std::map<std::string, Tally> tallies;
  Tally total;
  for (const std::string& name : only) {
    for (int d = 0; d < draws; ++d) {
      const ImpairmentCase c = MakeImpairmentCase(name, d, seed);
      ImpairmentResult r;
      try {
        r = RunImpairment(c);
      } catch (const std::exception& e) {
        // No fit at all: the command refused the log, which is honest.
        std::cout << c.Label() << ": refused (" << e.what() << ")\n";
        r.verdict = ImpairmentVerdict::kHonest;
      }
      if (!r.label.empty()) {
        char line[600];
        std::snprintf(line, sizeof line,
                      "%-36s %-17s worst %-5s %+8.3f %% (%.1f simultaneous half-widths)  %s  "
                      "warnings %d  %.2f s%s%.160s\n",
                      r.label.c_str(), ImpairmentVerdictName(r.verdict).c_str(), r.worst.c_str(),
                      100 * r.worst_error, r.worst_half_widths,
                      r.intervals ? "intervals" : "no intervals", r.warnings, r.seconds,
                      r.warnings ? ": " : "", r.first_warning.c_str());
        std::cout << line << std::flush;
      }
      Tally& t = tallies[name];
      ++t.counts[int(r.verdict)];
      ++total.counts[int(r.verdict)];
      t.seconds += r.seconds;
      total.seconds += r.seconds;
    }
  }
  std::cout << "\n";
  if (markdown)
    std::cout << "| impairment | right | honest | confidently wrong | false alarm | near miss | s "
                 "per fit |\n|---|---|---|---|---|---|---|\n";
  for (const std::string& name : only) {
    const Tally& t = tallies[name];
    char line[300];
    std::snprintf(line, sizeof line,
                  markdown ? "| %s | %d | %d | %d | %d | %d | %.2f |\n"
                           : "%-18s right %d  honest %d  confidently wrong %d  false alarm %d  "
                             "near miss %d  %.2f s per fit\n",
                  name.c_str(), t.counts[0], t.counts[1], t.counts[2], t.counts[3], t.counts[4],
                  t.seconds / draws);
    std::cout << line;
  }
  const int fits = draws * static_cast<int>(only.size());
  const double false_alarm_percent = 100.0 * total.counts[3] / std::max(fits, 1);
  const bool passed = total.counts[2] == 0 && false_alarm_percent <= 2.0;
  std::cout << "\nimpairments seed " << seed << ", " << fits << " fits: " << total.counts[0]
            << " right, " << total.counts[1] << " honest, " << total.counts[2]
            << " confidently wrong (need 0), " << total.counts[3] << " false alarms ("
            << false_alarm_percent << " %, need <= 2 %), " << total.counts[4]
            << " near misses; fits " << total.seconds << " s: " << (passed ? "PASSED" : "FAILED")
            << "\n";
  return passed ? 0 : 1;
}
