// Plots with gnuplot (gnuplot-nox renders PNG and SVG headless). Each plot leaves its script
// beside the images, so a figure can be re-rendered or edited by hand.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace mrac {

enum class Dash { solid, dashed, dotted };

// Colours: 0 is automatic (a series takes the next palette colour in order of the uncoloured
// series; a line is dark grey); k >= 1 is palette colour k (8 colours, repeating), so a series
// and its true value or its limits can be paired by giving them the same k.
struct PlotSeries {
  std::string file;      // CSV with a header line; empty: the inline points x, y below
  std::string x_column;  // column names (resolved to indices when the script is written)
  std::string y_column;
  std::string title;     // key entry; empty: none
  int color = 0;
  Dash dash = Dash::solid;
  bool points = false;   // drawn as dots, not joined (samples such as optimizer evaluations)
  std::vector<double> x = {}, y = {};  // inline data (file empty), written into the script as a data block
  double y_scale = 1;        // the curve drawn is y_scale * y (a file's column; normalized plots)
};

// A line across the whole plot: horizontal at y = value (hlines) or vertical at x = value (vlines).
struct PlotLine {
  double value = 0;
  std::string label;     // key entry; empty: none
  int color = 0;
  Dash dash = Dash::dashed;
};

// A key entry that belongs to no curve (to say what a line style means: "dashed: true value").
struct KeyEntry {
  std::string title;
  int color = 0;
  Dash dash = Dash::solid;
};

enum class KeyPlacement { outside, below };  // right of the plot area, or under it: never over curves

struct PlotSpec {
  std::string name;      // output base name: <name>.png, <name>.svg, <name>.gp
  std::string title, xlabel, ylabel;
  std::vector<PlotSeries> series;
  std::vector<PlotLine> hlines = {}, vlines = {};
  std::vector<KeyEntry> key_entries = {};  // after the curves' entries
  KeyPlacement key = KeyPlacement::outside;
  bool log_y = false;
};

bool gnuplot_available();

// A curve of n points (x ascending) drawn at a plot's width loses nothing if each of `bins`
// runs of consecutive points keeps its lowest and highest (a spike stays a spike): the
// indices kept, ascending, the first and last point among them; at most 2 bins + 2. Points
// whose y is not finite are skipped. n <= 2 bins + 2: every index.
constexpr std::size_t kPlotBins = 2000;
std::vector<std::size_t> envelope(const double* y, std::size_t n, std::size_t bins = kPlotBins);

// The gnuplot script render_plot writes (CSV files are read from `dir` for their column indices).
// A series from a CSV of more than 2 kPlotBins + 2 rows is written into the script as its
// envelope (a data block), so that gnuplot neither parses the file once per series and terminal
// nor draws more points than the plot has pixels (a 10 min log at 1 kHz took minutes).
std::string plot_script(const std::filesystem::path& dir, const PlotSpec& spec);

// Writes <dir>/<name>.gp and renders PNG and SVG. Returns false (and renders nothing) when
// gnuplot is missing; the data files are written by the caller either way.
bool render_plot(const std::filesystem::path& dir, const PlotSpec& spec);

}  // namespace mrac
