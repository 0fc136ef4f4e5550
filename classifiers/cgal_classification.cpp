// cgal.random-forest: CGAL's Classification package as a peer of the MMM
// pipeline in the classification3d task (issue 6). CGAL's point-set
// features, its ETHZ random forest and, optionally, its regularisations
// (Giraudot & Lafarge, CGAL Classification package, CGAL 5.5 manual; the
// forest after Walk's liblearning; the regularisation after Lafarge &
// Mallet, "Creating large-scale city models from 3D-point clouds: a robust
// approach with hybrid representation", IJCV 2012, section 2).
//
// Items: one per polygon, at its centroid, so that the labels map 1:1 to the
// polygons. Features: CGAL::Classification::Point_set_feature_generator on the
// centroids of one scene at a time (neighbourhoods never cross scenes):
// per scale, eigenvalues 0-2 of the 12-neighbour covariance, distance to
// plane, vertical dispersion, elevation, height below/above, vertical range
// and eigen verticality (10 features a scale), plus, with `normals`, the
// verticality of the polygons' own normals. The smallest scale's voxel size
// is `voxel_size` or, when 0, CGAL's estimate on the first training scene;
// it is then fixed for every scene (features must mean the same across
// scenes), each further scale doubling it.
//
// Training: the features of all training scenes are evaluated into one
// matrix (rows: polygons of every training scene) and the forest is trained
// on columns of it (CGAL trains on one Feature_set; concatenating evaluated
// features keeps the neighbourhoods per scene without translating scenes
// apart). Prediction rebuilds the features of the test scene and the forest
// from its saved configuration (save/load_configuration: CGAL's binary
// format, no Boost.Serialization needed), then labels with
// CGAL::Classification::classify (argmax), classify_with_local_smoothing
// (the classifier's values averaged over the k nearest centroids) or
// classify_with_graphcut (alpha-expansion over the k-nearest-neighbour
// graph, data term -log p, Potts weight `strength`, the bounding box split
// into at least `subdivisions` cells cut separately).
//
// Determinism: CGAL_LINKED_WITH_TBB is defined for this file, so feature
// generation, training (one tree a task) and classification run in parallel;
// every parallel task writes its own items only and CGAL seeds tree i with i,
// so the labels do not depend on the thread count (tested). CGAL 5.5's
// Random_forest_classifier::train has no seed (tree i: mt19937(i); bagging: a
// default-seeded rand48 shuffle, the same in-bag set for every tree); the
// component's seed permutes the order of the training rows, which changes
// that in-bag set and so the forest.
// classify_with_graphcut's Boost Boykov-Kolmogorov max-flow trips GCC 12's
// -Wmaybe-uninitialized when inlined (a false positive inside
// boost/property_map; as in classifiers/alpha_expansion_cgal.cpp).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Classification/ETHZ/Random_forest_classifier.h>
#include <CGAL/Classification/Feature_base.h>
#include <CGAL/Classification/Feature_set.h>
#include <CGAL/Classification/Label_set.h>
#include <CGAL/Classification/Point_set_feature_generator.h>
#include <CGAL/Classification/classify.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "classifiers/scene_classifier.hpp"
#include "harness/core/options.hpp"
#include "harness/core/parallel.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/registry.hpp"

namespace fb {
namespace {

namespace Cls = CGAL::Classification;
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Vector = Kernel::Vector_3;
using Items = std::vector<std::size_t>;  // item i: polygon i
using PointMap = CGAL::Pointer_property_map<Point>::const_type;
using NormalMap = CGAL::Pointer_property_map<Vector>::const_type;
using NormalMap = CGAL::Pointer_property_map<Vector>::const_type;
using Generator = Cls::Point_set_feature_generator<Kernel, Items, PointMap, CGAL::Parallel_if_available_tag>;
using Tag = CGAL::Parallel_if_available_tag;

enum class Regularization { None, LocalSmoothing, Graphcut };

struct Options {
  int scales = 5;
  double voxel_size = 0.0;
  bool normals = true;
  int trees = 25;
  int max_depth = 20;
  Regularization regularization = Regularization::None;
  int neighbors = 12;
  double strength = 0.2;
  int subdivisions = 1;
};

// The defaults above; ranges and docs here, once.
const ParamBinding<Options>& forest_params() {
  using O = Options;
  using R = Regularization;
  static const auto b =
      ParamBinding<O>()
          .integer("scales", &O::scales, 1, 12,
                   "feature scales; the voxel size doubles from one to the next (CGAL's examples: 5)")
          .number("voxel_size", &O::voxel_size, 0.0, 100.0,
                  "smallest scale's voxel size (m); 0: CGAL's estimate on the first training scene, then fixed")
          .flag("normals", &O::normals, "add the verticality of the polygons' own normals to CGAL's eigen verticality")
          .integer("trees", &O::trees, 1, 1000, "random-forest trees (CGAL's default: 25)")
          .integer("max_depth", &O::max_depth, 1, 64, "random-forest tree depth (CGAL's default: 20)")
          .choice("regularization", &O::regularization,
                  EnumTable<R>{{"none", R::None}, {"local-smoothing", R::LocalSmoothing}, {"graphcut", R::Graphcut}},
                  "none: argmax per polygon (classify); local-smoothing: classifier values averaged over the k nearest "
                  "centroids; graphcut: alpha-expansion over the k-nearest-neighbour graph (classify_with_graphcut)")
          .integer("neighbors", &O::neighbors, 1, 256,
                   "k nearest centroids of the smoothing / graph-cut neighbourhood (CGAL's examples: 12)")
          .number("strength", &O::strength, 0.0, 1e6,
                  "graphcut: Potts weight against the -log p data term (CGAL's examples: 0.2)")
          .integer("subdivisions", &O::subdivisions, 1, 10000,
                   "graphcut: at least this many bounding-box cells, cut separately (1: one cut)");
  return b;
}

// CGAL's estimate of the smallest scale (Local_eigen_analysis' mean_range:
// the mean distance to the 12th nearest neighbour), summed in item order.
// CGAL's parallel branch sums it under a mutex in thread order, so its own
// estimate changes in the last bits with the schedule, and the features with
// it (measured: OA 0.88-0.96 on one tiny scene pair, run to run).
float mean_range(const Items& items, PointMap pm) {
  const Generator::Neighborhood nb(items, pm, Tag());
  const auto query = nb.k_neighbor_query(12);
  std::vector<float> r(items.size());
  fb::parallel_for(tbb::blocked_range<size_t>(0, items.size()), [&](const tbb::blocked_range<size_t>& b) {
    std::vector<std::size_t> nn;
    for (size_t i = b.begin(); i != b.end(); ++i) {
      nn.clear();
      query(get(pm, i), std::back_inserter(nn));
      r[i] = float(CGAL::sqrt(CGAL::squared_distance(get(pm, i), get(pm, nn.back()))));
    }
  });
  float sum = 0;
  for (float x : r) sum += x;
  return sum / static_cast<float>(items.size());
}

// The centroids of one scene with CGAL's features on them. Not movable: the
// generator and the features keep references to the ranges.
struct SceneFeatures {
  std::vector<Point> points;
  std::vector<Vector> normals;
  Items items;
  PointMap point_map;
  // A member, not a temporary: with parallel additions CGAL's feature adder keeps
  // a reference to the map and reads it in end_parallel_additions().
  NormalMap normal_map;
  float voxel;  // the smallest scale's voxel size
  std::unique_ptr<Generator> generator;
  Cls::Feature_set features;

  // voxel_size <= 0: estimated on this scene.
  SceneFeatures(const ScanPolygons& g, const Options& o, float voxel_size) {
    points.reserve(g.size());
    normals.reserve(g.size());
    for (size_t i = 0; i < g.size(); ++i) {
      points.emplace_back(g.centroid[i].x(), g.centroid[i].y(), g.centroid[i].z());
      normals.emplace_back(g.normal[i].x(), g.normal[i].y(), g.normal[i].z());
    }
    items.resize(g.size());
    std::iota(items.begin(), items.end(), std::size_t{0});
    point_map = CGAL::make_property_map(static_cast<const Point*>(points.data()));
    voxel = voxel_size > 0 ? voxel_size : mean_range(items, point_map);
    generator = std::make_unique<Generator>(items, point_map, static_cast<std::size_t>(o.scales), voxel);
    features.begin_parallel_additions();
    generator->generate_point_based_features(features);
    normal_map = CGAL::make_property_map(static_cast<const Vector*>(normals.data()));
    if (o.normals) generator->generate_normal_based_features(features, normal_map);
    features.end_parallel_additions();
  }
  SceneFeatures(const SceneFeatures&) = delete;
  SceneFeatures& operator=(const SceneFeatures&) = delete;
};

// One column of a row-major matrix of evaluated features, its rows read in
// `order` (item i is matrix row order[i]).
class Column final : public Cls::Feature_base {
 public:
  Column(const std::vector<float>* m, const std::vector<size_t>* order, size_t stride, size_t col,
         const std::string& name)
      : m_(m), order_(order), stride_(stride), col_(col) {
    set_name(name);
  }
  float value(std::size_t i) override { return (*m_)[(*order_)[i] * stride_ + col_]; }

 private:
  const std::vector<float>* m_;
  const std::vector<size_t>* order_;
  size_t stride_, col_;
};

Cls::Label_set make_labels(int classes) {
  Cls::Label_set labels;
  for (int k = 0; k < classes; ++k)
    labels.add(k < kScanClasses ? scan_class_name(k) : ("class" + std::to_string(k)).c_str());
  return labels;
}

class CgalForestModel final : public SceneModel {
 public:
  CgalForestModel(Options o, int classes, float voxel, size_t features, std::string forest)
      : o_(o), labels_(make_labels(classes)), voxel_(voxel), features_(features), forest_(std::move(forest)) {}

  std::vector<int> predict(const ScanPolygons& g) const override {
    if (g.size() == 0) return {};
    SceneFeatures f(g, o_, voxel_);
    if (f.features.size() != features_)
      throw std::logic_error("cgal.random-forest: " + std::to_string(f.features.size()) + " features, trained on " +
                             std::to_string(features_));
    Cls::ETHZ::Random_forest_classifier rf(labels_, f.features);
    std::istringstream in(forest_);
    rf.load_configuration(in);
    std::vector<int> out(g.size(), -1);
    switch (o_.regularization) {
      case Regularization::None: Cls::classify<Tag>(f.items, labels_, rf, out); break;
      case Regularization::LocalSmoothing:
        Cls::classify_with_local_smoothing<Tag>(f.items, f.point_map, labels_, rf,
                                                f.generator->neighborhood().k_neighbor_query(o_.neighbors), out);
        break;
      case Regularization::Graphcut:
        Cls::classify_with_graphcut<Tag>(f.items, f.point_map, labels_, rf,
                                         f.generator->neighborhood().k_neighbor_query(o_.neighbors),
                                         static_cast<float>(o_.strength), static_cast<std::size_t>(o_.subdivisions),
                                         out);
        break;
    }
    return out;
  }
  size_t features() const override { return features_; }

 private:
  Options o_;
  Cls::Label_set labels_;
  float voxel_;
  size_t features_;
  std::string forest_;  // CGAL's binary save_configuration
};

class CgalRandomForest final : public SceneClassifier {
 public:
  explicit CgalRandomForest(Options o) : o_(o) {}

  std::unique_ptr<SceneModel> train(const std::vector<const ScanPolygons*>& scenes, int classes,
                                    std::uint64_t seed) const override {
    size_t rows = 0;
    for (const ScanPolygons* g : scenes) rows += g->size();
    if (rows == 0) precondition_failed("cgal.random-forest: no training polygon");
    // Evaluate every training scene's features into one matrix (row-major).
    float voxel = static_cast<float>(o_.voxel_size);  // <= 0: estimated on the first training scene
    std::vector<float> m;
    std::vector<int> gt;
    std::vector<std::string> names;
    size_t cols = 0;
    for (const ScanPolygons* g : scenes) {
      if (g->size() == 0) continue;
      SceneFeatures f(*g, o_, voxel);
      voxel = f.voxel;
      if (names.empty()) {
        cols = f.features.size();
        for (const auto& h : f.features) names.push_back(h->name());
        m.reserve(rows * cols);
      }
      for (size_t i = 0; i < g->size(); ++i) {
        for (size_t c = 0; c < cols; ++c) m.push_back(f.features[c]->value(i));
        gt.push_back(g->label[i]);
      }
    }
    // The seed permutes the training rows (CGAL's train takes no seed; see above).
    std::vector<size_t> order(gt.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::mt19937_64 rng(seed);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    std::vector<int> pgt(gt.size());
    for (size_t r = 0; r < order.size(); ++r) pgt[r] = gt[order[r]];
    Cls::Feature_set features;
    for (size_t c = 0; c < cols; ++c) features.add<Column>(&m, &order, cols, c, names[c]);
    const Cls::Label_set labels = make_labels(classes);
    Cls::ETHZ::Random_forest_classifier rf(labels, features);
    rf.train<Tag>(pgt, true, static_cast<std::size_t>(o_.trees), static_cast<std::size_t>(o_.max_depth));
    std::ostringstream out;
    rf.save_configuration(out);
    return std::make_unique<CgalForestModel>(o_, classes, voxel, cols, out.str());
  }

 private:
  Options o_;
};

}  // namespace

void register_cgal_classification(Registry& r) {
  ComponentInfo i;
  i.name = "cgal.random-forest";
  i.doc = "CGAL Classification: Point_set_feature_generator features on the polygon centroids (multi-scale local "
          "eigen analysis, elevation, dispersion, verticality), ETHZ random forest, optional local smoothing or "
          "graph-cut regularisation";
  i.origin = "cgal";
  i.params = forest_params().schema();
  i.check = [](const ParamSet& p, const std::string& path) {
    const std::string reg = p.get_string("regularization");
    for (const char* k : {"strength", "subdivisions"})
      if (p.given(k) && reg != "graphcut")
        throw InputError(path, std::string(k) + " applies to regularization \"graphcut\" only, not \"" + reg + "\"");
    if (p.given("neighbors") && reg == "none")
      throw InputError(path, "neighbors applies to a regularization, not \"none\"");
  };
  i.extra["role"] = kRoleSceneClassifier;
  r.add<SceneClassifier>(i, [](const ParamSet& p) {
    return std::make_unique<CgalRandomForest>(forest_params().decode(p));
  });
}

}  // namespace fb
