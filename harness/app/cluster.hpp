#pragma once
// Partial runs, shards, merge and resume (README: Running on a cluster):
// which cases a run selects (--filter, --shard, --resume), the checkpoint a
// run writes beside its --out as cases finish, and the merge of shard reports
// into the report of the unsharded run.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "harness/app/suite.hpp"

namespace fb {

// Where `--shard-costs REPORT.json` deals the cases of a previous run: (task
// label, case position k) -> shard.
using DealtCases = std::map<std::pair<std::string, size_t>, int>;

// `--shard I/N`: shard I (0-based, 0 <= I < N) of N.
struct ShardSpec {
  int index = 0, count = 0;  // count 0: not sharded
  // With --shard-costs: the cases the previous report measured, dealt by
  // their cost (deal_by_cost); every other case by shard_of.
  std::shared_ptr<const DealtCases> dealt;
  std::string costs_digest;  // "fnv1a64:<hex>" of the costs report's bytes
  bool active() const { return count > 0; }
  // The shard of case k of the task labelled `label`.
  int of(const std::string& label, size_t k) const;
  json to_json() const;
  // How cases are dealt to shards; merge and --resume refuse a mix.
  static constexpr const char* kShardAssignment = "weyl-golden-per-task";
  static constexpr const char* kCostAssignment = "lpt-measured-cpu";
};
// Throws InputError "--shard TEXT: ..." unless TEXT is I/N with 0 <= I < N <= 100000.
ShardSpec parse_shard(const std::string& text);
// The shard of case k (its position in the full run's order of its task,
// the record's case_index) of the task labelled `label`: the k-th point of a
// golden-ratio Weyl sequence, x_k = o + k / phi (mod 1) with the offset o
// from the label's FNV-1a 64 hash, in 64-bit fixed point (no floating point,
// so every machine deals alike), times N.
//
// The cost estimate it balances: cases next to each other in a task's order
// cost alike (a task orders its cases component by component, then item by
// item and transform by transform, so a run of neighbours shares a component,
// an image and an image size). Any run of L neighbours is dealt evenly: each
// shard gets L/N of it within +-2 (the three-distance theorem; the test
// checks it for N up to 16), so every component's cases, and with them its
// cost, are spread evenly over the shards, and every task's case count is
// within 2 of its share. The golden ratio is irrational, so no stride of the
// order (one transform level every P cases) lines up with the shards: each
// shard gets each level of a sweep equally often. It depends on the task's
// label and k only: a case lands in the same shard for a given suite and
// data, whatever the thread count or the machine.
int shard_of(const std::string& label, size_t k, int count);

// `--shard-costs REPORT.json`: a previous report of the suite (a full run, or
// the merge of a sharded one) gives each case a cost: the CPU time of its
// timed calls (each entry's median cpu_ms, else wall_ms, times its
// repetitions). Its cases are dealt by longest processing time first (the
// costliest case to the shard with the least cost so far; ties by task order,
// position and shard index), so shards finish together within about one
// case's cost. Cases of classification3d, places and recognition3d are left
// to shard_of: those tasks do their whole work in every shard (README: Partial
// runs), so where their records go costs nothing. Cases the report does not
// have (the suite grew) go by shard_of too. InputError naming the file for an
// unreadable report or one without records.
DealtCases deal_by_cost(const json& report, const std::string& path, int count);

// A --filter GLOB (fnmatch, '*' also across '/') matches a record if it
// matches its case id, its task label, or the name (or display alias "as")
// of one of its components. Several globs: any one matching selects.
bool filter_matches(const std::vector<std::string>& globs, const json& record);

struct Selection {
  std::vector<std::string> filters;
  ShardSpec shard;
  std::set<std::string> finished;  // case ids already in the checkpoint (--resume)
  bool active() const { return !filters.empty() || shard.active() || !finished.empty(); }
  // filters and shard (what a report records as its selection); null when neither.
  json to_json() const;
};
// The RunSettings::select of a selection (empty function when !active()).
std::function<bool(size_t k, const json& record)> make_selector(const Selection& sel);

// The checkpoint of a run: OUT.partial.jsonl beside --out. Its first line
// names the run (suite hash, commit, seed, repetitions, featbench version,
// selection); then one line per finished case {"case_index": k, "record":
// {...}}, appended with one write() each as cases finish. A line cut by a
// kill is not valid JSON and is ignored on --resume. Its name never looks like
// a report; a run that writes its report removes it.
class Checkpoint {
 public:
  // OUT.partial.jsonl; when that name would pass NAME_MAX (255 bytes), the
  // hidden .<fnv1a64 of OUT's name>.partial.jsonl in the same folder.
  static std::string path_for(const std::string& out_path);
  // The header line a run with these settings writes.
  static json header(const Suite& s, const RunSettings& rs, const Selection& sel);
  struct Loaded {
    bool found = false;
    std::vector<json> records;  // each with its "case_index"
    size_t torn_lines = 0;      // lines cut by a kill, ignored
  };
  // Reads the checkpoint of a run to resume: InputError (exit 2) naming the
  // file and field when it was written by a different suite, commit, seed,
  // repetitions, featbench version or selection.
  static Loaded load(const std::string& path, const json& expected_header);

  // Starts a new checkpoint (truncating) or, with `append`, goes on after a loaded one.
  Checkpoint(const std::string& path, const json& header, bool append);
  ~Checkpoint();
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;
  // Appends a finished case once (a case id seen before is ignored); thread-safe.
  void add(size_t k, const json& record);
  void remove();  // the report is written: the checkpoint goes

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mu_;
  std::set<std::string> seen_;
};

// Orders records as a full run does: by the suite's task order (by label),
// then by "case_index"; with `strip`, drops the case_index fields.
void order_records(json& records, const json& suite_tasks, bool strip);
// Recomputes a report's summary (cases, failed) and components from its records.
void recompute_summaries(json& report);

// Merges shard reports (`paths` name them in messages) into the report of the
// unsharded run: InputError (exit 2) naming the file and field for reports of
// different suites (suite hash), commits, seeds, repetitions, featbench
// versions, filters or shard counts, for a shard given twice or missing, for
// a case in two shards and for a report without "shard".
json merge_shard_reports(const std::vector<json>& reports, const std::vector<std::string>& paths);

// The case ids a run of the suite with these filters would run, in the
// suite's task order (sorted within a task). It loads the datasets and builds
// the transformed images, and runs the tasks that cannot tell their cases
// beforehand (classification3d, places, recognition3d).
std::vector<std::string> list_cases(Suite& suite, const RunSettings& rs, const std::vector<std::string>& filters);

}  // namespace fb
