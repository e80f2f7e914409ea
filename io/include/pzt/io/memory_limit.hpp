#pragma once
// A memory limit as a user gives it (`pzt identify --max-memory`, pzt.identify(max_memory=)):
// "available" (the memory available now, MemAvailable) or a size, and the check that refuses
// work beyond it before it starts, with a message that says how much and what to do.

#include <string>

namespace pzt {

// Bytes from "2G", "500M", "64k", "1.5GB" or a plain number (powers of 1024); InvalidArgument
// naming `option` for anything else.
double ParseBytes(const std::string& text, const std::string& option);
// MemAvailable of /proc/meminfo [bytes]; 0 when unknown.
double AvailableMemory_bytes();
// "1.23 GB", "456 MB".
std::string BytesText(double bytes);

// Throws InvalidArgument when `work` ("the fit of 1000000 samples") would take more than
// `max_memory` allows: work_bytes, plus held_bytes (inputs already in memory) against a given
// size; against "available", work_bytes alone (what is held is no longer available). `advice`
// ends the message. An unknown limit (no MemAvailable) refuses nothing.
void CheckMemoryLimit(const std::string& max_memory, const std::string& option,
                      const std::string& work, double work_bytes, double held_bytes,
                      const std::string& advice);

}  // namespace pzt
