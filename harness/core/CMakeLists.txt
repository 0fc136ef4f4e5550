# harness/core: errors, util, params, registry, build info, parallel_for, timed
# repetitions, footprints. Depends on nothing in the project.
add_library(featbench_core STATIC
  ${CMAKE_BINARY_DIR}/generated/build_info.cpp
  command.cpp
  params.cpp
  process.cpp
  registry.cpp
  sha256.cpp
  input_files.cpp
  util.cpp
)
# harness/core/version.hpp is generated (version.hpp.in) under generated/include.
configure_file(version.hpp.in ${CMAKE_BINARY_DIR}/generated/include/harness/core/version.hpp @ONLY)
# harness/core/build_options.hpp too: the optional parts built (FEATBENCH_WITH_PCL, ...), as 0/1 macros.
configure_file(build_options.hpp.in ${CMAKE_BINARY_DIR}/generated/include/harness/core/build_options.hpp @ONLY)
target_include_directories(featbench_core PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated/include)
target_link_libraries(featbench_core PUBLIC nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(featbench_core PRIVATE -Wall -Wextra)
