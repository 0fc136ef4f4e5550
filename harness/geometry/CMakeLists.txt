# harness/geometry: 2D geometry and homographies, point clouds, the kd-tree
# (nanoflann, header-only) and the mesh resolution.
add_library(featbench_geometry STATIC
  geometry2d.cpp
  cloud3d.cpp
  rigid.cpp
)
target_link_libraries(featbench_geometry PUBLIC featbench_core ${OpenCV_LIBS} Eigen3::Eigen)
target_compile_options(featbench_geometry PRIVATE -Wall -Wextra)
# PCL: the registration peer of the native RANSAC (rigid_pcl.cpp, the one PCL
# translation unit of this folder).
if(FEATBENCH_WITH_PCL)
  target_sources(featbench_geometry PRIVATE rigid_pcl.cpp)
  set_source_files_properties(rigid_pcl.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
  target_link_libraries(featbench_geometry PRIVATE ${FB_PCL_LIBS} pcl_registration pcl_sample_consensus)
endif()
