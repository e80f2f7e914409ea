#pragma once
// A struct's numeric parameters by name, from one table of (name, member) per struct: reading,
// writing and the list of valid names (for errors and for callers that iterate) all come from
// it, so a parameter is added in one row.

#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "pzt/core/errors.hpp"

namespace pzt {

template <class P>
struct NamedField {
  std::string_view name;
  double P::*member;
};

// The names of a table's rows, in order.
template <class P, size_t N>
std::vector<std::string> FieldNames(const NamedField<P> (&fields)[N]) {
  std::vector<std::string> names;
  for (const NamedField<P>& f : fields) names.emplace_back(f.name);
  return names;
}

// p's field called `name` (const for a const p); InvalidArgument "unknown <what> '<name>';
// valid: ..." for a name not in the table.
template <class P, size_t N>
auto& FieldByName(P& p, const NamedField<std::remove_const_t<P>> (&fields)[N],
                  const std::string& name, const std::string& what) {
  for (const auto& f : fields)
    if (f.name == name) return p.*f.member;
  std::string valid;
  for (const auto& f : fields) valid += (valid.empty() ? "" : ", ") + std::string(f.name);
  throw InvalidArgument("unknown " + what + " '" + name + "'; valid: " + valid);
}

}  // namespace pzt
