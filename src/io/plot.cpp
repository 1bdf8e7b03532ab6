#include "io/plot.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mrac {

namespace {

int column_index(const std::filesystem::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string header, field;
  std::getline(in, header);
  std::istringstream fields(header);
  for (int i = 1; std::getline(fields, field, ','); ++i)
    if (field == name) return i;
  throw std::runtime_error("plot: no column " + name + " in " + csv.string());
}

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool render_plot(const std::filesystem::path& dir, const PlotSpec& spec) {
  if (!gnuplot_available()) return false;
  std::ostringstream plot;
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    const auto csv = dir / s.file;
    plot << (i ? ", \\\n     " : "plot ") << quoted(s.file) << " using " << column_index(csv, s.x_column) << ":"
         << column_index(csv, s.y_column) << " with lines lw 1.5 title " << quoted(s.title);
  }
  std::ofstream gp(dir / (spec.name + ".gp"));
  gp << "# Rendered by mrac; run `gnuplot " << spec.name << ".gp` in this folder to redraw.\n"
     << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
     << "set title " << quoted(spec.title) << "\nset xlabel " << quoted(spec.xlabel) << "\nset ylabel "
     << quoted(spec.ylabel) << "\n";
  for (const char* term : {"pngcairo noenhanced size 900,540 font ',10'", "svg noenhanced size 900,540"}) {
    const std::string ext = std::string(term).rfind("png", 0) == 0 ? "png" : "svg";
    gp << "set terminal " << term << "\nset output " << quoted(spec.name + "." + ext) << "\n"
       << plot.str() << "\nunset output\n";
  }
  gp.close();
  const std::string cmd = "cd " + quoted(dir.string()) + " && gnuplot " + quoted(spec.name + ".gp") + " 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace mrac
