#pragma once
// `featbench html REPORT.json --out report.html`: one self-contained page
// (CSS inline, figures as inline SVG, no external URL) with the provenance,
// summary tables, pivot tables per headline metric, confusion matrices, the
// figures of `featbench plot`, and the failed cases.
#include <string>

#include <nlohmann/json.hpp>

#include "reports/plot.hpp"

namespace fb {

struct HtmlOptions {
  bool plots = true;  // false: no figures (gnuplot not needed)
  PlotOptions plot;
};

std::string html_report(const nlohmann::json& report, const std::string& source, const HtmlOptions& opt);

}  // namespace fb
