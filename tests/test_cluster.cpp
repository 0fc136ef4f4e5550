// Partial runs, shards, merge and resume (harness/app/cluster.hpp). The
// end-to-end checks (ci suite 1 vs 4 shards, kill -9 and --resume, Slurm)
// are the shell ctests cluster_cli and slurm (tests/cluster_cli.sh, tests/slurm_cluster.sh).
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "harness/app/cluster.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/util.hpp"

namespace {
using fb::json;

TEST(Cluster, ShardParsing) {
  EXPECT_EQ(fb::parse_shard("0/4").index, 0);
  EXPECT_EQ(fb::parse_shard("3/4").index, 3);
  EXPECT_EQ(fb::parse_shard("3/4").count, 4);
  EXPECT_EQ(fb::parse_shard("0/1").count, 1);
  for (const char* bad : {"4/4", "1/0", "-1/4", "a/4", "1", "1/", "/4", "1/4/2", "0/1000000"})
    EXPECT_THROW(fb::parse_shard(bad), fb::InputError) << bad;
}

// The shard of case k of a task is the k-th point of a golden-ratio Weyl
// sequence offset by the label's FNV-1a 64 hash, times N, in 64-bit fixed
// point. The values below are the same formula evaluated in Python integers
// ((fnv1a64(label) + k * 0x9E3779B97F4A7C15) mod 2^64 * N) >> 64, so any machine
// and any thread count deals the same cases to the same shard.
TEST(Cluster, ShardOfIsTheWeylSequenceOfTheTaskPosition) {
  const std::vector<int> python = {1, 0, 2, 1, 3, 2, 0, 3, 1, 0, 2, 0};
  for (size_t k = 0; k < python.size(); ++k) EXPECT_EQ(fb::shard_of("ci-synthetic", k, 4), python[k]) << k;
  // featbench's fnv1a64 starts from 1469598103934665603, one digit short of
  // FNV's published offset basis 14695981039346656037 (harness/core/util.cpp;
  // every seed derives from it, so it stays): the Python check uses the same.
  EXPECT_EQ(fb::fnv1a64("ci-synthetic"), 8263337857494119645ull);
  for (size_t k = 0; k < 100; ++k) EXPECT_EQ(fb::shard_of("x", k, 1), 0);
}

// Cost balance: a task orders its cases component by component, then item
// and transform, so neighbours cost alike; every run of L neighbours must be
// dealt evenly. Bound: within 3 cases of L/N for N up to 16 and any window
// (the three-distance theorem bounds it by O(log L); the worst over these
// windows in a Python check of the same formula is 2.06). A hash of the case id (the previous assignment) is binomial:
// for L = 801 and N = 4 its standard deviation is 12 cases.
TEST(Cluster, ShardsDealEveryRunOfNeighboursEvenly) {
  for (const char* label : {"ci-synthetic", "matching-graffiti"})
    for (int n : {2, 3, 4, 5, 7, 8, 16})
      for (size_t len : {size_t(n), size_t(10), size_t(37), size_t(100), size_t(801)})
        for (size_t start = 0; start < 1500; start += 37) {
          std::vector<int> c(static_cast<size_t>(n), 0);
          for (size_t k = start; k < start + len; ++k) ++c[static_cast<size_t>(fb::shard_of(label, k, n))];
          for (int i = 0; i < n; ++i)
            EXPECT_NEAR(c[static_cast<size_t>(i)], static_cast<double>(len) / n, 3.0)
                << label << " N=" << n << " window " << start << "+" << len << " shard " << i;
        }
  // No stride lines up with the shards: with 16 transforms per component
  // (k = 16 c + p) and 4 shards, k mod 4 would give transform p to the same
  // shard for every component; here each transform visits at least 3 of the 4
  // shards over 40 components.
  for (size_t p = 0; p < 16; ++p) {
    std::set<int> shards;
    for (size_t c = 0; c < 40; ++c) shards.insert(fb::shard_of("t", 16 * c + p, 4));
    EXPECT_GE(shards.size(), 3u) << "transform " << p;
  }
}

// --shard-costs: longest processing time first over the previous report's
// measured CPU (cost = median cpu_ms x repetitions, summed over entries).
// By hand for costs 5, 4, 3, 3, 2, 1 (task a's k = 0..5) on 2 shards: 5 -> 0,
// 4 -> 1, 3 (k 2) -> 1 (load 7), 3 (k 3) -> 0 (8), 2 -> 1 (9), 1 -> 0 (9):
// loads 9 and 9. A classification3d record is left to shard_of (that task
// runs whole in every shard).
TEST(Cluster, ShardCostsDealLongestFirstToTheLeastLoadedShard) {
  json recs = json::array();
  const std::vector<double> cost = {5, 4, 3, 3, 2, 1};
  for (size_t k = 0; k < cost.size(); ++k)
    recs.push_back({{"label", "a"},
                    {"task", "repeatability2d"},
                    {"timing", {{"detect", {{"cpu_ms", {{"median", cost[k] / 2}}}, {"repetitions", 2}}}}}});
  recs.push_back({{"label", "c"}, {"task", "classification3d"}, {"timing", json::object()}});
  const fb::DealtCases d = fb::deal_by_cost(json{{"records", recs}}, "prev.json", 2);
  EXPECT_EQ(d.size(), 6u);  // the classification3d case is not dealt here
  const std::vector<int> want = {0, 1, 1, 0, 1, 0};
  for (size_t k = 0; k < want.size(); ++k) EXPECT_EQ(d.at({"a", k}), want[k]) << k;
  fb::ShardSpec sh = fb::parse_shard("1/2");
  sh.dealt = std::make_shared<const fb::DealtCases>(d);
  EXPECT_EQ(sh.of("a", 1), 1);
  EXPECT_EQ(sh.of("c", 0), fb::shard_of("c", 0, 2));    // not in the costs: the Weyl deal
  EXPECT_EQ(sh.of("a", 40), fb::shard_of("a", 40, 2));  // a case the report did not have
  EXPECT_EQ(sh.to_json()["assignment"], fb::ShardSpec::kCostAssignment);
  try {
    fb::deal_by_cost(json{{"schema_version", 1}}, "prev.json", 2);
    ADD_FAILURE() << "a report without records was accepted";
  } catch (const fb::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prev.json"), std::string::npos) << e.what();
  }
}

TEST(Cluster, FilterMatchesIdLabelAndComponentNames) {
  const json rec = {{"case_id", "ci-matching/harris+zncc/shapes-0/rotation@30"},
                    {"label", "ci-matching"},
                    {"components",
                     {{"detector", {{"name", "harris"}}}, {"descriptor", {{"name", "zncc"}, {"as", "Z"}}}}}};
  EXPECT_TRUE(fb::filter_matches({"ci-matching"}, rec));   // the label
  EXPECT_TRUE(fb::filter_matches({"zncc"}, rec));          // a component name
  EXPECT_TRUE(fb::filter_matches({"Z"}, rec));             // its display alias
  EXPECT_TRUE(fb::filter_matches({"*rotation@30"}, rec));  // '*' spans the '/' of the case id
  EXPECT_FALSE(fb::filter_matches({"sift*"}, rec));
  EXPECT_FALSE(fb::filter_matches({"rotation@30"}, rec));     // a glob matches whole strings
  EXPECT_TRUE(fb::filter_matches({"sift*", "harr?s"}, rec));  // any one of several
}

TEST(Cluster, SelectorCombinesFilterShardAndFinished) {
  fb::Selection sel;
  EXPECT_FALSE(static_cast<bool>(fb::make_selector(sel)));  // no selection: no function, every case runs
  sel.shard = fb::parse_shard("1/3");
  sel.finished = {"t/a/2"};
  const auto f = fb::make_selector(sel);
  int selected = 0;
  for (int i = 0; i < 30; ++i) {
    const std::string id = "t/a/" + std::to_string(i);
    const bool s = f(static_cast<size_t>(i), json{{"case_id", id}, {"label", "t"}});
    EXPECT_EQ(s, fb::shard_of("t", static_cast<size_t>(i), 3) == 1 && id != "t/a/2") << id;
    selected += s;
  }
  EXPECT_GT(selected, 0);
}

json shard_report(int index, int count, const std::vector<std::pair<std::string, int>>& cases) {
  json recs = json::array();
  for (const auto& [id, k] : cases)
    recs.push_back({{"case_id", id},
                    {"task", "repeatability2d"},
                    {"label", id.substr(0, id.find('/'))},
                    {"status", "ok"},
                    {"case_index", k},
                    {"components", {{"detector", {{"name", "harris"}}}}},
                    {"metrics", {{"repeatability", 0.5 + k}}},
                    {"timing", json::object()}});
  return {{"suite", {{"hash", "fnv1a64:1"}, {"tasks", {{{"label", "a"}}, {{"label", "b"}}}}}},
          {"provenance",
           {{"git_commit", "c1"},
            {"seed", 7},
            {"repetitions", 3},
            {"featbench_version", "0.1.0"},
            {"wall_s", 1.0 + index},
            {"start_time", "2026-12-17T10:00:0" + std::to_string(index) + "Z"},
            {"end_time", "2026-12-17T10:01:0" + std::to_string(index) + "Z"}}},
          {"shard",
           {{"index", index},
            {"count", count},
            {"assignment", fb::ShardSpec::kShardAssignment},
            {"cases", cases.size()}}},
          {"summary", {{"cases", cases.size()}, {"failed", 0}}},
          {"records", recs},
          {"components", json::array()}};
}

TEST(Cluster, MergeRestoresTheFullRunOrderAndSummaries) {
  const json s0 = shard_report(0, 2, {{"b/x/1", 1}, {"a/x/0", 0}});
  const json s1 = shard_report(1, 2, {{"a/x/2", 2}, {"b/x/0", 0}});
  const json m = fb::merge_shard_reports({s1, s0}, {"s1.json", "s0.json"});
  ASSERT_EQ(m["records"].size(), 4u);
  // Task a before b (the suite's order), then by case_index; case_index dropped.
  std::vector<std::string> ids;
  for (const auto& r : m["records"]) {
    ids.push_back(r["case_id"]);
    EXPECT_FALSE(r.contains("case_index"));
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"a/x/0", "a/x/2", "b/x/0", "b/x/1"}));
  EXPECT_FALSE(m.contains("shard"));
  EXPECT_EQ(m["summary"]["cases"], 4);
  EXPECT_EQ(m["provenance"]["merged_shards"].size(), 2u);
  EXPECT_DOUBLE_EQ(m["provenance"]["wall_s"].get<double>(), 2.0);  // the longest shard's
  // Summaries recomputed: task a's mean repeatability is (0.5 + 2.5) / 2 = 1.5 (by hand).
  bool found = false;
  for (const auto& c : m["components"])
    if (c["label"] == "a") {
      EXPECT_NEAR(c["mean_metrics"]["repeatability"].get<double>(), 1.5, 1e-12);
      found = true;
    }
  EXPECT_TRUE(found);
}

void expect_refused(const std::vector<json>& reps, const std::string& needle) {
  std::vector<std::string> paths;
  for (size_t i = 0; i < reps.size(); ++i) paths.push_back("s" + std::to_string(i) + ".json");
  try {
    fb::merge_shard_reports(reps, paths);
    ADD_FAILURE() << "merged, expected a refusal mentioning " << needle;
  } catch (const fb::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Cluster, MergeRefusesMismatchedMissingOrOverlappingShards) {
  const json a = shard_report(0, 2, {{"a/x/0", 0}}), b = shard_report(1, 2, {{"a/x/1", 1}});
  expect_refused({a}, "shard(s) 1 of 2 missing");
  expect_refused({a, a}, "given twice");
  json other = b;
  other["suite"]["hash"] = "fnv1a64:2";
  expect_refused({a, other}, "suite.hash");
  other = b;
  other["provenance"]["git_commit"] = "c2";
  expect_refused({a, other}, "provenance.git_commit");
  other = b;
  other["provenance"]["seed"] = 8;
  expect_refused({a, other}, "provenance.seed");
  other = b;
  other["provenance"]["featbench_version"] = "0.2.0";
  expect_refused({a, other}, "provenance.featbench_version");
  other = b;
  other["shard"]["count"] = 3;
  expect_refused({a, other}, "shard.count");
  other = b;
  other["shard"].erase("assignment");  // a shard dealt by the case-id hash of an older featbench
  expect_refused({a, other}, "shard.assignment");
  other = shard_report(1, 2, {{"a/x/0", 0}});
  expect_refused({a, other}, "overlapping");
  other = b;
  other.erase("shard");
  expect_refused({a, other}, "has no \"shard\"");
  other = b;
  other["filter"] = {"harris"};
  expect_refused({a, other}, "filter");
}

// A checkpoint cut by a kill -9 in the middle of a line: the cut line is
// ignored, the whole ones are read back; a different seed is refused.
TEST(Cluster, CheckpointSurvivesACutLineAndRefusesAnotherRun) {
  const std::string path = ::testing::TempDir() + "cluster_ck_" + std::to_string(::getpid()) + ".partial.jsonl";
  const json head = {{"featbench_checkpoint", 1}, {"suite_hash", "h"}, {"seed", 7}};
  {
    fb::Checkpoint ck(path, head, false);
    ck.add(0, json{{"case_id", "t/a/0"}, {"status", "ok"}});
    ck.add(0, json{{"case_id", "t/a/0"}, {"status", "ok"}});  // told twice: written once
    ck.add(3, json{{"case_id", "t/a/3"}, {"status", "ok"}});
  }
  {
    std::ofstream out(path, std::ios::app);
    out << R"({"case_index": 4, "record": {"case_id": "t/a/)";  // cut by the kill
  }
  auto l = fb::Checkpoint::load(path, head);
  ASSERT_TRUE(l.found);
  ASSERT_EQ(l.records.size(), 2u);
  EXPECT_EQ(l.records[1]["case_index"], 3);
  EXPECT_EQ(l.torn_lines, 1u);
  {
    fb::Checkpoint ck(path, head, true);  // resumed: goes on on a fresh line
    ck.add(4, json{{"case_id", "t/a/4"}, {"status", "ok"}});
  }
  l = fb::Checkpoint::load(path, head);
  EXPECT_EQ(l.records.size(), 3u);
  json other = head;
  other["seed"] = 8;
  EXPECT_THROW(fb::Checkpoint::load(path, other), fb::InputError);
  ::unlink(path.c_str());
  EXPECT_FALSE(fb::Checkpoint::load(path, head).found);
}

}  // namespace
