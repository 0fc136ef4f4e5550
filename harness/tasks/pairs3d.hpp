#pragma once
// What the 3D tasks share: a cloud dataset, 3D transforms with levels, and the
// normal estimator, read from a task block; the (model, scene) pairs they
// produce with exact ground truth (rigid motion and point correspondences),
// normals estimated on both and scored against analytic normals where the
// dataset has them.
#include <memory>
#include <string>
#include <vector>

#include "datasets/cloud3d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "harness/metrics/normal_error.hpp"
#include "harness/core/timed.hpp"
#include "harness/metrics/repeatability3d.hpp"
#include "harness/tasks/pairs2d.hpp"
#include "harness/tasks/task.hpp"
#include "datasets/transforms3d.hpp"

namespace fb {

struct Transform3DSpec {
  ComponentRef ref;
  std::shared_ptr<Transform3D> impl;
  LevelSpec level;
  std::vector<double> levels;
};

struct CloudSource {
  ComponentRef dataset_ref;
  std::shared_ptr<CloudDataset> dataset;
  std::vector<Transform3DSpec> transforms;
  ComponentRef normals_ref;
  std::shared_ptr<Normals3D> normals;
  bool item_pairs = false;  // the dataset defines the pairs (fragments-3dmatch): no transforms
  size_t pairs_per_item() const;
  size_t pair_count() const;  // scenes the set will hold
};
// Keys "dataset", "transforms" and "normals" (default normals.pcl) of a task
// block. A dataset that defines its own pairs (CloudDataset::has_item_pairs)
// is accepted only where `allow_item_pairs` (matching3d), and then takes no
// transforms.
CloudSource parse_cloud_source(const json& spec, const std::string& path, const Registry& reg, bool need_transforms,
                               bool allow_item_pairs = false);

struct ModelCloud {
  CloudItem item;                          // normals replaced by the estimated ones
  std::vector<Eigen::Vector3f> reference;  // the dataset's own normals (analytic), or empty
  NormalError normal_error;
  std::vector<double> normals_wall, normals_cpu;
  ChildTiming normals_res;  // the estimation calls' page faults and peak-memory growth
  std::string error;
};

struct CloudPair {
  int item = 0, transform = 0;  // transform -1: a pair the dataset defines (item_pair)
  int item_pair = -1;           // into CloudSet::item_pairs
  double level = 0;
  TransformedCloud scene;  // normals replaced by the estimated ones
  double scene_mr = 0;
  NormalError normal_error;  // against the transformed reference normals
  std::vector<double> normals_wall, normals_cpu;
  ChildTiming normals_res;  // the estimation calls' page faults and peak-memory growth
  std::string id, error;
};

struct CloudSet {
  std::vector<ModelCloud> models;
  std::vector<CloudPair> pairs;
  // The dataset's own pairs: pair k's model is the source fragment, its
  // scene a copy of the target fragment with T as the motion.
  std::vector<CloudItemPair> item_pairs;
  // Clouds indexed 0..n_clouds(): the models, then the scenes; null where
  // loading, transforming or normal estimation failed.
  size_t n_clouds() const { return models.size() + pairs.size(); }
  const Cloud* cloud(size_t k) const;
  double mesh_resolution(size_t k) const;  // the model's, for scenes too
  // Where cloud k came from (harness/core/source.hpp).
  InputSource source(size_t k) const;
};

struct Detection3D {
  std::vector<int> kps;
  std::vector<double> wall, cpu;
  ChildTiming child;  // what the detector's processes cost (external commands)
  std::string error;
};
// Every detector on every cloud of the set, timed over `reps`, in parallel:
// result[d * n_clouds + k]. With `needed` (same indexing), only where
// needed[d * n_clouds + k] is set (the clouds a selected case uses: run
// --filter / --shard / --resume), as detect_all in pairs2d.hpp.
std::vector<Detection3D> detect_all_3d(const std::vector<std::unique_ptr<Keypoint3D>>& detectors, const CloudSet& set,
                                       int reps, Progress& progress, const std::vector<char>* needed = nullptr);

CloudSet build_cloud_pairs(const CloudSource& src, const RunSettings& s, Progress& progress);

// Estimates normals (timed over `reps`), returns the reference normals scored.
void estimate_normals(const Normals3D& n, Cloud& c, double mr, int reps, std::vector<double>& wall,
                      std::vector<double>& cpu, ChildTiming& res);

void describe_cloud_pair(json& rec, const CloudSource& src, const CloudSet& set, const CloudPair& p);
void set_normal_metrics(json& rec, const std::string& prefix, const NormalError& e, bool has_reference);

}  // namespace fb
