#pragma once
// Errors a user can act on. The CLI catches them once and exits with code 2.

#include <sstream>
#include <stdexcept>
#include <string>

namespace pzt {

// An option, parameter or argument with a value that violates a documented constraint.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A problem with an input file: names the file and, where known, the line and the field.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, int line, const std::string& field,
             const std::string& problem)
      : std::runtime_error(Format(file, line, field, problem)) {}

 private:
  static std::string Format(const std::string& file, int line, const std::string& field,
                            const std::string& problem) {
    std::ostringstream out;
    out << file;
    if (line > 0) out << ":" << line;
    if (!field.empty()) out << ": field '" << field << "'";
    out << ": " << problem;
    return out.str();
  }
};

// Builds the Ceres-style message "Struct::field = value. Violated constraint: rule".
template <typename V>
[[noreturn]] void ThrowViolation(const std::string& where, const V& value,
                                 const std::string& constraint) {
  std::ostringstream out;
  out << where << " = " << value << ". Violated constraint: " << constraint;
  throw InvalidArgument(out.str());
}

}  // namespace pzt
