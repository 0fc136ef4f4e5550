# harness/core: errors, util, params, registry, build info, parallel_for, timed
# repetitions, footprints. Depends on nothing in the project.
add_library(featbench_core STATIC
  ${CMAKE_BINARY_DIR}/generated/build_info.cpp
  command.cpp
  params.cpp
  process.cpp
  registry.cpp
  util.cpp
)
target_include_directories(featbench_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(featbench_core PUBLIC nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(featbench_core PRIVATE -Wall -Wextra)
