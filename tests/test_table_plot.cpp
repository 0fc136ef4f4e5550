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

#include <fstream>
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
                                             "match--recall_vs_1-precision--graf1--real-pair"}));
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
  EXPECT_EQ(files.size(), 6u);
  for (const auto& f : figs) {
    const std::string svg = slurp(dir + "/" + f.name + ".svg");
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
  EXPECT_NE(out.find("3 figure(s), 6 file(s)"), std::string::npos) << out;
}

}  // namespace
