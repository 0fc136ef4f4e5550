#pragma once
// `featbench compare --within REPORT --a X --b Y [--metric M]`: is component
// A better than component B on this suite? Pairs the cases of A and B that
// differ only in that component (same task label, dataset item, transform and
// level, and the same other roles), and runs a two-sided Wilcoxon
// signed-rank test (reports/wilcoxon.hpp) on the differences A - B of the
// metric, with the rank-biserial effect size and the per-case table.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/wilcoxon.hpp"

namespace fb {

using json = nlohmann::json;

struct PairedCase {
  std::string label, where;  // task label; item, transform@level and the other roles
  double a = 0, b = 0;
};

struct PairedComparison {
  std::string report_path, a, b, metric, direction;  // direction: higher | lower | none
  double alpha = 0.05;
  std::vector<PairedCase> cases;
  int only_a = 0, only_b = 0, null_pairs = 0;  // cases without a partner; pairs with a null value
  WilcoxonResult test;
  double median_difference = 0;  // of A - B
  std::string verdict;           // a sentence: which is better, or no significant difference
  json to_json() const;
  std::string to_markdown() const;
};

// X matches a record when it is the record's component label (as tables
// show it, "harris + zncc", or an alias) or the name or alias of one of its
// roles (then the other roles must be equal to pair). `metric` empty: the
// first headline metric of A's first task label. Throws InputError naming
// --a/--b/--metric when nothing matches or no case pairs.
PairedComparison compare_within(const json& report, const std::string& path, const std::string& a, const std::string& b,
                                const std::string& metric, double alpha = 0.05);

}  // namespace fb
