// One output policy for every command (docs/usage.md#outputs), applied after parsing and before
// the command runs, so that no command can forget it:
// - an output file that exists is replaced only with --force (every command that writes a file
//   has the flag); a device or FIFO (/dev/null) is written through and needs none;
// - an output is never an input of the same run (identify log.csv --out log.csv), --force or
//   not, nor two outputs the same file;
// - an output directory that holds files needs --force (bench directories are resumed: exempt);
// - an output directory the command created is removed again when the command fails before
//   writing anything into it.
// The writer itself (io/src/output_files.cpp) handles symlinks, devices and temporaries.

#include "output_policy.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::cli {

namespace {

namespace fs = std::filesystem;

enum class Kind { kFile, kDirectory, kResumedDirectory };

struct OutputOption {
  const char* command;  // the command's path below pzt, "bench merge"
  const char* flag;
  Kind kind;
};

// Every option that names something a command writes.
constexpr OutputOption kOutputs[] = {
    {"simulate", "--out", Kind::kFile},
    {"simulate", "--json", Kind::kFile},
    {"identify", "--out", Kind::kFile},
    {"identify", "--report", Kind::kDirectory},
    {"tune", "--out", Kind::kFile},
    {"tune-thesis", "--json", Kind::kFile},
    {"reproduce", "--json", Kind::kFile},
    {"reproduce", "--out", Kind::kDirectory},
    {"export", "--out", Kind::kFile},
    {"export", "--verification", Kind::kFile},
    {"pipeline", "--out", Kind::kDirectory},
    {"bench", "--out", Kind::kResumedDirectory},
    {"bench merge", "--out", Kind::kResumedDirectory},
    {"bench best", "--out", Kind::kFile},
};

std::string CommandPath(const CLI::App* command) {
  std::string path = command->get_name();
  for (const CLI::App* p = command->get_parent(); p && p->get_parent(); p = p->get_parent())
    path = p->get_name() + " " + path;
  return path;
}

std::vector<std::pair<CLI::Option*, Kind>> OutputsOf(CLI::App* command) {
  std::vector<std::pair<CLI::Option*, Kind>> outputs;
  const std::string path = CommandPath(command);
  for (const OutputOption& o : kOutputs)
    if (path == o.command)
      if (CLI::Option* option = command->get_option_no_throw(o.flag))
        outputs.emplace_back(option, o.kind);
  return outputs;
}

// A file --force protects: a regular file not named through /dev/ or /proc/ (/dev/stdout
// redirected by the shell is written through, output_files.cpp).
bool IsReplaceableFile(const std::string& path) {
  if (path.rfind("/dev/", 0) == 0 || path.rfind("/proc/", 0) == 0) return false;
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

bool HoldsFiles(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && !fs::is_empty(dir, ec);
}

std::string Quoted(const std::string& path) { return "'" + Printable(path) + "'"; }

void CheckCommand(CLI::App* command, bool nested, std::vector<std::string>* created_dirs) {
  const auto outputs = OutputsOf(command);
  if (outputs.empty()) return;
  const CLI::Option* force_option = command->get_option_no_throw("--force");
  const bool force = nested || (force_option && force_option->count() > 0);
  std::vector<std::pair<std::string, std::string>> files;  // (flag, path) of outputs given
  for (const auto& [option, kind] : outputs) {
    if (option->count() == 0 || option->results().empty()) continue;
    const std::string path = option->results().back();
    if (path.empty()) throw InvalidArgument(option->get_name() + " is empty: give a path");
    if (kind == Kind::kFile) {
      files.emplace_back(option->get_name(), path);
      if (!force && IsReplaceableFile(path))
        throw InvalidArgument(option->get_name() + " " + Quoted(path) +
                              " exists; pass --force to replace it");
      continue;
    }
    std::error_code ec;
    if (kind == Kind::kDirectory && !force && HoldsFiles(path))
      throw InvalidArgument(option->get_name() + " " + Quoted(path) +
                            " holds files already; pass --force to write into it");
    if (!fs::exists(path, ec)) {
      // Its first missing ancestor: what to remove if the command fails with nothing written.
      fs::path first_missing = fs::absolute(path);
      while (first_missing.has_parent_path() && !fs::exists(first_missing.parent_path(), ec) &&
             first_missing.parent_path() != first_missing)
        first_missing = first_missing.parent_path();
      created_dirs->push_back(first_missing.string());
    }
  }
  for (size_t i = 0; i < files.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (SameFile(files[i].second, files[j].second) || files[i].second == files[j].second)
        throw InvalidArgument(files[j].first + " and " + files[i].first + " name the same file " +
                              Quoted(files[i].second));
  // Every other value of the command that names an existing file is an input of this run.
  for (const CLI::Option* option : command->get_options()) {
    bool is_output = false;
    for (const auto& o : outputs) is_output |= o.first == option;
    if (is_output) continue;
    for (const std::string& value : option->results())
      for (const auto& [flag, path] : files)
        if (SameFile(value, path))
          throw InvalidArgument(flag + " " + Quoted(path) + " is also an input of this run (" +
                                (option->get_name().empty() ? "a log" : option->get_name()) + " " +
                                Quoted(value) + "); write the output to another file");
  }
}

}  // namespace

void AddForceFlags(CLI::App* app) {
  for (CLI::App* sub : app->get_subcommands({})) {
    bool writes_files = false;
    for (const auto& output : OutputsOf(sub))
      writes_files |= output.second != Kind::kResumedDirectory;
    if (writes_files && !sub->get_option_no_throw("--force"))
      sub->add_flag("--force", "Replace output files that exist (never an input of the run)");
    AddForceFlags(sub);
  }
}

OutputGuard::OutputGuard(CLI::App* command, bool nested) {
  for (CLI::App* c = command; c;
       c = c->get_subcommands().empty() ? nullptr : c->get_subcommands().front())
    CheckCommand(c, nested, &created_dirs_);
}

OutputGuard::~OutputGuard() {
  if (committed_) return;
  // Only directories the failed command left empty: never a file it or anyone else wrote.
  const auto holds_only_directories = [](const std::string& dir) {
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
      if (!it->is_directory(ec)) return false;
    return !ec;
  };
  for (const std::string& dir : created_dirs_) {
    std::error_code ec;
    if (fs::is_directory(dir, ec) && holds_only_directories(dir)) fs::remove_all(dir, ec);
  }
}

}  // namespace pzt::cli
