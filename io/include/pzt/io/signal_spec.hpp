#pragma once
// Signal specs: the reference and input forms the command line and the tuning files use. A spec
// of kind "sampled" reads a log, which is why specs live with the files and not in the kernel.

#include <string>

#include "pzt/core/signals.hpp"

namespace pzt {

// Builds a signal from a spec "kind:key=value,key=value", e.g. "step:amplitude=80",
// "triangle:amplitude=80,frequency=1", "sine:amplitude=40,frequency=5,offset=40",
// "multisine:amplitudes=10;5,frequencies=1;7", "chirp:amplitude=40,f0=0.5,f1=50,duration=2",
// "sampled:file=log.csv,column=2". Unknown kinds or keys are errors that list the valid ones.
SignalPtr ParseSignalSpec(const std::string& spec);
std::string SignalSpecHelp();

}  // namespace pzt
