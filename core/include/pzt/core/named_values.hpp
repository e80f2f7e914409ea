#pragma once
// Enums with their names in one place: one constexpr table of {value, name} per enum, next to
// the enum, from which its Name(), its Parse() (whose error lists the valid names) and the
// lists in --help are all read, so that they cannot drift apart (NLopt's enum, names array
// and dispatch are three lists that must agree; here there is one).
//
//   enum class GapHandling { kSplit, kRefuse, kIgnore };
//   inline constexpr NamedValue<GapHandling> kGapHandlingNames[] = {
//       {GapHandling::kSplit, "split"}, {GapHandling::kRefuse, "refuse"}, ...};
//   NameOf(kGapHandlingNames, GapHandling::kSplit)        // "split"
//   ParseName(kGapHandlingNames, "--gaps", "x")           // throws: unknown --gaps 'x'; valid: ...
//   JoinNames(kGapHandlingNames, ", ", " or ")             // "split, refuse or ignore"

#include <cstddef>
#include <string>
#include <vector>

#include "pzt/core/errors.hpp"

namespace pzt {

template <typename E>
struct NamedValue {
  E value;
  const char* name;
  // Said after the name in a parse error's list of valid names, in parentheses (nullptr: none).
  const char* note = nullptr;
};

// "a, b, c" (last_separator ", ") or "a, b or c" (" or ").
inline std::string JoinNames(const std::vector<std::string>& names, const char* separator = ", ",
                             const char* last_separator = nullptr) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() && last_separator ? last_separator : separator;
    out += names[i];
  }
  return out;
}

template <typename E, size_t N>
std::vector<std::string> NamesOf(const NamedValue<E> (&table)[N]) {
  std::vector<std::string> names;
  for (const NamedValue<E>& entry : table) names.emplace_back(entry.name);
  return names;
}

template <typename E, size_t N>
std::string JoinNames(const NamedValue<E> (&table)[N], const char* separator = ", ",
                      const char* last_separator = nullptr) {
  return JoinNames(NamesOf(table), separator, last_separator);
}

// The list a parse error gives: "rest (at rest at 0 V ...), first-command (...)".
template <typename E, size_t N>
std::string ValidNames(const NamedValue<E> (&table)[N], const char* last_separator = nullptr) {
  std::vector<std::string> names;
  for (const NamedValue<E>& entry : table)
    names.push_back(std::string(entry.name) +
                    (entry.note ? std::string(" (") + entry.note + ")" : std::string()));
  return JoinNames(names, ", ", last_separator);
}

// nullptr unless `value` is in the table.
template <typename E, size_t N>
const NamedValue<E>* FindValue(const NamedValue<E> (&table)[N], E value) {
  for (const NamedValue<E>& entry : table)
    if (entry.value == value) return &entry;
  return nullptr;
}

// "?" for a value the table does not hold (a cast out of the enum's range).
template <typename E, size_t N>
std::string NameOf(const NamedValue<E> (&table)[N], E value) {
  const NamedValue<E>* entry = FindValue(table, value);
  return entry ? entry->name : "?";
}

// nullptr unless `name` is in the table.
template <typename E, size_t N>
const NamedValue<E>* FindName(const NamedValue<E> (&table)[N], const std::string& name) {
  for (const NamedValue<E>& entry : table)
    if (name == entry.name) return &entry;
  return nullptr;
}

// Throws InvalidArgument "unknown WHAT 'NAME'; valid: ..." unless `name` is in the table.
template <typename E, size_t N>
E ParseName(const NamedValue<E> (&table)[N], const std::string& what, const std::string& name) {
  if (const NamedValue<E>* entry = FindName(table, name)) return entry->value;
  throw InvalidArgument("unknown " + what + " '" + name + "'; valid: " + ValidNames(table));
}

}  // namespace pzt
