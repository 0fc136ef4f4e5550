cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: Debian's PCLConfig pulls VTK, whose VTK::mpi target
# needs MPI::MPI_C, which FindMPI only provides when C is enabled.
project(featbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PCL 1.12 REQUIRED COMPONENTS common io features keypoints search kdtree)
find_package(CGAL REQUIRED)
find_package(benchmark REQUIRED)
find_package(GTest REQUIRED)
# OpenBLAS: single-precision GEMM for brute-force descriptor matching.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)
# Kolmogorov's Boykov-Kolmogorov max-flow (libmaxflow-dev), for the native alpha-expansion.
pkg_check_modules(MAXFLOW REQUIRED IMPORTED_TARGET maxflow)

# Provenance baked in at configure time (the report also records it at run time).
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE FB_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FB_GIT_COMMIT)
  set(FB_GIT_COMMIT "unknown")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(FB_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}}")
string(STRIP "${FB_CXX_FLAGS}" FB_CXX_FLAGS)

# The default suite is a JSON file embedded into the binary.
file(READ ${CMAKE_SOURCE_DIR}/suites/default.json FB_DEFAULT_SUITE_JSON)
configure_file(harness/core/build_info.cpp.in ${CMAKE_BINARY_DIR}/generated/build_info.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/suites/default.json)
# The report schema, embedded too: every report read is checked against it (reports/report_check.hpp).
file(READ ${CMAKE_SOURCE_DIR}/reports/report.schema.json FB_REPORT_SCHEMA_JSON)
configure_file(reports/report_schema.cpp.in ${CMAKE_BINARY_DIR}/generated/report_schema.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/reports/report.schema.json)
# valijson (libvalijson-dev) is header-only, in /usr/include.
find_path(FB_VALIJSON_DIR valijson/validator.hpp REQUIRED)

# Sanitizer builds (README: Guarantees; .ci/run builds both in build-asan/ and build-tsan/).
set(FEATBENCH_SANITIZE "" CACHE STRING "address (ASan + UBSan), thread (TSan), or empty")
if(FEATBENCH_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
  # Eigen turns off its "malloc is already aligned" assumption under
  # __SANITIZE_ADDRESS__ and then frees with handmade_aligned_free memory that
  # the uninstrumented libpcl allocated with plain malloc (FPFHEstimation's
  # destructor: a false heap-buffer-overflow). libpcl was built with the
  # assumption on (glibc's malloc aligns to 16 on x86-64), so say the same here.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
elseif(FEATBENCH_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=thread)
elseif(NOT FEATBENCH_SANITIZE STREQUAL "")
  message(FATAL_ERROR "FEATBENCH_SANITIZE must be address, thread or empty, not '${FEATBENCH_SANITIZE}'")
endif()
# libFuzzer coverage on every translation unit (clang only); the fuzz targets link -fsanitize=fuzzer.
option(FEATBENCH_FUZZ "build fuzz/ as libFuzzer targets (clang)" OFF)
if(FEATBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "FEATBENCH_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
option(FEATBENCH_BENCH "build the Google Benchmark binary (bench/)" ON)

set(FB_DATA_DIR "/usr/share/doc/opencv-doc/examples" CACHE PATH "Root of the opencv-doc examples (real data)")

add_library(featbench_core STATIC
  ${CMAKE_BINARY_DIR}/generated/build_info.cpp
  harness/core/params.cpp
  harness/core/registry.cpp
  harness/app/suite.cpp
  harness/app/runner.cpp
  datasets/transforms2d.cpp
  harness/geometry/geometry2d.cpp
  harness/metrics/repeatability2d.cpp
  harness/tasks/pairs2d.cpp
  harness/tasks/repeatability2d.cpp
  harness/tasks/matching2d.cpp
  harness/tasks/pairs3d.cpp
  harness/tasks/repeatability3d.cpp
  harness/tasks/matching3d.cpp
  harness/tasks/recognition3d.cpp
  harness/tasks/edges2d.cpp
  harness/metrics/edges_eval.cpp
  harness/tasks/places.cpp
  harness/app/builtin.cpp
  harness/core/util.cpp
  harness/tasks/input_guard.cpp
  detectors/corner_selection.cpp
  detectors/harris.cpp
  detectors/harris_opencv.cpp
  detectors/harris_laplace.cpp
  detectors/opencv_detectors.cpp
  detectors/edge2d.cpp
  detectors/cumani.cpp
  detectors/edges_opencv.cpp
  detectors/log_edges.cpp
  detectors/sobel_color.cpp
  detectors/reconstruction2d.cpp
  descriptors/patch.cpp
  descriptors/opencv_descriptors.cpp
  descriptors/matching.cpp
  datasets/images2d.cpp
  datasets/cloud3d.cpp
  datasets/io3d_pcl.cpp
  descriptors/features3d_pcl.cpp
  detectors/keypoints3d_pcl.cpp
  descriptors/lsh.cpp
  descriptors/normal_error.cpp
  datasets/transforms3d.cpp
  datasets/edges2d.cpp
  datasets/places.cpp
  datasets/range_scan.cpp
  datasets/range_scan_cgal.cpp
  classifiers/scan_classifiers.cpp
  classifiers/object_features.cpp
  classifiers/alpha_expansion_cgal.cpp
  classifiers/alpha_expansion.cpp
  classifiers/cgal_classification.cpp
  harness/tasks/classification3d.cpp
  classifiers/hmm.cpp
  classifiers/place_votes.cpp
  reports/report.cpp
  reports/report_check.cpp
  ${CMAKE_BINARY_DIR}/generated/report_schema.cpp
  reports/provenance.cpp
  reports/calibration.cpp
  reports/mann_whitney.cpp
  reports/compare.cpp
  reports/table.cpp
  reports/plot.cpp
  reports/html.cpp
)
target_include_directories(featbench_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(featbench_core PUBLIC FB_DATA_DIR="${FB_DATA_DIR}")
# The source path only where it is used (provenance reads the git state there), so
# that object files do not depend on where the checkout lies (ccache hits across clones).
set_property(SOURCE reports/provenance.cpp APPEND PROPERTY COMPILE_DEFINITIONS FB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(featbench_core PUBLIC
  ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb PkgConfig::OPENBLAS PkgConfig::MAXFLOW)
target_compile_options(featbench_core PRIVATE -Wall -Wextra)
# Only provenance.cpp includes PCL/CGAL headers (their version macros; CGAL is header-only
# and CGAL::CGAL adds -isystem /usr/include and -frounding-math, so it is not linked here);
# or put heavy headers in few translation units.
find_path(FB_PCL_CONFIG_DIR pcl/pcl_config.h HINTS ${PCL_INCLUDE_DIRS} REQUIRED)
set_source_files_properties(reports/provenance.cpp PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
# The PCL translation units (3D I/O, features, keypoints): PCL's include
# directories and definitions on these files only, its libraries on the target.
set(FB_PCL_SOURCES datasets/io3d_pcl.cpp descriptors/features3d_pcl.cpp detectors/keypoints3d_pcl.cpp)
# Only pcl-1.x itself: PCL_INCLUDE_DIRS also lists /usr/include, which as a
# system directory would break #include_next in libstdc++.
set_source_files_properties(${FB_PCL_SOURCES} PROPERTIES INCLUDE_DIRECTORIES "${FB_PCL_CONFIG_DIR}")
target_link_libraries(featbench_core PRIVATE pcl_common pcl_io pcl_features pcl_keypoints pcl_search pcl_kdtree
  pcl_filters pcl_octree)

# CGAL Classification (header-only, like the other CGAL files: CGAL::CGAL is not
# linked). Its Point_set_feature_generator needs Eigen (CGAL_EIGEN3_ENABLED);
# CGAL_LINKED_WITH_TBB turns on its parallel code paths (TBB is linked already).
# Only this file includes the Classification headers (heavy to compile).
set_source_files_properties(classifiers/cgal_classification.cpp PROPERTIES
  COMPILE_DEFINITIONS "CGAL_EIGEN3_ENABLED;CGAL_LINKED_WITH_TBB")

add_executable(featbench harness/app/main.cpp)
target_link_libraries(featbench PRIVATE featbench_core CLI11::CLI11)
target_compile_options(featbench PRIVATE -Wall -Wextra)

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)
if(FEATBENCH_BENCH)
  add_subdirectory(bench)
endif()
