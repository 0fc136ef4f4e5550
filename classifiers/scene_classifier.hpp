#pragma once
// Scene classifiers (registry kind "classifier3d", extra["role"] =
// "scene-classifier"): complete polygon-labelling pipelines with features of
// their own, run by the classification3d task as peers of the MMM pipeline
// (descriptor + polygon classifier + label smoother, classifiers/scan_classifier.hpp)
// on the same scenes and scored with the same metrics. e.g. cgal.random-forest
// (classifiers/cgal_classification.cpp).
// Const after construction; a trained model's predict may be called concurrently.
#include <cstdint>
#include <memory>
#include <vector>

#include "datasets/range_scan.hpp"
#include "harness/core/kind.hpp"

namespace fb {

class SceneModel {
 public:
  virtual ~SceneModel() = default;
  // One label in [0, classes) per polygon of g, in polygon order.
  virtual std::vector<int> predict(const ScanPolygons& g) const = 0;
  virtual size_t features() const = 0;  // features per polygon the model was trained on
};

class SceneClassifier {
 public:
  virtual ~SceneClassifier() = default;
  // Trains on the labelled polygons of `scenes` (labels in [0, classes)).
  // Throws std::invalid_argument when the scenes hold no polygon.
  virtual std::unique_ptr<SceneModel> train(const std::vector<const ScanPolygons*>& scenes, int classes,
                                            std::uint64_t seed) const = 0;
};

template <>
struct Kind<SceneClassifier> {
  static constexpr const char* name = "classifier3d";
  static constexpr const char* what = "scene classifier";
};
inline constexpr const char* kRoleSceneClassifier = "scene-classifier";

}  // namespace fb
