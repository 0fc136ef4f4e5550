// The one place that lists the descriptors of descriptors/. Adding one: its own .cpp
// (with its register function), one declaration and one call here, and its
// name in the registry test (tests/test_registry_suite.cpp).
#include "descriptors/register.hpp"
#include "harness/core/registry.hpp"

namespace fb {

void register_patch_descriptors(Registry& r);          // patch.cpp: descriptor2d: ssd, zncc
void register_opencv_descriptors(Registry& r);         // opencv_descriptors.cpp: descriptor2d
void register_pcl_features(Registry& r);               // features3d_pcl.cpp: normals3d, descriptor3d, global3d (PCL)
void register_lsh(Registry& r);                        // lsh.cpp: descriptor3d: local shape histograms
void register_features_file_descriptors(Registry& r);  // features_file.cpp: descriptor2d, descriptor3d: features.file
void register_command_descriptors(Registry& r);        // command.cpp: descriptor2d, descriptor3d: external commands

void register_descriptors(Registry& r) {
  register_patch_descriptors(r);
  register_opencv_descriptors(r);
  register_pcl_features(r);
  register_lsh(r);
  register_features_file_descriptors(r);
  register_command_descriptors(r);
}

}  // namespace fb
