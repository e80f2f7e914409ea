#include "plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pzt/core/errors.hpp"
#include "pzt/io/table.hpp"

namespace pzt::cli {

namespace {
constexpr size_t kMaxPointsPerSeries = 4000;

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
}  // namespace

bool GnuplotAvailable() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

void WritePng(const std::string& path, const std::vector<Panel>& panels, int columns, int width_px,
              int panel_height_px) {
  if (!GnuplotAvailable())
    throw InvalidArgument(
        "plots need gnuplot, which is not installed (apt-get install gnuplot-nox)");
  namespace fs = std::filesystem;
  // gnuplot opens its output by name: it writes into a private directory of ours (no one else
  // can plant a file there), and the finished plot goes through the one output writer.
  const fs::path private_dir = CreateTemporaryDirectoryBeside(path);
  const fs::path temp = private_dir / "plot.png";
  struct RemoveDir {
    fs::path dir;
    ~RemoveDir() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } remove_dir{private_dir};
  const int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  std::ostringstream script;
  script.precision(10);
  script << "set terminal pngcairo size " << width_px << "," << panel_height_px * rows
         << " font 'Sans,10'\n";
  script << "set output " << Quote(temp.string()) << "\n";
  script << "set termoption noenhanced\nset grid\nset key box opaque\n";
  int block = 0;
  for (const Panel& p : panels) {
    for (const Series& s : p.series) {
      script << "$d" << block++ << " << EOD\n";
      const size_t stride = std::max<size_t>(1, s.x.size() / kMaxPointsPerSeries);
      for (size_t i = 0; i < s.x.size(); i += stride) script << s.x[i] << " " << s.y[i] << "\n";
      script << "EOD\n";
    }
  }
  script << "set multiplot layout " << rows << "," << columns << "\n";
  block = 0;
  for (const Panel& p : panels) {
    script << "set title " << Quote(p.title) << "\nset xlabel " << Quote(p.xlabel)
           << "\nset ylabel " << Quote(p.ylabel) << "\nplot ";
    for (size_t k = 0; k < p.series.size(); ++k) {
      script << (k ? ", " : "") << "$d" << block++ << " using 1:2 with " << p.series[k].style
             << " title " << Quote(p.series[k].title);
    }
    script << "\n";
  }
  script << "unset multiplot\nset output\n";
  FILE* pipe = ::popen("gnuplot 2>&1", "w");
  if (!pipe) throw InvalidArgument("cannot start gnuplot");
  const std::string text = script.str();
  std::fwrite(text.data(), 1, text.size(), pipe);
  const int status = ::pclose(pipe);
  std::ifstream png(temp, std::ios::binary);
  std::ostringstream bytes;
  bytes << png.rdbuf();
  if (status != 0 || !png || bytes.str().empty())
    throw InvalidArgument("gnuplot failed while writing " + path);
  WriteFileAtomically(path, bytes.str());
}

}  // namespace pzt::cli
