#pragma once
// The built pzt program run with a command line (as a shell would split it): exit code and
// stdout with stderr.

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace pzt::test_support {

struct PztResult {
  int code;
  std::string out;
};

inline PztResult RunPzt(const std::string& args) {
  const std::string cmd = std::string(PZT_BINARY_DIR) + "/pzt " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = ::pclose(pipe);
  return {WEXITSTATUS(status), out};
}

}  // namespace pzt::test_support
