#pragma once
// Numeric tables from the files labs write: text logs (CSV, semicolon, tab or whitespace
// separated, with or without a header line, '#', '%' and ';' comment lines, quoted fields,
// decimal commas beside semicolon or tab delimiters) and MATLAB .mat files (v5, v7, v7.3).

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "pzt/io/table_data.hpp"

namespace pzt {

// Throws InputError naming the file, line and column for an empty file, ragged rows,
// non-numeric cells and NaN or Inf values.
//
// Delimiter, from the first line that is not a comment: a tab where a tab-separated name holds
// a space ("Time (ms)<TAB>Pos (um)"), else ';', else ',', else runs of spaces and tabs. With
// ';' or tab delimiters a comma is a decimal comma ("0,5"). Fields may be "quoted".
//
// A .mat file (by its 128-byte header, read with libmatio) gives one column per real numeric
// vector variable, named by the variable (an N x k matrix gives name_1 .. name_k), of the
// length most of them share; scalars, text and other lengths are left out. Its "lines" are
// 1-based row numbers.
Table ReadTable(const std::string& path);

// A column name and the unit written in it, lower-cased, micro signs (U+00B5, U+03BC) read as
// 'u': "Time (ms)" and "time [ms]" -> {"time", "ms", true}; "t_ms" -> {"t", "ms", false} when
// is_unit("ms"), else {"t_ms", "", false} (so that "u_in" stays a name).
struct ColumnName {
  std::string base, unit;
  bool bracketed = false;  // the unit was in brackets: it is one, known or not
};
ColumnName SplitColumnName(const std::string& name,
                           const std::function<bool(const std::string&)>& is_unit);

// A column by header name (case-insensitive) or 1-based index ("5"). Throws InputError that
// lists the available columns.
int FindColumn(const Table& table, const std::string& name_or_index);

// The units pzt reads in column names (SplitColumnName) and in unit options, one table for
// every reader, by quantity: "time" (s, ms, us), "input" (V, mV, kV for the piezo stage's
// voltage; N, mN, kN for the oscillator's force) and "output" (m, mm, um, nm); lower-case name
// to the factor to SI and the SI unit it converts to (which quantity the column holds).
// std::out_of_range for another quantity.
struct SiUnit {
  double factor;
  const char* si;
};
const std::map<std::string, SiUnit>& UnitsOf(const std::string& quantity);

// The factor to seconds of a time column, from the unit in its name as `pzt identify` reads it
// (SplitColumnName): t_ms or "Time (ms)" 1e-3, us 1e-6, s or none 1; another declared unit
// is an InputError.
double TimeColumnFactor(const Table& table, int column);
// The time column converted to seconds.
std::vector<double> TimeColumn_s(const Table& table, int column);

// Output files (io/src/output_files.cpp, docs/usage.md#outputs): written in full to a temporary
// beside the target (exclusive, no-follow creation under a random name), then renamed into place.
// A symlink's target is replaced; a character device or FIFO is written through; a directory,
// socket or block device is refused (InputError naming the path).

// Writes a CSV atomically.
void WriteCsvAtomically(const std::string& path, const std::vector<std::string>& header,
                        const std::vector<const std::vector<double>*>& columns);

// Writes text atomically (same scheme).
void WriteFileAtomically(const std::string& path, const std::string& contents);

// Writes several files all or nothing: every one to its temporary file first, then all renamed
// into place; a failed write leaves none of them (use it for a command's outputs, e.g. a trace
// and its JSON summary).
void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& path_contents);

// Creates dir and its parents for a command's outputs. A file in the way, or a directory that
// cannot be made, is an InvalidArgument naming `option` ("--report 'out' is a file, not a
// directory"). Commands call it before their long work, not after.
void CreateOutputDirectory(const std::string& dir, const std::string& option);

// Removes temporaries of our naming beside `target` (.NAME.tmp.PID...) whose process is gone and
// which belong to this user: what a kill left behind. Called by every write.
void RemoveStaleTemporaries(const std::string& target);

// A fresh private directory (mode 0700, random name of our temporary naming) beside `target`, for
// a tool that writes by name (gnuplot); the caller removes it.
std::string CreateTemporaryDirectoryBeside(const std::string& target);

// The CSV text WriteCsvAtomically writes.
std::string CsvText(const std::vector<std::string>& header,
                    const std::vector<const std::vector<double>*>& columns);

}  // namespace pzt
