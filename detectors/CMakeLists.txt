# detectors/: 2D keypoint detectors, 2D edge detectors, 3D normals and keypoints.
add_library(featbench_detectors STATIC
  register.cpp
  detector2d.cpp
  detector3d.cpp
  feature_io.cpp
  features_file.cpp
  corner_selection.cpp
  harris.cpp
  harris_opencv.cpp
  harris_laplace.cpp
  hessian_laplace.cpp
  affine_adaptation.cpp
  affine_detectors.cpp
  opencv_detectors.cpp
  mser_opencv.cpp
  edge2d.cpp
  cumani.cpp
  edges_opencv.cpp
  log_edges.cpp
  sobel_color.cpp
  reconstruction2d.cpp
  command.cpp
)
target_link_libraries(featbench_detectors PUBLIC featbench_datasets)
# harris's AVX2 path reproduces OpenCV's float filters operation by operation
# (explicit FMAs where they use them): no other multiply-add may be fused.
set_source_files_properties(harris.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_options(featbench_detectors PRIVATE -Wall -Wextra)
# cumani's scalar row tails and canny.opencv's gradient-plane loop
# (edges_opencv.cpp) take float square roots: without errno (which std::sqrt
# would otherwise have to set for a negative argument) they are inlined and
# vectorise (sqrtps, correctly rounded as sqrtf: the same values).
set_source_files_properties(cumani.cpp edges_opencv.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# PCL: the 3D keypoint detectors (sift3d.pcl, iss3d.pcl, harris3d.pcl).
if(FEATBENCH_WITH_PCL)
  target_sources(featbench_detectors PRIVATE keypoints3d_pcl.cpp)
  set_source_files_properties(keypoints3d_pcl.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
  target_link_libraries(featbench_detectors PRIVATE ${FB_PCL_LIBS})
endif()
