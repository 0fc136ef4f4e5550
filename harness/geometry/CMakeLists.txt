# harness/geometry: 2D geometry and homographies, point clouds, the kd-tree
# (nanoflann, header-only) and the mesh resolution.
add_library(featbench_geometry STATIC
  geometry2d.cpp
  cloud3d.cpp
  rigid.cpp
)
target_link_libraries(featbench_geometry PUBLIC featbench_core ${OpenCV_LIBS} Eigen3::Eigen)
target_compile_options(featbench_geometry PRIVATE -Wall -Wextra)
