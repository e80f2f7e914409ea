// Writes the generated logs of datasets/generated: every excitation of generate.hpp from the
// thesis parameters, 10 kHz, 10 nm noise, with the truth beside them.
//   pzt_make_identify_logs OUTPUT_DIR

#include <filesystem>
#include <iostream>

#include "pzt/core/json_io.hpp"
#include "pzt/identify/generate.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: pzt_make_identify_logs OUTPUT_DIR\n";
    return 2;
  }
  using namespace pzt::identify;
  const std::string dir = argv[1];
  try {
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
