#pragma once
// Brute-force nearest neighbours between two descriptor sets.
//
// Float rows (L2): squared distances |q|^2 + |t|^2 - 2 q.t, the cross terms as
// one single-precision matrix product per block of 256 queries (OpenBLAS
// sgemm, single-threaded: cases already run in parallel), then the two
// smallest per row. Binary rows (Hamming): 64-bit XOR and popcount.
// Distances returned are Euclidean (not squared) or bit counts.
#include <opencv2/core.hpp>

#include <vector>

#include "descriptors/descriptor2d.hpp"

namespace fb {

struct Knn2 {
  std::vector<int> nn1, nn2;  // index into train of the nearest and second nearest (-1 if none)
  std::vector<float> d1, d2;  // their distances (d2 = +inf when train has one row)
};

Knn2 knn2(const cv::Mat& query, const cv::Mat& train, DistanceType type);

// knn2 of the query against each of several train sets stacked in `train`:
// segment s is rows [starts[s], starts[s + 1]) (starts[0] = 0, the last entry
// train.rows; empty segments allowed). Entry [i * segments + s] is what
// knn2(query, train.rowRange(segment s)) gives for query row i (nn1/nn2 index
// the segment's rows). Float rows: one matrix product for all the segments
// instead of one per segment (the places task's votes over every place).
struct SegmentKnn2 {
  int segments = 0;
  std::vector<int> nn1, nn2;
  std::vector<float> d1, d2;
};
SegmentKnn2 knn2_segments(const cv::Mat& query, const cv::Mat& train, const std::vector<int>& starts,
                          DistanceType type);

// Distance between row i of a and row j of b (for ground-truth pairs).
float descriptor_distance(const cv::Mat& a, int i, const cv::Mat& b, int j, DistanceType type);

// Calls f(i, j, d) for every pair with distance < max_dist (block by block).
void for_pairs_below(const cv::Mat& query, const cv::Mat& train, DistanceType type, float max_dist,
                     const std::function<void(int, int, float)>& f);

}  // namespace fb
