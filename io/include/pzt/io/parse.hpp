#pragma once
// Strict reading of the numbers pzt takes from files and the command line, and quoting of what
// a user's file holds in a message. Every reader uses these: a number is the whole text or an
// error, never a numeric prefix with the rest dropped (std::stod("0.3x") is 0.3).

#include <cstdint>
#include <string>
#include <string_view>

namespace pzt {

// The whole of text as a finite double: no leading or trailing spaces, no junk after the
// number, not NaN or infinite, not beyond +-1.8e308 (1e400). Tiny values such as 1e-320
// (subnormal) are numbers. Returns "" and sets *value, or returns the problem as a phrase that
// quotes the text, "'0.3x' is not a number", "'1e400' is beyond the range of a double (about
// +-1.8e308)", for the caller to prefix with the file, line and field.
std::string ParseDouble(std::string_view text, double* value);
// The whole of text as a decimal integer in [min, max] (optional sign, digits only).
std::string ParseInteger(std::string_view text, long long* value, long long min = INT64_MIN,
                         long long max = INT64_MAX);
// The whole of text as an unsigned decimal integer (digits only, <= 2^64 - 1).
std::string ParseUnsigned(std::string_view text, std::uint64_t* value);

// Throwing forms for options: InvalidArgument("<what>: <problem>").
double ToDouble(std::string_view text, const std::string& what);
long long ToInteger(std::string_view text, const std::string& what, long long min = INT64_MIN,
                    long long max = INT64_MAX);

// raw as it can be shown on a terminal: control characters (NUL, ESC, CR, ...) and bytes that
// are not UTF-8 become \xNN escapes (\t, \n, \r as such), at most max_bytes of the input are
// shown, then "...". Quote file content with this, never raw.
std::string Printable(std::string_view raw, size_t max_bytes = 80);

// "" when the first bytes of a file look like text; otherwise why not (a UTF-16 byte-order
// mark, NUL bytes) with what to do about it. Readers check this before parsing, so that a UTF-16
// file is not reported as a puzzling syntax error.
std::string NotTextProblem(std::string_view first_bytes);

}  // namespace pzt
