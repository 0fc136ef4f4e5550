# descriptors/: 2D patch and OpenCV descriptors with their matcher, 3D local
# (PCL, LSH) and global descriptors.
add_library(featbench_descriptors STATIC
  register.cpp
  descriptor2d.cpp
  descriptor3d.cpp
  patch.cpp
  opencv_descriptors.cpp
  matching.cpp
  lsh.cpp
  features_file.cpp
  command.cpp
)
target_link_libraries(featbench_descriptors PUBLIC featbench_detectors PRIVATE PkgConfig::OPENBLAS)
target_compile_options(featbench_descriptors PRIVATE -Wall -Wextra)
# PCL: normals.pcl, pfh.pcl / fpfh.pcl / shot.pcl, vfh.pcl.
if(FEATBENCH_WITH_PCL)
  target_sources(featbench_descriptors PRIVATE features3d_pcl.cpp)
  set_source_files_properties(features3d_pcl.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
  target_link_libraries(featbench_descriptors PRIVATE ${FB_PCL_LIBS})
endif()
