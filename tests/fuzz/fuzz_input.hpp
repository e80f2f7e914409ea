#pragma once
// The readers under fuzz take a path, as pzt's commands do: each input is written to one file
// per process (in TMPDIR, /tmp by default) and read back from there.

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace pzt::fuzz {

inline std::string WriteInput(const uint8_t* data, size_t size, const char* suffix) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string path =
      std::string(tmp ? tmp : "/tmp") + "/pzt_fuzz_" + std::to_string(::getpid()) + suffix;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// A reader's contract on bad input: an exception pzt's CLI turns into exit code 2. Anything
// else (another exception type, a crash, a sanitizer report) is a finding.
#define PZT_FUZZ_EXPECT_USER_ERRORS(statement) \
  try {                                        \
    statement;                                 \
  } catch (const ::pzt::InputError&) {         \
  } catch (const ::pzt::InvalidArgument&) {    \
  }

}  // namespace pzt::fuzz
