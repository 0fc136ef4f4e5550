cmake_minimum_required(VERSION 3.22)
# C is enabled on purpose: Debian's PCLConfig pulls VTK, whose VTK::mpi target
# needs MPI::MPI_C, which FindMPI only provides when C is enabled.
project(featbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Every layer library is also linked into the shared libfeatbench.so (the
# installed package, and what run-time plugins resolve against).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# The plugin ABI (harness/core/version.hpp.in): bump when a public interface
# changes in a way that breaks compiled plugins (6: Edge2D::find takes an
# EdgeRequest; 5: the place world's members and the dataset and filter
# interfaces' new methods; 4: SequenceModel gained the
# new-place state's virtual methods; 3: Descriptor2D::describe_regions, the
# affine shapes; 2: ImageItem::pairs, ComponentRef::alias,
# per-instance library objects; 1: the first installed package).
set(FB_ABI_VERSION 6)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
# The optional heavy parts (README: Build options), each on by default. OFF: its
# translation units are not compiled, its components are not registered (a
# suite naming one is told which option builds it), its package is not looked
# for, and its tests are skipped with that reason. The generated
# harness/core/build_options.hpp tells the code (FB_BUILT(PCL), ...).
option(FEATBENCH_WITH_PCL "PCL: normals.pcl, the 3D keypoints and descriptors (*.pcl), binary_compressed PCD" ON)
option(FEATBENCH_WITH_CGAL "CGAL: the simulated-scans dataset, cgal.random-forest, the cgal/cgal-csr MRF solvers" ON)
option(FEATBENCH_WITH_BROWSER_TESTS "the HTML layout test in headless Chromium (tests/test_html.cpp)" ON)
# As ON / OFF (featbenchConfig.cmake's featbench_WITH_*) and 1 / 0 (build_options.hpp),
# whatever true or false value was given.
foreach(_part PCL CGAL BROWSER_TESTS)
  if(FEATBENCH_WITH_${_part})
    set(FEATBENCH_WITH_${_part} ON)
    set(FB_WITH_${_part}_01 1)
  else()
    set(FEATBENCH_WITH_${_part} OFF)
    set(FB_WITH_${_part}_01 0)
  endif()
endforeach()
if(FEATBENCH_WITH_PCL)
  find_package(PCL 1.12 REQUIRED COMPONENTS common io features keypoints search kdtree)
endif()
if(FEATBENCH_WITH_CGAL)
  find_package(CGAL REQUIRED)
endif()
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
# python3-skimage's data files: the Middlebury 2014 Motorcycle stereo pair of the stereo-pairs dataset.
set(FB_SKIMAGE_DATA_DIR "/usr/lib/python3/dist-packages/skimage/data" CACHE PATH "python3-skimage's data folder (real data)")

# Real labelled LiDAR (issue 13): Debian's libcgal-demo ships CGAL's data as a
# tarball; the labelled-cloud dataset's cgal-data:<path> reads the files
# extracted from it here, into the build directory (re-extracted when the
# tarball changes). Missing tarball: a warning, and the b9 tests fail.
set(FB_CGAL_DATA_TARBALL "/usr/share/doc/libcgal-dev/data.tar.gz" CACHE FILEPATH
    "libcgal-demo's data tarball (b9_training.ply)")
set(FB_CGAL_DATA_DIR "")
if(FEATBENCH_WITH_CGAL)
  set(FB_CGAL_DATA_DIR "${CMAKE_BINARY_DIR}/data/cgal")
  if(EXISTS "${FB_CGAL_DATA_TARBALL}")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${FB_CGAL_DATA_TARBALL}")
    if(NOT EXISTS "${FB_CGAL_DATA_DIR}/points_3/b9_training.ply"
       OR "${FB_CGAL_DATA_TARBALL}" IS_NEWER_THAN "${FB_CGAL_DATA_DIR}/points_3/b9_training.ply")
      file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/data/cgal-extract")
      file(ARCHIVE_EXTRACT INPUT "${FB_CGAL_DATA_TARBALL}" DESTINATION "${CMAKE_BINARY_DIR}/data/cgal-extract"
           PATTERNS "data/points_3/b9_training.ply")
      file(MAKE_DIRECTORY "${FB_CGAL_DATA_DIR}/points_3")
      file(COPY "${CMAKE_BINARY_DIR}/data/cgal-extract/data/points_3/b9_training.ply"
           DESTINATION "${FB_CGAL_DATA_DIR}/points_3")
      file(REMOVE_RECURSE "${CMAKE_BINARY_DIR}/data/cgal-extract")
    endif()
  else()
    message(WARNING "${FB_CGAL_DATA_TARBALL} not found (Debian's libcgal-demo): the labelled-cloud dataset's "
                    "cgal-data: files (b9_training.ply) are missing and their tests fail")
  endif()
endif()

# One static library per layer (README: Layout). Each folder's CMakeLists.txt
# lists its sources and declares what it depends on; tests/check_layers.cmake
# (ctest "layers") checks that every #include goes down the layers.
#   harness/core <- harness/geometry <- datasets <- detectors <- descriptors
#   <- classifiers <- harness/metrics <- harness/tasks <- harness/app
#   harness/core <- reports <- harness/app
# PCL: its include directory on the few translation units that wrap it, its
# libraries on their folder's target. Only pcl-1.x itself: PCL_INCLUDE_DIRS
# also lists /usr/include, which as a system directory would break
# #include_next in libstdc++.
if(FEATBENCH_WITH_PCL)
  find_path(FB_PCL_CONFIG_DIR pcl/pcl_config.h HINTS ${PCL_INCLUDE_DIRS} REQUIRED)
  set(FB_PCL_LIBS pcl_common pcl_io pcl_features pcl_keypoints pcl_search pcl_kdtree pcl_filters pcl_octree)
else()
  set(FB_PCL_CONFIG_DIR "")
  set(FB_PCL_LIBS "")
endif()
add_subdirectory(harness/core)
add_subdirectory(harness/geometry)
add_subdirectory(datasets)
add_subdirectory(detectors)
add_subdirectory(descriptors)
add_subdirectory(classifiers)
add_subdirectory(harness/metrics)
add_subdirectory(harness/tasks)
add_subdirectory(reports)
add_subdirectory(harness/app)

include(cmake/install.cmake)

enable_testing()
add_subdirectory(tests)
add_subdirectory(fuzz)
if(FEATBENCH_BENCH)
  add_subdirectory(bench)
endif()
