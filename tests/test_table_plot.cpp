// Tables and plots of a small synthetic report (tests/data/small-report.json,
// handwritten: three detectors x two viewpoint levels x two items, a failed
// case, two recall-vs-1-precision curves and a 3-class confusion matrix).
// Tables must match tests/data/expected exactly; the expected cells were
// checked by hand, e.g. harris[sigma_i=1.5] at 20 deg = (0.80 + 0.70) / 2 =
// 0.750, and the confusion matrix's wall recall 50 / 55 = 0.909, wall
// precision 50 / 57 = 0.877, accuracy 130 / 150 = 0.867. Plots are checked by
// structure: the gnuplot script and data exactly, and in the SVG one
// <g id="gnuplot_plot_N"><title>label</title> group per series, in the
// component's colour.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <regex>
#include <sstream>

#include "harness/core/errors.hpp"
#include "reports/plot.hpp"
#include "reports/report.hpp"
#include "reports/table.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

std::string data(const std::string& name) { return std::string(FB_TEST_DATA) + "/" + name; }

using fbtest::slurp;

const json& small() {
  static const json r = read_report(data("small-report.json"));
  return r;
}

TableOptions viewpoint_table(const std::string& format) {
  TableOptions t;
  t.metric = "repeatability";
  t.rows = "detector";
  t.cols = "level";
  t.format = format;
  t.where = {{"transform", "viewpoint"}};
  return t;
}

TEST(Table, PivotMatchesExpectations) {
  EXPECT_EQ(render_pivot(make_pivot(small(), viewpoint_table("md")), "md", 3), slurp(data("expected/pivot.md")));
  EXPECT_EQ(render_pivot(make_pivot(small(), viewpoint_table("latex")), "latex", 3), slurp(data("expected/pivot.tex")));
  TableOptions t;
  t.metric = "timing.detect_b";
  t.rows = "component";
  t.cols = "item";
  t.agg = "median";
  EXPECT_EQ(render_pivot(make_pivot(small(), t), "csv", 3), slurp(data("expected/pivot-timing.csv")));
  TableOptions h;
  h.metric = "point_repeatability";
  h.rows = "level";
  h.cols = "detector";
  h.where = {{"label", "syn"}};
  EXPECT_EQ(render_pivot(make_pivot(small(), h), "html", 2), slurp(data("expected/pivot.html")));
}

TEST(Table, CellsAggregateTheCasesTheyHold) {
  const Pivot p = make_pivot(small(), viewpoint_table("md"));
  ASSERT_EQ(p.rows, (std::vector<std::string>{"harris[sigma_i=1.5]", "harris[sigma_i=2.0]", "sift.opencv"}));
  ASSERT_EQ(p.cols, (std::vector<std::string>{"20", "40"}));
  EXPECT_DOUBLE_EQ(*p.cells[2][1], (0.60 + 0.64) / 2);
  EXPECT_EQ(p.counts[0][0], 2);
  TableOptions med = viewpoint_table("md");
  med.agg = "median";
  med.rows = "component";
  med.cols = "transform";
  // sift: 0.90, 0.88, 0.60, 0.64 -> median (0.64 + 0.88) / 2
  EXPECT_DOUBLE_EQ(*make_pivot(small(), med).cells[2][0], (0.64 + 0.88) / 2);
}

TEST(Table, ConfusionMatrixInTheSeedLayout) {
  const auto cms = confusions(small(), {});
  ASSERT_EQ(cms.size(), 1u);
  EXPECT_EQ(render_confusion(cms[0], "md", 3), slurp(data("expected/confusion.md")));
  EXPECT_EQ(render_confusion(cms[0], "latex", 3), slurp(data("expected/confusion.tex")));
}

TEST(Table, BadOptionsNameTheOption) {
  TableOptions t = viewpoint_table("md");
  t.rows = "colour";
  try {
    make_pivot(small(), t);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dimension 'colour'"), std::string::npos) << e.what();
  }
  t = viewpoint_table("md");
  t.metric = "nonexistent";
  EXPECT_THROW(make_pivot(small(), t), InputError);
  t = viewpoint_table("docx");
  EXPECT_THROW(make_pivot(small(), t), InputError);
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " table " + data("small-report.json") + " --rows colour", &out), 2);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " table " + data("small-report.json") +
                                  " --rows detector --cols level --where transform=viewpoint",
                              &out),
            0);
  EXPECT_EQ(out, slurp(data("expected/pivot.md")));
}

TEST(Plot, FiguresOfTheSmallReport) {
  const auto figs = make_figures(small(), {});
  std::vector<std::string> names;
  for (const auto& f : figs) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"syn--repeatability-vs-viewpoint", "syn--time-detect_b-vs-input-size",
                                             "match--recall_vs_1-precision--graf1--real-pair",
                                             "confusion--cls_codebook_scan-0"}));
  EXPECT_EQ(figs[0].series.size(), 3u);
  EXPECT_EQ(figs[1].series.size(), 3u);
  EXPECT_EQ(figs[2].series.size(), 2u);
  EXPECT_EQ(gnuplot_script(figs[0], true, true), slurp(data("expected/syn--repeatability-vs-viewpoint.gp")));
  EXPECT_EQ(gnuplot_data(figs[0]), slurp(data("expected/syn--repeatability-vs-viewpoint.dat")));
  // One colour per component across figures.
  EXPECT_EQ(figs[0].series[2].label, "sift.opencv");
  EXPECT_EQ(figs[2].series[1].label, "sift.opencv");
  EXPECT_EQ(figs[0].series[2].colour, figs[2].series[1].colour);
  EXPECT_EQ(figs[0].series[0].colour, figs[1].series[0].colour);
  EXPECT_NE(figs[0].series[0].colour, figs[0].series[1].colour);
}

bool ci() {
  const char* c = std::getenv("CI");
  return c && *c && std::string(c) != "false" && std::string(c) != "0";
}

TEST(Plot, GnuplotDrawsOneSeriesGroupPerComponent) {
  if (!gnuplot_available()) {
    if (ci()) FAIL() << "gnuplot missing under CI (scripts/setup.sh installs gnuplot-nox)";
    GTEST_SKIP() << "gnuplot not installed";
  }
  const std::string dir = ::testing::TempDir() + "fbplot";
  const auto figs = make_figures(small(), {});
  const auto files = render_figures(figs, dir, {});
  EXPECT_EQ(files.size(), 8u);
  for (const auto& f : figs) {
    const std::string svg = slurp(dir + "/" + f.name + ".svg");
    if (f.heatmap()) {
      for (const auto& c : f.classes) EXPECT_NE(svg.find(">" + c + "<"), std::string::npos) << f.name << " " << c;
      EXPECT_NE(svg.find("<image"), std::string::npos) << "the matrix is drawn as an image";
      continue;
    }
    std::regex group("<g id=\"gnuplot_plot_([0-9]+)\" ><title>([^<]*)</title>");
    std::vector<std::string> titles;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), group); it != std::sregex_iterator(); ++it)
      titles.push_back((*it)[2]);
    ASSERT_EQ(titles.size(), f.series.size()) << f.name;
    for (size_t i = 0; i < titles.size(); ++i) {
      EXPECT_EQ(titles[i], f.series[i].label);
      // gnuplot writes the colour as rgb(r, g, b) with 3-wide fields.
      const std::string& c = f.series[i].colour;
      char rgb[32];
      std::snprintf(rgb, sizeof rgb, "stroke='rgb(%3d, %3d, %3d)'", std::stoi(c.substr(1, 2), nullptr, 16),
                    std::stoi(c.substr(3, 2), nullptr, 16), std::stoi(c.substr(5, 2), nullptr, 16));
      EXPECT_NE(svg.find(rgb), std::string::npos) << f.name << " " << rgb;
    }
    EXPECT_NE(svg.find(f.xlabel), std::string::npos);
    const std::string png = slurp(dir + "/" + f.name + ".png");
    ASSERT_GT(png.size(), 1000u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " plot " + data("small-report.json") + " --out " + dir + "2", &out), 0)
      << out;
  EXPECT_NE(out.find("4 figure(s), 8 file(s)"), std::string::npos) << out;
}

// A report of n detectors ("d00", "d01", ...) on two transforms, one level each.
json many_components(int n) {
  json recs = json::array();
  for (int d = 0; d < n; ++d)
    for (const char* t : {"rotation", "viewpoint"}) {
      char name[8];
      std::snprintf(name, sizeof name, "d%02d", d);
      json r = {{"label", "syn"},
                {"task", "repeatability2d"},
                {"status", "ok"},
                {"case_id", std::string(name) + t},
                {"components", {{"detector", {{"name", name}, {"params", json::object()}}}}},
                {"dataset", {{"name", "synthetic2d"}, {"item", "a"}}},
                {"transform", {{"name", t}, {"level", 10}}},
                {"metrics", {{"repeatability", 0.5 + 0.01 * d}}}};
      if (d == 3) r["components"]["detector"]["as"] = "Harris σ=2";
      recs.push_back(r);
    }
  return {{"records", recs}, {"suite", {{"tasks", json::array()}}}};
}

TEST(Plot, StylesNeverCollideInAFigureAndFollowTheComponent) {
  // 20 components: the old palette of 14 repeated colour and point from the 15th.
  PlotOptions o;
  o.metrics = {"repeatability"};
  const auto figs = make_figures(many_components(20), o);
  ASSERT_EQ(figs.size(), 2u);
  std::map<std::string, std::pair<std::string, int>> style;
  for (const auto& f : figs) {
    ASSERT_EQ(f.series.size(), 20u);
    std::set<std::pair<std::string, int>> seen;
    for (const auto& s : f.series) {
      EXPECT_TRUE(seen.insert({s.colour, s.point_type}).second) << f.name << ": " << s.label << " repeats a style";
      auto [it, fresh] = style.emplace(s.label, std::make_pair(s.colour, s.point_type));
      if (!fresh) EXPECT_EQ(it->second, std::make_pair(s.colour, s.point_type)) << s.label;
      EXPECT_NE(std::find(plot_palette().begin(), plot_palette().end(), s.colour), plot_palette().end());
    }
  }
  // The first 8 components get the 8 Okabe–Ito colours, each once.
  std::set<std::string> first8;
  for (size_t i = 0; i < 8; ++i) first8.insert(figs[0].series[i].colour);
  EXPECT_EQ(first8.size(), 8u);
  // Past 56 (8 colours x 7 points) a figure still has no repeated pair.
  const auto big = make_figures(many_components(60), o);
  std::set<std::pair<std::string, int>> seen;
  for (const auto& s : big[0].series) seen.insert({s.colour, s.point_type});
  EXPECT_EQ(seen.size(), 56u);  // every pair used; the 4 beyond cannot be unique
}

TEST(Plot, AliasesNameTheSeriesAndTableRows) {
  PlotOptions o;
  o.metrics = {"repeatability"};
  const auto figs = make_figures(many_components(5), o);
  std::vector<std::string> labels;
  for (const auto& s : figs[0].series) labels.push_back(s.label);
  EXPECT_NE(std::find(labels.begin(), labels.end(), "Harris σ=2"), labels.end());
  EXPECT_EQ(std::find(labels.begin(), labels.end(), "d03"), labels.end());
  TableOptions t;
  t.metric = "repeatability";
  t.rows = "component";
  t.cols = "transform";
  const Pivot p = make_pivot(many_components(5), t);
  EXPECT_NE(std::find(p.rows.begin(), p.rows.end(), "Harris σ=2"), p.rows.end());
  // Roles in one order everywhere: detector before descriptor.
  json rec = {{"components",
               {{"descriptor", {{"name", "zncc"}, {"params", json::object()}}},
                {"detector", {{"name", "harris"}, {"params", json::object()}}}}}};
  EXPECT_EQ(component_labels(json::array({rec}))[0], "harris + zncc");
}

TEST(Table, SeveralReportsSideBySideAndRolesInOneOrder) {
  json worse = small();
  for (auto& r : worse["records"])
    if (r["metrics"].contains("repeatability") && r["metrics"]["repeatability"].is_number())
      r["metrics"]["repeatability"] = r["metrics"]["repeatability"].get<double>() - 0.1;
  const json both = combine_reports({small(), worse}, {"base", "new"});
  TableOptions t = viewpoint_table("md");
  t.cols = "report";
  t.where = {{"transform", "viewpoint"}, {"level", "20"}};
  const Pivot p = make_pivot(both, t);
  EXPECT_EQ(p.cols, (std::vector<std::string>{"base", "new"}));
  ASSERT_EQ(p.rows.size(), 3u);
  for (size_t r = 0; r < 3; ++r) EXPECT_NEAR(*p.cells[r][0] - *p.cells[r][1], 0.1, 1e-12) << p.rows[r];
  // n per cell on request: 2 dataset items per cell.
  t.show_n = true;
  EXPECT_NE(render_pivot(make_pivot(both, t), "md", 3).find(" (n=2) |"), std::string::npos);
  // One curve per component and report.
  const auto figs = make_figures(both, {});
  ASSERT_FALSE(figs.empty());
  ASSERT_EQ(figs[0].series.size(), 6u);
  EXPECT_EQ(figs[0].series[0].label, "harris[sigma_i=1.5] (base)");
  EXPECT_THROW(combine_reports({small(), worse}, {"one"}), InputError);
  // A role's part of a label in the display order (detector before descriptor).
  json rec = {{"components",
               {{"descriptor", {{"name", "zncc"}, {"params", json::object()}}},
                {"detector", {{"name", "harris"}, {"params", json::object()}}}}}};
  EXPECT_EQ(dimension_value(rec, "detector", "harris + zncc"), "harris");
  EXPECT_EQ(dimension_value(rec, "descriptor", "harris + zncc"), "zncc");
}

TEST(Plot, BoundedAxesAreClampedTimingsUseLogAxesLegendsSitBelow) {
  const auto figs = make_figures(small(), {});
  ASSERT_GE(figs.size(), 3u);
  const std::string rep = gnuplot_script(figs[0], true, false);
  EXPECT_NE(rep.find("set yrange [0:1]\n"), std::string::npos) << rep;
  EXPECT_NE(rep.find("set key at screen 0.5, screen 0.01 center bottom horizontal maxcols 4"), std::string::npos);
  EXPECT_NE(rep.find("set bmargin 5.5\n"), std::string::npos);  // 3 series: one legend row
  const std::string time = gnuplot_script(figs[1], true, false);
  EXPECT_NE(time.find("set logscale x\nset logscale y\n"), std::string::npos) << time;
  // recall versus 1 - precision: both axes end at 0 and 1, no offsets past them.
  const std::string pr = gnuplot_script(figs[2], true, false);
  EXPECT_NE(pr.find("set xrange [0:1]\nset yrange [0:1]\n"), std::string::npos) << pr;
  EXPECT_EQ(pr.find("set offsets"), std::string::npos) << pr;
}

TEST(Plot, PdfAndTikzBesidesSvgAndPng) {
  if (!gnuplot_available()) {
    if (ci()) FAIL() << "gnuplot missing under CI (scripts/setup.sh installs gnuplot-nox)";
    GTEST_SKIP() << "gnuplot not installed";
  }
  const std::string dir = ::testing::TempDir() + "fbplot-paper";
  std::string out;
  ASSERT_EQ(fbtest::run_shell(fbtest::cli() + " plot " + data("small-report.json") + " --format pdf,tex --out " + dir,
                              &out),
            0)
      << out;
  EXPECT_NE(out.find("4 figure(s), 8 file(s)"), std::string::npos) << out;
  const std::string pdf = slurp(dir + "/syn--repeatability-vs-viewpoint.pdf");
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  const std::string tex = slurp(dir + "/syn--time-detect_b-vs-input-size.tex");
  EXPECT_NE(tex.find("\\begin{tikzpicture}"), std::string::npos);
  EXPECT_EQ(tex.find("\\documentclass"), std::string::npos) << "for \\input, not standalone";
  // Report text reaches LaTeX escaped: "detect_b" as detect\_b.
  EXPECT_NE(tex.find("detect\\_b"), std::string::npos);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " plot " + data("small-report.json") + " --format gif --out " + dir,
                              &out),
            2);
  EXPECT_NE(out.find("'gif' is not one of svg, png, pdf, tex"), std::string::npos) << out;
}

}  // namespace
