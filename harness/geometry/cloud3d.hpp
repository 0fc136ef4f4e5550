#pragma once
// Point clouds, kept free of PCL headers (PCL is confined to the few
// translation units that wrap it): points, optional normals, a kd-tree
// (nanoflann) for the native code, and the mesh resolution that scales every
// 3D radius.
#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace fb {

struct Cloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // empty, or one per point (unit; NaN where unknown)
  bool has_normals() const { return !normals.empty() && normals.size() == points.size(); }
  size_t size() const { return points.size(); }
};

// Exact nearest-neighbour and radius queries over a cloud's points.
class KdTree3 {
 public:
  explicit KdTree3(const std::vector<Eigen::Vector3f>& pts);
  ~KdTree3();
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;
  // k nearest (index, squared distance), nearest first.
  std::vector<std::pair<int, float>> knn(const Eigen::Vector3f& q, int k) const;
  // All within radius (index, squared distance), nearest first; with
  // sorted = false in the tree's traversal order (deterministic, cheaper).
  std::vector<std::pair<int, float>> radius(const Eigen::Vector3f& q, float r, bool sorted = true) const;
  size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Mean distance of each point to its nearest other point (the "mesh
// resolution" of the 3D keypoint literature, Tombari et al.).
double mesh_resolution(const Cloud& c);

// Drops points with a non-finite coordinate (and their normals); returns how many.
size_t drop_non_finite(Cloud& c);

}  // namespace fb
