#pragma once
// Logs from Python arguments: paths, pzt.Log objects or (t_s, u, y) tuples of arrays.

#include <string>
#include <vector>

#include "bindings.hpp"
#include "pzt/identify/stage_log.hpp"

namespace pzt::python {

// read_log's keyword options (time_col=..., rate=...), validated.
identify::LogReadOptions ReadOptions(const py::kwargs& options);
// One log or a list of them; `what` names the argument in messages ("logs", "validate").
std::vector<identify::StageLog> LogsFrom(py::handle logs, const identify::LogReadOptions& read,
                                         const std::string& what);

}  // namespace pzt::python
