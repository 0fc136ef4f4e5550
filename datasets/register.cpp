// The one place that lists the datasets of datasets/. Adding one: its own .cpp
// (with its register function), one declaration and one call here, and its
// name in the registry test (tests/test_registry_suite.cpp).
#include "datasets/register.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

void register_datasets2d(Registry& r);         // images2d.cpp: dataset2d: synthetic2d, opencv-doc images, graffiti pair
void register_stereo_datasets(Registry& r);    // stereo2d.cpp: dataset2d: stereo-pairs (Motorcycle, Aloe)
void register_sequence_datasets(Registry& r);  // sequences2d.cpp: dataset2d: homography-sequences (Oxford, HPatches)
void register_transforms2d(Registry& r);       // transforms2d.cpp: transform2d
void register_edge_datasets(Registry& r);      // edges2d.cpp: edgeset2d
void register_place_datasets(Registry& r);     // places.cpp: dataset-places
void register_datasets3d(Registry& r);         // cloud3d.cpp: dataset3d
void register_transforms3d(Registry& r);       // transforms3d.cpp: transform3d
void register_scan_datasets(Registry& r);      // range_scan.cpp: scanset3d (CGAL ray casting: range_scan_cgal.cpp)
void register_labelled_cloud(Registry& r);     // labelled_cloud.cpp: scanset3d labelled-cloud (real LiDAR from disk)
void register_fragment_datasets(Registry& r);  // fragments3dmatch.cpp: dataset3d fragments-3dmatch (3DMatch scenes)

// The components of this folder's optional parts (README: Build options):
// registered when the part is built, named as not built otherwise. (Without
// PCL, the cloud reader refuses binary_compressed PCD: io3d_pcl.cpp.)
const std::vector<OptionalComponent>& optional_datasets() {
  static const std::vector<OptionalComponent> t = {{"scanset3d", "simulated-scans", "cgal"}};
  return t;
}

void register_datasets(Registry& r) {
  register_datasets2d(r);
  register_sequence_datasets(r);
  register_stereo_datasets(r);
  register_transforms2d(r);
  register_edge_datasets(r);
  register_place_datasets(r);
  register_datasets3d(r);
  register_transforms3d(r);
  register_labelled_cloud(r);
  register_fragment_datasets(r);
#if FB_BUILT(CGAL)
  register_scan_datasets(r);
#endif
  r.note_not_built(optional_datasets());
}

}  // namespace fb
