// The output writer (io/src/output_files.cpp): what it replaces, what it writes through, and
// that no file planted beside the target is ever written through.

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"
#include "support/scratch_dir.hpp"

namespace pzt {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const std::string& path) {
  std::stringstream s;
  s << std::ifstream(path, std::ios::binary).rdbuf();
  return s.str();
}

// A process id that is certainly not running: a child that has exited and been reaped.
pid_t DeadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

int Entries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += !e.path().empty();
  return n;
}

using io_OutputFiles = test_support::ScratchDirTest;

TEST_F(io_OutputFiles, ASymlinkKeepsPointingAtTheReplacedFileWhichKeepsItsMode) {
  Write("target.txt", "old");
  ASSERT_EQ(::chmod(Path("target.txt").c_str(), 0640), 0);
  fs::create_symlink("target.txt", Path("link.txt"));
  WriteFileAtomically(Path("link.txt"), "new");
  EXPECT_TRUE(fs::is_symlink(Path("link.txt")));
  EXPECT_EQ(Slurp(Path("target.txt")), "new");
  struct stat st {};
  ASSERT_EQ(::stat(Path("target.txt").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0640u);
  EXPECT_EQ(Entries(dir_), 2) << "a temporary was left";
}

TEST_F(io_OutputFiles, AFifoIsWrittenThroughAndADirectoryRefused) {
  ASSERT_EQ(::mkfifo(Path("fifo").c_str(), 0600), 0);
  EXPECT_THROW(WriteFileAtomically(Path("fifo"), "x"), InputError);  // no reader: refused
  std::string received;
  std::thread reader([&] { received = Slurp(Path("fifo")); });
  // The reader may not have opened the FIFO yet: retry until it has.
  for (int attempt = 0;; ++attempt) {
    try {
      WriteFileAtomically(Path("fifo"), "through the pipe");
      break;
    } catch (const InputError&) {
      ASSERT_LT(attempt, 500);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  EXPECT_TRUE(fs::is_fifo(Path("fifo")));
  WriteFileAtomically("/dev/null", "x");  // a device: written through, never renamed over
  fs::create_directory(Path("d"));
  EXPECT_THROW(WriteFileAtomically(Path("d"), "x"), InputError);
  EXPECT_TRUE(fs::is_directory(Path("d")));
}

TEST_F(io_OutputFiles, PlantedTemporariesAreNotFollowedAndStaleOnesAreRemoved) {
  Write("victim.txt", "precious");
  // Where a writer of the old naming (.NAME.tmp.PID) would have written.
  fs::create_symlink(Path("victim.txt"), Path(".out.csv.tmp." + std::to_string(::getpid())));
  const std::string stale = Path(".out.csv.tmp." + std::to_string(DeadPid()) + ".abcdefgh");
  Write(stale.substr(dir_.string().size() + 1), "left by a kill");
  const std::string live = Path(".out.csv.tmp." + std::to_string(::getppid()) + ".abcdefgh");
  Write(live.substr(dir_.string().size() + 1), "a running writer's");
  WriteFileAtomically(Path("out.csv"), "result");
  EXPECT_EQ(Slurp(Path("out.csv")), "result");
  EXPECT_EQ(Slurp(Path("victim.txt")), "precious");
  EXPECT_FALSE(fs::exists(stale)) << "a stale temporary was kept";
  EXPECT_TRUE(fs::exists(live)) << "a live writer's temporary was removed";
  // The planted symlink names our own, living, pid: not ours to remove.
  EXPECT_TRUE(fs::is_symlink(Path(".out.csv.tmp." + std::to_string(::getpid()))));
}

TEST_F(io_OutputFiles, AllOrNothingAndNoNameTwice) {
  EXPECT_THROW(WriteFilesAtomically({{Path("a"), "1"}, {Path("no/such/dir/b"), "2"}}), InputError);
  EXPECT_EQ(Entries(dir_), 0);
  EXPECT_THROW(WriteFilesAtomically({{Path("a"), "1"}, {Path("./a"), "2"}}), InputError);
  EXPECT_EQ(Entries(dir_), 0);
}

// pzt ... --out /dev/stdout > trace.csv: the file the shell opened is written through its
// descriptor, not replaced by a rename (which would leave the shell writing to a deleted file).
TEST_F(io_OutputFiles, AFileNamedThroughDevFdIsWrittenThrough) {
  const std::string path = Path("redirected.csv");
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ASSERT_GE(fd, 0);
  struct stat before {};
  ASSERT_EQ(::fstat(fd, &before), 0);
  WriteFileAtomically("/dev/fd/" + std::to_string(fd), "through the descriptor");
  struct stat after {};
  ASSERT_EQ(::stat(path.c_str(), &after), 0);
  ::close(fd);
  EXPECT_EQ(after.st_ino, before.st_ino) << "the file was replaced, not written through";
  EXPECT_EQ(Slurp(path), "through the descriptor");
}

}  // namespace
}  // namespace pzt
