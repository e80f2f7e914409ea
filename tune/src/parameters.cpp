#include "pzt/tune/parameters.hpp"

#include <climits>
#include <cmath>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/parse.hpp"

namespace pzt::tune {

namespace {
[[noreturn]] void Bad(const std::string& key, const std::string& text, const std::string& want) {
  throw InvalidArgument("hyperparameter " + key + " = '" + text + "': expected " + want);
}

std::string Join(const std::set<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "(none)" : out;
}
}  // namespace

Parameters Parameters::Parse(const std::string& text) {
  Parameters p;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InvalidArgument("hyperparameter '" + item + "': expected key=value");
    p.values_[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return p;
}

template <typename T>
void Parameters::Used(const std::string& key, const T& value) {
  std::ostringstream text;
  text.precision(12);
  text << std::boolalpha << value;
  used_[key] = text.str();
}

const std::string* Parameters::Find(const std::string& key) {
  known_.insert(key);
  auto it = values_.find(key);
  return it == values_.end() ? nullptr : &it->second;
}

void Parameters::Read(const std::string& key, double* value) {
  const std::string* s = Find(key);
  if (s) {
    double v = 0.0;
    if (!ParseDouble(*s, &v).empty()) Bad(key, *s, "a finite number");
    *value = v;
  }
  Used(key, *value);
}

void Parameters::Read(const std::string& key, long* value) {
  const std::string* s = Find(key);
  if (s) {
    long long v = 0;
    if (!ParseInteger(*s, &v, LONG_MIN, LONG_MAX).empty()) Bad(key, *s, "an integer");
    *value = static_cast<long>(v);
  }
  Used(key, *value);
}

void Parameters::Read(const std::string& key, int* value) {
  long v = *value;
  Read(key, &v);
  if (v != static_cast<int>(v)) Bad(key, std::to_string(v), "an int");
  *value = static_cast<int>(v);
  Used(key, *value);
}

void Parameters::Read(const std::string& key, bool* value) {
  const std::string* s = Find(key);
  if (s) {
    if (*s == "true" || *s == "1") {
      *value = true;
    } else if (*s == "false" || *s == "0") {
      *value = false;
    } else {
      Bad(key, *s, "true or false");
    }
  }
  Used(key, *value);
}

void Parameters::Read(const std::string& key, std::string* value) {
  if (const std::string* s = Find(key)) *value = *s;
  Used(key, *value);
}

void Parameters::ReadChoice(const std::string& key, const std::vector<std::string>& choices,
                            std::string* value) {
  const std::string* s = Find(key);
  if (!s) return Used(key, *value);
  std::string list;
  for (const auto& c : choices) {
    if (c == *s) {
      *value = *s;
      return Used(key, *value);
    }
    list += (list.empty() ? "" : ", ") + c;
  }
  Bad(key, *s, "one of " + list);
}

void Parameters::CheckAllRead(const std::string& tuner) const {
  for (const auto& [key, v] : values_)
    if (!known_.count(key))
      throw InvalidArgument(tuner + ": unknown hyperparameter '" + key +
                            "'; valid: " + Join(known_));
}

}  // namespace pzt::tune
