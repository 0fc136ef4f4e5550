// featbench command line: list, run, validate, export-images, compare, table, plot, html, overlay,
// history;
// one class per subcommand (its options, then run()), and run_cli() parsing and
// mapping errors to exit codes in one place.
// Exit codes: harness/core/errors.hpp (compare: reports/compare.hpp GateExit: 0 pass, 1 regression,
// 2 unusable input, 4 write failed, 70 internal error).
#include <CLI/CLI.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <vector>

#include "harness/app/cli.hpp"

#include "harness/app/overlay.hpp"
#include "harness/app/cluster.hpp"
#include "harness/app/plugins.hpp"
#include "harness/app/suite.hpp"
#include "harness/core/build_info.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/paths.hpp"
#include "harness/core/util.hpp"
#include "harness/app/runner.hpp"
#include "harness/tasks/export_inputs.hpp"
#include "reports/compare.hpp"
#include "reports/history.hpp"
#include "reports/paired.hpp"
#include "reports/seeds.hpp"
#include "reports/html.hpp"
#include "reports/plot.hpp"
#include "reports/table.hpp"
#include "reports/report.hpp"

namespace fb {
namespace {

// Writes a result file; a failure is exit 4 (kExitWriteFailed), with the reason.
template <class F>
int write_or_fail(F&& write) {
  try {
    write();
  } catch (const std::exception& e) {
    std::cerr << "featbench: " << e.what() << "\n";
    return kExitWriteFailed;
  }
  return kExitOk;
}

// `table` and `plot` given several reports: read each, label each (the
// --report-label values, else the file name without .json) and combine them.
json read_reports(const std::vector<std::string>& paths, std::vector<std::string> labels) {
  if (!labels.empty() && labels.size() != paths.size())
    throw InputError("--report-label", "give one label per report (" + std::to_string(paths.size()) + " reports, " +
                                           std::to_string(labels.size()) + " labels)");
  std::vector<json> reps;
  for (const auto& p : paths) reps.push_back(read_report(p));
  if (labels.empty())
    for (const auto& p : paths) labels.push_back(path_stem(p));
  return combine_reports(reps, labels);
}

class Command {
 public:
  virtual ~Command() = default;
  bool chosen() const { return sub_ && sub_->parsed(); }
  // Throws InputError (exit 2), Interrupted (128 + signal) or anything else (exit 1).
  // The registry is mutable so that a command loads the plugins it is given.
  virtual int run(Registry& reg) = 0;

 protected:
  CLI::App* sub_ = nullptr;
};

// --plugin FILE (repeatable) on a subcommand, and the "plugins" of its suite:
// loaded into the registry before the suite is resolved (harness/app/plugins.hpp).
class WithPlugins {
 protected:
  void add_plugin_option(CLI::App* sub) {
    sub->add_option("--plugin", plugins_,
                    "shared library adding components (repeatable; a bare name is searched in $FEATBENCH_PLUGIN_PATH)");
  }
  // Loads --plugin, then the suite's "plugins" (relative to the suite file).
  json load_plugins(Registry& reg, const std::string& suite_path) const {
    json loaded = json::array();
    for (const auto& p : plugins_) loaded.push_back(load_plugin(p, "--plugin", reg));
    if (!suite_path.empty())
      for (const auto& [spec, where] : suite_plugin_list(suite_path)) loaded.push_back(load_plugin(spec, where, reg));
    return loaded;
  }
  std::vector<std::string> plugins_;
};

class ListCommand final : public Command, WithPlugins {
 public:
  explicit ListCommand(CLI::App& app) {
    sub_ = app.add_subcommand("list", "list every registered component with its parameters");
    sub_->add_flag("--json", json_, "machine-readable output");
    sub_->add_option("--kind", kind_, "only this kind (detector2d, transform2d, dataset2d, task)");
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    load_plugins(reg, "");
    const auto comps = reg.list(kind_);
    if (!kind_.empty() && comps.empty()) {
      std::cerr << "featbench list: unknown kind '" << kind_ << "'\n";
      return kExitBadInput;
    }
    if (json_) {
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
            std::cout << "  in [" << (p.min ? json(*p.min).dump() : "-inf") << ", "
                      << (p.max ? json(*p.max).dump() : "inf") << "]";
          if (!p.choices.empty()) std::cout << "  one of " << json(p.choices).dump();
          std::cout << "  -- " << p.doc << "\n";
        }
      }
    }
    return kExitOk;
  }

 private:
  bool json_ = false;
  std::string kind_;
};

class RunCommand final : public Command, WithPlugins {
 public:
  explicit RunCommand(CLI::App& app) {
    sub_ = app.add_subcommand("run", "run a suite (default: the embedded default suite) and write a JSON report");
    sub_->add_option("suite", suite_path_, "suite file (JSON); omitted: the embedded default suite");
    sub_->add_option("--out,-o", out_path_, "report file")->capture_default_str();
    sub_->add_option("--threads,-j", threads_, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    sub_->add_option("--seed", seed_, "override the suite's seed")->check(CLI::Range(0LL, 9223372036854775807LL));
    sub_->add_option("--repetitions,-r", repetitions_, "override the suite's timed repetitions")
        ->check(CLI::Range(1, 1000));
    sub_->add_option("--seeds", seeds_,
                     "run every case with K seeds (seed .. seed + K - 1): per-seed values, mean, std, 95% CI "
                     "(overrides the suite's \"seeds\")")
        ->check(CLI::Range(1, 100));
    sub_->add_option("--case-timeout", case_timeout_,
                     "budget in seconds of each timed series of component calls; past it the case fails (0: none; "
                     "default: the suite's case_timeout_s, else 600)")
        ->check(CLI::Range(0.0, 1e7));
    sub_->add_option("--min-time", min_time_,
                     "a timed series of calls stops once its calls have taken this many seconds, or after "
                     "--repetitions calls (as Google Benchmark's min_time with a maximum count; 0: always "
                     "--repetitions calls; default: the suite's min_time_s, else 0.5)")
        ->check(CLI::Range(0.0, 1e7));
    sub_->add_flag("--quiet,-q", quiet_, "no progress or summary");
    add_cluster_options();
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    const json plugins = load_plugins(reg, suite_path_);
    Suite s = suite_path_.empty() ? default_suite(reg) : load_suite_file(suite_path_, reg);
    for (const auto& line : s.skipped_lines()) std::cerr << "featbench: " << line << "\n";
    s.plugins = plugins;
    RunSettings rs;
    rs.seed = seed_ >= 0 ? static_cast<std::uint64_t>(seed_) : s.seed;
    rs.repetitions = repetitions_ > 0 ? repetitions_ : s.repetitions;
    rs.threads = threads_;
    rs.case_timeout_s = case_timeout_ >= 0 ? case_timeout_ : s.case_timeout_s;
    // The series length policy: --min-time, else the suite's "min_time_s" (checked when parsed), else 0.5 s.
    rs.min_time_s = min_time_ >= 0 ? min_time_ : s.spec.value("min_time_s", RunSettings().min_time_s);
    // A bad --out fails now, not after the whole run.
    if (const int rc = write_or_fail([&] { check_output_path(out_path_); })) return rc;
    const int seeds = seeds_ > 0 ? seeds_ : s.seeds;
    std::unique_ptr<Checkpoint> checkpoint;
    std::vector<json> prior;  // cases the checkpoint already has (--resume)
    if (const int rc = select_cases(s, rs, seeds, checkpoint, prior)) return rc;
    install_interrupt_handlers();
    RunOutcome o;
    try {
      o = run_suite(s, rs, !quiet_);
      if (const int sig = interrupt_signal()) throw Interrupted(sig);
    } catch (const Interrupted&) {
      if (checkpoint)
        std::cerr << "\nfeatbench: the finished cases are in " << Checkpoint::path_for(out_path_)
                  << "; run the same command with --resume to go on\n";
      throw;
    }
    if (seeds > 1) {
      // The whole suite once per seed, merged (reports/seeds.hpp).
      std::vector<json> reports{o.report};
      std::vector<std::uint64_t> used{rs.seed};
      for (int k = 1; k < seeds; ++k) {
        RunSettings rk = rs;
        rk.seed = rs.seed + static_cast<std::uint64_t>(k);
        if (!quiet_) std::cerr << "featbench: seed " << rk.seed << " (" << k + 1 << " of " << seeds << ")\n";
        RunOutcome ok = run_suite(s, rk, !quiet_);
        if (const int sig = interrupt_signal()) throw Interrupted(sig);
        reports.push_back(std::move(ok.report));
        used.push_back(rk.seed);
      }
      o.report = merge_seed_reports(reports, used);
      o.failed = o.report["summary"]["failed"].get<int>();
    }
    if (seeds == 1) finish_selection(o, prior);
    else if (!sel_.filters.empty()) o.report["filter"] = sel_.filters;
    sanitise_non_finite(o.report);
    if (const int rc = write_or_fail([&] { write_json_atomic(out_path_, o.report); })) return rc;
    if (checkpoint) checkpoint->remove();
    if (!quiet_) {
      std::cout << human_summary(o.report, reg);
      std::cout << "\nreport: " << out_path_ << "\n";
    }
    if (o.failed > 0) {
      std::cerr << "featbench: " << o.failed << " of " << o.cases << " cases failed (see \"error\" in the report)\n";
      return kExitCasesFailed;
    }
    return kExitOk;
  }

 private:
  // --filter, --shard, --resume (harness/app/cluster.hpp; README: Running on a cluster).
  void add_cluster_options() {
    sub_->add_option("--filter", filters_,
                     "run only the cases whose case id, task label or a component name matches this glob "
                     "(repeatable: any matching; `featbench cases` lists them)");
    sub_->add_option("--shard", shard_,
                     "run shard I of N (0-based, e.g. 0/4): every task's cases dealt evenly over N shards; "
                     "`featbench merge` joins the N reports");
    sub_->add_option("--shard-costs", shard_costs_,
                     "with --shard: deal the cases by their CPU time in this earlier report of the suite "
                     "(longest first to the least-loaded shard), so shards finish together; every shard "
                     "must be given the same report");
    sub_->add_flag("--resume", resume_,
                   "go on from the checkpoint OUT.partial.jsonl of an interrupted run of the same suite, commit, "
                   "seed and selection: its finished cases are kept, the rest run");
  }
  // The selection and the checkpoint of this run; prior: the checkpoint's cases (--resume).
  int select_cases(const Suite& s, RunSettings& rs, int seeds, std::unique_ptr<Checkpoint>& checkpoint,
                   std::vector<json>& prior) {
    sel_.filters = filters_;
    if (!shard_.empty()) sel_.shard = parse_shard(shard_);
    if (!shard_costs_.empty()) {
      if (!sel_.shard.active()) throw InputError("--shard-costs", "needs --shard I/N");
      std::ifstream in(shard_costs_, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      sel_.shard.dealt =
          std::make_shared<const DealtCases>(deal_by_cost(read_report(shard_costs_), shard_costs_, sel_.shard.count));
      sel_.shard.costs_digest = "fnv1a64:" + hex64(fnv1a64(bytes));
    }
    if (seeds > 1 && (resume_ || sel_.shard.active()))
      throw InputError(resume_ ? "--resume" : "--shard",
                       "cannot be combined with --seeds K > 1 (run one seed per job)");
    const std::string path = Checkpoint::path_for(out_path_);
    const json head = Checkpoint::header(s, rs, sel_);
    if (resume_) {
      const Checkpoint::Loaded l = Checkpoint::load(path, head);
      if (!l.found) std::cerr << "featbench: --resume: no checkpoint " << path << ", running every case\n";
      for (const auto& r : l.records) sel_.finished.insert(r.value("case_id", std::string()));
      if (l.found && !quiet_)
        std::cerr << "featbench: resuming: " << l.records.size() << " finished case(s) in " << path
                  << (l.torn_lines ? " (" + std::to_string(l.torn_lines) + " cut line(s) ignored)" : "") << "\n";
      prior = l.records;
    }
    if (seeds == 1 &&
        write_or_fail([&] { checkpoint = std::make_unique<Checkpoint>(path, head, resume_ && !prior.empty()); }))
      return kExitWriteFailed;
    rs.select = make_selector(sel_);
    // After a signal, cancelled stages may leave later cases half-computed: nothing more is checkpointed.
    if (checkpoint)
      rs.finished = [c = checkpoint.get()](size_t k, const json& r) {
        if (!interrupt_signal()) c->add(k, r);
      };
    return kExitOk;
  }
  // Joins the checkpoint's cases and records the selection in the report.
  void finish_selection(RunOutcome& o, std::vector<json>& prior) {
    json& rep = o.report;
    for (auto& r : prior) rep["records"].push_back(std::move(r));
    const bool partial = !sel_.filters.empty() || sel_.shard.active();
    // A full run (no filter or shard) has no case_index, resumed or not.
    order_records(rep["records"], rep["suite"]["tasks"], !partial);
    recompute_summaries(rep);
    if (!sel_.filters.empty()) rep["filter"] = sel_.filters;
    if (sel_.shard.active()) {
      rep["shard"] = sel_.shard.to_json();
      rep["shard"]["cases"] = rep["records"].size();
    }
    if (resume_) rep["provenance"]["resumed_cases"] = sel_.finished.size();
    o.cases = rep["summary"]["cases"].get<size_t>();
    o.failed = rep["summary"]["failed"].get<size_t>();
  }
  Selection sel_;
  std::vector<std::string> filters_;
  std::string shard_, shard_costs_;
  bool resume_ = false;
  std::string suite_path_, out_path_ = "featbench-report.json";
  int threads_ = 0, repetitions_ = 0, seeds_ = 0;
  double case_timeout_ = -1, min_time_ = -1;
  long long seed_ = -1;
  bool quiet_ = false;
};

// `featbench cases SUITE [--filter GLOB]`: the case ids a run would run (README: Running on a cluster).
class CasesCommand final : public Command, WithPlugins {
 public:
  explicit CasesCommand(CLI::App& app) {
    sub_ = app.add_subcommand("cases", "list the case ids a run of the suite would run (one a line)");
    sub_->add_option("suite", suite_path_, "suite file (JSON); omitted: the embedded default suite");
    sub_->add_option("--filter", filters_, "only the cases matching this glob (as run --filter; repeatable)");
    sub_->add_option("--seed", seed_, "override the suite's seed")->check(CLI::Range(0LL, 9223372036854775807LL));
    sub_->add_option("--threads,-j", threads_, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    load_plugins(reg, suite_path_);
    Suite s = suite_path_.empty() ? default_suite(reg) : load_suite_file(suite_path_, reg);
    RunSettings rs;
    rs.seed = seed_ >= 0 ? static_cast<std::uint64_t>(seed_) : s.seed;
    rs.threads = threads_;
    rs.case_timeout_s = s.case_timeout_s;
    install_interrupt_handlers();
    const auto ids = list_cases(s, rs, filters_);
    if (const int sig = interrupt_signal()) throw Interrupted(sig);
    for (const auto& id : ids) std::cout << id << "\n";
    std::cerr << "featbench: " << ids.size() << " case(s)\n";
    return kExitOk;
  }

 private:
  std::string suite_path_;
  std::vector<std::string> filters_;
  long long seed_ = -1;
  int threads_ = 0;
};

// `featbench merge A.json B.json ... --out R.json`: shard reports into the unsharded run's report.
class MergeCommand final : public Command {
 public:
  explicit MergeCommand(CLI::App& app) {
    sub_ = app.add_subcommand("merge", "merge the reports of run --shard I/N (every I once) into one report");
    sub_->add_option("reports", reports_, "shard reports")->required();
    sub_->add_option("--out,-o", out_, "merged report")->required();
  }
  int run(Registry&) override {
    if (const int rc = write_or_fail([&] { check_output_path(out_); })) return rc;
    std::vector<json> reps;
    for (const auto& p : reports_) reps.push_back(read_report(p));
    const json merged = merge_shard_reports(reps, reports_);
    if (const int rc = write_or_fail([&] { write_json_atomic(out_, merged); })) return rc;
    std::cout << out_ << ": " << reps.size() << " shard(s), " << merged["summary"]["cases"].get<long>() << " cases, "
              << merged["summary"]["failed"].get<long>() << " failed\n";
    return kExitOk;
  }

 private:
  std::vector<std::string> reports_;
  std::string out_;
};

class ValidateCommand final : public Command, WithPlugins {
 public:
  explicit ValidateCommand(CLI::App& app) {
    sub_ = app.add_subcommand("validate", "check a suite without running it");
    sub_->add_option("suite", path_, "suite file (JSON)")->required();
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    load_plugins(reg, path_);
    Suite s = load_suite_file(path_, reg);
    for (const auto& line : s.skipped_lines()) std::cerr << "featbench: " << line << "\n";
    for (auto& t : s.tasks) t.plan->check_data();
    std::cout << path_ << ": ok: suite '" << s.name << "', " << s.tasks.size() << " task(s)"
              << (s.skipped.empty() ? "" : " (" + std::to_string(s.skipped.size()) + " skipped)") << ", "
              << s.case_count() << " case(s)\n";
    return kExitOk;
  }

 private:
  std::string path_;
};

class ExportImagesCommand final : public Command, WithPlugins {
 public:
  explicit ExportImagesCommand(CLI::App& app) {
    sub_ = app.add_subcommand("export-images",
                              "write every image and cloud a suite's feature tasks evaluate, with the ground truth "
                              "and a manifest, for features computed elsewhere (README: Features from files)");
    sub_->add_option("suite", suite_path_, "suite file (JSON)")->required();
    sub_->add_option("--out,-o", out_dir_, "output folder (created if absent; its parent must exist)")->required();
    sub_->add_option("--seed", seed_, "override the suite's seed (as run's --seed: the images depend on it)")
        ->check(CLI::Range(0LL, 9223372036854775807LL));
    sub_->add_option("--threads,-j", threads_, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
    sub_->add_flag("--quiet,-q", quiet_, "no progress or summary");
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    load_plugins(reg, suite_path_);
    Suite s = load_suite_file(suite_path_, reg);
    for (auto& t : s.tasks) t.plan->check_data();
    // A bad --out fails now, before any image is built.
    if (const int rc = write_or_fail([&] { check_output_dir(out_dir_); })) return rc;
    RunSettings rs;
    rs.seed = seed_ >= 0 ? static_cast<std::uint64_t>(seed_) : s.seed;
    rs.repetitions = 1;
    rs.case_timeout_s = 0;
    const int threads = threads_ > 0 ? threads_ : static_cast<int>(tbb::info::default_concurrency());
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    const int cv_threads = cv::getNumThreads();
    cv::setNumThreads(0);  // as run_suite: transforms single-threaded inside the parallel loops
    Progress progress(!quiet_);
    const InputExport e = export_inputs(s.spec, s.source, reg, rs, progress);
    cv::setNumThreads(cv_threads);
    if (const int rc = write_or_fail([&] {
          for (const auto& f : e.files) {
            const auto slash = f.path.find('/');
            if (slash != std::string::npos) make_directory(out_dir_ + "/" + f.path.substr(0, slash));
            write_text_atomic(out_dir_ + "/" + f.path, f.bytes);
          }
        }))
      return rc;
    for (const auto& sk : e.skipped) std::cerr << "featbench: not exported: " << sk << "\n";
    if (!quiet_)
      std::cout << out_dir_ << ": " << e.images << " image(s), " << e.clouds << " cloud(s), " << e.files.size()
                << " file(s) with the ground truth and manifest.json\n";
    if (!e.failed.empty()) {
      for (const auto& f : e.failed) std::cerr << "featbench: not exported: " << f << "\n";
      std::cerr << "featbench: " << e.failed.size() << " input(s) could not be built (listed in manifest.json)\n";
      return kExitCasesFailed;
    }
    return kExitOk;
  }

 private:
  // The folder must be absent (created here; its parent must exist) or a
  // directory; a symbolic link, a file or a device is refused.
  static void check_output_dir(const std::string& dir) {
    struct stat st;
    if (::lstat(dir.c_str(), &st) == 0) {
      if (S_ISLNK(st.st_mode)) throw std::runtime_error(dir + ": is a symbolic link; give a directory");
      if (!S_ISDIR(st.st_mode)) throw std::runtime_error(dir + ": exists and is not a directory");
      if (::access(dir.c_str(), W_OK) != 0) throw std::runtime_error(dir + ": directory is not writable");
      return;
    }
    make_directory(dir);
  }
  static void make_directory(const std::string& dir) {
    if (::mkdir(dir.c_str(), 0777) == 0) return;
    const int err = errno;
    struct stat st;
    if (err == EEXIST && ::lstat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return;
    throw std::runtime_error(dir + ": cannot create directory (" +
                             (err == EEXIST ? std::string("exists and is not a directory") : std::strerror(err)) + ")");
  }
  std::string suite_path_, out_dir_;
  int threads_ = 0;
  long long seed_ = -1;
  bool quiet_ = false;
};

class CompareCommand final : public Command {
 public:
  explicit CompareCommand(CLI::App& app) {
    sub_ =
        app.add_subcommand("compare", "regression gate: compare NEW against BASE (reports or Google Benchmark JSON)");
    sub_->add_option("base", base_, "baseline report (featbench JSON or Google Benchmark JSON)");
    sub_->add_option("new", new_, "new report of the same kind");
    sub_->add_option("--within", within_, "instead: compare two components of this one report (paired Wilcoxon test)");
    sub_->add_option("--a", a_, "with --within: component A (a component label, name or alias)");
    sub_->add_option("--b", b_, "with --within: component B");
    sub_->add_option("--metric,-m", metric_, "with --within: the metric (default: the first headline metric)");
    sub_->add_option("--alpha", alpha_, "with --within: significance level")
        ->capture_default_str()
        ->check(CLI::Range(1e-9, 0.5));
    sub_->add_option("--rules", rules_, "gate rules (JSON; README: The regression gate)");
    sub_->add_flag("--normalize", normalize_, "scale NEW times by the calibration ratio (machine speed)");
    sub_->add_option("--timing", timing_, "timing regressions: fail or warn (overrides the rules file)")
        ->check(CLI::IsMember({"fail", "warn"}));
    sub_->add_flag("--json", json_, "print the comparison as JSON instead of Markdown");
    sub_->add_option("--json-out", json_out_, "also write the JSON comparison to this file");
    sub_->add_option("--md-out", md_out_, "also write the Markdown summary to this file");
    sub_->add_option("--junit", junit_, "also write JUnit XML (one test case per compared case) to this file");
    sub_->add_flag("--github", github_, "also print GitHub Actions workflow commands (::error, ::warning)");
    sub_->add_option("--summary-out", summary_out_,
                     "also write a size-capped Markdown job summary (e.g. \"$GITHUB_STEP_SUMMARY\")");
    sub_->add_option("--summary-limit", summary_limit_, "the job summary's cap in bytes")
        ->capture_default_str()
        ->check(CLI::Range(1024, 1 << 30));
    sub_->add_option("--benchmark-out", bench_out_,
                     "also write NEW's timings as github-action-benchmark customSmallerIsBetter JSON");
    sub_->add_option("--history", history_,
                     "instead of BASE: gate NEW against the last --window runs of each case in this results history "
                     "(README: Tracking results over time)");
    sub_->add_option("--window", window_, "with --history: how many past runs of each case")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
  }
  // A bug exits 70, never 1 (which reads as a regression): README, Exit codes.
  int run(Registry& reg) override {
    try {
      return gate(reg);
    } catch (const InputError&) {
      throw;
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "featbench: internal error: " << e.what() << "\n";
      return gate_exit_code(std::current_exception());
    } catch (...) {
      std::cerr << "featbench: internal error\n";
      return gate_exit_code(std::current_exception());
    }
  }

 private:
  int within() {
    if (a_.empty() || b_.empty()) throw InputError("--within", "needs --a COMPONENT and --b COMPONENT");
    if (!base_.empty()) throw InputError("--within", "takes one report, not BASE and NEW");
    const json rep = read_report(within_);
    const PairedComparison p = compare_within(rep, within_, a_, b_, metric_, alpha_);
    std::cout << (json_ ? p.to_json().dump(1) + "\n" : p.to_markdown());
    const int rc = write_or_fail([&] {
      if (!json_out_.empty()) write_json_atomic(json_out_, p.to_json());
      if (!md_out_.empty()) write_text_atomic(md_out_, p.to_markdown());
    });
    return rc ? kGateWriteFailed : kGatePass;
  }
  // --history DB --window N NEW.json: the gate against the window of past runs.
  CompareResult history_gate(const Registry& reg, const GateRules& rules) {
    if (!new_.empty()) throw InputError("--history", "takes one report (NEW.json), not BASE and NEW");
    if (base_.empty()) throw InputError("--history", "needs NEW.json");
    HistoryGateOptions ho;
    ho.rules = rules;
    ho.window = window_;
    ho.normalize = normalize_;
    ho.registry = &reg;
    const json n = read_report(base_);
    HistoryDb db(history_, false);
    return compare_history(db, n, base_, ho);
  }
  int gate(const Registry& reg) {
    if (!within_.empty()) return within();
    if (history_.empty() && (base_.empty() || new_.empty()))
      throw InputError("compare",
                       "needs BASE.json NEW.json (or --history DB NEW.json, or --within REPORT --a X --b Y)");
    CompareOptions opt;
    if (!rules_.empty()) opt.rules = GateRules::load(rules_);
    if (!timing_.empty()) opt.rules.timing_on_regression = timing_;
    if (!history_.empty()) return emit(history_gate(reg, opt.rules));
    opt.normalize = normalize_;
    opt.registry = &reg;
    const json b = load_comparable(base_), n = load_comparable(new_);
    return emit(compare_documents(b, base_, n, new_, opt));
  }
  // Prints and writes the comparison in every requested form; the gate's exit code.
  int emit(const CompareResult& r) {
    const json rj = r.to_json();
    const std::string md = r.to_markdown();
    std::cout << (json_ ? rj.dump(1) + "\n" : md);
    if (github_) std::cout << r.to_github_commands();
    const int rc = write_or_fail([&] {
      if (!json_out_.empty()) write_json_atomic(json_out_, rj);
      if (!md_out_.empty()) write_text_atomic(md_out_, md);
      if (!junit_.empty()) write_text_atomic(junit_, r.to_junit());
      if (!bench_out_.empty()) write_json_atomic(bench_out_, r.to_benchmark_action());
      if (!summary_out_.empty()) {
        MarkdownOptions mo;
        mo.max_bytes = summary_limit_;
        mo.full_file = !md_out_.empty() ? md_out_ : json_out_;
        write_text_atomic(summary_out_, r.to_markdown(mo));
      }
    });
    if (rc) return kGateWriteFailed;
    return r.passed() ? kGatePass : kGateRegressed;
  }
  std::string base_, new_, rules_, json_out_, md_out_, timing_, junit_, summary_out_, bench_out_;
  std::string within_, a_, b_, metric_, history_;
  int window_ = 10;
  double alpha_ = 0.05;
  size_t summary_limit_ = 65000;
  bool json_ = false, normalize_ = false, github_ = false;
};

class TableCommand final : public Command {
 public:
  explicit TableCommand(CLI::App& app) {
    sub_ = app.add_subcommand("table", "pivot table of a metric (or the confusion matrices) of a report");
    sub_->add_option("report", reports_, "featbench report(s); several: combined, dimension 'report'")->required();
    sub_->add_option("--report-label", report_labels_, "label of each report (default: its file name without .json)");
    sub_->add_option("--metric,-m", o_.metric, "metric, or timing.<key> (default: the first headline metric)");
    sub_->add_option("--rows", o_.rows,
                     "row dimension: component, a role (detector), transform, level, transform@level, item, dataset, "
                     "label")
        ->capture_default_str();
    sub_->add_option("--cols", o_.cols, "column dimension (as --rows)")->capture_default_str();
    sub_->add_option("--agg", o_.agg, "mean or median over the cases of a cell")->capture_default_str();
    sub_->add_option("--format,-f", o_.format, "md, latex, csv or html")->capture_default_str();
    sub_->add_option("--where", where_, "DIM=GLOB filter, repeatable (e.g. transform=viewpoint)");
    sub_->add_option("--precision", o_.precision, "decimals")->capture_default_str();
    sub_->add_flag("--confusion", confusion_, "the confusion matrices of the records instead of a pivot");
    sub_->add_option("--caption", o_.caption,
                     "table caption (LaTeX \\caption, Markdown 'Table:' line, HTML <caption>)");
    sub_->add_option("--label", o_.label, "LaTeX \\label (HTML id) of the table");
    sub_->add_flag("--no-best", no_best_, "do not set the best value of each column in bold");
    sub_->add_flag("--n", o_.show_n, "follow each cell by (n=K), the number of cases it aggregates");
    sub_->add_flag("--no-companion", no_companion_,
                   "without --metric: do not show the count (correspondences) beside the repeatability");
    sub_->add_option("--out,-o", out_, "write to this file instead of stdout");
  }
  int run(Registry&) override {
    const json rep = read_reports(reports_, report_labels_);
    const std::string report_ = reports_[0];
    o_.best = !no_best_;
    for (const auto& w : where_) {
      const auto eq = w.find('=');
      if (eq == std::string::npos) throw InputError("--where " + w, "expected DIM=GLOB");
      o_.where.emplace_back(w.substr(0, eq), w.substr(eq + 1));
    }
    std::string text;
    if (confusion_) {
      o_.check();
      const auto cms = confusions(rep, o_.where);
      if (cms.empty()) throw InputError(report_, "no record has a \"confusion\" matrix (after --where filters)");
      text = render_confusions(cms, o_.format, o_.precision);
    } else {
      if (o_.metric.empty()) {
        // As plot and html: a repeatability with its count beside it (README: table).
        o_.metric = first_headline_metric(rep);
        if (!no_companion_) o_.companion = companion_metric(rep, "", o_.metric);
      }
      text = render_pivot(make_pivot(rep, o_), o_.format, o_.precision);
    }
    if (out_.empty()) {
      std::cout << text;
      return kExitOk;
    }
    return write_or_fail([&] { write_text_atomic(out_, text); });
  }

 private:
  static std::string first_headline_metric(const json& rep) {
    for (const auto& r : rep["records"]) {
      const auto h = headline_metrics(rep, r.value("label", std::string()));
      if (!h.empty()) return h[0];
    }
    throw InputError("--metric", "required: the report names no headline metric");
  }
  std::string out_;
  std::vector<std::string> reports_, report_labels_, where_;
  bool confusion_ = false, no_best_ = false, no_companion_ = false;
  TableOptions o_;
};

class PlotCommand final : public Command {
 public:
  explicit PlotCommand(CLI::App& app) {
    sub_ = app.add_subcommand("plot", "figures of a report (SVG, PNG, PDF, LaTeX/TikZ, through gnuplot)");
    sub_->add_option("report", reports_, "featbench report(s); several: one curve per component and report");
    sub_->add_option("--history", history_,
                     "instead of reports: trends over the runs of this results history (README: Tracking results "
                     "over time)");
    sub_->add_option("--where", where_, "with --history: DIM=GLOB filter, repeatable (as history show)");
    sub_->add_option("--last", last_, "with --history: the newest N runs (0: all)")->capture_default_str();
    sub_->add_option("--report-label", report_labels_, "label of each report (default: its file name without .json)");
    sub_->add_option("--out,-o", out_, "output folder")->required();
    sub_->add_option("--metric,-m", o_.metrics, "metrics to plot against transform levels (default: headline metrics)");
    sub_->add_option("--agg", o_.agg, "mean or median over dataset items")
        ->capture_default_str()
        ->check(CLI::IsMember({"mean", "median"}));
    sub_->add_option("--curves", o_.curves,
                     "record curves: averaged (per component over items and levels), per-item (also one "
                     "figure per item) or per-case (also one per item and level, as measured)")
        ->capture_default_str()
        ->check(CLI::IsMember({"averaged", "per-item", "per-case"}));
    sub_->add_option("--format", format_, "comma-separated: svg, png, pdf (pdfcairo), tex (TikZ)")
        ->capture_default_str();
  }
  int run(Registry&) override {
    std::set<std::string> formats;
    for (size_t at = 0; at <= format_.size();) {
      const size_t comma = std::min(format_.find(',', at), format_.size());
      const std::string f = format_.substr(at, comma - at);
      if (f != "svg" && f != "png" && f != "pdf" && f != "tex")
        throw InputError("--format " + format_, "'" + f + "' is not one of svg, png, pdf, tex");
      formats.insert(f);
      at = comma + 1;
    }
    o_.svg = formats.count("svg");
    o_.png = formats.count("png");
    o_.pdf = formats.count("pdf");
    o_.tex = formats.count("tex");
    if (!history_.empty()) {
      if (!reports_.empty()) throw InputError("--history", "draws from the database; give no report");
      HistoryDb db(history_, false);
      const auto figs = history_figures(db, o_.metrics, parse_history_where(where_), last_);
      const auto files = render_figures(figs, out_, o_);
      std::cout << out_ << ": " << figs.size() << " trend figure(s), " << files.size() << " file(s)\n";
      return kExitOk;
    }
    if (reports_.empty()) throw InputError("plot", "needs REPORT.json (or --history DB)");
    const json rep = read_reports(reports_, report_labels_);
    const auto figs = make_figures(rep, o_);
    if (figs.empty()) throw InputError(reports_[0], "nothing to plot (no transform levels, curves or input sizes)");
    const auto files = render_figures(figs, out_, o_);
    std::cout << out_ << ": " << figs.size() << " figure(s), " << files.size() << " file(s)\n";
    return kExitOk;
  }

 private:
  std::string out_, format_ = "svg,png", history_;
  std::vector<std::string> reports_, report_labels_, where_;
  int last_ = 0;
  PlotOptions o_;
};

// `featbench history add|show`: the results history in SQLite (reports/history.hpp).
class HistoryCommand final : public Command {
 public:
  explicit HistoryCommand(CLI::App& app) {
    sub_ = app.add_subcommand("history", "results history in SQLite: add reports, show a metric over commits");
    sub_->require_subcommand(1);
    add_ = sub_->add_subcommand("add", "store reports (one transaction each; a report already stored is skipped)");
    add_->add_option("report", add_reports_, "featbench report(s)")->required();
    add_->add_option("--db", db_, "history database (created if absent)")->required();
    add_->add_flag("--quiet,-q", quiet_, "no line per report");
    show_ = sub_->add_subcommand("show", "table of a metric over the stored runs (columns: runs by date)");
    show_->add_option("--db", db_, "history database")->required();
    show_->add_option("--metric,-m", o_.metric,
                      "metric, or timing.<key> (default: the first headline metric of the run "
                      "metric)");
    show_->add_option("--where", where_,
                      "DIM=GLOB filter, repeatable, all must hold; DIM: task, label, component, case, item, "
                      "transform, commit, machine, suite");
    show_->add_option("--rows", o_.rows, "row dimension: component, case, label, task, item, transform")
        ->capture_default_str();
    show_->add_option("--agg", o_.agg, "mean or median over the cases of a cell")->capture_default_str();
    show_->add_option("--last", o_.last, "the newest N runs with a value (0: all)")->capture_default_str();
    show_->add_option("--format,-f", format_, "md, latex, csv or html")
        ->capture_default_str()
        ->check(CLI::IsMember({"md", "latex", "csv", "html"}));
    show_->add_option("--precision", precision_, "decimals")->capture_default_str();
    show_->add_flag("--n", o_.show_n, "follow each cell by (n=K), the number of cases it aggregates");
    show_->add_option("--out,-o", out_, "write to this file instead of stdout");
  }
  int run(Registry& reg) override {
    if (add_->parsed()) {
      HistoryDb db(db_, true);
      for (const auto& p : add_reports_) {
        const json rep = read_report(p);
        const HistoryAddResult r = db.add(rep, p, &reg);
        if (!quiet_)
          std::cout << p << ": " << (r.added ? "added as run " : "already stored as run ") << r.report_id << " ("
                    << r.content_hash.substr(0, 19) << ")\n";
      }
      return kExitOk;
    }
    HistoryDb db(db_, false);
    o_.where = parse_history_where(where_);
    const std::string text = render_pivot(history_pivot(db, o_), format_, precision_);
    if (out_.empty()) {
      std::cout << text;
      return kExitOk;
    }
    return write_or_fail([&] { write_text_atomic(out_, text); });
  }

 private:
  CLI::App *add_ = nullptr, *show_ = nullptr;
  std::vector<std::string> add_reports_, where_;
  std::string db_, format_ = "md", out_;
  int precision_ = 3;
  bool quiet_ = false;
  HistoryShowOptions o_;
};

class HtmlCommand final : public Command {
 public:
  explicit HtmlCommand(CLI::App& app) {
    sub_ = app.add_subcommand("html", "one self-contained HTML page: results, figures, failed cases, provenance");
    sub_->add_option("report", report_, "featbench report")->required();
    sub_->add_option("--out,-o", out_, "HTML file")->capture_default_str();
    sub_->add_flag("--no-plots", no_plots_, "leave the figures out (no gnuplot needed)");
    sub_->add_option("--figure-budget", budget_,
                     "bytes of inline SVG past which figures are lazily loaded images (0: none)")
        ->capture_default_str();
  }
  int run(Registry&) override {
    const json rep = read_report(report_);
    HtmlOptions ho;
    ho.plots = !no_plots_;
    ho.figure_budget_bytes = budget_;
    const std::string page = html_report(rep, report_, ho);
    if (const int rc = write_or_fail([&] { write_text_atomic(out_, page); })) return rc;
    std::cout << out_ << "\n";
    return kExitOk;
  }

 private:
  std::string report_, out_ = "featbench-report.html";
  bool no_plots_ = false;
  size_t budget_ = HtmlOptions().figure_budget_bytes;
};

class OverlayCommand final : public Command, WithPlugins {
 public:
  explicit OverlayCommand(CLI::App& app) {
    sub_ = app.add_subcommand("overlay",
                              "draw one 2D case: both images side by side, keypoints, correspondences coloured by "
                              "their reprojection error under the ground truth (PNG or SVG)");
    sub_->add_option("input", input_,
                     "suite file, or a report (its suite and seed); omitted: the embedded default suite");
    sub_->add_option("--case,-c", case_, "the case_id (as in the report: LABEL/COMPONENTS/ITEM/TRANSFORM@LEVEL)")
        ->required();
    sub_->add_option("--out,-o", out_, "output file, .png or .svg")->required();
    sub_->add_option("--seed", seed_, "override the seed (default: the suite's, or the report's)")
        ->check(CLI::Range(0LL, 9223372036854775807LL));
    sub_->add_option("--thresholds", thresholds_, "comma-separated reprojection error bins in px")
        ->capture_default_str();
    add_plugin_option(sub_);
  }
  int run(Registry& reg) override {
    OverlayOptions oo;
    oo.thresholds_px.clear();
    for (size_t at = 0; at <= thresholds_.size();) {
      const size_t comma = std::min(thresholds_.find(',', at), thresholds_.size());
      const std::string t = thresholds_.substr(at, comma - at);
      char* end = nullptr;
      const double v = std::strtod(t.c_str(), &end);
      if (t.empty() || *end) throw InputError("--thresholds " + thresholds_, "'" + t + "' is not a number");
      oo.thresholds_px.push_back(v);
      at = comma + 1;
    }
    oo.check();
    const auto dot = out_.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : out_.substr(dot + 1);
    if (ext != "png" && ext != "svg") throw InputError("--out " + out_, "expected a .png or .svg file");
    if (const int rc = write_or_fail([&] { check_output_path(out_); })) return rc;
    // A report: its suite as it ran, with its seed.
    std::uint64_t seed = 0;
    Suite s = [&] {
      if (input_.empty()) return load_plugins(reg, ""), default_suite(reg);
      if (is_report(input_)) {
        const json rep = read_report(input_);
        load_plugins(reg, "");
        seed = rep["provenance"].value("seed", std::uint64_t(1));
        return parse_suite(rep["suite"]["spec"].dump(), input_ + " (its suite)", reg);
      }
      load_plugins(reg, input_);
      Suite su = load_suite_file(input_, reg);
      seed = su.seed;
      return su;
    }();
    if (input_.empty()) seed = s.seed;
    RunSettings rs;
    rs.seed = seed_ >= 0 ? static_cast<std::uint64_t>(seed_) : seed;
    rs.repetitions = 1;
    rs.case_timeout_s = 0;
    const PlannedTask* task = nullptr;
    for (const auto& t : s.tasks)
      if (case_.rfind(t.label + "/", 0) == 0 && (!task || t.label.size() > task->label.size())) task = &t;
    if (!task) {
      std::string labels;
      for (const auto& t : s.tasks) labels += (labels.empty() ? "" : ", ") + t.label;
      throw InputError("--case " + case_,
                       "no task of the suite has this label (a case id starts with one of: " + labels + ")");
    }
    OverlayCase c;
    const auto* drawable = dynamic_cast<const OverlaySource*>(task->plan.get());
    if (!drawable)
      throw InputError("--case " + case_, "task '" + task->label + "' (" + task->task +
                                              ") draws no overlays (repeatability2d and matching2d do)");
    drawable->overlay(case_, rs, c);
    std::string bytes;
    cv::Size size;
    if (ext == "svg") {
      bytes = render_overlay_svg(c, oo);
      size = overlay_canvas(c, oo);
    } else {
      const cv::Mat img = render_overlay(c, oo);
      std::vector<uchar> buf;
      if (!cv::imencode(".png", img, buf)) throw std::runtime_error("cannot encode the PNG");
      bytes.assign(buf.begin(), buf.end());
      size = img.size();
    }
    if (const int rc = write_or_fail([&] { write_text_atomic(out_, bytes); })) return rc;
    int inliers = 0;
    for (size_t k = 0; k < c.pairs.size(); ++k) inliers += overlay_bin(c.error_px(k), oo) < oo.thresholds_px.size();
    std::cout << out_ << ": " << c.case_id << ": " << c.pairs.size() << " " << c.correspondences << ", " << inliers
              << " within " << oo.thresholds_px.back() << " px; " << size.width << " x " << size.height << " px\n";
    return kExitOk;
  }

 private:
  // A featbench report (an object with "records"), not a suite; a file that
  // does not parse is left to the suite reader's message.
  static bool is_report(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    try {
      const json doc = parse_json_document(ss.str(), kMaxSuiteDepth);
      return doc.is_object() && doc.contains("records");
    } catch (const InputError&) {
      return false;
    }
  }
  std::string input_, case_, out_, thresholds_ = "1,3,5";
  long long seed_ = -1;
};

}  // namespace

int run_cli(int argc, char** argv, Registry& registry) {
  CLI::App app{"featbench: benchmark and evaluation of feature detectors, descriptors and classifiers"};
  app.set_version_flag("--version", featbench_version());
  app.require_subcommand(1);
  std::vector<std::unique_ptr<Command>> commands;
  commands.push_back(std::make_unique<ListCommand>(app));
  commands.push_back(std::make_unique<RunCommand>(app));
  commands.push_back(std::make_unique<ValidateCommand>(app));
  commands.push_back(std::make_unique<CasesCommand>(app));
  commands.push_back(std::make_unique<MergeCommand>(app));
  commands.push_back(std::make_unique<ExportImagesCommand>(app));
  commands.push_back(std::make_unique<CompareCommand>(app));
  commands.push_back(std::make_unique<TableCommand>(app));
  commands.push_back(std::make_unique<PlotCommand>(app));
  commands.push_back(std::make_unique<HtmlCommand>(app));
  commands.push_back(std::make_unique<OverlayCommand>(app));
  commands.push_back(std::make_unique<HistoryCommand>(app));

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
    for (const auto& c : commands)
      if (c->chosen()) return c->run(registry);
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

}  // namespace fb
