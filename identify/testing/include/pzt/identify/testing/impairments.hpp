#pragma once
// The impairment suite of `pzt identify` (notes/identify-measurements.md, "Impairments"):
// logs generated with known truth (10 kHz, 1 s, start at rest, a random stage per draw as in the
// generated-truth suite, 10 nm white noise unless the impairment replaces it) with one of the
// things real sensors and stacks do to a log: coloured noise, 1/f, quantisation, hum, spikes,
// drift, delay, creep, clipping, jittered, dropped or missing rows. Each fit (the default
// command, or the documented remedy where the case says so) is judged against the truth:
//   right: intervals reported, no warning, and every identifiable parameter within 0.5 % of
//     the truth or inside its simultaneous 95 % interval;
//   honest: it warns or withholds the intervals, and some parameter is off (outside 0.5 % and
//     outside its interval);
//   confidently wrong: intervals reported, no warning, and some parameter is off;
//   false alarm: it warns or withholds though every parameter is within 0.5 % or inside its
//     reported interval.
// Run by pzt_identify_impairments (scripts/identify_impairments.sh) and, on a few cases, by
// the tests.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pzt/core/named_values.hpp"
#include "pzt/identify/testing/truth_suite.hpp"

namespace pzt::identify {

struct ImpairmentCase {
  std::string impairment;  // a name of ImpairmentNames()
  int draw = 0;            // the draw: the stage, excitation and noise
  uint64_t seed = 1;
  SuiteCase base;             // the truth and the clean log's options
  ParameterSpec spec;         // what the command is told (--free drift for "drift-free-drift")
  IdentifyOptions options;    // (--loss huber for "spikes-huber")
  std::string Label() const;  // "filtered-1k #3 multisine"
};

// The impairments, in the order of the table.
const std::vector<std::string>& ImpairmentNames();
// One line each: what the impairment does and the command used.
std::string DescribeImpairment(const std::string& name);

ImpairmentCase MakeImpairmentCase(const std::string& impairment, int draw, uint64_t seed,
                                  const IdentifyOptions& base = {});
// The impaired log of the case (its truth is case.base.truth).
StageLog MakeImpairedLog(const ImpairmentCase& c);

constexpr double kTolerance = 0.005;
constexpr double kFarOffHalfWidths = 2.0;

enum class ImpairmentVerdict { kRight, kHonest, kConfidentlyWrong, kFalseAlarm, kNearMiss };
inline constexpr NamedValue<ImpairmentVerdict> kImpairmentVerdictNames[] = {
    {ImpairmentVerdict::kRight, "right"},
    {ImpairmentVerdict::kHonest, "honest"},
    {ImpairmentVerdict::kConfidentlyWrong, "CONFIDENTLY WRONG"},
    {ImpairmentVerdict::kFalseAlarm, "false alarm"},
    {ImpairmentVerdict::kNearMiss, "near miss"}};
std::string ImpairmentVerdictName(ImpairmentVerdict v);

struct ImpairmentResult {
  std::string label;
  ImpairmentVerdict verdict = ImpairmentVerdict::kHonest;
  bool intervals = false;
  int warnings = 0;
  std::string worst;               // the identifiable parameter furthest off
  double worst_error = 0.0;        // its relative error
  double worst_half_widths = 0.0;  // |error| over its simultaneous half-width (NaN: none)
  double seconds = 0.0;
  std::string first_warning;
  // Every misfit test: "slow 28.8/20.2 shift 1.7, creep ...", and the noise model's order and
  // low-frequency ratio.
  std::string tests;
};

// Judges a finished fit of the case against its truth with per-parameter tolerances.
ImpairmentResult JudgeImpairment(const ImpairmentCase& c, const IdentifyResult& fit,
                                 const std::array<double, kIdentifiable>& tolerance);
// The tolerances of the case (see above): one fit from the truth of the clean log.
std::array<double, kIdentifiable> CleanTolerance(const ImpairmentCase& c);
// Generates, fits and judges.
ImpairmentResult RunImpairment(const ImpairmentCase& c);

// How often the intervals of fits started at the truth contain it, over `draws` draws of the
// impairment (a stage, excitation and noise each): the calibration of the intervals under
// coloured noise, apart from the search.
CoverageCount MeasureImpairmentCoverage(const std::string& impairment, int draws, uint64_t seed);

}  // namespace pzt::identify
