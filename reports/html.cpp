// Self-contained HTML report (see html.hpp).
#include "reports/html.hpp"

#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "harness/core/errors.hpp"
#include "reports/report_check.hpp"
#include "reports/table.hpp"

namespace fb {
namespace {

std::string esc(const std::string& s) { return html_escape(s); }

std::string val(const json& j) {
  if (j.is_string()) return j.get<std::string>();
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// Removes the figures' scratch folder (flat: gnuplot scripts, data, SVGs).
void remove_scratch(const std::string& dir) {
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") ::unlink((dir + "/" + n).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(dir.c_str());
}

// Gives the ids of one inline SVG a prefix, so several gnuplot figures (which
// all define gpPt0, gnuplot_plot_1, ...) can share a page.
std::string inline_svg(std::string svg, const std::string& prefix) {
  const auto start = svg.find("<svg");
  if (start != std::string::npos) svg = svg.substr(start);
  std::string out;
  for (size_t i = 0; i < svg.size();) {
    bool hit = false;
    for (const char* pat : {"id='", "id=\"", "href='#", "href=\"#", "url(#"}) {
      const size_t n = std::char_traits<char>::length(pat);
      if (svg.compare(i, n, pat) == 0) {
        out += pat + prefix;
        i += n;
        hit = true;
        break;
      }
    }
    if (!hit) out += svg[i++];
  }
  return out;
}

const char* kCss = R"(body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table.fb-table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
table.fb-table th,table.fb-table td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
table.fb-table th:first-child{text-align:left}table.fb-table thead th{background:#f2f2f2}
tr.fb-foot td,tr.fb-foot th{border-top:2px solid #888}
figure.fb-figure{margin:1em 0}figure.fb-figure svg{max-width:100%;height:auto}
.fb-failed{color:#a00}code{background:#f4f4f4;padding:0 .2em})";

}  // namespace

std::string html_report(const json& report, const std::string& source, const HtmlOptions& opt) {
  if (!member(report, "records").is_array()) throw InputError(source, "$.records: missing or not an array");
  std::ostringstream os;
  const std::string suite = string_member(member(report, "suite"), "name");
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>featbench report: " << esc(suite)
     << "</title>\n<style>\n"
     << kCss << "\n</style>\n</head>\n<body>\n";
  const json& summary = member(report, "summary");
  auto count = [](const json& v) { return v.is_number_integer() ? v.dump() : std::string("?"); };
  const std::string cases = count(member(summary, "cases")), failed_n = count(member(summary, "failed"));
  os << "<h1>featbench report: suite '" << esc(suite) << "'</h1>\n<p>" << esc(source) << ": " << cases
     << " cases, <span class=\"" << (failed_n != "0" ? "fb-failed" : "") << "\">" << failed_n
     << " failed</span>.</p>\n";

  // Provenance, flattened.
  os << "<h2 id=\"provenance\">Provenance</h2>\n<table class=\"fb-table fb-provenance\">\n<tbody>\n";
  std::function<void(const std::string&, const json&)> flat = [&](const std::string& k, const json& v) {
    if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it)
        if (it.key() != "samples_ms") flat(k.empty() ? it.key() : k + "." + it.key(), *it);
    } else {
      os << "<tr><th>" << esc(k) << "</th><td>" << esc(val(v)) << "</td></tr>\n";
    }
  };
  flat("", member(report, "provenance"));
  if (report.contains("suite"))
    os << "<tr><th>suite.hash</th><td>" << esc(string_member(report["suite"], "hash")) << "</td></tr>\n";
  os << "</tbody>\n</table>\n";

  // Summary per task label: components x headline metrics (mean) and median times.
  std::vector<std::string> labels;
  for (const auto& r : report["records"]) {
    const std::string l = string_member(r, "label");
    if (std::find(labels.begin(), labels.end(), l) == labels.end()) labels.push_back(l);
  }
  os << "<h2 id=\"summary\">Summary</h2>\n";
  for (const auto& l : labels) {
    os << "<h3>" << esc(l) << "</h3>\n";
    const std::vector<std::string> head = headline_metrics(report, l);
    for (const auto& m : head) {
      TableOptions t;
      t.metric = m;
      t.rows = "component";
      t.cols = "transform@level";
      t.where = {{"label", l}};
      try {
        os << "<p>" << esc(m) << " (mean over dataset items)</p>\n" << render_pivot(make_pivot(report, t), "html", 3);
      } catch (const InputError&) {
        os << "<p>" << esc(m) << ": no successful case.</p>\n";
      }
    }
    std::set<std::string> keys;
    for (const auto& r : report["records"])
      if (string_member(r, "label") == l && member(r, "timing").is_object())
        for (auto it = r["timing"].begin(); it != r["timing"].end(); ++it) keys.insert(it.key());
    if (!keys.empty()) {
      TableOptions t;
      t.rows = "component";
      t.cols = "transform";
      t.agg = "median";
      t.where = {{"label", l}};
      for (const auto& k : keys) {
        t.metric = "timing." + k;
        try {
          os << "<p>" << esc(k) << ": median wall time per call (ms)</p>\n"
             << render_pivot(make_pivot(report, t), "html", 3);
        } catch (const InputError&) {
        }
      }
    }
  }
  const auto cms = confusions(report, {});
  if (!cms.empty()) {
    os << "<h2 id=\"confusion\">Confusion matrices</h2>\n";
    for (const auto& c : cms) os << "<h3>" << esc(c.name) << "</h3>\n" << render_confusion(c, "html", 3);
  }

  if (opt.plots) {
    os << "<h2 id=\"figures\">Figures</h2>\n";
    PlotOptions po = opt.plot;
    po.svg = true;
    po.png = false;
    const auto figs = make_figures(report, po);
    char tmpl[] = "/tmp/featbench-html-XXXXXX";
    if (!::mkdtemp(tmpl)) throw std::runtime_error("cannot create a temporary folder");
    const std::string dir = tmpl;
    try {
      render_figures(figs, dir, po);
    } catch (...) {
      remove_scratch(dir);
      throw;
    }
    int k = 0;
    for (const auto& f : figs) {
      std::ifstream in(dir + "/" + f.name + ".svg");
      std::stringstream ss;
      ss << in.rdbuf();
      os << "<figure class=\"fb-figure\" id=\"fig-" << esc(f.name) << "\">\n"
         << inline_svg(ss.str(), "f" + std::to_string(++k) + "-") << "\n<figcaption>" << esc(f.title)
         << "</figcaption>\n</figure>\n";
    }
    if (figs.empty()) os << "<p>No figure: no transform levels, curves or input sizes in this report.</p>\n";
    remove_scratch(dir);
  }

  os << "<h2 id=\"failed\">Failed cases</h2>\n";
  std::vector<std::pair<std::string, std::vector<std::string>>> failed;
  for (const auto& r : report["records"])
    if (string_member(r, "status") != "ok")
      failed.push_back({string_member(r, "case_id"), {string_member(r, "error")}});
  if (failed.empty()) {
    os << "<p>None: every case ran.</p>\n";
  } else {
    os << "<table class=\"fb-table fb-failed-cases\">\n<thead><tr><th>case</th><th>error</th></tr></thead>\n<tbody>\n";
    for (const auto& [id, e] : failed)
      os << "<tr><th>" << esc(id) << "</th><td class=\"fb-failed\">" << esc(e[0]) << "</td></tr>\n";
    os << "</tbody>\n</table>\n";
  }
  os << "</body>\n</html>\n";
  return os.str();
}

}  // namespace fb
