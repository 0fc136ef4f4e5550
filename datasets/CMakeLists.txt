# datasets/: image, edge, cloud, place and range-scan datasets, and the 2D/3D
# transforms that generate pairs with exact ground truth.
add_library(featbench_datasets STATIC
  register.cpp
  images2d.cpp
  sequences2d.cpp
  transforms2d.cpp
  edges2d.cpp
  places.cpp
  cloud3d.cpp
  cloud_write.cpp
  io3d_pcl.cpp
  transforms3d.cpp
  range_scan.cpp
  labelled_cloud.cpp
  fragments3dmatch.cpp
  numpy_io.cpp
  stereo2d.cpp
  patches2d.cpp
  hpatches_tasks.cpp
)
target_link_libraries(featbench_datasets PUBLIC featbench_geometry)
target_compile_options(featbench_datasets PRIVATE -Wall -Wextra)
# libzip (Debian's libzip-dev) reads and writes the NumPy .npz archives of numpy_io.cpp.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
target_link_libraries(featbench_datasets PRIVATE PkgConfig::LIBZIP)
set_property(SOURCE images2d.cpp APPEND PROPERTY COMPILE_DEFINITIONS FB_DATA_DIR="${FB_DATA_DIR}")
set_property(SOURCE stereo2d.cpp APPEND PROPERTY COMPILE_DEFINITIONS FB_SKIMAGE_DATA_DIR="${FB_SKIMAGE_DATA_DIR}")
# cgal-data:<path> of the labelled-cloud dataset: the files the top-level
# CMakeLists.txt extracts from libcgal-demo's data tarball (empty without CGAL).
set_property(SOURCE labelled_cloud.cpp APPEND PROPERTY COMPILE_DEFINITIONS FB_CGAL_DATA_DIR="${FB_CGAL_DATA_DIR}")
# The one PCL translation unit of this folder: featbench's own PLY/PCD reader,
# which takes only PCL's LZF decoder for binary_compressed PCD (without PCL
# such a file is refused).
if(FEATBENCH_WITH_PCL)
  set_source_files_properties(io3d_pcl.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
  target_link_libraries(featbench_datasets PRIVATE ${FB_PCL_LIBS})
endif()
# CGAL: the ray casting of the simulated scanner (the simulated-scans dataset, range_scan.cpp).
if(FEATBENCH_WITH_CGAL)
  target_sources(featbench_datasets PRIVATE range_scan_cgal.cpp)
endif()
