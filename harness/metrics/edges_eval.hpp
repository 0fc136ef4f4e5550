#pragma once
// Edge-map evaluation against ground truth (the edges2d task's metrics):
//  - one-to-one matching of detected and true edge pixels within a distance
//    tolerance, as the BSDS boundary benchmark (D. Martin, C. Fowlkes, J.
//    Malik, PAMI 26(5), 2004): a maximum-cardinality bipartite matching
//    (Hopcroft-Karp) over the pairs closer than the tolerance, started from the
//    greedy nearest-first assignment. Maximum cardinality is what precision and
//    recall count; the greedy start keeps the matched pairs short, as BSDS's
//    minimum-cost assignment does (it is not guaranteed to be the minimum-cost
//    maximum matching, which changes only localisation_error);
//  - precision = matched / detected, recall = matched / true, F = 2PR/(P+R);
//  - Pratt's figure of merit, FOM = 1/max(N_I, N_D) sum_d 1/(1 + alpha d^2)
//    over detected pixels, d the distance to the nearest true edge pixel
//    (W. K. Pratt, Digital Image Processing, 1978; alpha = 1/9);
//  - localisation error: mean distance of a matched detection's subpixel
//    point from the true boundary's tangent line at its matched pixel.
// As BSDS (bwmorph 'thin' on the detector's map), the detected map is thinned
// first when `thin` is set (Guo-Hall, which removes the staircase pixels of a
// 4-connected line so that a one-pixel-thick 8-connected curve remains).
// Per class (isoluminant, ordinary) the true set is that class's pixels and
// the detected set the detections whose nearest true pixel is of that class.
#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "detectors/edge2d.hpp"

namespace fb {

struct EdgeClassScore {
  long n_true = 0, n_detected = 0, matched_true = 0, matched_detected = 0;
  double precision = 0, recall = 0, f = 0, fom = 0, localisation_error = 0;  // NaN when undefined
};

struct EdgeScore {
  EdgeClassScore all, iso, ord;
  std::vector<std::pair<int, int>> pairs;  // (detected point index, true pixel index)
  std::vector<cv::Point> true_pixels;      // row-major
};

// Maximum one-to-one matching of `a` and `b` (pixel positions) with distance
// <= tol; returns (index in a, index in b) pairs.
std::vector<std::pair<int, int>> match_within(const std::vector<cv::Point>& a, const std::vector<cv::Point>& b,
                                              double tol);

// truth: CV_8U, 0 none, 1 ordinary, 2 isoluminant edge pixel; foot: CV_32FC4
// (x, y, nx, ny) of the boundary at each true pixel, or empty (then the
// localisation error is measured to the true pixel's centre).
EdgeScore evaluate_edges(const EdgeMap& det, const cv::Mat& truth, const cv::Mat& foot, double tol, double alpha,
                         bool thin = true);
// Guo-Hall thinning of a CV_8U 0/non-zero map, in place (Z. Guo, R. W. Hall,
// "Parallel thinning with two-subiteration algorithms", CACM 32(3), 1989).
void thin_edges(cv::Mat& map);
// The points of `e` whose pixels survive thinning of its map.
EdgeMap thinned(const EdgeMap& e);

}  // namespace fb
