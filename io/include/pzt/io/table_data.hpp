#pragma once
// A log as every table reader returns it (text and CSV in table.cpp, MATLAB .mat in
// mat_table.cpp): named columns and the file line of each row, for located messages.

#include <string>
#include <vector>

namespace pzt {

struct Table {
  std::string file;
  std::vector<std::string> header;           // empty names when the file has no header
  std::vector<std::vector<double>> columns;  // columns[c][row]
  std::vector<int> line_of_row;              // 1-based file line of every row
  size_t rows() const { return line_of_row.size(); }
};

}  // namespace pzt
