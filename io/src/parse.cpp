#include "pzt/io/parse.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pzt/core/errors.hpp"

namespace pzt {

namespace {

std::string Quoted(std::string_view text) { return "'" + Printable(text) + "'"; }

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Common checks before strtod/strtoull see the text: empty, spaces, embedded NUL.
std::string Shape(std::string_view text, const char* what) {
  if (text.empty()) return "an empty value is not " + std::string(what);
  if (IsSpace(text.front()) || IsSpace(text.back()))
    return Quoted(text) + " has spaces around the number";
  if (text.find('\0') != std::string_view::npos) return Quoted(text) + " is not " + what;
  return "";
}

// Length of the UTF-8 sequence starting at s[i], or 0 when it is not one.
size_t Utf8Length(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  size_t n = 0;
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF)
    n = 3;
  else if (c >= 0xF0 && c <= 0xF4)
    n = 4;
  else
    return 0;
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  return n;
}

}  // namespace

std::string ParseDouble(std::string_view text, double* value) {
  if (std::string problem = Shape(text, "a number"); !problem.empty()) return problem;
  // A plain finite decimal number by from_chars (correctly rounded, as strtod; several times
  // faster); anything else (a sign '+', hex, inf, nan, out of range) by strtod, for its messages.
  {
    double v = 0.0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (error == std::errc() && end == text.data() + text.size() && std::isfinite(v)) {
      *value = v;
      return "";
    }
  }
  // strtod needs a terminated copy: on the stack for a number's length (a log has millions).
  char buffer[64];
  std::string long_copy;
  const char* copy = buffer;
  if (text.size() < sizeof(buffer)) {
    text.copy(buffer, text.size());
    buffer[text.size()] = '\0';
  } else {
    long_copy.assign(text);
    copy = long_copy.c_str();
  }
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(copy, &end);
  if (end == copy) return Quoted(text) + " is not a number";
  if (end != copy + text.size())
    return Quoted(text) + " is not a number (junk after " + Quoted(text.substr(0, end - copy)) +
           ")";
  if (std::isnan(v)) return Quoted(text) + " is NaN, not a finite number";
  // strtod gives ERANGE for overflow (+-HUGE_VAL) and for underflow into the subnormals; only
  // the first loses the value.
  if (std::isinf(v)) {
    if (errno == ERANGE) return Quoted(text) + " is beyond the range of a double (about +-1.8e308)";
    return Quoted(text) + " is infinite, not a finite number";
  }
  *value = v;
  return "";
}

std::string ParseInteger(std::string_view text, long long* value, long long min, long long max) {
  if (std::string problem = Shape(text, "an integer"); !problem.empty()) return problem;
  const size_t digits_from = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (digits_from == text.size()) return Quoted(text) + " is not an integer";
  for (size_t i = digits_from; i < text.size(); ++i)
    if (text[i] < '0' || text[i] > '9') return Quoted(text) + " is not an integer";
  const std::string copy(text);
  errno = 0;
  const long long v = std::strtoll(copy.c_str(), nullptr, 10);
  if (errno == ERANGE || v < min || v > max)
    return Quoted(text) + " is out of range (" + std::to_string(min) + " to " +
           std::to_string(max) + ")";
  *value = v;
  return "";
}

std::string ParseUnsigned(std::string_view text, std::uint64_t* value) {
  if (std::string problem = Shape(text, "an unsigned integer"); !problem.empty()) return problem;
  for (char c : text)
    if (c < '0' || c > '9') return Quoted(text) + " is not an unsigned integer";
  const std::string copy(text);
  errno = 0;
  const unsigned long long v = std::strtoull(copy.c_str(), nullptr, 10);
  if (errno == ERANGE) return Quoted(text) + " is out of range (0 to 18446744073709551615)";
  *value = v;
  return "";
}

double ToDouble(std::string_view text, const std::string& what) {
  double v = 0.0;
  const std::string problem = ParseDouble(text, &v);
  if (!problem.empty()) throw InvalidArgument(what + ": " + problem);
  return v;
}

long long ToInteger(std::string_view text, const std::string& what, long long min, long long max) {
  long long v = 0;
  const std::string problem = ParseInteger(text, &v, min, max);
  if (!problem.empty()) throw InvalidArgument(what + ": " + problem);
  return v;
}

std::string Printable(std::string_view raw, size_t max_bytes) {
  std::string out;
  const size_t shown = raw.size() > max_bytes ? max_bytes : raw.size();
  for (size_t i = 0; i < shown;) {
    const unsigned char c = static_cast<unsigned char>(raw[i]);
    if (c == '\t' || c == '\n' || c == '\r') {
      out += c == '\t' ? "\\t" : c == '\n' ? "\\n" : "\\r";
      ++i;
    } else if (c < 0x20 || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
      ++i;
    } else if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if (const size_t n = Utf8Length(raw, i); n > 0 && i + n <= shown) {
      out.append(raw.substr(i, n));
      i += n;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
      ++i;
    }
  }
  if (shown < raw.size()) out += "...";
  return out;
}

std::string NotTextProblem(std::string_view first_bytes) {
  const auto starts = [&](std::string_view magic) { return first_bytes.substr(0, 2) == magic; };
  const std::string hint = "; save it as UTF-8 or ASCII text (e.g. iconv -f UTF-16 -t UTF-8)";
  if (starts("\xFF\xFE") || starts("\xFE\xFF"))
    return "is UTF-16 text (it starts with a UTF-16 byte-order mark)" + hint;
  if (first_bytes.find('\0') != std::string_view::npos)
    return "holds NUL bytes: UTF-16 text or a binary file" + hint;
  return "";
}

}  // namespace pzt
