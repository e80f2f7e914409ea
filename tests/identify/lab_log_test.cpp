// Logs as labs write them (tab-separated names with spaces and units, micro signs, '%'
// comments, decimal commas, quoted fields, MATLAB .mat files written by Octave) read as the
// same samples, and fitted to the same model, as the SI CSV they were made from.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "pzt/core/errors.hpp"
#include "pzt/identify/identify.hpp"
#include "pzt/identify/stage_log.hpp"
#include "support/thrown_message.hpp"

namespace pzt::identify {
namespace {

const std::string kSiLog = std::string(PZT_SOURCE_DIR) + "/datasets/generated/triangle.csv";

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/pzt_lab_" + name; }

// %.17g, with the decimal point turned into a comma when asked.
std::string Number(double v, bool decimal_comma) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  std::string s = text;
  if (decimal_comma)
    for (char& c : s)
      if (c == '.') c = ',';
  return s;
}

// The SI log written as a lab would: time in ms, displacement in um, with this header,
// delimiter and comment block.
std::string WriteLabLog(const std::string& name, const StageLog& si, const std::string& comments,
                        const std::string& header, char delimiter, bool decimal_comma) {
  const std::string path = TempPath(name);
  std::ofstream out(path);
  out << comments << header << "\n";
  for (size_t i = 0; i < si.size(); ++i)
    out << Number(si.t_s[i] * 1e3, decimal_comma) << delimiter << Number(si.u_V[i], decimal_comma)
        << delimiter << Number(si.y_m[i] * 1e6, decimal_comma) << "\n";
  return path;
}

void ExpectSameSamples(const StageLog& a, const StageLog& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    // ms -> s and um -> m round once each way: a few ulps.
    ASSERT_NEAR(a.t_s[i], b.t_s[i], 1e-15 * std::max(1.0, std::abs(a.t_s[i]))) << i;
    ASSERT_EQ(a.u_V[i], b.u_V[i]) << i;
    ASSERT_NEAR(a.y_m[i], b.y_m[i], 1e-15 * std::abs(a.y_m[i]) + 1e-30) << i;
  }
}

TEST(identify_LabLogs, TabSeparatedNamesWithUnitsMicroSignsAndPercentComments) {
  const StageLog si = ReadStageLog(kSiLog);
  const std::string path =
      WriteLabLog("tab.txt", si, "% Stage P-885 bench, run 3\n% exported by the DAQ software\n",
                  "Time (ms)\tAmp out (V)\tPos (\xC2\xB5m)", '\t', false);
  LogReadOptions options;
  options.input_column = "Amp out (V)";  // not a default input name
  const StageLog lab = ReadStageLog(path, options);
  ExpectSameSamples(si, lab);
  // The Greek mu (U+03BC) is a micro sign too.
  const std::string greek =
      WriteLabLog("greek.txt", si, "", "Time (ms)\tAmp out (V)\tPos (\xCE\xBCm)", '\t', false);
  ExpectSameSamples(si, ReadStageLog(greek, options));
}

TEST(identify_LabLogs, SemicolonsWithDecimalCommasAndQuotedNames) {
  const StageLog si = ReadStageLog(kSiLog);
  const std::string path = WriteLabLog("semicolon.csv", si, "; acquisition 2026-12-01\n",
                                       "\"t [ms]\";\"u (V)\";\"x [um]\"", ';', true);
  ExpectSameSamples(si, ReadStageLog(path));
  const std::string tabs =
      WriteLabLog("tab-comma.txt", si, "", "Time (ms)\tu (V)\tPos (um)", '\t', true);
  ExpectSameSamples(si, ReadStageLog(tabs));
}

TEST(identify_LabLogs, AnUnknownDeclaredUnitIsRefusedNotIgnored) {
  const StageLog si = ReadStageLog(kSiLog);
  const std::string path =
      WriteLabLog("inch.txt", si, "", "Time (ms)\tu (V)\tPos (inch)", '\t', false);
  const std::string message = test_support::MessageOf<InputError>([&] { ReadStageLog(path); });
  EXPECT_NE(message.find("inch"), std::string::npos) << message;
  EXPECT_NE(message.find("--output-unit"), std::string::npos) << message;
}

TEST(identify_LabLogs, AMissingColumnListsTheColumnsFound) {
  const std::string path = TempPath("unnamed.csv");
  std::ofstream(path) << "a,b,c\n0,1,2\n1,2,3\n";
  try {
    ReadStageLog(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("column 1 (a), column 2 (b), column 3 (c)"),
              std::string::npos)
        << e.what();
  }
}

bool HaveOctave() { return std::system("octave --version >/dev/null 2>&1") == 0; }

// The SI log saved by Octave as a .mat file (format -v6: MATLAB v5; -v7: compressed v5), the
// time in ms as a row vector, a scalar setting and a text beside the samples.
std::string WriteMatWithOctave(const std::string& format) {
  const std::string path = TempPath("log" + format + ".mat");
  const std::string script = TempPath("save" + format + ".m");
  std::ofstream(script) << "d = csvread('" << kSiLog << "', 1, 0);\n"
                        << "t_ms = d(:, 1)' * 1e3; u_V = d(:, 2); y_um = d(:, 3) * 1e6;\n"
                        << "rate = 10000; note = 'bench run';\n"
                        << "save('" << format << "', '" << path
                        << "', 't_ms', 'u_V', 'y_um', 'rate', 'note');\n";
  const std::string command = "octave --no-gui --quiet --norc " + script + " >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) return "";
  return path;
}

TEST(identify_LabLogs, MatFilesWrittenByOctave) {
  if (!HaveOctave()) GTEST_SKIP() << "octave is not installed (scripts/quickstart.sh installs it)";
  const StageLog si = ReadStageLog(kSiLog);
  for (const std::string format : {"-v6", "-v7"}) {
    const std::string path = WriteMatWithOctave(format);
    ASSERT_FALSE(path.empty()) << "octave could not write " << format;
    const StageLog mat = ReadStageLog(path);
    // csvread and Octave's arithmetic against ours: a few ulps.
    ASSERT_EQ(mat.size(), si.size());
    for (size_t i = 0; i < si.size(); ++i) {
      ASSERT_NEAR(mat.t_s[i], si.t_s[i], 1e-15 * std::max(1.0, si.t_s[i])) << format << " " << i;
      ASSERT_EQ(mat.u_V[i], si.u_V[i]);
      ASSERT_NEAR(mat.y_m[i], si.y_m[i], 1e-15 * std::abs(si.y_m[i]) + 1e-30);
    }
  }
}

TEST(identify_LabLogs, ALabLogFitsTheSameModelAsItsSiFile) {
  const StageLog si = ReadStageLog(kSiLog);
  const std::string path = WriteLabLog("fit.txt", si, "% for the fit\n",
                                       "Time (ms)\tAmp out (V)\tPos (\xC2\xB5m)", '\t', true);
  LogReadOptions options;
  options.input_column = "Amp out (V)";
  const IdentifyResult a = Identify({si}, ParameterSpec{}, IdentifyOptions{});
  const IdentifyResult b =
      Identify({ReadStageLog(path, options)}, ParameterSpec{}, IdentifyOptions{});
  ASSERT_EQ(a.values.size(), b.values.size());
  for (size_t i = 0; i < a.values.size(); ++i)
    EXPECT_NEAR(a.values[i], b.values[i], 1e-6 * std::abs(a.values[i]) + 1e-300) << i;
}

}  // namespace
}  // namespace pzt::identify
