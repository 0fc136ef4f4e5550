// The HTML report: self-contained (no external URL, no file reference), with
// the provenance, tables, inline figures and failed cases; and rendered by
// headless Chromium (Debian's chromium), which must lay out every table and
// figure with a non-zero size (FEATBENCH_WITH_BROWSER_TESTS=OFF: skipped, and
// scripts/setup.sh does not install chromium).
#include <gtest/gtest.h>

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
  for (const char* s : {"id=\"provenance\"", "id=\"summary\"", "id=\"confusion\"", "id=\"failed\"",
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
  if (o.plots) {
    EXPECT_EQ(count_of(page, "<svg"), 3u);
    // ids made unique per figure
    EXPECT_EQ(count_of(page, "id='f1-gpPt0'"), 1u);
    EXPECT_EQ(count_of(page, "id='f2-gpPt0'"), 1u);
    EXPECT_EQ(count_of(page, "id='gpPt0'"), 0u);
  }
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
  std::string page = html_report(small(), "small-report.json", {});
  // The probe measures the laid-out size of every table and figure; it runs at
  // the end of <body>, after the inline SVGs are parsed (layout is forced by
  // getBoundingClientRect).
  const std::string probe = R"(<script>
(function () {
  function shown(e) { var r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0; }
  var t = [].slice.call(document.querySelectorAll('table')), s = [].slice.call(document.querySelectorAll('figure svg'));
  var g = document.querySelectorAll('figure svg g[id*="gnuplot_plot_"]').length;
  var pre = document.createElement('pre');
  pre.id = 'fb-check';
  pre.textContent = 'tables=' + t.length + ' shown=' + t.filter(shown).length + ' svgs=' + s.length + ' shown=' +
                    s.filter(shown).length + ' series=' + g;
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
                                       " --disable-dev-shm-usage --user-data-dir='" +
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
  EXPECT_EQ(m[3], "3");
  EXPECT_EQ(m[4], "3");
  EXPECT_EQ(m[5], "8");  // 3 + 3 + 2 series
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
