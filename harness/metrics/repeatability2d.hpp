#pragma once
// Detector repeatability between two images related by a homography.
//
// Region version: K. Mikolajczyk, T. Tuytelaars, C. Schmid et al., "A
// comparison of affine region detectors", IJCV 65, 2005, and VGG's
// repeatability.m (also vlfeat/vlbenchmarks RepeatabilityBenchmark.m):
//  - a keypoint is a circle of radius magnification * size / 2, mapped to the
//    other image by the homography linearised at its centre;
//  - common part: a region is kept only if its bounding box lies inside its own
//    image and the bounding box of its projection lies inside the other;
//  - overlap error eps = 1 - |Ra n Rb| / |Ra u Rb|, computed in image A after
//    scaling both region shapes (not their centre offset) so that region A has
//    radius normalised_radius (30 px), exactly as repeatability.m and OpenCV's
//    evaluation.cpp do; candidates are region pairs whose centres are closer
//    than 4 sqrt(a b) px (a, b the semi-axes of region A, as both references);
//  - pairs with eps < overlap_threshold (0.4) are matched one to one, greedily
//    by increasing error; repeatability = correspondences / min(nA, nB) over
//    the common part.
// The overlap is computed exactly (geometry2d), not sampled on a grid.
//
// Point version: C. Schmid, R. Mohr, C. Bauckhage, "Evaluation of interest
// point detectors", IJCV 37, 2000: one-to-one pairs with |H xa - xb| <
// point_tolerance (1.5 px), greedy by distance, over the same common part as
// the region version (so a keypoint next to the border, whose response depends
// on the border rule or on the black out-of-frame area, is left out of both).
//
// common_part = opencv reproduces cv::evaluateFeatureDetector's filter instead:
// A regions need only lie inside image A, B regions' projections inside image A
// (its image-1 keypoints are never required to project into image 2).
#include <opencv2/core.hpp>
#include <utility>

#include "detectors/detector2d.hpp"
#include <vector>

namespace fb {

struct RepeatabilityOptions {
  double overlap_threshold = 0.4;   // correspondence if overlap error < this, (0, 1]
  double normalised_radius = 30.0;  // px; 0 disables the scale normalisation
  double magnification = 1.0;       // region radius = magnification * size / 2
  double point_tolerance = 1.5;     // px, point version
  double candidate_radius = 4.0;    // candidates: centre distance < candidate_radius * sqrt(a b) px
  enum class CommonPart { Vgg, OpenCv } common_part = CommonPart::Vgg;
  // Reject a candidate pair without the exact intersection when a cheap exact
  // bound already puts its overlap error at or above the threshold (the
  // intersection is at most the part of each region on the near side of the
  // other's supporting line across the centres' direction; see region_pairs). Results are bit-identical either way (tests); false: every
  // candidate's overlap computed exactly (the reference path of the tests).
  bool overlap_bound = true;
};

struct RepeatabilityResult {
  int n_a = 0, n_b = 0;                // keypoints detected
  int n_a_common = 0, n_b_common = 0;  // regions in the common part
  int correspondences = 0;
  double repeatability = 0;          // NaN when min(n_a_common, n_b_common) == 0
  double mean_overlap_error = 0;     // over correspondences; NaN when none
  double localisation_error = 0;     // mean |H xa - xb| (px) over correspondences; NaN when none
  int point_n_a = 0, point_n_b = 0;  // = n_a_common, n_b_common
  int point_correspondences = 0;
  double point_repeatability = 0;            // NaN when no point in the common part
  double point_localisation_error = 0;       // NaN when none
  std::vector<std::pair<int, int>> matches;  // region correspondences (index in A, index in B)
  long long candidate_pairs = 0;             // pairs whose overlap was computed exactly
  long long bounded_pairs = 0;               // pairs rejected by the overlap bound before that
};

// The common part and every candidate region pair under the overlap threshold
// (not yet one to one): the ground truth of descriptor matching (with
// overlap_threshold 0.5, Mikolajczyk & Schmid, PAMI 2005).
struct RegionPairs {
  std::vector<int> ia, ib;  // indices into a, b of the regions in the common part
  struct P {
    double error;
    int i, j;  // indices into ia, ib
  };
  std::vector<P> pairs;
  long long candidate_pairs = 0;  // pairs whose overlap was computed exactly
  long long bounded_pairs = 0;    // pairs rejected by the overlap bound (RepeatabilityOptions::overlap_bound)
};
// `shapes_a` / `shapes_b`: the affine regions of an affine detector (one per
// keypoint, detectors/detector2d.hpp), scored as those ellipses; empty: each
// keypoint is the circle of radius magnification * size / 2.
RegionPairs region_pairs(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b, const cv::Matx33d& H,
                         cv::Size size_a, cv::Size size_b, const RepeatabilityOptions& opt,
                         const std::vector<AffineShape>& shapes_a = {}, const std::vector<AffineShape>& shapes_b = {});
// Greedy one-to-one assignment of region pairs by increasing error; returns (i, j) pairs into ia, ib.
std::vector<std::pair<int, int>> one_to_one(const RegionPairs& rp);

// H maps image A to image B. Keypoints as produced by a Detector2D.
RepeatabilityResult evaluate_repeatability(const std::vector<cv::KeyPoint>& a, const std::vector<cv::KeyPoint>& b,
                                           const cv::Matx33d& H, cv::Size size_a, cv::Size size_b,
                                           const RepeatabilityOptions& opt = {},
                                           const std::vector<AffineShape>& shapes_a = {},
                                           const std::vector<AffineShape>& shapes_b = {});

}  // namespace fb
