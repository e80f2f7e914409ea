#include <map>

#include "commands.hpp"

namespace pzt::cli {

namespace {
std::map<const CLI::App*, std::function<void()>>& Actions() {
  static std::map<const CLI::App*, std::function<void()>> actions;
  return actions;
}
}  // namespace

void SetAction(CLI::App* command, std::function<void()> action) {
  Actions()[command] = std::move(action);
}

void RunSelected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    auto it = Actions().find(sub);
    if (it != Actions().end()) it->second();
  }
}

}  // namespace pzt::cli
