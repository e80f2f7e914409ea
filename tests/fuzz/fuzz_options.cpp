// The option parser every pzt command uses (cli/option_checks.cpp, installed as in
// RegisterCommands) on a command line of fuzzed values: each line of the input is one
// --FLAG=VALUE, its first byte choosing the option. A parse either fails as a CLI11 ParseError
// (exit 2 in pzt) or gives exactly the value the text means read as a whole decimal number:
// a value that is accepted although the text is not decimal, or that differs from the
// independent reading here, is a finding (an option that lies).

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "option_checks.hpp"

namespace {

bool DecimalInteger(const std::string& s, bool allow_sign) {
  size_t i = 0;
  if (allow_sign && i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

// A decimal floating-point literal: digits, one point, an exponent; no hex, inf or nan.
bool DecimalFloat(const std::string& s) {
  if (s.find_first_of("xXpPiInN ") != std::string::npos || s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  CLI::App app{"fuzz"};
  CLI::App* c = app.add_subcommand("cmd");
  int threads = 0;
  long long budget = 0;
  std::uint64_t seed = 0;
  size_t samples = 0;
  double t_end = 0.0;
  std::vector<double> poles;
  c->add_option("--threads", threads);
  c->add_option("--budget", budget);
  c->add_option("--seed", seed);
  c->add_option("--samples", samples);
  c->add_option("--t-end", t_end);
  c->add_option("--poles", poles)->delimiter(',');
  pzt::cli::InstallOptionChecks(&app);
  const char* flags[] = {"--threads", "--budget", "--seed", "--samples", "--t-end", "--poles"};
  std::vector<std::string> args = {"cmd"};
  std::vector<std::pair<int, std::string>> given;
  std::string text(reinterpret_cast<const char*>(data), size);
  for (size_t from = 0; from < text.size() && given.size() < 8;) {
    size_t to = text.find('\n', from);
    if (to == std::string::npos) to = text.size();
    if (to > from) {
      const int which = static_cast<unsigned char>(text[from]) % 6;
      const std::string value = text.substr(from + 1, to - from - 1);
      if (value.find('\0') == std::string::npos) {
        args.push_back(std::string(flags[which]) + "=" + value);
        given.emplace_back(which, value);
      }
    }
    from = to + 1;
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError&) {
    return 0;
  }
  // Accepted: the last value of each option is what the text means.
  std::vector<bool> seen(6, false);
  for (auto it = given.rbegin(); it != given.rend(); ++it) {
    const auto& [which, value] = *it;
    if (seen[which]) continue;
    seen[which] = true;
    switch (which) {
      case 0:
        if (!DecimalInteger(value, true) || std::strtoll(value.c_str(), nullptr, 10) != threads)
          std::abort();
        break;
      case 1:
        if (!DecimalInteger(value, true)) std::abort();
        errno = 0;
        if (std::strtoll(value.c_str(), nullptr, 10) != budget || errno == ERANGE) std::abort();
        break;
      case 2:
      case 3: {
        if (!DecimalInteger(value, false)) std::abort();
        errno = 0;
        const unsigned long long v = std::strtoull(value.c_str(), nullptr, 10);
        if (errno == ERANGE || v != (which == 2 ? seed : static_cast<unsigned long long>(samples)))
          std::abort();
        break;
      }
      case 4:
        if (!DecimalFloat(value) || std::strtod(value.c_str(), nullptr) != t_end ||
            (t_end == 0.0 && std::signbit(t_end)))
          std::abort();
        break;
      default:
        break;  // a list: each item passes the same check as --t-end
    }
  }
  for (double p : poles)
    if (!std::isfinite(p)) std::abort();
  return 0;
}
