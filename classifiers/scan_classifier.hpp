#pragma once
// Polygon classifiers for range scans (registry kind "classifier3d"), after
// the MMM seed (Agrawal, Nakazawa, Takemura, ICRA 2009, seed 004):
//  - a PolygonClassifier (extra["role"] = "polygon-classifier", e.g.
//    knn-codebook) is trained on labelled scenes and gives every polygon of a
//    test scene a class distribution P^s (rows sum to 1);
//  - a LabelSmoother (role "label-smoother", e.g. mrf.alpha-expansion) turns
//    the distributions into labels over the polygon adjacency graph.
// Const after construction; every method may be called concurrently.
#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "datasets/range_scan.hpp"
#include "harness/registry.hpp"

namespace fb {

// The per-polygon features of one scene.
struct ScanFeatures {
  const ScanPolygons* polygons = nullptr;
  cv::Mat lsh;              // CV_32F, one row per polygon
  std::vector<char> valid;  // 0: no descriptor (the polygon gets a uniform distribution)
};

class PolygonModel {
 public:
  virtual ~PolygonModel() = default;
  // n_polygons x classes CV_32F, rows sum to 1.
  virtual cv::Mat predict(const ScanFeatures& f) const = 0;
  virtual size_t entries() const = 0;  // codebook entries (or training objects)
};

class PolygonClassifier {
 public:
  virtual ~PolygonClassifier() = default;
  // Throws std::invalid_argument when no training polygon has a descriptor.
  virtual std::unique_ptr<PolygonModel> train(const std::vector<ScanFeatures>& scenes, int classes,
                                              std::uint64_t seed) const = 0;
};

struct SmoothResult {
  std::vector<int> labels;
  double energy_initial = 0;  // energy of the per-polygon argmax labelling
  double energy_final = 0;    // energy of the returned labelling
};

class LabelSmoother {
 public:
  virtual ~LabelSmoother() = default;
  // p: n x classes distributions (P^s), one row per polygon of g.
  virtual SmoothResult smooth(const ScanPolygons& g, const cv::Mat& p) const = 0;
};

template <>
struct Kind<PolygonClassifier> {
  static constexpr const char* name = "classifier3d";
};
template <>
struct Kind<LabelSmoother> {
  static constexpr const char* name = "classifier3d";
};
inline constexpr const char* kRolePolygonClassifier = "polygon-classifier";
inline constexpr const char* kRoleLabelSmoother = "label-smoother";

// Per-row argmax (ties to the lowest class).
std::vector<int> argmax_rows(const cv::Mat& p);

// Potts MRF: E(l) = sum_i cost[l_i][i] + sum_(i,j) w_ij [l_i != l_j].
using Edges = std::vector<std::pair<std::size_t, std::size_t>>;
double potts_energy(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                    const std::vector<std::size_t>& labels);
// Alpha-expansion by CGAL::alpha_expansion_graphcut (classifiers/alpha_expansion_cgal.cpp);
// `labels` is the initial labelling on input and the result on output.
// cost[label][vertex]. Returns the final energy as CGAL reports it.
double alpha_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                       std::vector<std::size_t>& labels);

void register_scan_classifiers(Registry& r);  // classifiers/scan_classifiers.cpp

}  // namespace fb
