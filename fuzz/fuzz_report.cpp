// Fuzz target: report loading and everything that reads a loaded report
// (table, confusion tables, figures' data, HTML without plots, compare against
// itself). Reports travel between people and CI jobs: whatever the bytes, the
// answer is a rendering or an InputError (exit 2). Any other exception, a
// crash or a sanitizer report is a finding. See fuzz_suite.cpp for the builds.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "harness/core/errors.hpp"
#include "reports/compare.hpp"
#include "reports/html.hpp"
#include "reports/plot.hpp"
#include "reports/report.hpp"
#include "reports/table.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  // The readers take files: one per process, rewritten for every input.
  static const std::string path = "/tmp/featbench-fuzz-report-" + std::to_string(::getpid()) + ".json";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const fb::json rep = fb::read_report(path);
    fb::TableOptions t;
    t.metric = "repeatability";
    try {
      (void)fb::render_pivot(fb::make_pivot(rep, t), "md", 3);
    } catch (const fb::InputError&) {
    }
    try {
      (void)fb::confusions(rep, {});
    } catch (const fb::InputError&) {
    }
    fb::PlotOptions p;
    try {
      (void)fb::make_figures(rep, p);
    } catch (const fb::InputError&) {
    }
    fb::HtmlOptions h;
    h.plots = false;
    (void)fb::html_report(rep, path, h);
    const fb::json doc = fb::load_comparable(path);
    (void)fb::compare_documents(doc, path, doc, path, fb::CompareOptions{}).to_markdown();
  } catch (const fb::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_report: not an InputError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
