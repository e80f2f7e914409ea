// Memory limits (memory_limit.hpp).

#include "pzt/io/memory_limit.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "pzt/core/errors.hpp"

namespace pzt {

// Bytes from "2G", "500M", "64k", "1.5GB" or a plain number (powers of 1024).
double ParseBytes(const std::string& text, const std::string& option) {
  size_t used = 0;
  double value = -1.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
  }
  std::string unit = text.substr(std::min(used, text.size()));
  if (!unit.empty() && (unit.back() == 'B' || unit.back() == 'b')) unit.pop_back();
  const std::string units = "kKmMgGtT";
  double factor = 1.0;
  if (unit.size() == 1 && units.find(unit[0]) != std::string::npos)
    factor = std::pow(1024.0, 1 + double(units.find(unit[0]) / 2));
  else if (!unit.empty())
    value = -1.0;
  if (!(value > 0) || !std::isfinite(value))
    throw InvalidArgument(option + " '" + text +
                          "': expected a size such as 2G, 500M or 800000000 (bytes), or "
                          "'available'");
  return value * factor;
}

// MemAvailable of /proc/meminfo [bytes]; 0 when unknown.
double AvailableMemory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double kib = 0.0;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return 0.0;
}

std::string BytesText(double bytes) {
  std::ostringstream out;
  out.precision(3);
  if (bytes >= 1024.0 * 1024 * 1024)
    out << bytes / (1024.0 * 1024 * 1024) << " GB";
  else
    out << bytes / (1024.0 * 1024) << " MB";
  return out.str();
}

void CheckMemoryLimit(const std::string& max_memory, const std::string& option,
                      const std::string& work, double work_bytes, double held_bytes,
                      const std::string& advice) {
  const bool available = max_memory == "available";
  const double limit = available ? AvailableMemory_bytes() : ParseBytes(max_memory, option);
  if (!(limit > 0)) return;  // unknown: nothing to check against
  const double need = available ? work_bytes : work_bytes + held_bytes;
  if (need <= limit) return;
  std::ostringstream why;
  why.precision(3);
  why << work << " would take about " << BytesText(need)
      << (available ? "" : " with the logs read (" + BytesText(held_bytes) + ")") << ", more than "
      << (available ? "the " + BytesText(limit) + " of memory available (MemAvailable)"
                    : option + " " + max_memory)
      << "; " << advice;
  throw InvalidArgument(why.str());
}

}  // namespace pzt
