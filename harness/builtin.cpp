// Explicit registration of every built-in component (no static initialisers:
// the linker would drop them from the static library). A new component adds
// one line here; tests/test_registry.cpp checks the list of names.
#include "classifiers/place_recognition.hpp"
#include "datasets/images2d.hpp"
#include "datasets/places.hpp"
#include "descriptors/descriptor2d.hpp"
#include "detectors/detector2d.hpp"
#include "harness/registry.hpp"
#include "harness/task.hpp"
#include "harness/transforms2d.hpp"

namespace fb {

void register_builtin_components(Registry& r) {
  // detector2d
  register_harris(r);
  register_harris_opencv(r);
  register_harris_laplace(r);
  register_opencv_detectors(r);
  // descriptor2d
  register_patch_descriptors(r);
  register_opencv_descriptors(r);
  // transform2d, dataset2d
  register_transforms2d(r);
  register_datasets2d(r);
  // dataset-places
  register_place_datasets(r);
  // classifier
  register_place_votes(r);
  register_hmm(r);
  // tasks
  register_repeatability2d(r);
  register_matching2d(r);
  register_places(r);
}

}  // namespace fb
