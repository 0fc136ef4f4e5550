// Explicit registration of every built-in component (no static initialisers:
// the linker would drop them from the static library). A new component adds
// one line here; tests/test_registry.cpp checks the list of names.
#include "datasets/cloud3d.hpp"
#include "datasets/edges2d.hpp"
#include "datasets/images2d.hpp"
#include "descriptors/descriptor3d.hpp"
#include "datasets/transforms3d.hpp"
#include "classifiers/place_recognition.hpp"
#include "classifiers/scan_classifier.hpp"
#include "classifiers/scene_classifier.hpp"
#include "datasets/range_scan.hpp"
#include "datasets/places.hpp"
#include "descriptors/descriptor2d.hpp"
#include "detectors/detector2d.hpp"
#include "detectors/edge2d.hpp"
#include "harness/app/builtin.hpp"
#include "harness/core/registry.hpp"
#include "harness/tasks/task.hpp"
#include "datasets/transforms2d.hpp"

namespace fb {

// harness/tasks/edges2d.cpp (declared here, not in the widely included task.hpp).
void register_edges2d(Registry& r);
// harness/tasks/classification3d.cpp
void register_classification3d(Registry& r);

void register_builtin_components(Registry& r) {
  // detector2d
  register_harris(r);
  register_harris_opencv(r);
  register_harris_laplace(r);
  register_opencv_detectors(r);
  // edge2d
  register_cumani(r);
  register_edges_opencv(r);
  register_log_edges(r);
  register_sobel_color(r);
  // descriptor2d
  register_patch_descriptors(r);
  register_opencv_descriptors(r);
  // transform2d, dataset2d
  register_transforms2d(r);
  register_datasets2d(r);
  // 3D: datasets, transforms, normals, detectors, descriptors
  register_datasets3d(r);
  register_transforms3d(r);
  register_pcl_features(r);
  register_pcl_keypoints(r);
  register_lsh(r);
  register_edge_datasets(r);
  // dataset-places, classifier
  register_place_datasets(r);
  register_place_votes(r);
  register_hmm(r);
  // scanset3d, classifier3d (range-scan classification)
  register_scan_datasets(r);
  register_scan_classifiers(r);
  register_object_features(r);
  register_cgal_classification(r);
  // tasks
  register_repeatability2d(r);
  register_matching2d(r);
  register_repeatability3d(r);
  register_matching3d(r);
  register_recognition3d(r);
  register_edges2d(r);
  register_places(r);
  register_classification3d(r);
}

}  // namespace fb

namespace fb {

const Registry& builtin_registry() {
  static const Registry r = [] {
    Registry reg;
    register_builtin_components(reg);
    return reg;
  }();
  return r;
}

}  // namespace fb
