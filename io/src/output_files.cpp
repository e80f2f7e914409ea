// The one way pzt writes an output file (docs/usage.md#outputs): the finished text goes to a
// temporary beside the target, created exclusively under a random name, and is renamed into
// place only when every file of the command is complete.
//
// - A symlink is followed: the file it points to is replaced, the link stays.
// - A character device or a FIFO (/dev/null, /dev/stdout, a named pipe with a reader), or any
//   file named through /dev/ or /proc/ (/dev/stdout redirected to a file), is written through,
//   never renamed over; a directory, socket or block device is refused.
// - The temporary (.NAME.tmp.PID.RANDOM) is opened with O_CREAT | O_EXCL | O_NOFOLLOW, so a file
//   or symlink planted at its name is never written through; a replaced file keeps its mode.
// - Temporaries of our naming left by a process that is gone (a kill, a power cut) are removed.

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"
#include "pzt/io/table.hpp"

namespace pzt {

namespace fs = std::filesystem;

namespace {

enum class TargetKind { kNew, kRegular, kWriteThrough };

struct Target {
  std::string given;  // as the user named it, for messages
  fs::path resolved;  // symlinks followed
  TargetKind kind = TargetKind::kNew;
  mode_t mode = 0;
  fs::path temporary;
};

[[noreturn]] void Refuse(const std::string& path, const std::string& problem) {
  throw InputError(Printable(path), 0, "", problem);
}

// The path with every symlink along it followed (the last component may not exist yet).
fs::path Resolve(const std::string& path) {
  fs::path p = fs::absolute(path);
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    const fs::file_status s = fs::symlink_status(p, ec);
    if (ec || !fs::is_symlink(s)) {
      const fs::path canonical = fs::weakly_canonical(p, ec);
      return ec ? p : canonical;
    }
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) return p;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  Refuse(path, "too many levels of symbolic links");
}

Target Classify(const std::string& path) {
  Target t;
  t.given = path;
  if (path.empty()) Refuse(path, "an output file needs a name");
  t.resolved = Resolve(path);
  struct stat st {};
  if (::stat(t.resolved.c_str(), &st) != 0) {
    if (errno != ENOENT)
      Refuse(path, std::string("cannot inspect the file: ") + std::strerror(errno));
    return t;
  }
  // /dev/stdout, /dev/fd/N, /proc/self/fd/N name an open file of this process (a shell's
  // redirection): written through, never replaced by a rename behind the shell's back.
  const bool names_a_descriptor = path.rfind("/dev/", 0) == 0 || path.rfind("/proc/", 0) == 0;
  if (S_ISREG(st.st_mode) && !names_a_descriptor) {
    t.kind = TargetKind::kRegular;
    t.mode = st.st_mode & 07777;
  } else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISREG(st.st_mode)) {
    t.kind = TargetKind::kWriteThrough;
  } else {
    Refuse(path, S_ISDIR(st.st_mode) ? "is a directory, not a file"
                                     : "is not a regular file (a socket or block device); "
                                       "refusing to replace it");
  }
  return t;
}

bool WriteAll(int fd, const std::string& contents) {
  size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

std::string RandomSuffix() {
  static const char kChars[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  std::random_device device;
  std::string s;
  for (int i = 0; i < 8; ++i) s += kChars[device() % (sizeof kChars - 1)];
  return s;
}

std::string TemporaryPrefix(const fs::path& target) {
  return "." + target.filename().string() + ".tmp.";
}

// Creates the temporary exclusively (never through a planted file or symlink); returns its fd.
int CreateTemporary(Target* t) {
  const fs::path dir = t->resolved.parent_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    t->temporary =
        dir / (TemporaryPrefix(t->resolved) + std::to_string(::getpid()) + "." + RandomSuffix());
    const int fd =
        ::open(t->temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST)
      Refuse(t->given, std::string("cannot write (") + std::strerror(errno) +
                           "; is the directory there and writable?)");
  }
  Refuse(t->given, "cannot create a temporary file beside it");
}

void WriteThrough(const Target& t, const std::string& contents) {
  // O_NONBLOCK: a FIFO with no reader is refused instead of waiting forever. O_APPEND: a file
  // behind /dev/stdout gets the text after what the shell's descriptor already wrote there.
  const int fd = ::open(t.given.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK | O_APPEND);
  if (fd < 0)
    Refuse(t.given, errno == ENXIO
                        ? "is a FIFO with no reader"
                        : std::string("cannot open for writing: ") + std::strerror(errno));
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  const bool ok = WriteAll(fd, contents);
  ::close(fd);
  if (!ok) Refuse(t.given, "write failed");
}

bool ProcessIsGone(const std::string& pid_text) {
  if (pid_text.empty() || pid_text.size() > 9 ||
      pid_text.find_first_not_of("0123456789") != std::string::npos)
    return false;
  const long pid = std::stol(pid_text);
  return pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

void RemoveStaleTemporaries(const std::string& target) {
  const fs::path resolved = Resolve(target);
  const std::string prefix = TemporaryPrefix(resolved);
  std::error_code ec;
  fs::directory_iterator it(resolved.parent_path(), ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    // .NAME.tmp.PID (before random names), .NAME.tmp.PID.RANDOM, or .NAME.tmp.PID.RANDOM.png
    const std::string rest = name.substr(prefix.size());
    if (!ProcessIsGone(rest.substr(0, rest.find('.')))) continue;
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || st.st_uid != ::geteuid()) continue;
    std::error_code ignored;
    if (S_ISREG(st.st_mode)) fs::remove(it->path(), ignored);
    if (S_ISDIR(st.st_mode)) fs::remove_all(it->path(), ignored);
  }
}

std::string CreateTemporaryDirectoryBeside(const std::string& target) {
  const fs::path resolved = Resolve(target);
  RemoveStaleTemporaries(target);
  std::string templ = (resolved.parent_path() /
                       (TemporaryPrefix(resolved) + std::to_string(::getpid()) + ".XXXXXX"))
                          .string();
  if (::mkdtemp(&templ[0]) == nullptr)
    Refuse(target, std::string("cannot write (") + std::strerror(errno) +
                       "; is the directory there and writable?)");
  return templ;
}

void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<Target> targets;
  std::set<fs::path> seen;
  for (const auto& file : files) {
    targets.push_back(Classify(file.first));
    if (!seen.insert(targets.back().resolved).second)
      Refuse(file.first, "is named twice as an output of the same command");
  }
  const auto remove_temporaries = [&] {
    std::error_code ignored;
    for (const Target& t : targets)
      if (!t.temporary.empty()) fs::remove(t.temporary, ignored);
  };
  // Every file is written in full before any is moved into place.
  for (size_t i = 0; i < files.size(); ++i) {
    Target& t = targets[i];
    if (t.kind == TargetKind::kWriteThrough) continue;
    RemoveStaleTemporaries(t.given);
    int fd = -1;
    try {
      fd = CreateTemporary(&t);
    } catch (...) {
      remove_temporaries();
      throw;
    }
    if (t.kind == TargetKind::kRegular) ::fchmod(fd, t.mode);
    const bool ok = WriteAll(fd, files[i].second) && ::fsync(fd) == 0;
    ::close(fd);
    if (!ok) {
      remove_temporaries();
      Refuse(t.given, "write failed (disk full?)");
    }
  }
  for (const Target& t : targets) {
    if (t.kind == TargetKind::kWriteThrough) continue;
    if (::rename(t.temporary.c_str(), t.resolved.c_str()) != 0) {
      remove_temporaries();
      Refuse(t.given,
             std::string("cannot move the finished file into place: ") + std::strerror(errno));
    }
  }
  for (size_t i = 0; i < files.size(); ++i)
    if (targets[i].kind == TargetKind::kWriteThrough) WriteThrough(targets[i], files[i].second);
}

void CreateOutputDirectory(const std::string& dir, const std::string& option) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InvalidArgument(option + " '" + Printable(dir) + "' is a file, not a directory");
  fs::create_directories(dir, ec);
  if (ec)
    throw InvalidArgument(option + " '" + Printable(dir) + "': cannot create the directory (" +
                          ec.message() + ")");
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  WriteFilesAtomically({{path, contents}});
}

void WriteCsvAtomically(const std::string& path, const std::vector<std::string>& header,
                        const std::vector<const std::vector<double>*>& columns) {
  WriteFileAtomically(path, CsvText(header, columns));
}

}  // namespace pzt
