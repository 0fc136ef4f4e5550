#pragma once
// `featbench plot REPORT.json --out DIR`: the figures of this field, drawn by
// gnuplot (Debian's gnuplot-nox) from generated scripts and data files:
//   - metric versus transform level, one line per component (repeatability
//     versus viewpoint angle), for every task label, transform and headline metric;
//   - curves stored in records (REPORT_FORMAT.md: "curves"), e.g. recall versus
//     1 - precision, one line per component per case;
//   - timing versus input size (timing.<key>.input_size), one line per component.
// SVG and PNG (pngcairo). Each component keeps its colour and point type in
// every figure of a report: a fixed palette indexed by the sorted component labels.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace fb {

using json = nlohmann::json;

struct PlotOptions {
  std::vector<std::string> metrics;  // empty: each task's headline metrics
  std::string agg = "mean";          // over dataset items: "mean" | "median"
  bool svg = true, png = true;
  std::string gnuplot = "gnuplot";  // executable
};

struct Series {
  std::string label, colour;
  int point_type = 7;
  std::vector<std::pair<double, double>> points;
};

struct Figure {
  std::string name;  // file stem, [A-Za-z0-9._-] only
  std::string title, xlabel, ylabel;
  bool y_unit_interval = false;  // y in [0, 1]
  std::vector<Series> series;
};

// The Okabe–Ito colour-blind-safe palette (Okabe & Ito 2008), then Tableau 10.
const std::vector<std::string>& plot_palette();

// Figures of a report (pure; no file written).
std::vector<Figure> make_figures(const json& report, const PlotOptions& opt);

// The gnuplot script (reads <name>.dat, writes <name>.svg / <name>.png in the
// current directory) and the data file (one block per series).
std::string gnuplot_script(const Figure& f, bool svg, bool png);
std::string gnuplot_data(const Figure& f);

// Writes <dir>/<name>.{gp,dat} and runs gnuplot in `dir`; returns the image
// paths. Throws InputError when gnuplot is missing or fails (README: plot).
std::vector<std::string> render_figures(const std::vector<Figure>& figs, const std::string& dir,
                                        const PlotOptions& opt);

bool gnuplot_available(const std::string& exe = "gnuplot");

}  // namespace fb
