#pragma once
// Numbers as the exported files and the targets' notes write them.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace pzt::render {

// The shortest %g form that reads back to the same double; infinities become +-1e308.
inline std::string Num(double v) {
  if (std::isinf(v)) return v > 0 ? "1e308" : "-1e308";
  char buf[40];
  // The shortest form that reads back to the same double.
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace pzt::render
