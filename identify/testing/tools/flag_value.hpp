#pragma once
// The suite tools' command lines: the value after a flag.

#include <string>

#include "pzt/core/errors.hpp"

namespace pzt::identify {

// argv[*i + 1], the value of the flag argv[*i], and *i moved onto it; InvalidArgument naming
// the flag when the command line ends first.
inline std::string FlagValue(int argc, char** argv, int* i) {
  if (*i + 1 >= argc) throw InvalidArgument(std::string(argv[*i]) + " needs a value");
  return argv[++*i];
}

}  // namespace pzt::identify
