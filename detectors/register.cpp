// The one place that lists the detectors of detectors/. Adding one: its own .cpp
// (with its register function), one declaration and one call here, and its
// name in the registry test (tests/test_registry_suite.cpp).
#include "detectors/register.hpp"
#include "harness/core/build_options.hpp"
#include "harness/core/registry.hpp"

namespace fb {

void register_harris(Registry& r);                   // harris.cpp: detector2d
void register_harris_opencv(Registry& r);            // harris_opencv.cpp: detector2d
void register_harris_laplace(Registry& r);           // harris_laplace.cpp: detector2d
void register_hessian_laplace(Registry& r);          // hessian_laplace.cpp: detector2d
void register_affine_detectors(Registry& r);         // affine_detectors.cpp: detector2d: harris-affine, hessian-affine
void register_opencv_detectors(Registry& r);         // opencv_detectors.cpp: detector2d: the OpenCV Feature2D wrappers
void register_mser_opencv(Registry& r);              // mser_opencv.cpp: detector2d: mser.opencv (ellipses)
void register_cumani(Registry& r);                   // cumani.cpp: edge2d
void register_edges_opencv(Registry& r);             // edges_opencv.cpp: edge2d
void register_log_edges(Registry& r);                // log_edges.cpp: edge2d
void register_sobel_color(Registry& r);              // sobel_color.cpp: edge2d
void register_pcl_keypoints(Registry& r);            // keypoints3d_pcl.cpp: detector3d (PCL)
void register_features_file_detectors(Registry& r);  // features_file.cpp: detector2d, detector3d: features.file
void register_command_detectors(Registry& r);        // command.cpp: detector2d, detector3d: external commands

// The components of this folder's optional parts (README: Build options):
// registered when the part is built, named as not built otherwise.
const std::vector<OptionalComponent>& optional_detectors() {
  static const std::vector<OptionalComponent> t = {{"detector3d", "harris3d.pcl", "pcl"},
                                                   {"detector3d", "iss3d.pcl", "pcl"},
                                                   {"detector3d", "sift3d.pcl", "pcl"}};
  return t;
}

void register_detectors(Registry& r) {
  register_harris(r);
  register_harris_opencv(r);
  register_harris_laplace(r);
  register_hessian_laplace(r);
  register_affine_detectors(r);  // after harris-laplace and hessian-laplace, whose parameters it takes
  register_opencv_detectors(r);
  register_mser_opencv(r);
  register_cumani(r);
  register_edges_opencv(r);
  register_log_edges(r);
  register_sobel_color(r);
#if FB_BUILT(PCL)
  register_pcl_keypoints(r);
#endif
  register_features_file_detectors(r);
  register_command_detectors(r);
  r.note_not_built(optional_detectors());
}

}  // namespace fb
