// Writes the generated logs of datasets/generated: every excitation of generate.hpp from the
// thesis parameters, 10 kHz, 10 nm noise, with the truth beside them.
//   pzt_make_identify_logs OUTPUT_DIR
// or one long log of the thesis triangle (10 kHz, 10 nm noise, at rest at the start) for the
// memory and speed measurements of scripts/identify_long.sh:
//   pzt_make_identify_logs --long FILE DURATION_S
// or one log of the impairment suite (impairments.hpp) with its truth, for the pipeline's gates
// on impaired logs (scripts/pipeline_impairments.sh): DIR/log.csv and DIR/truth.json (the
// stage, which `pzt export --plant` reads):
//   pzt_make_identify_logs --impaired IMPAIRMENT DRAW SEED DIR

#include <filesystem>
#include <iostream>
#include <string>

#include "pzt/identify/testing/generate.hpp"
#include "pzt/identify/testing/impairments.hpp"
#include "pzt/io/json_io.hpp"

int main(int argc, char** argv) {
  using namespace pzt::identify;
  const bool long_log = argc == 4 && std::string(argv[1]) == "--long";
  const bool impaired = argc == 6 && std::string(argv[1]) == "--impaired";
  if ((argc != 2 && !long_log && !impaired) || (argc == 2 && argv[1][0] == '-')) {
    std::cerr << "usage: pzt_make_identify_logs OUTPUT_DIR\n"
                 "       pzt_make_identify_logs --long FILE DURATION_S\n"
                 "       pzt_make_identify_logs --impaired IMPAIRMENT DRAW SEED DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  try {
    if (impaired) {
      const ImpairmentCase c =
          MakeImpairmentCase(argv[2], std::stoi(argv[3]), std::stoull(argv[4]));
      const std::string out = argv[5];
      std::filesystem::create_directories(out);
      WriteStageLog(out + "/log.csv", MakeImpairedLog(c));
      pzt::WriteJsonFile(out + "/truth.json", pzt::StageToJson(c.base.truth));
      std::cout << c.Label() << "\n";
      return 0;
    }
    if (long_log) {
      GenerateOptions o;
      o.duration_s = std::stod(argv[3]);
      WriteStageLog(argv[2], GenerateLog(pzt::StageParams{}, o));
      return 0;
    }
    std::filesystem::create_directories(dir);
    const pzt::StageParams truth;
    nlohmann::json manifest = {{"model", "piezo-stage"},
                               {"parameters", pzt::StageToJson(truth)},
                               {"noise_m", 1e-8},
                               {"rate_Hz", 10000.0},
                               {"offset_m", 0.0},
                               {"h0_m", 0.0},
                               {"logs", nlohmann::json::array()}};
    uint64_t seed = 11;
    for (Excitation e : {Excitation::kTriangle, Excitation::kRandomTriangles,
                         Excitation::kMultisine, Excitation::kChirp}) {
      GenerateOptions o;
      o.excitation = e;
      o.duration_s = 0.3;
      o.seed = seed++;
      const std::string file = ExcitationName(e) + ".csv";
      WriteStageLog(dir + "/" + file, GenerateLog(truth, o));
      manifest["logs"].push_back({{"file", file},
                                  {"excitation", ExcitationName(e)},
                                  {"duration_s", o.duration_s},
                                  {"seed", o.seed}});
    }
    pzt::WriteJsonFile(dir + "/truth.json", manifest);
  } catch (const std::exception& e) {
    std::cerr << "pzt_make_identify_logs: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
