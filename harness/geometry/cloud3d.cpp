#include "harness/geometry/cloud3d.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>

namespace fb {

namespace {
struct PointsAdaptor {
  const std::vector<Eigen::Vector3f>& pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class BBOX>
  bool kdtree_get_bbox(BBOX&) const {
    return false;
  }
};
using Tree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3, int>;
}  // namespace

struct KdTree3::Impl {
  PointsAdaptor adaptor;
  Tree tree;
  explicit Impl(const std::vector<Eigen::Vector3f>& p)
      : adaptor{p}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }
};

KdTree3::KdTree3(const std::vector<Eigen::Vector3f>& pts) : impl_(std::make_unique<Impl>(pts)) {}
KdTree3::~KdTree3() = default;
size_t KdTree3::size() const { return impl_->adaptor.pts.size(); }

std::vector<std::pair<int, float>> KdTree3::knn(const Eigen::Vector3f& q, int k) const {
  k = std::min<int>(k, static_cast<int>(size()));
  std::vector<int> idx(k);
  std::vector<float> d(k);
  if (k == 0) return {};
  const size_t n = impl_->tree.knnSearch(q.data(), static_cast<size_t>(k), idx.data(), d.data());
  std::vector<std::pair<int, float>> out;
  for (size_t i = 0; i < n; ++i) out.emplace_back(idx[i], d[i]);
  return out;
}

std::vector<std::pair<int, float>> KdTree3::radius(const Eigen::Vector3f& q, float r, bool sorted) const {
  std::vector<std::pair<int, float>> m;
  nanoflann::SearchParams params;
  params.sorted = sorted;
  impl_->tree.radiusSearch(q.data(), r * r, m, params);
  return m;
}

double mesh_resolution(const Cloud& c) {
  if (c.size() < 2) return 0;
  KdTree3 tree(c.points);
  double s = 0;
  for (const auto& p : c.points) {
    const auto nn = tree.knn(p, 2);
    s += std::sqrt(nn.back().second);
  }
  return s / c.size();
}

size_t drop_non_finite(Cloud& c) {
  size_t w = 0, dropped = 0;
  const bool hn = c.has_normals();
  for (size_t i = 0; i < c.points.size(); ++i) {
    if (!c.points[i].allFinite()) {
      ++dropped;
      continue;
    }
    c.points[w] = c.points[i];
    if (hn) c.normals[w] = c.normals[i];
    ++w;
  }
  c.points.resize(w);
  if (hn) c.normals.resize(w);
  return dropped;
}

}  // namespace fb
