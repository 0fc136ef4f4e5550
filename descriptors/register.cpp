// The one place that lists the descriptors of descriptors/. Adding one: its own .cpp
// (with its register function), one declaration and one call here, and its
// name in the registry test (tests/test_registry_suite.cpp).
#include "descriptors/register.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

void register_patch_descriptors(Registry& r);          // patch.cpp: descriptor2d: ssd, zncc
void register_opencv_descriptors(Registry& r);         // opencv_descriptors.cpp: descriptor2d
void register_pcl_features(Registry& r);               // features3d_pcl.cpp: normals3d, descriptor3d, global3d (PCL)
void register_lsh(Registry& r);                        // lsh.cpp: descriptor3d: local shape histograms
void register_features_file_descriptors(Registry& r);  // features_file.cpp: descriptor2d, descriptor3d: features.file
void register_command_descriptors(Registry& r);        // command.cpp: descriptor2d, descriptor3d: external commands

// The components of this folder's optional parts (README: Build options):
// registered when the part is built, named as not built otherwise.
const std::vector<OptionalComponent>& optional_descriptors() {
  static const std::vector<OptionalComponent> t = {{"normals3d", "normals.pcl", "pcl"},
                                                   {"descriptor3d", "fpfh.pcl", "pcl"},
                                                   {"descriptor3d", "pfh.pcl", "pcl"},
                                                   {"descriptor3d", "shot.pcl", "pcl"},
                                                   {"global3d", "vfh.pcl", "pcl"}};
  return t;
}

void register_descriptors(Registry& r) {
  register_patch_descriptors(r);
  register_opencv_descriptors(r);
#if FB_BUILT(PCL)
  register_pcl_features(r);
#endif
  register_lsh(r);
  register_features_file_descriptors(r);
  register_command_descriptors(r);
  r.note_not_built(optional_descriptors());
}

}  // namespace fb
