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
#include "harness/core/kind.hpp"

namespace fb {

// The per-polygon features of one scene.
struct ScanFeatures {
  const ScanPolygons* polygons = nullptr;
  cv::Mat lsh;              // CV_32F, one row per polygon
  std::vector<char> valid;  // 0: no descriptor (the polygon gets a uniform distribution)
};

class Descriptor3D;
// Every polygon of p described by d (e.g. lsh) over the surface of the
// polygon centroids with their sensor-facing normals.
ScanFeatures describe_polygons(const Descriptor3D& d, const ScanPolygons& p);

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
  // Solvers that report them: the energy before the first expansion cycle and
  // after each cycle (empty otherwise), and whether the last cycle changed nothing.
  std::vector<double> cycle_energies;
  bool converged = true;
};

class LabelSmoother {
 public:
  virtual ~LabelSmoother() = default;
  // ps: n x classes shape distributions P^s, one row per polygon of g; po:
  // object distributions P^o of the same layout, or null (shape only).
  virtual SmoothResult smooth(const ScanPolygons& g, const cv::Mat& ps, const cv::Mat* po) const = 0;
};

// Object features (MMM seed, section IV; role "object-classifier", e.g.
// object-features): trained on the ground-truth objects (instances) of the
// training scenes; at test time the scene is segmented into connected polygon
// groups and every polygon gets its group's object class distribution P^o.
class ObjectModel {
 public:
  virtual ~ObjectModel() = default;
  // ps: the scene's P^s (the segmentation may use it). n x classes CV_32F, rows sum to 1.
  virtual cv::Mat predict(const ScanFeatures& f, const cv::Mat& ps) const = 0;
  virtual size_t entries() const = 0;                                           // training objects
  virtual size_t segments(const ScanFeatures& f, const cv::Mat& ps) const = 0;  // test segments
};
class ObjectClassifier {
 public:
  virtual ~ObjectClassifier() = default;
  virtual std::unique_ptr<ObjectModel> train(const std::vector<ScanFeatures>& scenes, int classes) const = 0;
};

template <>
struct Kind<PolygonClassifier> {
  static constexpr const char* name = "classifier3d";
  static constexpr const char* what = "polygon classifier";
};
template <>
struct Kind<LabelSmoother> {
  static constexpr const char* name = "classifier3d";
  static constexpr const char* what = "label smoother";
};
template <>
struct Kind<ObjectClassifier> {
  static constexpr const char* name = "classifier3d";
  static constexpr const char* what = "object classifier";
};
inline constexpr const char* kRolePolygonClassifier = "polygon-classifier";
inline constexpr const char* kRoleLabelSmoother = "label-smoother";
inline constexpr const char* kRoleObjectClassifier = "object-classifier";

// Bhattacharyya distance between zero-mean Gaussians of covariances a and b:
// 1/2 ln(det((a + b) / 2) / sqrt(det a det b)).
double bhattacharyya(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);
// Covariance (1/(n-1)) of points, rotated about the vertical so that its
// horizontal block is diagonal with the larger variance first (yaw
// invariant), plus reg * I (near-singular groups: flat or linear).
Eigen::Matrix3d object_covariance(const std::vector<Eigen::Vector3f>& pts, double reg);

// Per-row argmax (ties to the lowest class).
std::vector<int> argmax_rows(const cv::Mat& p);

// Potts MRF: E(l) = sum_i cost[l_i][i] + sum_(i,j) w_ij [l_i != l_j].
using Edges = std::vector<std::pair<std::size_t, std::size_t>>;
double potts_energy(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                    const std::vector<std::size_t>& labels);
// cost[label][vertex] minus each vertex's smallest cost (a constant per
// vertex: the minimiser is unchanged), so that every energy is non-negative;
// *constant receives the sum of the subtracted minima.
std::vector<std::vector<double>> shift_costs_non_negative(const std::vector<std::vector<double>>& cost,
                                                          double* constant);
// Alpha-expansion by CGAL::alpha_expansion_graphcut (classifiers/alpha_expansion_cgal.cpp);
// `labels` is the initial labelling on input and the result on output.
// cost[label][vertex]. Returns the final energy as CGAL reports it. The
// max-flow graph: Boost's adjacency_list or compressed_sparse_row (CGAL's
// two Boost-based implementations; both Boykov-Kolmogorov). adjacency_list is
// the default: compressed_sparse_row measured 10x slower (bench, 100k nodes).
// Each vertex's smallest cost is subtracted first (CGAL's stopping test
// never holds for negative energies: the stall of issue 6; see the .cpp).
// resolution > 0 then rounds costs and weights to multiples of it (as
// integer-valued doubles, so that Boost's max-flow sums exactly); 0 passes
// them as they are.
enum class MaxFlowGraph { AdjacencyList, CompressedSparseRow };
double alpha_expansion(const Edges& edges, const std::vector<double>& w, const std::vector<std::vector<double>>& cost,
                       std::vector<std::size_t>& labels, MaxFlowGraph impl = MaxFlowGraph::AdjacencyList,
                       double resolution = 0);

// Native alpha-expansion loop over libmaxflow's Boykov-Kolmogorov max-flow
// on integer capacities (classifiers/alpha_expansion.cpp): labels 0..L-1 in
// order each cycle, a move kept only when it lowers the (rounded) energy,
// stop after a cycle without a decrease or after max_cycles.
struct ExpansionOptions {
  double resolution = 1e-6;  // costs and weights rounded to multiples of this
  int max_cycles = 100;
};
struct ExpansionStats {
  std::vector<double> energies;  // unrounded energy before the first cycle and after each cycle
  int cycles = 0;                // cycles run (the last one changed nothing when converged)
  long long maxflows = 0;
  bool converged = false;
};
// Vertex costs may be negative (each vertex's smallest cost is subtracted
// before rounding). Throws std::invalid_argument on non-finite costs,
// negative edge weights, labels out of range, or edges naming a vertex out of
// range or a loop.
ExpansionStats alpha_expansion_bk(const Edges& edges, const std::vector<double>& w,
                                  const std::vector<std::vector<double>>& cost, std::vector<std::size_t>& labels,
                                  const ExpansionOptions& opt = {});

}  // namespace fb
