// featbench command line: list, run, validate, compare, table, plot, html.
// Exit codes: harness/core/errors.hpp (compare: 0 pass, 1 regression, 2 unusable input).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <map>

#include "harness/app/builtin.hpp"
#include "harness/core/build_info.hpp"
#include "harness/core/errors.hpp"
#include "harness/app/runner.hpp"
#include "reports/compare.hpp"
#include "reports/html.hpp"
#include "reports/plot.hpp"
#include "reports/table.hpp"
#include "reports/report.hpp"

using namespace fb;

namespace {

int cmd_list(bool as_json, const std::string& kind) {
  const Registry& reg = builtin_registry();
  const auto comps = reg.list(kind);
  if (!kind.empty() && comps.empty()) {
    std::cerr << "featbench list: unknown kind '" << kind << "'\n";
    return kExitBadInput;
  }
  if (as_json) {
    json a = json::array();
    for (const auto* c : comps) a.push_back(c->to_json());
    std::cout << json{{"components", a}}.dump(2) << "\n";
    return kExitOk;
  }
  std::map<std::string, std::vector<const ComponentInfo*>> by_kind;
  for (const auto* c : comps) by_kind[c->kind].push_back(c);
  for (const auto& [k, cs] : by_kind) {
    std::cout << k << ":\n";
    for (const auto* c : cs) {
      std::cout << "  " << c->name << "  (" << c->origin << ")  " << c->doc << "\n";
      if (c->extra.contains("level")) {
        const auto& l = c->extra["level"];
        std::cout << "      level: " << l["unit"].get<std::string>() << " in [" << l["min"] << ", " << l["max"]
                  << "], identity " << l["identity"] << "\n";
      }
      for (const auto& p : c->params.specs()) {
        std::cout << "      " << p.name << " : " << to_string(p.type) << " = " << p.default_value.dump();
        if (p.min || p.max)
          std::cout << "  in [" << (p.min ? json(*p.min).dump() : "-inf") << ", " << (p.max ? json(*p.max).dump() : "inf")
                    << "]";
        if (!p.choices.empty()) std::cout << "  one of " << json(p.choices).dump();
        std::cout << "  -- " << p.doc << "\n";
      }
    }
  }
  return kExitOk;
}

Suite load(const std::string& path) {
  return path.empty() ? default_suite(builtin_registry()) : load_suite_file(path, builtin_registry());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"featbench: benchmark and evaluation of feature detectors, descriptors and classifiers"};
  app.set_version_flag("--version", featbench_version());
  app.require_subcommand(1);

  auto* list = app.add_subcommand("list", "list every registered component with its parameters");
  bool list_json = false;
  std::string list_kind;
  list->add_flag("--json", list_json, "machine-readable output");
  list->add_option("--kind", list_kind, "only this kind (detector2d, transform2d, dataset2d, task)");

  auto* run = app.add_subcommand("run", "run a suite (default: the embedded default suite) and write a JSON report");
  std::string suite_path, out_path = "featbench-report.json";
  int threads = 0, repetitions = 0;
  double case_timeout = -1;
  long long seed = -1;
  bool quiet = false;
  run->add_option("suite", suite_path, "suite file (JSON); omitted: the embedded default suite");
  run->add_option("--out,-o", out_path, "report file")->capture_default_str();
  run->add_option("--threads,-j", threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  run->add_option("--seed", seed, "override the suite's seed")->check(CLI::Range(0LL, 9223372036854775807LL));
  run->add_option("--repetitions,-r", repetitions, "override the suite's timed repetitions")->check(CLI::Range(1, 1000));
  run->add_option("--case-timeout", case_timeout,
                  "budget in seconds of each timed series of component calls; past it the case fails (0: none; "
                  "default: the suite's case_timeout_s, else 600)")
      ->check(CLI::Range(0.0, 1e7));
  run->add_flag("--quiet,-q", quiet, "no progress or summary");

  auto* validate = app.add_subcommand("validate", "check a suite without running it");
  std::string validate_path;
  validate->add_option("suite", validate_path, "suite file (JSON)")->required();

  auto* compare = app.add_subcommand("compare", "regression gate: compare NEW against BASE (reports or Google Benchmark JSON)");
  std::string cmp_base, cmp_new, cmp_rules, cmp_json_out, cmp_md_out, cmp_timing;
  bool cmp_json = false, cmp_normalize = false;
  compare->add_option("base", cmp_base, "baseline report (featbench JSON or Google Benchmark JSON)")->required();
  compare->add_option("new", cmp_new, "new report of the same kind")->required();
  compare->add_option("--rules", cmp_rules, "gate rules (JSON; README: The regression gate)");
  compare->add_flag("--normalize", cmp_normalize, "scale NEW times by the calibration ratio (machine speed)");
  compare->add_option("--timing", cmp_timing, "timing regressions: fail or warn (overrides the rules file)")
      ->check(CLI::IsMember({"fail", "warn"}));
  compare->add_flag("--json", cmp_json, "print the comparison as JSON instead of Markdown");
  compare->add_option("--json-out", cmp_json_out, "also write the JSON comparison to this file");
  compare->add_option("--md-out", cmp_md_out, "also write the Markdown summary to this file");

  auto* table = app.add_subcommand("table", "pivot table of a metric (or the confusion matrices) of a report");
  std::string tb_report, tb_out;
  std::vector<std::string> tb_where;
  bool tb_confusion = false;
  TableOptions tb;
  table->add_option("report", tb_report, "featbench report")->required();
  table->add_option("--metric,-m", tb.metric, "metric, or timing.<key> (default: the first headline metric)");
  table->add_option("--rows", tb.rows, "row dimension: component, a role (detector), transform, level, transform@level, item, dataset, label")
      ->capture_default_str();
  table->add_option("--cols", tb.cols, "column dimension (as --rows)")->capture_default_str();
  table->add_option("--agg", tb.agg, "mean or median over the cases of a cell")->capture_default_str();
  table->add_option("--format,-f", tb.format, "md, latex, csv or html")->capture_default_str();
  table->add_option("--where", tb_where, "DIM=GLOB filter, repeatable (e.g. transform=viewpoint)");
  table->add_option("--precision", tb.precision, "decimals")->capture_default_str();
  table->add_flag("--confusion", tb_confusion, "the confusion matrices of the records instead of a pivot");
  table->add_option("--out,-o", tb_out, "write to this file instead of stdout");

  auto* plot = app.add_subcommand("plot", "figures of a report (SVG and PNG, through gnuplot)");
  std::string pl_report, pl_out;
  PlotOptions pl;
  std::string pl_format = "svg,png";
  plot->add_option("report", pl_report, "featbench report")->required();
  plot->add_option("--out,-o", pl_out, "output folder")->required();
  plot->add_option("--metric,-m", pl.metrics, "metrics to plot against transform levels (default: headline metrics)");
  plot->add_option("--agg", pl.agg, "mean or median over dataset items")->capture_default_str()->check(CLI::IsMember({"mean", "median"}));
  plot->add_option("--format", pl_format, "svg, png or svg,png")->capture_default_str()->check(CLI::IsMember({"svg", "png", "svg,png", "png,svg"}));

  auto* html = app.add_subcommand("html", "one self-contained HTML page: provenance, tables, figures, failed cases");
  std::string ht_report, ht_out = "featbench-report.html";
  bool ht_no_plots = false;
  html->add_option("report", ht_report, "featbench report")->required();
  html->add_option("--out,-o", ht_out, "HTML file")->capture_default_str();
  html->add_flag("--no-plots", ht_no_plots, "leave the figures out (no gnuplot needed)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }

  try {
    if (*list) return cmd_list(list_json, list_kind);
    if (*validate) {
      Suite s = load_suite_file(validate_path, builtin_registry());
      for (auto& t : s.tasks) t.plan->check_data();
      std::cout << validate_path << ": ok: suite '" << s.name << "', " << s.tasks.size() << " task(s), "
                << s.case_count() << " case(s)\n";
      return kExitOk;
    }
    if (*compare) {
      CompareOptions opt;
      if (!cmp_rules.empty()) opt.rules = GateRules::load(cmp_rules);
      if (!cmp_timing.empty()) opt.rules.timing_on_regression = cmp_timing;
      opt.normalize = cmp_normalize;
      const json b = load_comparable(cmp_base), n = load_comparable(cmp_new);
      const CompareResult r = compare_documents(b, cmp_base, n, cmp_new, opt);
      const json rj = r.to_json();
      const std::string md = r.to_markdown();
      std::cout << (cmp_json ? rj.dump(1) + "\n" : md);
      try {
        if (!cmp_json_out.empty()) write_json_atomic(cmp_json_out, rj);
        if (!cmp_md_out.empty()) write_text_atomic(cmp_md_out, md);
      } catch (const std::exception& e) {
        std::cerr << "featbench: " << e.what() << "\n";
        return kExitWriteFailed;
      }
      return r.passed() ? kExitOk : 1;
    }
    if (*table) {
      const json rep = read_report(tb_report);
      std::string text;
      for (const auto& w : tb_where) {
        const auto eq = w.find('=');
        if (eq == std::string::npos) throw InputError("--where " + w, "expected DIM=GLOB");
        tb.where.emplace_back(w.substr(0, eq), w.substr(eq + 1));
      }
      if (tb_confusion) {
        tb.check();
        const auto cms = confusions(rep, tb.where);
        if (cms.empty()) throw InputError(tb_report, "no record has a \"confusion\" matrix (after --where filters)");
        text = render_confusions(cms, tb.format, tb.precision);
      } else {
        if (tb.metric.empty()) {
          for (const auto& r : rep["records"]) {
            const auto h = headline_metrics(rep, r.value("label", std::string()));
            if (!h.empty()) {
              tb.metric = h[0];
              break;
            }
          }
          if (tb.metric.empty()) throw InputError("--metric", "required: the report names no headline metric");
        }
        text = render_pivot(make_pivot(rep, tb), tb.format, tb.precision);
      }
      if (tb_out.empty()) {
        std::cout << text;
      } else {
        try {
          write_text_atomic(tb_out, text);
        } catch (const std::exception& e) {
          std::cerr << "featbench: " << e.what() << "\n";
          return kExitWriteFailed;
        }
      }
      return kExitOk;
    }
    if (*plot) {
      const json rep = read_report(pl_report);
      pl.svg = pl_format.find("svg") != std::string::npos;
      pl.png = pl_format.find("png") != std::string::npos;
      const auto figs = make_figures(rep, pl);
      if (figs.empty()) throw InputError(pl_report, "nothing to plot (no transform levels, curves or input sizes)");
      const auto files = render_figures(figs, pl_out, pl);
      std::cout << pl_out << ": " << figs.size() << " figure(s), " << files.size() << " file(s)\n";
      return kExitOk;
    }
    if (*html) {
      const json rep = read_report(ht_report);
      HtmlOptions ho;
      ho.plots = !ht_no_plots;
      const std::string page = html_report(rep, ht_report, ho);
      try {
        write_text_atomic(ht_out, page);
      } catch (const std::exception& e) {
        std::cerr << "featbench: " << e.what() << "\n";
        return kExitWriteFailed;
      }
      std::cout << ht_out << "\n";
      return kExitOk;
    }
    if (*run) {
      Suite s = load(suite_path);
      RunSettings rs;
      rs.seed = seed >= 0 ? static_cast<std::uint64_t>(seed) : s.seed;
      rs.repetitions = repetitions > 0 ? repetitions : s.repetitions;
      rs.threads = threads;
      rs.case_timeout_s = case_timeout >= 0 ? case_timeout : s.case_timeout_s;
      // A bad --out fails now, not after the whole run.
      try {
        check_output_path(out_path);
      } catch (const std::exception& e) {
        std::cerr << "featbench: " << e.what() << "\n";
        return kExitWriteFailed;
      }
      install_interrupt_handlers();
      RunOutcome o = run_suite(s, rs, !quiet);
      if (const int sig = interrupt_signal()) throw Interrupted(sig);
      sanitise_non_finite(o.report);
      try {
        write_json_atomic(out_path, o.report);
      } catch (const std::exception& e) {
        std::cerr << "featbench: " << e.what() << "\n";
        return kExitWriteFailed;
      }
      if (!quiet) {
        std::cout << human_summary(o.report, builtin_registry());
        std::cout << "\nreport: " << out_path << "\n";
      }
      if (o.failed > 0) {
        std::cerr << "featbench: " << o.failed << " of " << o.cases << " cases failed (see \"error\" in the report)\n";
        return kExitCasesFailed;
      }
      return kExitOk;
    }
  } catch (const InputError& e) {
    std::cerr << "featbench: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const Interrupted& e) {
    std::cerr << "\nfeatbench: " << e.what() << "; no report written\n";
    return kExitInterruptedBase + e.signal();
  } catch (const std::exception& e) {
    std::cerr << "featbench: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitInternal;
}
