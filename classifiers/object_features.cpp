// object-features (MMM seed, section IV; classifiers/scan_classifier.hpp).
//
// Training: every ground-truth object (instance) of the training scenes with
// at least min_polygons polygons gives [COV, label], COV the covariance of its
// polygon centroids (equation 2). Test: the scene is auto-segmented into
// connected polygon groups along the adjacency; as the ground connects every
// object standing on it, an adjacency edge is only followed between polygons
// that P^s both calls ground or both calls not ground (the ground is cut away
// first). Each group's COV is matched to the training objects by
// Bhattacharyya distance; the classes of the k nearest, counted and
// normalised, are P^o of every polygon of the group (uniform for groups
// smaller than min_polygons).
//
// Deviation from the paper, stated: COV is rotated about the vertical to its
// horizontal principal axes before matching (objects here have random yaw;
// the paper's raw COV is not yaw invariant), and regularised by reg * I.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "classifiers/scan_classifier.hpp"
#include "harness/core/errors.hpp"
#include "harness/core/options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

double bhattacharyya(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d m = 0.5 * (a + b);
  return 0.5 * (std::log(m.determinant()) - 0.5 * (std::log(a.determinant()) + std::log(b.determinant())));
}

Eigen::Matrix3d object_covariance(const std::vector<Eigen::Vector3f>& pts, double reg) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.cast<double>();
  mean /= std::max<size_t>(1, pts.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    c += d * d.transpose();
  }
  c /= std::max<double>(1.0, static_cast<double>(pts.size()) - 1.0);
  // Rotate about z: the horizontal block's eigenvectors, larger variance first.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(c.topLeftCorner<2, 2>());
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  R.topLeftCorner<2, 2>().col(0) = es.eigenvectors().col(1);  // eigenvalues ascending
  R.topLeftCorner<2, 2>().col(1) = es.eigenvectors().col(0);
  Eigen::Matrix3d r = R.transpose() * c * R;
  if (r(0, 2) < 0) {  // fix the sign of the first axis: the xz covariance non-negative
    r(0, 2) = -r(0, 2);
    r(2, 0) = -r(2, 0);
    r(0, 1) = -r(0, 1);
    r(1, 0) = -r(1, 0);
  }
  return r + reg * Eigen::Matrix3d::Identity();
}

namespace {

struct Object {
  Eigen::Matrix3d cov;
  int label = 0;
};

// Connected groups along the adjacency, edges followed only between polygons
// that P^s puts on the same side of "ground".
std::vector<int> segment(const ScanPolygons& g, const cv::Mat& ps, int* count) {
  const std::vector<int> arg = argmax_rows(ps);
  std::vector<int> seg(g.size(), -1);
  int n = 0;
  std::vector<int> stack;
  for (size_t s = 0; s < g.size(); ++s) {
    if (seg[s] >= 0) continue;
    seg[s] = n;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int u : g.adjacency[t])
        if (seg[u] < 0 && (arg[u] == kGround) == (arg[t] == kGround)) {
          seg[u] = n;
          stack.push_back(u);
        }
    }
    ++n;
  }
  *count = n;
  return seg;
}

class Model final : public ObjectModel {
 public:
  std::vector<Object> db;
  int classes = 0, k = 1, min_polygons = 10;
  double reg = 1e-4;

  size_t entries() const override { return db.size(); }
  size_t segments(const ScanFeatures& f, const cv::Mat& ps) const override {
    int n = 0;
    segment(*f.polygons, ps, &n);
    return static_cast<size_t>(n);
  }

  cv::Mat predict(const ScanFeatures& f, const cv::Mat& ps) const override {
    const ScanPolygons& g = *f.polygons;
    cv::Mat out(static_cast<int>(g.size()), classes, CV_32F, cv::Scalar(1.0f / classes));
    int n = 0;
    const std::vector<int> seg = segment(g, ps, &n);
    std::vector<std::vector<Eigen::Vector3f>> pts(n);
    for (size_t t = 0; t < g.size(); ++t) pts[seg[t]].push_back(g.centroid[t]);
    std::vector<std::vector<float>> dist(n);
    for (int s = 0; s < n; ++s) {
      if (static_cast<int>(pts[s].size()) < min_polygons || db.empty()) continue;
      const Eigen::Matrix3d c = object_covariance(pts[s], reg);
      std::vector<std::pair<double, int>> d;
      for (size_t j = 0; j < db.size(); ++j) d.emplace_back(bhattacharyya(c, db[j].cov), static_cast<int>(j));
      const int kk = std::min<int>(k, static_cast<int>(d.size()));
      std::partial_sort(d.begin(), d.begin() + kk, d.end());
      dist[s].assign(classes, 0.0f);
      for (int i = 0; i < kk; ++i) dist[s][db[d[i].second].label] += 1.0f / kk;
    }
    for (size_t t = 0; t < g.size(); ++t)
      if (!dist[seg[t]].empty())
        std::copy(dist[seg[t]].begin(), dist[seg[t]].end(), out.ptr<float>(static_cast<int>(t)));
    return out;
  }
};

struct ObjectFeaturesOptions {
  int k = 1;
  int min_polygons = 10;
  double reg = 1e-4;
};

const ParamBinding<ObjectFeaturesOptions>& object_features_params() {
  using O = ObjectFeaturesOptions;
  static const auto b =
      ParamBinding<O>()
          .integer("k", &O::k, 1, 1000, "nearest training objects voting for P^o (the paper: 1)")
          .integer("min_polygons", &O::min_polygons, 3, 1000000,
                   "smallest object (training) or group (test) given a covariance")
          .number("reg", &O::reg, 0.0, 10.0, "added to the covariance diagonal (m^2), for flat or linear groups");
  return b;
}

class ObjectFeatures final : public ObjectClassifier {
 public:
  explicit ObjectFeatures(ObjectFeaturesOptions o) : o_(o) {}

  std::unique_ptr<ObjectModel> train(const std::vector<ScanFeatures>& scenes, int classes) const override {
    const int min_polygons = o_.min_polygons;
    const double reg = o_.reg;
    auto m = std::make_unique<Model>();
    m->classes = classes;
    m->k = o_.k;
    m->min_polygons = min_polygons;
    m->reg = reg;
    for (const auto& s : scenes) {
      const ScanPolygons& g = *s.polygons;
      int inst = 0;
      for (int v : g.instance) inst = std::max(inst, v + 1);
      std::vector<std::vector<Eigen::Vector3f>> pts(inst);
      std::vector<std::vector<int>> votes(inst, std::vector<int>(classes, 0));
      for (size_t t = 0; t < g.size(); ++t) {
        if (g.instance[t] < 0) continue;
        pts[g.instance[t]].push_back(g.centroid[t]);
        ++votes[g.instance[t]][g.label[t]];
      }
      for (int i = 0; i < inst; ++i) {
        if (static_cast<int>(pts[i].size()) < min_polygons) continue;
        Object o;
        o.cov = object_covariance(pts[i], reg);
        o.label = static_cast<int>(std::max_element(votes[i].begin(), votes[i].end()) - votes[i].begin());
        m->db.push_back(o);
      }
    }
    if (m->db.empty()) precondition_failed("object-features: no training object has min_polygons polygons");
    return m;
  }

 private:
  ObjectFeaturesOptions o_;
};

}  // namespace

void register_object_features(Registry& r) {
  ComponentInfo i;
  i.name = "object-features";
  i.doc =
      "MMM seed: covariance of connected polygon groups matched to training objects by Bhattacharyya distance -> P^o";
  i.origin = "native";
  i.params = object_features_params().schema();
  i.extra["role"] = kRoleObjectClassifier;
  r.add<ObjectClassifier>(i, [](const ParamSet& p) {
    return std::make_unique<ObjectFeatures>(object_features_params().decode(p));
  });
}

}  // namespace fb
