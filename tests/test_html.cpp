// The HTML report: self-contained (no external URL, no file reference), with
// the provenance, tables, inline figures and failed cases; and rendered by
// headless Chromium (Debian's chromium), which must lay out every table and
// figure with a non-zero size (FEATBENCH_WITH_BROWSER_TESTS=OFF: skipped, and
// scripts/setup.sh does not install chromium).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "reports/html.hpp"
#include "reports/plot.hpp"
#include "reports/report.hpp"
#include "test_util.hpp"

using namespace fb;

namespace {

const json& small() {
  static const json r = read_report(std::string(FB_TEST_DATA) + "/small-report.json");
  return r;
}

size_t count_of(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

bool ci() {
  const char* c = std::getenv("CI");
  return c && *c && std::string(c) != "false" && std::string(c) != "0";
}

std::string chromium() {
  for (const char* exe : {"chromium", "chromium-browser"})
    if (std::system((std::string("command -v ") + exe + " >/dev/null 2>&1").c_str()) == 0) return exe;
  return "";
}

TEST(Html, SelfContainedPageWithEverySection) {
  HtmlOptions o;
  o.plots = gnuplot_available();
  const std::string page = html_report(small(), "small-report.json", o);
  for (const char* s : {"id=\"provenance\"", "id=\"summary\"", "id=\"confusion\"", "id=\"failed\"", "id=\"contents\"",
                        "synthetic failure for the test", "fnv1a64:0123456789abcdef", "harris[sigma_i=1.5]", "<style>"})
    EXPECT_NE(page.find(s), std::string::npos) << s;
  // No fetched resource: no src=, no link, no http(s) URL outside SVG namespace declarations.
  EXPECT_EQ(page.find("src="), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
  std::string stripped =
      std::regex_replace(page, std::regex("xmlns(:xlink)?=\"http://www\\.w3\\.org/[0-9]+/(svg|xlink)\""), "");
  EXPECT_EQ(stripped.find("http://"), std::string::npos);
  EXPECT_EQ(stripped.find("https://"), std::string::npos);
  EXPECT_EQ(count_of(page, "<table"), 7u);  // provenance, 4 summary pivots, confusion, failed cases
  // Results first, provenance folded at the end; every table in a scrolling box.
  EXPECT_LT(page.find("id=\"summary\""), page.find("id=\"provenance\""));
  EXPECT_LT(page.find("id=\"failed\""), page.find("<details class=\"fb-provenance\">"));
  EXPECT_EQ(count_of(page, "<div class=\"fb-scroll\">"), 7u);
  EXPECT_EQ(count_of(page, "class=\"fb-table fb-sortable\""), 4u);  // the pivots
  if (o.plots) {
    EXPECT_EQ(count_of(page, "<svg"), 4u);  // 3 figures and the confusion heatmap
    // ids made unique per figure
    EXPECT_EQ(count_of(page, "id='f1-gpPt0'"), 1u);
    EXPECT_EQ(count_of(page, "id='f2-gpPt0'"), 1u);
    EXPECT_EQ(count_of(page, "id='gpPt0'"), 0u);
  }
}

std::string unbase64(const std::string& in) {
  const std::string t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned v = 0;
  int bits = 0;
  for (char c : in) {
    if (c == '=') break;
    v = (v << 6) | static_cast<unsigned>(t.find(c));
    bits += 6;
    if (bits >= 8) out += static_cast<char>((v >> (bits -= 8)) & 0xff);
  }
  return out;
}

// Past the budget, figures are lazily loaded images with the SVG as a data:
// URI (the page stays self-contained): a budget of 1 byte makes all 4 lazy.
TEST(Html, FiguresPastTheBudgetAreLazyImages) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed";
  HtmlOptions o;
  o.figure_budget_bytes = 1;
  const std::string page = html_report(small(), "small-report.json", o);
  EXPECT_EQ(count_of(page, "<svg"), 0u);
  EXPECT_EQ(count_of(page, "<img class=\"fb-lazy\" loading=\"lazy\""), 4u);
  EXPECT_EQ(count_of(page, "src="), 4u);
  EXPECT_EQ(count_of(page, "src=\"data:image/svg+xml;base64,"), 4u);  // nothing fetched
  EXPECT_NE(page.find("id=\"figures-lazy\">4 figure(s)"), std::string::npos);
  // The first image decodes to gnuplot's SVG with its series groups.
  const size_t p = page.find("base64,") + 7;
  const std::string svg = unbase64(page.substr(p, page.find('"', p) - p));
  EXPECT_NE(svg.find("<svg"), std::string::npos) << svg.substr(0, 200);
  EXPECT_NE(svg.find("gnuplot_plot_1"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // Every figure keeps its caption; the default budget embeds all 4 inline.
  EXPECT_EQ(count_of(page, "<figcaption>"), 4u);
  const std::string inl = html_report(small(), "small-report.json", {});
  EXPECT_EQ(count_of(inl, "<svg"), 4u);
  EXPECT_EQ(count_of(inl, "loading=\"lazy\""), 0u);
}

TEST(Html, HeadlessChromiumRendersTablesAndFigures) {
#ifdef FB_NO_BROWSER_TESTS
  GTEST_SKIP() << "needs featbench configured with FEATBENCH_WITH_BROWSER_TESTS=ON (and chromium installed)";
#endif
  const std::string exe = chromium();
  if (exe.empty() || !gnuplot_available()) {
    if (ci()) FAIL() << "chromium or gnuplot missing under CI (scripts/setup.sh installs chromium and gnuplot-nox)";
    GTEST_SKIP() << "chromium or gnuplot not installed";
  }
  const std::string dir = ::testing::TempDir() + "fbhtml";
  ASSERT_EQ(fbtest::run_shell("rm -rf '" + dir + "' && mkdir -p '" + dir + "/profile'"), 0);
  // The small report, plus a wide table: 40 viewpoint levels of one detector.
  json wide = small();
  for (int k = 0; k < 40; ++k) {
    json r = wide["records"][0];
    r["case_id"] = "wide-" + std::to_string(k);
    r["transform"]["level"] = 100 + k;
    wide["records"].push_back(r);
  }
  std::string page = html_report(wide, "small-report.json", {});
  // The probe measures the laid-out size of every table and figure, that the
  // page is no wider than the 1400 px window (wide tables scroll in their
  // box), and sorts the first pivot by its second column twice (clicks); it
  // runs at the end of <body>, after the inline SVGs are parsed (layout is
  // forced by getBoundingClientRect).
  const std::string probe = R"(<script>
(function () {
  function shown(e) { var r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0; }
  var t = [].slice.call(document.querySelectorAll('table')), s = [].slice.call(document.querySelectorAll('figure svg'));
  var g = document.querySelectorAll('figure svg g[id*="gnuplot_plot_"]').length;
  var boxes = [].slice.call(document.querySelectorAll('.fb-scroll'));
  var scrolling = boxes.filter(function (b) { return b.scrollWidth > b.clientWidth; }).length;
  var p = document.querySelector('table.fb-sortable');
  function col(i) { return [].map.call(p.tBodies[0].rows, function (r) { return r.cells[i].textContent; }).join(','); }
  var before = col(1);
  p.tHead.rows[0].cells[1].click();
  var up = col(1);
  p.tHead.rows[0].cells[1].click();
  var down = col(1);
  var pre = document.createElement('pre');
  pre.id = 'fb-check';
  pre.textContent = 'tables=' + t.length + ' shown=' + t.filter(shown).length + ' svgs=' + s.length + ' shown=' +
                    s.filter(shown).length + ' series=' + g + ' page=' + document.documentElement.scrollWidth +
                    ' window=' + window.innerWidth + ' scrolling=' + scrolling + '\nbefore=' + before + '\nup=' + up +
                    '\ndown=' + down + '\n';
  document.body.appendChild(pre);
})();
</script>
</body>)";
  page.replace(page.rfind("</body>"), 7, probe);
  write_text_atomic(dir + "/report.html", page);
  std::string out;
  const int rc = fbtest::run_shell("timeout 120 " + exe +
                                       " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
                                       " --disable-background-networking --disable-component-update --disable-sync"
                                       " --disable-dev-shm-usage --window-size=1400,900 --user-data-dir='" +
                                       dir + "/profile' --dump-dom 'file://" + dir + "/report.html'",
                                   &out);
  ASSERT_EQ(rc, 0) << out;
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(out, m,
                        std::regex("tables=([0-9]+) shown=([0-9]+) svgs=([0-9]+) shown=([0-9]+) series=([0-9]+)")))
      << out.substr(0, 2000);
  EXPECT_EQ(m[1], "7");
  EXPECT_EQ(m[2], "7");
  EXPECT_EQ(m[3], "4");
  EXPECT_EQ(m[4], "4");
  EXPECT_GE(std::stoi(m[5]), 8);  // 3 + 3 + 2 series (and the heatmap's image and labels)
  // Nothing widens the page past the window; the wide pivot scrolls in its box.
  std::smatch w;
  ASSERT_TRUE(std::regex_search(out, w, std::regex("page=([0-9]+) window=([0-9]+) scrolling=([0-9]+)")));
  EXPECT_EQ(w[2], "1400");
  EXPECT_LE(std::stoi(w[1]), 1400) << "the page overflows the window";
  EXPECT_GE(std::stoi(w[3]), 1) << "the 40-level table should scroll inside its box";
  // Sorting: ascending, then descending, numbers before "–".
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(out, sm, std::regex("before=([^\n]*)\nup=([^\n]*)\ndown=([^\n]*)\n")));
  auto numbers = [](const std::string& csv) {
    std::vector<double> v;
    std::stringstream ss(csv);
    for (std::string c; std::getline(ss, c, ',');)
      if (!c.empty() && (std::isdigit(static_cast<unsigned char>(c[0])) || c[0] == '-')) v.push_back(std::stod(c));
    return v;
  };
  const auto up = numbers(sm[2]), down = numbers(sm[3]);
  ASSERT_GE(up.size(), 2u) << sm[2];
  EXPECT_TRUE(std::is_sorted(up.begin(), up.end())) << sm[2];
  EXPECT_TRUE(std::is_sorted(down.rbegin(), down.rend())) << sm[3];
  EXPECT_TRUE(sm[1] != sm[2] || sm[1] != sm[3]) << "the clicks changed nothing: " << sm[1];
  // The rendered DOM has the table cells (confusion matrix precision row).
  EXPECT_NE(out.find("<th>precision</th>"), std::string::npos);
}

TEST(Html, CliWritesThePage) {
  const std::string out_file = ::testing::TempDir() + "fb-cli.html";
  std::string out;
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " html " + std::string(FB_TEST_DATA) +
                                  "/small-report.json --no-plots --out " + out_file,
                              &out),
            0)
      << out;
  std::ifstream in(out_file);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("<h1>featbench report"), std::string::npos);
  EXPECT_EQ(fbtest::run_shell(fbtest::cli() + " html /nonexistent.json --out " + out_file, &out), 2);
}

}  // namespace
