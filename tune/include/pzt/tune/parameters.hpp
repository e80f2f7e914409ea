#pragma once
// Hyperparameters given by name ("swarm_size=40,inertia_start=0.9"), as the CLI's --param
// passes them. Each tuner's factory reads the keys it knows into its options struct; keys it
// did not read are an error listing the valid ones, so a typo never passes silently.

#include <map>
#include <set>
#include <string>
#include <vector>

namespace pzt::tune {

class Parameters {
 public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, std::string> values) : values_(std::move(values)) {}
  // "key=value,key=value"; empty text gives no parameters.
  static Parameters Parse(const std::string& text);

  void Set(const std::string& key, const std::string& value) { values_[key] = value; }
  bool empty() const { return values_.empty(); }
  // Whether the key was given (a factory sizes only what the user left open).
  bool Has(const std::string& key) const { return values_.count(key) > 0; }

  // Each reader leaves *value unchanged when the key is absent; a value that does not parse
  // is an InvalidArgument naming the tuner and the key.
  void Read(const std::string& key, double* value);
  void Read(const std::string& key, int* value);
  void Read(const std::string& key, long* value);
  void Read(const std::string& key, bool* value);
  void Read(const std::string& key, std::string* value);
  // Several keys in order: Read("a", &o.a, "b", &o.b, ...).
  template <typename T, typename... More>
  void Read(const std::string& key, T* value, const std::string& next_key, More... more) {
    Read(key, value);
    Read(next_key, more...);
  }
  // A string that must be one of choices.
  void ReadChoice(const std::string& key, const std::vector<std::string>& choices,
                  std::string* value);

  // Throws if a key was given that no Read asked for.
  void CheckAllRead(const std::string& tuner) const;
  const std::set<std::string>& known() const { return known_; }
  // Every key a Read asked for, with the value it left (given, or the default): what the
  // tuner really runs with, for reports.
  const std::map<std::string, std::string>& used() const { return used_; }

 private:
  const std::string* Find(const std::string& key);
  template <typename T>
  void Used(const std::string& key, const T& value);
  std::map<std::string, std::string> values_;
  std::set<std::string> known_;
  std::map<std::string, std::string> used_;
};

}  // namespace pzt::tune
