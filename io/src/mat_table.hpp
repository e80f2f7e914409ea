#pragma once
// MATLAB .mat files as tables (internal to table.cpp's ReadTable), read with libmatio.

#include <string>

#include "pzt/io/table_data.hpp"

namespace pzt::detail {

// Whether the file's first bytes are a MAT-file header ("MATLAB 5.0 MAT-file", "MATLAB 7.3
// MAT-file", ...).
bool IsMatFile(const std::string& first_bytes);

// The real numeric vector variables of the length most of them share, one column each (an
// N x k matrix gives name_1 .. name_k); throws InputError when there is none.
Table ReadMatTable(const std::string& path);

}  // namespace pzt::detail
