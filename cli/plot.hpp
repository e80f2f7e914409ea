#pragma once
// PNG plots through gnuplot (Debian package gnuplot-nox). Data goes inline into the script,
// the picture to a temporary file renamed into place.

#include <string>
#include <vector>

namespace pzt::cli {

struct Series {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lines";  // a gnuplot "with" clause
};

struct Panel {
  std::string title, xlabel, ylabel;
  std::vector<Series> series;
};

// One figure with the panels stacked in `columns` columns. Throws InvalidArgument when gnuplot
// is missing or fails.
void WritePng(const std::string& path, const std::vector<Panel>& panels, int columns = 1,
              int width_px = 1000, int panel_height_px = 360);

bool GnuplotAvailable();

}  // namespace pzt::cli
