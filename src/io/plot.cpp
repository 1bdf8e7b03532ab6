#include "io/plot.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <string_view>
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

// A gnuplot string: double-quoted, so that a newline in a title breaks the line (backquotes,
// which gnuplot substitutes even there, become plain quotes).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') out += "\\n";
    else out += c == '`' ? '\'' : c;  // a backquote would run a shell command
  }
  return out + "\"";
}

// A word for the shell.
std::string shell_quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Shortest text that reads back as the same double.
std::string number(double x) {
  if (!std::isfinite(x)) throw std::runtime_error("plot: a non-finite value cannot be drawn");
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// Colour-blind-safe enough, distinct on white: blue, red, green, orange, purple, brown, pink, cyan.
const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];
constexpr const char* kLineGrey = "#404040";

std::string colour(int k) {
  return std::string("lc rgb '") + (k >= 1 ? kPalette[(k - 1) % kPaletteSize] : kLineGrey) + "'";
}

std::string dash(Dash d) {
  switch (d) {
    case Dash::dashed: return "dt 2";
    case Dash::dotted: return "dt 3";
    default: return "dt solid";
  }
}

std::string title_of(const std::string& t) { return t.empty() ? "notitle" : "title " + quoted(t); }

// The named columns of a CSV (header line first, ',' separated, as CsvWriter writes), read in one
// pass; a field that is not a number reads as NaN (the envelope skips it).
std::vector<std::vector<double>> read_columns(const std::filesystem::path& csv, const std::vector<int>& indices) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> out(indices.size());
  int widest = 0;
  for (int i : indices) widest = std::max(widest, i);
  std::vector<std::string_view> fields;
  while (std::getline(in, line)) {
    fields.clear();
    std::size_t start = 0;
    for (int f = 1; f <= widest; ++f) {
      const std::size_t end = std::min(line.find(',', start), line.size());
      fields.emplace_back(line.data() + start, end - start);
      start = end + 1;
      if (end == line.size()) break;
    }
    for (std::size_t c = 0; c < indices.size(); ++c) {
      double v = std::numeric_limits<double>::quiet_NaN();
      const auto k = static_cast<std::size_t>(indices[c] - 1);
      if (k < fields.size()) {
        std::string_view f = fields[k];
        while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
        if (std::from_chars(f.data(), f.data() + f.size(), v).ec != std::errc()) v = std::numeric_limits<double>::quiet_NaN();
      }
      out[c].push_back(v);
    }
  }
  return out;
}

}  // namespace

std::vector<std::size_t> envelope(const double* y, std::size_t n, std::size_t bins) {
  std::vector<std::size_t> kept;
  if (n <= 2 * bins + 2) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(y[i])) kept.push_back(i);
    return kept;
  }
  kept.reserve(2 * bins + 2);
  const auto keep = [&](std::size_t i) {
    if (std::isfinite(y[i]) && (kept.empty() || kept.back() < i)) kept.push_back(i);
  };
  keep(0);
  for (std::size_t b = 0; b < bins; ++b) {
    const std::size_t from = b * n / bins, to = (b + 1) * n / bins;
    std::size_t lo = to, hi = to;
    for (std::size_t i = from; i < to; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (lo == to || y[i] < y[lo]) lo = i;
      if (hi == to || y[i] > y[hi]) hi = i;
    }
    if (lo == to) continue;
    keep(std::min(lo, hi));
    keep(std::max(lo, hi));
  }
  keep(n - 1);
  return kept;
}

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::string plot_script(const std::filesystem::path& dir, const PlotSpec& spec) {
  if (spec.series.empty()) throw std::runtime_error("plot " + spec.name + ": no series");
  std::ostringstream data, plot, head;
  // Each large file's columns, read once for all its series.
  std::map<std::string, std::map<int, std::vector<double>>> large;
  {
    std::map<std::string, std::vector<int>> wanted;
    for (const PlotSeries& s : spec.series)
      if (!s.file.empty() && !s.points)
        for (const std::string* c : {&s.x_column, &s.y_column}) wanted[s.file].push_back(column_index(dir / s.file, *c));
    for (auto& [file, indices] : wanted) {
      std::vector<std::vector<double>> columns = read_columns(dir / file, indices);
      if (columns.empty() || columns[0].size() <= 2 * kPlotBins + 2) continue;
      for (std::size_t c = 0; c < indices.size(); ++c) large[file][indices[c]] = std::move(columns[c]);
    }
  }
  int next_colour = 1;
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const PlotSeries& s = spec.series[i];
    std::string source, x = "1", y = "2";
    // gaps[k]: points before k whose x or y is not finite; where some lie between two points
    // kept, a blank line breaks the curve, as gnuplot breaks it at such a row of the file.
    const auto write_block = [&](const std::vector<double>& xs, const std::vector<double>& ys, const std::vector<std::size_t>& at,
                                 const std::vector<std::size_t>* gaps) {
      const std::string block = "$series" + std::to_string(i + 1);
      data << block << " << EOD\nx,y\n";  // a header line, as the CSV files have
      for (std::size_t j = 0; j < at.size(); ++j) {
        if (gaps && j > 0 && (*gaps)[at[j]] != (*gaps)[at[j - 1] + 1]) data << "\n";
        data << number(xs[at[j]]) << "," << number(ys[at[j]]) << "\n";
      }
      data << "EOD\n";
      source = block;
    };
    if (s.file.empty()) {
      if (s.x.size() != s.y.size() || s.x.empty())
        throw std::runtime_error("plot " + spec.name + ": inline series " + s.title + " needs as many x as y values");
      std::vector<std::size_t> all(s.x.size());
      for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
      write_block(s.x, s.y, all, nullptr);
    } else if (const auto it = large.find(s.file); it != large.end() && !s.points) {
      const std::vector<double>& xs = it->second.at(column_index(dir / s.file, s.x_column));
      std::vector<double> ys = it->second.at(column_index(dir / s.file, s.y_column));
      std::vector<std::size_t> gaps(ys.size() + 1, 0);
      for (std::size_t k = 0; k < ys.size(); ++k) {
        if (!std::isfinite(xs[k])) ys[k] = std::numeric_limits<double>::quiet_NaN();  // a row not drawn
        gaps[k + 1] = gaps[k] + !std::isfinite(ys[k]);
      }
      const std::vector<std::size_t> at = envelope(ys.data(), ys.size());
      data << "# " << s.file << " " << s.y_column << ": " << ys.size() << " rows, drawn as their envelope over "
           << kPlotBins << " runs (" << at.size() << " points)\n";
      write_block(xs, ys, at, &gaps);
    } else {
      const auto csv = dir / s.file;
      source = quoted(s.file);
      x = std::to_string(column_index(csv, s.x_column));
      y = std::to_string(column_index(csv, s.y_column));
    }
    if (s.y_scale != 1) y = "(" + number(s.y_scale) + "*$" + y + ")";
    const int c = s.color >= 1 ? s.color : next_colour++;
    plot << (i ? ", \\\n     " : "plot ") << source << " using " << x << ":" << y
         << (s.points ? " with points pt 7 ps 0.5 " : " with lines lw 1.5 " + dash(s.dash) + " ") << colour(c) << " "
         << title_of(s.title);
  }
  // Horizontal lines as constant functions (so that autoscaling keeps them in view), vertical
  // ones as arrows across the graph (they cannot widen the x range); their key entries follow.
  for (const PlotLine& l : spec.hlines)
    plot << ", \\\n     " << number(l.value) << " with lines lw 1.2 " << dash(l.dash) << " " << colour(l.color) << " "
         << title_of(l.label);
  for (std::size_t i = 0; i < spec.vlines.size(); ++i) {
    const PlotLine& l = spec.vlines[i];
    head << "set arrow " << i + 1 << " from first " << number(l.value) << ", graph 0 to first " << number(l.value)
         << ", graph 1 nohead front lw 1.2 " << dash(l.dash) << " " << colour(l.color) << "\n";
    if (!l.label.empty())
      plot << ", \\\n     keyentry with lines lw 1.2 " << dash(l.dash) << " " << colour(l.color) << " " << title_of(l.label);
  }
  for (const KeyEntry& k : spec.key_entries)
    plot << ", \\\n     keyentry with lines lw 1.5 " << dash(k.dash) << " " << colour(k.color) << " " << title_of(k.title);

  std::ostringstream gp;
  gp << "# Rendered by mrac; run `gnuplot " << spec.name << ".gp` in this folder to redraw.\n"
     << "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
     << (spec.key == KeyPlacement::below ? "set key below center horizontal maxrows 4\n"
                                         : "set key outside right top vertical Left reverse\n")
     << (spec.log_y ? "set logscale y\n" : "") << "set title " << quoted(spec.title) << "\nset xlabel "
     << quoted(spec.xlabel) << "\nset ylabel " << quoted(spec.ylabel) << "\n"
     << head.str() << data.str();
  for (const char* term : {"pngcairo noenhanced size 1000,560 font ',10'", "svg noenhanced size 1000,560"}) {
    const std::string ext = std::string(term).rfind("png", 0) == 0 ? "png" : "svg";
    gp << "set terminal " << term << "\nset output " << quoted(spec.name + "." + ext) << "\n"
       << plot.str() << "\nunset output\n";
  }
  return gp.str();
}

bool render_plot(const std::filesystem::path& dir, const PlotSpec& spec) {
  if (!gnuplot_available()) return false;
  const std::string script = plot_script(dir, spec);
  std::ofstream gp(dir / (spec.name + ".gp"));
  gp << script;
  gp.close();
  const std::string cmd = "cd " + shell_quoted(dir.string()) + " && gnuplot " + shell_quoted(spec.name + ".gp") + " 2>/dev/null";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace mrac
