#pragma once
// Descriptor matching metrics of K. Mikolajczyk and C. Schmid, "A performance
// evaluation of local descriptors", PAMI 27(10), 2005 (VGG descperf.m), and
// HPatches' homography estimation score, as pure functions of a ranking and
// the ground truth. The matching2d task (harness/tasks/matching2d.cpp) builds
// the ranking; declarations: metrics::matching2d_metrics().
#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "harness/metrics/repeatability2d.hpp"

namespace fb {

// Size of a maximum one-to-one matching in the bipartite graph of correct
// region pairs (Kuhn's augmenting paths, started from the greedy assignment).
// Any set of correct matches that credits each region once is such a
// matching, so recall = credited / this size never exceeds 1.
int max_matching(int na, int nb, const RegionPairs& rp);

// A candidate match of region i of A and j of B; lower score ranks first.
struct Candidate {
  float score;  // distance or ratio
  int i, j;
  bool correct;
};

// Counts along a ranking: correct_at[k] = correct matches among the first k
// (precision counts every correct match); credit_at[k] = those that credit a
// region of A and of B not credited before (recall credits each region once,
// so duplicate keypoints cannot push it past the correspondences).
// group_end[k] is true when candidate k (1-based) is the last of its run of
// equal scores: a tie is one threshold step, as any threshold sweep sees it.
struct RankingCounts {
  std::vector<int> correct_at, credit_at;  // size K + 1, [0] = 0
  std::vector<char> group_end;             // size K + 1
};
RankingCounts count_ranking(const std::vector<Candidate>& ranked, int na, int nb);

// Non-interpolated average precision, tie-aware: the sum over threshold steps
// (runs of equal score) of the recall the step adds times the precision at its
// end, AP = sum_g (credit_g / n_gt) * (correct_at_end_g / end_g), as
// scikit-learn's average_precision_score defines it. Without ties it is the
// mean, over the correspondences (n_gt), of the precision at each credited
// correct match; with ties the order of tied candidates (index order) does
// not matter: a constant score gives the positive rate, not 1 (HPatches issue
// #16). NaN when n_gt is 0.
double average_precision(const RankingCounts& c, int n_gt);

// Mean distance (px) of the four corners of an image of size `a` mapped by the
// estimated homography E and by the true H (HPatches' homography accuracy);
// infinite when E maps a corner to infinity.
double homography_corner_error(const cv::Matx33d& E, const cv::Matx33d& H, cv::Size a);

// False-positive rate at `recall` (0.95: "FPR95", Brown, Hua, Winder, PAMI
// 2011; HPatches' verification): candidates sorted by score (lower first);
// the smallest acceptance threshold whose accepted correct candidates reach
// recall x (all correct ones) gives FPR = accepted wrong / all wrong. A
// threshold cannot split equal scores, so a tie group is accepted whole.
// NaN when there is no correct or no wrong candidate.
double fpr_at_recall(std::vector<std::pair<float, bool>> scored, double recall);

// One gt.log pair of a 3DMatch scene as its matching3d record scored it.
struct ScenePairResult {
  bool consecutive = false;        // j = i + 1
  bool ok = true;                  // false: the case failed
  double registration_recall = 0;  // 1 or 0 (NaN on consecutive pairs or without registration)
  double feature_match_recall = 0;
  double inlier_ratio = 0;  // NaN when the pair has none
};
// The scene's aggregate, 3DMatch's way: registration recall = registered /
// non-consecutive pairs, FMR = mean over every pair; a failed pair counts as
// not registered and FMR 0; the mean inlier ratio is over the pairs that have
// one. NaN for a rate with no pair to count.
struct SceneAggregate {
  int pairs = 0, non_consecutive = 0, registered = 0, failed = 0;
  double registration_recall = 0, feature_match_recall = 0, mean_inlier_ratio = 0;
};
SceneAggregate aggregate_scene(const std::vector<ScenePairResult>& pairs);

}  // namespace fb
