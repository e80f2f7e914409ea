#include <algorithm>
#include <cctype>
#include <iostream>
#include <map>

#include "commands.hpp"
#include "option_checks.hpp"
#include "output_policy.hpp"
#include "pzt/core/errors.hpp"

namespace pzt::cli {

namespace {

std::map<const CLI::App*, std::function<void()>>& Actions() {
  static std::map<const CLI::App*, std::function<void()>> actions;
  return actions;
}

// Points std::cout at `target` while alive (nullptr: leaves it alone).
class RedirectCout {
 public:
  explicit RedirectCout(std::ostream* target)
      : saved_(target ? std::cout.rdbuf(target->rdbuf()) : nullptr) {}
  ~RedirectCout() {
    if (saved_) std::cout.rdbuf(saved_);
  }
  RedirectCout(const RedirectCout&) = delete;
  RedirectCout& operator=(const RedirectCout&) = delete;

 private:
  std::streambuf* saved_;
};

// A command line as a shell would take it back: values quoted where a shell would split them.
std::string ShellWord(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) ||
           std::string("_./:=,+-@%").find(c) != std::string::npos;
  });
  if (plain) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void SetAction(CLI::App* command, std::function<void()> action) {
  Actions()[command] = std::move(action);
}

void ForgetActions(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands({})) Actions().erase(sub);
}

void RunSelected(CLI::App& app, bool nested) {
  for (CLI::App* sub : app.get_subcommands()) {
    auto it = Actions().find(sub);
    if (it == Actions().end()) continue;
    for (CLI::App* c = sub; c; c = c->get_subcommands().empty() ? nullptr : c->get_subcommands()[0])
      CheckContradictions(c);
    OutputGuard guard(sub, nested);
    try {
      it->second();
    } catch (const InvalidArgument& e) {
      const std::string named = NameOptionsIn(sub, e.what());
      if (named == e.what()) throw;
      throw InvalidArgument(named);
    }
    guard.Commit();
  }
}

void RegisterCommands(CLI::App& app) {
  app.require_subcommand(1);
  RegisterSimulate(app);
  RegisterReproduce(app);
  RegisterIdentify(app);
  RegisterTune(app);
  RegisterExport(app);
  RegisterPipeline(app);
  RegisterBench(app);
  AddForceFlags(&app);
  InstallOptionChecks(&app);
}

std::string CommandLineText(const std::vector<std::string>& args) {
  std::string text = "pzt";
  for (const std::string& a : args) text += " " + ShellWord(a);
  return text;
}

void RunCommandLine(const std::vector<std::string>& args, std::ostream* out) {
  CLI::App app{"pzt"};
  RegisterCommands(app);
  struct Forget {  // the actions registered above die with `app`
    CLI::App& app;
    ~Forget() { ForgetActions(app); }
  } forget{app};
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // as CLI11 consumes them
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw InvalidArgument(CommandLineText(args) + ": " + e.what());
  }
  RedirectCout redirect(out);
  RunSelected(app, /*nested=*/true);
}

}  // namespace pzt::cli
