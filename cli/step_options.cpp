#include "step_options.hpp"

#include "commands.hpp"

namespace pzt::cli {

StepOptions::StepOptions(CLI::App* command, const Spec& spec) {
  CLI::App parser;
  spec.register_step(parser);
  const CLI::App* step = parser.get_subcommand(spec.step);
  for (const CLI::Option* o : step->get_options()) {
    const std::string name = o->get_name();
    if (!o->nonpositional() || name == "--help" || spec.skip.count(name)) continue;
    const auto renamed = spec.renamed.find(name);
    const std::string own = renamed == spec.renamed.end() ? name : renamed->second;
    if (command->get_option_no_throw(own)) continue;
    const bool flag = o->get_expected_min() == 0;
    CLI::Option* copy = flag ? command->add_flag(own, o->get_description())
                             : command->add_option(own, o->get_description());
    if (!flag) {
      copy->type_name(o->get_type_name());
      copy->type_size(o->get_type_size_min(), o->get_type_size_max());
      copy->expected(o->get_expected_min(), o->get_expected_max());
      copy->allow_extra_args(o->get_allow_extra_args());
      copy->multi_option_policy(o->get_multi_option_policy());
      copy->default_str(o->get_default_str());
      if (o->get_delimiter() != '\0') copy->delimiter(o->get_delimiter());
    }
    copy->group(spec.group);
    forwarded_.push_back({copy, name, flag});
  }
  ForgetActions(parser);
}

std::vector<std::string> StepOptions::Arguments() const {
  std::vector<std::string> out;
  for (const Forwarded& f : forwarded_) {
    if (f.flag) {
      for (size_t i = 0; i < f.option->count(); ++i) out.push_back(f.step_flag);
      continue;
    }
    for (const std::string& value : f.option->results())
      out.insert(out.end(), {f.step_flag, value});
  }
  return out;
}

std::vector<std::string> StepOptions::Flags() const {
  std::vector<std::string> out;
  for (const Forwarded& f : forwarded_) out.push_back(f.option->get_name());
  return out;
}

}  // namespace pzt::cli
