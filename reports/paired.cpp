// Paired comparison of two components inside one report (see paired.hpp).
#include "reports/paired.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "harness/core/errors.hpp"
#include "reports/compare.hpp"
#include "reports/report_check.hpp"
#include "reports/table.hpp"

namespace fb {
namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// The pairing key of record r for component x, or "" when x does not match.
std::string key_for(const json& r, const std::string& component_label, const std::string& x) {
  const std::string where = string_member(r, "label") + "|" + string_member(member(r, "dataset"), "name") + "|" +
                            dimension_value(r, "item", component_label) + "|" +
                            dimension_value(r, "transform@level", component_label);
  if (component_label == x) return where;
  const json& comps = member(r, "components");
  std::string matched, rest;
  for (const auto& role : component_role_order(comps)) {
    const json& c = comps[role];
    if (matched.empty() && (string_member(c, "name") == x || string_member(c, "as") == x)) matched = role;
    else rest += "|" + role + "=" + string_member(c, "name") + canonical_key(member(c, "params"));
  }
  return matched.empty() ? "" : where + "|" + matched + rest;
}

std::string where_text(const json& r, const std::string& component_label) {
  return dimension_value(r, "item", component_label) + ", " + dimension_value(r, "transform@level", component_label);
}

}  // namespace

PairedComparison compare_within(const json& report, const std::string& path, const std::string& a, const std::string& b,
                                const std::string& metric, double alpha) {
  if (!member(report, "records").is_array()) throw InputError(path, "$.records: missing or not an array");
  const json& recs = report["records"];
  const std::vector<std::string> labels = component_labels(recs);
  PairedComparison out;
  out.report_path = path;
  out.a = a;
  out.b = b;
  out.alpha = alpha;
  out.metric = metric;
  struct Side {
    std::map<std::string, size_t> by_key;
    std::vector<std::string> order;
  } sa, sb;
  for (size_t i = 0; i < recs.size(); ++i) {
    if (string_member(recs[i], "status") != "ok") continue;
    for (auto* s : {&sa, &sb}) {
      const std::string k = key_for(recs[i], labels[i], s == &sa ? a : b);
      if (!k.empty() && s->by_key.emplace(k, i).second) s->order.push_back(k);
    }
  }
  if (sa.order.empty()) throw InputError("--a " + a, "no successful case of this component in " + path);
  if (sb.order.empty()) throw InputError("--b " + b, "no successful case of this component in " + path);
  if (out.metric.empty()) {
    const auto h = headline_metrics(report, string_member(recs[sa.by_key.begin()->second], "label"));
    if (h.empty()) throw InputError("--metric", "required: the report names no headline metric");
    out.metric = h[0];
  }
  std::vector<double> diffs;
  for (const auto& k : sa.order) {
    const auto it = sb.by_key.find(k);
    if (it == sb.by_key.end()) {
      ++out.only_a;
      continue;
    }
    const json& ra = recs[sa.by_key[k]];
    const json& va = member(member(ra, "metrics"), out.metric);
    const json& vb = member(member(recs[it->second], "metrics"), out.metric);
    if (!va.is_number() || !vb.is_number()) {
      ++out.null_pairs;
      continue;
    }
    if (out.direction.empty())
      for (const auto& t : member(member(report, "suite"), "tasks"))
        if (string_member(t, "label") == string_member(ra, "label") &&
            member(member(t, "metrics"), out.metric).is_string())
          out.direction = t["metrics"][out.metric].get<std::string>();
    out.cases.push_back(
        {string_member(ra, "label"), where_text(ra, labels[sa.by_key[k]]), va.get<double>(), vb.get<double>()});
    diffs.push_back(va.get<double>() - vb.get<double>());
  }
  for (const auto& k : sb.order)
    if (!sa.by_key.count(k)) ++out.only_b;
  if (out.cases.empty())
    throw InputError("--a " + a + " --b " + b, "no case pairs the two components with a value of '" + out.metric +
                                                   "' (" + std::to_string(out.only_a) + " of A and " +
                                                   std::to_string(out.only_b) + " of B without a partner, " +
                                                   std::to_string(out.null_pairs) + " pairs with a null value)");
  if (out.direction.empty()) out.direction = default_direction(out.metric);
  out.test = wilcoxon_signed_rank(diffs);
  std::vector<double> s = diffs;
  std::sort(s.begin(), s.end());
  out.median_difference = s.size() % 2 ? s[s.size() / 2] : 0.5 * (s[s.size() / 2 - 1] + s[s.size() / 2]);
  const std::string p = "p = " + num(out.test.p_value);
  if (out.test.n == 0) out.verdict = "no difference: every pair is equal";
  else if (out.test.p_value >= alpha) out.verdict = "no significant difference (" + p + ", alpha " + num(alpha) + ")";
  else if (out.direction == "none")
    out.verdict = std::string(out.test.w_plus > out.test.w_minus ? a : b) + " is significantly larger (" + p +
                  "; the metric has no direction)";
  else {
    const bool a_larger = out.test.w_plus > out.test.w_minus;
    out.verdict = std::string(a_larger == (out.direction == "higher") ? a : b) + " is significantly better (" + p + ")";
  }
  return out;
}

json PairedComparison::to_json() const {
  json cs = json::array();
  for (const auto& c : cases)
    cs.push_back({{"label", c.label}, {"where", c.where}, {"a", c.a}, {"b", c.b}, {"difference", c.a - c.b}});
  json j = {{"report", report_path},
            {"a", a},
            {"b", b},
            {"metric", metric},
            {"direction", direction},
            {"pairs", cases.size()},
            {"only_a", only_a},
            {"only_b", only_b},
            {"null_pairs", null_pairs},
            {"test",
             {{"name", "Wilcoxon signed-rank, two-sided (zero differences dropped, as scipy.stats.wilcoxon)"},
              {"n", test.n},
              {"zeros", test.zeros},
              {"w_plus", test.w_plus},
              {"w_minus", test.w_minus},
              {"statistic", test.statistic},
              {"p_value", test.p_value},
              {"method", test.exact ? "exact" : "normal approximation"},
              {"alpha", alpha}}},
            {"effect_size", {{"rank_biserial", test.rank_biserial}, {"median_difference", median_difference}}},
            {"verdict", verdict},
            {"cases", cs}};
  return j;
}

std::string PairedComparison::to_markdown() const {
  std::ostringstream os;
  os << "## featbench compare --within: " << markdown_escape(a) << " vs " << markdown_escape(b) << "\n\n"
     << "- report: " << markdown_escape(report_path) << "\n- metric: " << markdown_escape(metric) << " ("
     << markdown_escape(direction) << " is better)\n- " << cases.size() << " paired cases (" << only_a << " of A and "
     << only_b << " of B without a partner, " << null_pairs << " pairs with a null value)\n"
     << "- Wilcoxon signed-rank, two-sided, " << (test.exact ? "exact" : "normal approximation") << ": n = " << test.n
     << " non-zero differences (" << test.zeros << " zero), W+ = " << num(test.w_plus) << ", W- = " << num(test.w_minus)
     << ", T = " << num(test.statistic) << ", p = " << num(test.p_value) << "\n"
     << "- effect size: rank-biserial r = " << num(test.rank_biserial)
     << ", median difference (A - B) = " << num(median_difference) << "\n\n**" << markdown_escape(verdict) << "**\n\n"
     << "| task | case | " << markdown_escape(a) << " | " << markdown_escape(b) << " | A - B |\n"
     << "| --- | --- | ---: | ---: | ---: |\n";
  for (const auto& c : cases)
    os << "| " << markdown_escape(c.label) << " | " << markdown_escape(c.where) << " | " << num(c.a) << " | "
       << num(c.b) << " | " << num(c.a - c.b) << " |\n";
  return os.str();
}

}  // namespace fb
