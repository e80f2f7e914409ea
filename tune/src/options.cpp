#include "pzt/tune/options.hpp"

#include <cmath>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/core/named_values.hpp"

namespace pzt::tune {

void TuneOptions::Validate(size_t dimension) const {
  if (max_evaluations <= 0) ThrowViolation("TuneOptions::max_evaluations", max_evaluations, "> 0");
  if (!(time_limit_s > 0)) ThrowViolation("TuneOptions::time_limit_s", time_limit_s, "> 0");
  if (std::isnan(target)) ThrowViolation("TuneOptions::target", target, "not NaN");
  if (threads < 1) ThrowViolation("TuneOptions::threads", threads, ">= 1");
  if (!initial_point.empty() && initial_point.size() != dimension)
    ThrowViolation("TuneOptions::initial_point.size()", initial_point.size(),
                   "== problem dimension " + std::to_string(dimension) + " (or empty)");
  for (double v : initial_point)
    if (!std::isfinite(v)) ThrowViolation("TuneOptions::initial_point", v, "finite");
}

namespace {
constexpr NamedValue<Termination> kTerminationNames[] = {
    {Termination::kNotRun, "not-run"},
    {Termination::kBudget, "budget"},
    {Termination::kTimeLimit, "time-limit"},
    {Termination::kTarget, "target"},
    {Termination::kConverged, "converged"},
    {Termination::kIterations, "iterations"},
    {Termination::kCallbackStop, "callback-stop"},
    {Termination::kFailure, "failure"}};
}  // namespace

std::string TerminationName(Termination t) { return NameOf(kTerminationNames, t); }

std::string TuneResult::BriefReport() const {
  std::ostringstream out;
  out << "best " << value << " after " << evaluations << " evaluations in " << wall_time_s
      << " s; termination: " << TerminationName(termination);
  if (native_code != 0) out << " (native code " << native_code << ")";
  if (!message.empty()) out << ": " << message;
  return out.str();
}

}  // namespace pzt::tune
