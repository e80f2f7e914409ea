#pragma once
// The C header's real consumers: a main.c compiled as C99 (gcc) and as C++17 (g++) with every
// warning an error, each run with its output kept, for the tests to read back.

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace pzt::test_support {

// dir/main.c: pzt_init, then n calls of pzt_step(setpoint r, measured y), r and y given as C
// expressions of the sample index k and of t (its own C expression of k), each command
// printed to 17 digits.
inline void WriteStepLoopMain(const std::filesystem::path& dir, int n, const std::string& t,
                              const std::string& r, const std::string& y) {
  std::ofstream((dir / "main.c").string())
      << "#include <math.h>\n#include <stdio.h>\n#include \"pzt_controller.h\"\n"
      << "int main(void) {\n  pzt_state s;\n  int k;\n  pzt_init(&s);\n"
      << "  for (k = 0; k < " << n << "; ++k) {\n"
      << "    double t = " << t << ";\n"
      << "    double r = " << r << ";\n"
      << "    double y = " << y << ";\n"
      << "    printf(\"%.17g\\n\", pzt_step(&s, r, y));\n  }\n  return 0;\n}\n";
}

// Compiles dir/main.c both ways (the header beside it) and runs each; returns the paths of
// their outputs (c99.out, cxx17.out), or an empty list when a compile or run failed.
inline std::vector<std::string> CompileAndRunAsC99AndCxx17(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  auto path = [&](const std::string& name) { return (dir / name).string(); };
  auto shell = [](const std::string& cmd) {
    return std::system((cmd + " >/dev/null 2>&1").c_str());
  };
  fs::copy_file(path("main.c"), path("main.cpp"), fs::copy_options::overwrite_existing);
  const std::string flags = " -Wall -Wextra -Werror -pedantic -I" + dir.string();
  if (shell("gcc -std=c99" + flags + " " + path("main.c") + " -o " + path("c99") + " -lm") != 0 ||
      shell("g++ -std=c++17" + flags + " " + path("main.cpp") + " -o " + path("cxx17")) != 0)
    return {};
  std::vector<std::string> outputs;
  for (const char* binary : {"c99", "cxx17"}) {
    const std::string out = path(std::string(binary) + ".out");
    if (std::system((path(binary) + " > " + out).c_str()) != 0) return {};
    outputs.push_back(out);
  }
  return outputs;
}

}  // namespace pzt::test_support
