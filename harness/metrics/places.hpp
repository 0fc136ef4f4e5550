#pragma once
// Place recognition metrics over a route (the per-frame recognition rate of
// Kosecka et al., CVPR 2003, as the Introduction to SLAM II seed reports it).
// Declarations: metrics::places_metrics() (harness/metrics/metric_decl.hpp).
#include <vector>

namespace fb {

// Share of the frames k with label[k] == truth[k], over the frames whose
// mask[k] is set (every frame when mask is empty); NaN when there is none.
double recognition_rate(const std::vector<int>& truth, const std::vector<int>& label,
                        const std::vector<char>& mask = {});
// Share of the wrong frames whose mask[k] is set; NaN without a wrong frame.
double error_share(const std::vector<int>& truth, const std::vector<int>& label, const std::vector<char>& mask);
// m[truth][label] over n places; labels outside [0, n) are not counted.
std::vector<std::vector<int>> place_confusion(int n, const std::vector<int>& truth, const std::vector<int>& label);

// Recall@N of the visual place recognition literature (Torii et al., CVPR
// 2013; Arandjelovic et al., NetVLAD, CVPR 2016): scores[q][i] ranks the
// database entries i for query q (higher first); positive[q][i] says whether
// entry i lies within the distance threshold of query q's true position.
// Recall@N = share of the queries with at least one positive whose N best
// entries hold one. Ties are broken against the query: an entry ranks
// behind every entry of a higher score and every negative of an equal score,
// so a constant score does not count as a retrieval (HPatches issue 16's
// lesson). Queries without a positive are left out. Returns one value per N
// of ns (NaN when no query has a positive).
std::vector<double> recall_at_n(const std::vector<std::vector<double>>& scores,
                                const std::vector<std::vector<char>>& positive, const std::vector<int>& ns);

// Loop-closure decisions (FAB-MAP, Cummins & Newman, IJRR 2008; Lowry et al.,
// T-RO 2016): query q is accepted when confidence[q] >= a threshold; an
// accepted decision is a true positive when correct[q], a false positive
// otherwise; recall = true positives / the queries that have a true loop
// closure (has_match[q]). Sweeping the threshold over the distinct
// confidences (highest first) gives the precision-recall curve; recall at
// 100% precision is the largest recall of a threshold that accepts no false
// positive (0 when the most confident decision is wrong). A tie group is
// accepted whole.
struct PrCurve {
  std::vector<double> precision, recall, threshold;
  double recall_at_full_precision = 0;
  double average_precision = 0;  // sum over thresholds of precision x recall increase
};
PrCurve loop_closure_pr(const std::vector<double>& confidence, const std::vector<char>& correct,
                        const std::vector<char>& has_match);

}  // namespace fb
