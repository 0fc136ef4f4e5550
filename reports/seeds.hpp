#pragma once
// Multi-seed runs (`featbench run --seeds K`, or a suite's "seeds"): the
// suite runs K times, with seeds s, s + 1, ..., s + K - 1, and the K reports
// are merged into one (REPORT_FORMAT.md, "Seeds and aggregates"):
//   - each record keeps its per-seed values (`seeds`, `per_seed`: metric ->
//     one value or null per seed) and `metrics` becomes the mean over the
//     seeds that computed it; `aggregates`: metric -> {n, mean, std, ci95}
//     with std the sample standard deviation (n - 1) and ci95 the two-sided
//     95 % Student-t interval mean ± t(0.975, n - 1) std / sqrt(n) (null for n < 2);
//   - timing pools the seeds: each timing entry's `samples` (wall_ms, cpu_ms,
//     and every other {median, min, max, samples} member) are all seeds'
//     samples in seed order, median/min/max recomputed over them and
//     `repetitions` summed; component summaries' timing recomputed from them;
//   - curves and confusion are those of the first seed;
//   - a case failed under any seed is failed, its error naming the seed;
//   - each component summary gets `aggregates` of its per-seed means (the
//     mean over its cases under one seed), the same statistics over seeds.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace fb {

using json = nlohmann::json;

// Two-sided 95 % quantile of Student's t with `df` degrees of freedom
// (t(0.975, df): tabulated for df <= 30, then t ≈ z + (z^3 + z) / (4 df), z = 1.959964).
double student_t_975(int df);

// {n, mean, std, ci95: [lo, hi]} of the non-null values; n < 2: std and ci95 null.
json seed_statistics(const std::vector<json>& values);

// One timing object (key -> entry) pooling the entries of `timings` (one per
// seed, same keys as the first): samples concatenated, median/min/max over
// them, repetitions summed; members without samples are the first seed's.
json pool_seed_timings(const std::vector<const json*>& timings);

// Merges reports of one suite run with the seeds `seeds` (reports[k] ran with
// seeds[k]); throws std::logic_error when they do not hold the same cases.
json merge_seed_reports(const std::vector<json>& reports, const std::vector<std::uint64_t>& seeds);

}  // namespace fb
