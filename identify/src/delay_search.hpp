#pragma once
// The output delay by default (docs/identify.md, "Delay"; internal to the library). An
// acquisition chain often adds a sample or a few of delay, and a fit with the delay held at 0
// takes it up in the fast pole: one sample at 10 kHz moves m/k by ~20 %. Freeing the delay on
// every log costs time and trades it off against m where there is none, so it is searched only
// where the data asks: when the misfit test (misfit.hpp) finds the fit wrong and its family of
// the prediction's derivatives (delay-like structure) is significant at its level, the cost is
// profiled over delays of 0 .. IdentifyOptions::delay_search_samples sample intervals, each a
// warm-started refit of the rest with the delay held; where the least cost is not at 0, the
// log is fitted again with the delay free from there, so that its intervals (m/k and b/k
// among them) hold the delay's trade-off.

#include <functional>
#include <vector>

#include "pzt/identify/fit_types.hpp"

namespace pzt::identify::detail {

// Identify with the delay as the spec says (the search and fit without this step).
using IdentifyAsGiven =
    std::function<IdentifyResult(const ParameterSpec& spec, const IdentifyOptions& options)>;

// first: identify(spec, options)'s result. Returns it with its DelaySearch filled, or the fit
// with the delay free when the profile says so (its DelaySearch filled).
IdentifyResult SearchDelay(const std::vector<StageLog>& logs, const ParameterSpec& spec,
                           const IdentifyOptions& options, IdentifyResult first,
                           const IdentifyAsGiven& identify);

}  // namespace pzt::identify::detail
