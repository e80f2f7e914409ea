#pragma once
// Options registered under one heading of a command's --help, so that a registration block
// says each option once, not `->capture_default_str()->group(...)` after every one of them.
//   const OptionGroup law(c, "The deployed law");
//   law.Add("--ts", a->ts_s, "Controller sample period [s]");   // default shown in --help
//   law.Plain("--sensor-noise", a->sensor_noise_m, "...");      // no default shown
//   law.Flag("--computation-delay", a->computation_delay, "...");

#include <string>
#include <utility>

#include <CLI/CLI.hpp>

namespace pzt::cli {

class OptionGroup {
 public:
  // name "": the command's default group (CLI11 would hide options in a group named "").
  OptionGroup(CLI::App* command, std::string name) : command_(command), name_(std::move(name)) {}

  const std::string& name() const { return name_; }

  template <class T>
  CLI::Option* Add(const std::string& flag, T& value, const std::string& help) const {
    return Plain(flag, value, help)->capture_default_str();
  }
  template <class T>
  CLI::Option* Plain(const std::string& flag, T& value, const std::string& help) const {
    return In(command_->add_option(flag, value, help));
  }
  template <class T>
  CLI::Option* Flag(const std::string& flag, T& value, const std::string& help) const {
    return In(command_->add_flag(flag, value, help));
  }

 private:
  CLI::Option* In(CLI::Option* option) const {
    return name_.empty() ? option : option->group(name_);
  }
  CLI::App* command_;
  std::string name_;
};

}  // namespace pzt::cli
