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

}  // namespace fb
