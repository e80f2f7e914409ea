#pragma once
// `pzt simulate --model bouc-wen-oscillator`: the Bouc-Wen oscillator driven by a force log or
// a signal, from rest or as a periodic steady state.

#include <string>

#include <CLI/CLI.hpp>

namespace pzt::cli {

struct OscillatorSimulateArgs {
  std::string input_log;  // force log; empty: the --signal of simulate, in N
  std::string time_col = "t_s", input_col = "u_N";
  bool periodic = false;
  std::string output_filter = "none";
  double tolerance = 1e-8;
};

// The options only this model has.
void AddOscillatorSimulateOptions(CLI::App* command, OscillatorSimulateArgs* args);

// The options simulate shares between its models.
struct SharedSimulateArgs {
  std::string plant_file, signal, out_csv, json_file;
  bool signal_given = false;
  double t_end_s = 1.0, sample_interval_s = 1e-5;
};

void RunOscillatorSimulation(const OscillatorSimulateArgs& args, const SharedSimulateArgs& shared);

}  // namespace pzt::cli
