// Plots with gnuplot (gnuplot-nox renders PNG and SVG headless). Each plot leaves its script
// beside the images, so a figure can be re-rendered or edited by hand.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mrac {

struct PlotSeries {
  std::string file;      // CSV with a header line
  std::string x_column;  // column names (resolved to indices when the script is written)
  std::string y_column;
  std::string title;
};

struct PlotSpec {
  std::string name;      // output base name: <name>.png, <name>.svg, <name>.gp
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
};

bool gnuplot_available();

// Writes <dir>/<name>.gp and renders PNG and SVG. Returns false (and renders nothing) when
// gnuplot is missing; the data files are written by the caller either way.
bool render_plot(const std::filesystem::path& dir, const PlotSpec& spec);

}  // namespace mrac
