// The impairment suite of pzt identify (impairments.hpp), fit by fit:
//   pzt_identify_impairments [--draws N] [--seed S] [--only NAME,NAME,...] [--markdown] [--list]
//                            [--tests] [--coverage DRAWS]
// (--tests: each fit's misfit tests and noise model too; --coverage DRAWS: instead, per
// impairment, how often the intervals of DRAWS fits from the truth contain it, and the RMS of
// the z-scores; with --tests, each fit's z-scores)
// prints one line per fit, then per impairment how many fits were right / honest / confidently
// wrong / false alarms / near misses (a markdown table with --markdown), and the totals. Exit 0
// when no fit is confidently wrong and at most 2 % are false alarms, 1 otherwise, 2 on bad
// arguments.

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <glog/logging.h>

#include "flag_value.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/identify/testing/impairments.hpp"
#include "pzt/io/parse.hpp"

namespace {

void Usage() {
  std::cerr << "usage: pzt_identify_impairments [--draws N] [--seed S] [--only NAME,...] "
               "[--markdown] [--list] [--tests] [--coverage DRAWS]\n";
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

// Per impairment: of the fits from the truth with intervals, how many contain the truth
// (marginal ci95 / simultaneous), per parameter and all six; then the totals.
int PrintCoverage(const std::vector<std::string>& names, int draws, uint64_t seed, bool each) {
  using namespace pzt::identify;
  int intervals = 0, marginal = 0, simultaneous = 0, all_marginal = 0, all_simultaneous = 0;
  int fits = 0;
  for (const std::string& name : names) {
    const CoverageCount n = MeasureImpairmentCoverage(name, draws, seed);
    std::cout << name << ": " << n.with_intervals << "/" << n.draws
              << " fits from the truth with intervals; containing the truth "
                 "(marginal/simultaneous):";
    for (int k = 0; k < kIdentifiable; ++k) {
      std::cout << " " << IdentifiableNames()[k] << " " << n.marginal[k] << "/"
                << n.simultaneous[k];
      marginal += n.marginal[k];
      simultaneous += n.simultaneous[k];
    }
    std::cout << "; all six " << n.all_marginal << "/" << n.all_simultaneous << "; RMS z";
    for (int k = 0; k < kIdentifiable; ++k) {
      double sum = 0;
      int count = 0;
      for (const auto& z : n.z)
        if (std::isfinite(z[size_t(k)])) sum += z[size_t(k)] * z[size_t(k)], ++count;
      std::printf(" %.2f", std::sqrt(sum / std::max(count, 1)));
    }
    std::cout << "\n";
    for (size_t f = 0; each && f < n.z.size(); ++f) {
      std::cout << "  z";
      for (const double z : n.z[f]) std::printf(" %+6.2f", z);
      std::cout << "\n";
    }
    std::cout << std::flush;
    intervals += n.with_intervals;
    fits += n.draws;
    all_marginal += n.all_marginal;
    all_simultaneous += n.all_simultaneous;
  }
  const double per = kIdentifiable * std::max(intervals, 1);
  std::cout << "coverage over " << intervals << " fits with intervals (" << fits
            << " fits): marginal ci95 " << 100.0 * marginal / per
            << " % of the intervals (nominal 95 %), all six "
            << 100.0 * all_marginal / std::max(intervals, 1) << " %; simultaneous "
            << 100.0 * simultaneous / per << " %, all six "
            << 100.0 * all_simultaneous / std::max(intervals, 1) << " % (nominal >= 95 %)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pzt::identify;
  FLAGS_minloglevel = google::GLOG_FATAL;  // Ceres' rank-deficiency notes: the verdicts say it
  int draws = 6;
  uint64_t seed = 1;
  bool markdown = false, tests = false;
  int coverage = 0;
  std::vector<std::string> only = ImpairmentNames();
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&] { return FlagValue(argc, argv, &i); };
      if (a == "--draws")
        draws = static_cast<int>(pzt::ToInteger(next(), "--draws", 1, 1000));
      else if (a == "--seed")
        seed = static_cast<uint64_t>(pzt::ToInteger(next(), "--seed", 0));
      else if (a == "--only") {
        only = SplitCommas(next());
        for (const std::string& name : only) DescribeImpairment(name);  // throws if unknown
      } else if (a == "--markdown")
        markdown = true;
      else if (a == "--coverage")
        coverage = static_cast<int>(pzt::ToInteger(next(), "--coverage", 1, 100000));
      else if (a == "--tests")
        tests = true;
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
  if (coverage > 0) return PrintCoverage(only, coverage, seed, tests);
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
        char line[1200];
        std::snprintf(line, sizeof line,
                      "%-36s %-17s worst %-5s %+8.3f %% (%.1f simultaneous half-widths)  %s  "
                      "warnings %d  %.2f s%s%.700s\n",
                      r.label.c_str(), ImpairmentVerdictName(r.verdict).c_str(), r.worst.c_str(),
                      100 * r.worst_error, r.worst_half_widths,
                      r.intervals ? "intervals" : "no intervals", r.warnings, r.seconds,
                      r.warnings ? ": " : "", r.first_warning.c_str());
        std::cout << line;
        if (tests) std::cout << "    tests: " << r.tests << "\n";
        std::cout << std::flush;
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
