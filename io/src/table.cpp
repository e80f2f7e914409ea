#include "pzt/io/table.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include "mat_table.hpp"
#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"

namespace pzt {

namespace {

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Fields split at delimiter (' ': at runs of spaces and tabs), trimmed, "quoted" fields
// unquoted ("" inside is one quote; a delimiter inside is text).
std::vector<std::string> Split(const std::string& line, char delimiter) {
  std::vector<std::string> cells;
  if (delimiter == ' ') {
    std::istringstream in(line);
    std::string cell;
    while (in >> cell) cells.push_back(cell);
    return cells;
  }
  std::string cell;
  bool quoted = false, was_quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"' && Trim(cell).empty()) {
      quoted = was_quoted = true;
      cell.clear();
    } else if (c == delimiter) {
      cells.push_back(was_quoted ? cell : Trim(cell));
      cell.clear();
      was_quoted = false;
    } else if (!was_quoted || !std::isspace(static_cast<unsigned char>(c))) {
      cell += c;
    }
  }
  cells.push_back(was_quoted ? cell : Trim(cell));
  return cells;
}

// The fields of an unquoted line split at a delimiter other than spaces, trimmed, as views into
// the line (Split's cells, without a string per cell): false for a line with quotes or a
// delimiter of spaces, which Split reads.
bool SplitViews(std::string_view line, char delimiter, std::vector<std::string_view>* cells) {
  cells->clear();
  if (delimiter == ' ' || line.find('"') != std::string_view::npos) return false;
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  for (size_t start = 0;;) {
    const size_t end = std::min(line.find(delimiter, start), line.size());
    std::string_view cell = line.substr(start, end - start);
    while (!cell.empty() && space(cell.front())) cell.remove_prefix(1);
    while (!cell.empty() && space(cell.back())) cell.remove_suffix(1);
    cells->push_back(cell);
    if (end == line.size()) return true;
    start = end + 1;
  }
}

bool IsCommentLine(const std::string& trimmed) {
  return trimmed.empty() || trimmed[0] == '#' || trimmed[0] == '%' || trimmed[0] == ';';
}

// "0,5" -> "0.5" where the delimiter leaves the comma free to be a decimal one.
std::string DecimalPoint(const std::string& cell, char delimiter) {
  if (delimiter != ';' && delimiter != '\t') return cell;
  const size_t comma = cell.find(',');
  if (comma == std::string::npos || cell.find(',', comma + 1) != std::string::npos ||
      cell.find('.') != std::string::npos)
    return cell;
  std::string point = cell;
  point[comma] = '.';
  return point;
}

// Whether a cell reads as a number at all (NaN, Inf and 1e400 included), to tell a header line
// from a data line; the values themselves are read with ParseDouble.
bool LooksNumeric(const std::string& cell) {
  char* end = nullptr;
  std::strtod(cell.c_str(), &end);
  return !cell.empty() && end == cell.c_str() + cell.size();
}

// A tab where the tab-separated names hold spaces ("Time (ms)<TAB>Pos (um)"), then ';' and
// ','; otherwise any run of spaces and tabs separates fields (aligned columns of numbers).
char DetectDelimiter(const std::string& line) {
  if (line.find('\t') != std::string::npos) {
    const std::vector<std::string> words = Split(line, ' ');
    const bool header = !std::all_of(words.begin(), words.end(), [](const std::string& w) {
      return LooksNumeric(DecimalPoint(w, '\t'));
    });
    for (const std::string& cell : Split(line, '\t'))
      if (header && cell.find(' ') != std::string::npos) return '\t';
  }
  for (char d : {';', ','})
    if (line.find(d) != std::string::npos) return d;
  return ' ';
}

std::string ColumnLabel(const Table& t, size_t c) {
  std::string label = "column " + std::to_string(c + 1);
  if (c < t.header.size() && !t.header[c].empty()) label += " (" + Printable(t.header[c]) + ")";
  return label;
}

}  // namespace

Table ReadTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open the file for reading");
  std::string first_bytes(4096, '\0');
  in.read(&first_bytes[0], static_cast<std::streamsize>(first_bytes.size()));
  first_bytes.resize(static_cast<size_t>(in.gcount()));
  if (detail::IsMatFile(first_bytes)) return detail::ReadMatTable(path);
  if (const std::string problem = NotTextProblem(first_bytes); !problem.empty())
    throw InputError(path, 0, "", problem);
  in.clear();
  in.seekg(0);
  Table t;
  t.file = path;
  std::string raw;
  int line_number = 0;
  char delimiter = 0;
  size_t width = 0;
  std::vector<std::string_view> views;
  while (std::getline(in, raw)) {
    ++line_number;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    // A UTF-8 byte-order mark (Excel, Notepad) would glue itself to the first header name.
    if (line_number == 1 && raw.rfind("\xEF\xBB\xBF", 0) == 0) raw.erase(0, 3);
    if (raw.find('\0') != std::string::npos)
      throw InputError(path, line_number, "", "holds a NUL byte: not a text line");
    const std::string line = Trim(raw);
    if (IsCommentLine(line)) continue;
    if (delimiter == 0) delimiter = DetectDelimiter(line);
    // Data rows of plain numbers (the bulk of a long log) without a string per cell; anything
    // else (quotes, a decimal comma, a wrong field count, a bad number) by the general path.
    if (width > 0 && SplitViews(line, delimiter, &views) && views.size() == width) {
      const bool decimal_comma_possible = delimiter == ';' || delimiter == '\t';
      bool parsed = true;
      for (size_t c = 0; c < width && parsed; ++c) {
        double v = 0.0;
        parsed = !(decimal_comma_possible && views[c].find(',') != std::string_view::npos) &&
                 ParseDouble(views[c], &v).empty();
        if (parsed) t.columns[c].push_back(v);
      }
      if (parsed) {
        t.line_of_row.push_back(line_number);
        continue;
      }
      for (size_t c = 0; c < width; ++c)  // undo the row's cells read before the one that failed
        if (t.columns[c].size() > t.line_of_row.size()) t.columns[c].pop_back();
    }
    const std::vector<std::string> cells = Split(line, delimiter);
    if (width == 0) {
      width = cells.size();
      t.columns.assign(width, {});
      // A first line with any non-numeric cell is the header.
      const bool numeric = std::all_of(cells.begin(), cells.end(), [&](const std::string& c) {
        return LooksNumeric(DecimalPoint(c, delimiter));
      });
      if (!numeric) {
        t.header = cells;
        continue;
      }
      t.header.assign(width, "");
    }
    if (cells.size() != width)
      throw InputError(path, line_number, "",
                       "has " + std::to_string(cells.size()) + " fields where the first row has " +
                           std::to_string(width));
    for (size_t c = 0; c < width; ++c) {
      double v = 0.0;
      const std::string problem = ParseDouble(DecimalPoint(cells[c], delimiter), &v);
      if (!problem.empty()) throw InputError(path, line_number, ColumnLabel(t, c), problem);
      t.columns[c].push_back(v);
    }
    t.line_of_row.push_back(line_number);
  }
  if (t.rows() == 0) throw InputError(path, 0, "", "holds no data rows");
  return t;
}

ColumnName SplitColumnName(const std::string& name,
                           const std::function<bool(const std::string&)>& is_unit) {
  std::string lower;
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    const bool micro = i + 1 < name.size() && ((c == 0xC2 && name[i + 1] == '\xB5') ||
                                               (c == 0xCE && name[i + 1] == '\xBC'));
    if (micro) {
      lower += 'u';
      ++i;
    } else {
      lower += static_cast<char>(std::tolower(c));
    }
  }
  lower = Trim(lower);
  ColumnName out;
  const char close = lower.empty() ? '\0' : lower.back();
  if (close == ')' || close == ']') {
    const size_t open = lower.rfind(close == ')' ? '(' : '[');
    if (open != std::string::npos) {
      out.base = Trim(lower.substr(0, open));
      out.unit = Trim(lower.substr(open + 1, lower.size() - open - 2));
      out.bracketed = true;
      return out;
    }
  }
  const size_t cut = lower.rfind('_');
  if (cut != std::string::npos && is_unit(lower.substr(cut + 1))) {
    out.base = lower.substr(0, cut);
    out.unit = lower.substr(cut + 1);
    return out;
  }
  out.base = lower;
  return out;
}

int FindColumn(const Table& t, const std::string& key) {
  const size_t width = t.columns.size();
  if (!key.empty() && std::all_of(key.begin(), key.end(), ::isdigit)) {
    const long index = std::strtol(key.c_str(), nullptr, 10);
    if (index >= 1 && static_cast<size_t>(index) <= width) return static_cast<int>(index - 1);
    throw InputError(
        t.file, 0, key,
        "column index out of range; the file has " + std::to_string(width) + " columns");
  }
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), ::tolower);
    return s;
  };
  for (size_t c = 0; c < t.header.size(); ++c)
    if (lower(t.header[c]) == lower(key)) return static_cast<int>(c);
  std::string available;
  for (size_t c = 0; c < width; ++c) available += (c ? ", " : "") + ColumnLabel(t, c);
  throw InputError(t.file, 0, Printable(key), "no such column; available: " + available);
}

const std::map<std::string, SiUnit>& UnitsOf(const std::string& quantity) {
  static const std::map<std::string, std::map<std::string, SiUnit>> units = {
      {"time", {{"s", {1.0, "s"}}, {"ms", {1e-3, "s"}}, {"us", {1e-6, "s"}}}},
      {"input",
       {{"v", {1.0, "V"}},
        {"mv", {1e-3, "V"}},
        {"kv", {1e3, "V"}},
        {"n", {1.0, "N"}},
        {"mn", {1e-3, "N"}},
        {"kn", {1e3, "N"}}}},
      {"output",
       {{"m", {1.0, "m"}}, {"mm", {1e-3, "m"}}, {"um", {1e-6, "m"}}, {"nm", {1e-9, "m"}}}}};
  return units.at(quantity);
}

double TimeColumnFactor(const Table& t, int column) {
  if (column < 0 || static_cast<size_t>(column) >= t.header.size()) return 1.0;
  const auto& units = UnitsOf("time");
  const auto is_time_unit = [&](const std::string& u) { return units.count(u) > 0; };
  const ColumnName name = SplitColumnName(t.header[column], is_time_unit);
  if (name.unit.empty()) return 1.0;
  if (const auto it = units.find(name.unit); it != units.end()) return it->second.factor;
  throw InputError(t.file, 0, ColumnLabel(t, static_cast<size_t>(column)),
                   "declares the time unit '" + Printable(name.unit) + "'; pzt knows s, ms, us");
}

std::vector<double> TimeColumn_s(const Table& t, int column) {
  std::vector<double> time = t.columns.at(column);
  const double factor = TimeColumnFactor(t, column);
  for (double& v : time) v *= factor;
  return time;
}

std::string CsvText(const std::vector<std::string>& header,
                    const std::vector<const std::vector<double>*>& columns) {
  std::ostringstream out;
  out.precision(10);
  for (size_t c = 0; c < header.size(); ++c) out << (c ? "," : "") << header[c];
  out << "\n";
  const size_t rows = columns.empty() ? 0 : columns[0]->size();
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << (*columns[c])[r];
    out << "\n";
  }
  return out.str();
}

}  // namespace pzt
